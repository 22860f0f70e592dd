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
  libcpp-httplib-dev                 # the live view's HTTP server
  nlohmann-json3-dev                 # the live view's JSON requests
  libboost-dev                       # Boost.Beast: the Foxglove WebSocket bridge
  libzstd-dev zlib1g-dev             # MCAP logs: zstd chunks, CRC-32
  chromium                           # the live view's browser test (driven by puppeteer-core)
  clang libclang-rt-14-dev           # the libFuzzer harnesses (tests/fuzz, docs/fuzzing.md)
)
# Node.js and npm for the page's tests, unless a Node is already installed.
command -v node >/dev/null || packages+=(nodejs)
command -v npm >/dev/null || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo=()
  if [ "$(id -u)" -ne 0 ]; then sudo=(sudo); fi
  echo "install-deps: installing ${missing[*]}"
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# The npm packages of the Node tests (tests/web: puppeteer-core, @foxglove/ws-protocol; tests/mcap:
# @mcap/core), each from its committed lock file; again only when the lock file is newer than what is
# installed.
root="$(cd "$(dirname "$0")/.." && pwd)"
for dir in "$root/tests/web" "$root/tests/mcap"; do
  if [ ! -f "$dir/node_modules/.package-lock.json" ] || [ "$dir/package-lock.json" -nt "$dir/node_modules/.package-lock.json" ]; then
    echo "install-deps: npm ci in ${dir#"$root"/}"
    (cd "$dir" && npm ci --no-audit --no-fund --silent)
  fi
done
