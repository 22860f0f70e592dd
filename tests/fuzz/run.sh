#!/usr/bin/env bash
# Runs each libFuzzer harness for SECONDS from its seed corpus (tests/fuzz/corpus/NAME; the world
# harness also from worlds/). Exits non-zero at the first finding: a crash, a leak, undefined
# behaviour, an input slower than 10 s or a reader that throws anything but a one-line Error. The
# corpus grows in a temporary folder, never in the repository; findings are kept in
# BUILD_DIR/fuzz-findings/.
# usage: tests/fuzz/run.sh BUILD_DIR [SECONDS [NAME...]]   (docs/fuzzing.md)
# FUZZ_SEED (default 1) seeds libFuzzer's mutations, so that CI's runs repeat; vary it by hand.
# -close_fd_mask=2: the harness's stderr is discarded (decoders chatter there, and stereonav silences
# it around them), while libFuzzer's and the sanitizers' reports keep a copy of it, so a crash inside
# a silenced decoder is still reported. A finding's input is printed in base64, so that a CI log
# alone reproduces it: base64 -d > input && build-fuzz/tests/fuzz/fuzz_NAME input.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build=$(cd "$1" && pwd)
seconds=${2:-30}
shift $(($# < 2 ? $# : 2))
names=("$@")
[ ${#names[@]} -gt 0 ] || names=(world robot_config calibration pfm image csv frame board_line mcap kitti faults bench_results viewer)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$build/fuzz-findings"
for name in "${names[@]}"; do
  harness="$build/tests/fuzz/fuzz_$name"
  [ -x "$harness" ] || { echo "fuzz: $harness is missing: build the target fuzz_all (-DSTEREONAV_FUZZ=ON)"; exit 2; }
  seeds=("$root/tests/fuzz/corpus/$name")
  [ "$name" = world ] && seeds+=("$root/worlds")
  for dir in "${seeds[@]}"; do
    [ -n "$(ls -A "$dir" 2>/dev/null)" ] || { echo "fuzz: the seed corpus $dir is missing or empty: add a seed file there"; exit 2; }
  done
  mkdir -p "$work/$name"
  touch "$work/$name.start"  # findings newer than this are this run's
  if "$harness" -seed="${FUZZ_SEED:-1}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 -close_fd_mask=2 \
      -artifact_prefix="$build/fuzz-findings/$name-" "$work/$name" "${seeds[@]}" >"$work/$name.log" 2>&1; then
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$work/$name.log" | grep -o '[0-9]*$' || echo '?')
    echo "fuzz_$name: $seconds s, $runs inputs, no finding"
  else
    echo "fuzz_$name: FINDING (inputs in $build/fuzz-findings/)"
    tail -n 60 "$work/$name.log"
    for input in "$build/fuzz-findings/$name-"*; do
      [ -f "$input" ] && [ "$input" -nt "$work/$name.start" ] || continue
      echo "fuzz_$name: $(basename "$input"), $(stat -c %s "$input") bytes, base64:"
      head -c 65536 "$input" | base64 -w 0
      echo
    done
    exit 1
  fi
done
