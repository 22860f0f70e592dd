#!/usr/bin/env bash
# Installs every Debian 12 package that stereonav's build, tests and benchmarks need.
# Idempotent; prints nothing when everything is already there. Uses sudo when not run as root.
set -euo pipefail

packages=(
  g++ cmake ninja-build pkg-config   # toolchain (CMake >= 3.25, Ninja)
  libeigen3-dev                      # matrices, poses
  libopencv-dev                      # image I/O, calibration, rectification; cv::StereoBM as the peer
  libfmt-dev libspdlog-dev           # formatting, logging
  libcli11-dev                       # command line
  libyaml-cpp-dev                    # config and world files
  libgtest-dev libgmock-dev          # tests
  libbenchmark-dev                   # benchmarks
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

sudo=()
if [ "$(id -u)" -ne 0 ]; then sudo=(sudo); fi
echo "install-deps: installing ${missing[*]}"
"${sudo[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
