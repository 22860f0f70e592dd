#!/usr/bin/env bash
# Runs each libFuzzer harness for SECONDS from its seed corpus (tests/fuzz/corpus/NAME; the world
# harness also from worlds/). Exits non-zero at the first finding: a crash, a leak, undefined
# behaviour, an input slower than 10 s or a reader that throws anything but a one-line Error. The
# corpus grows in a temporary folder, never in the repository; findings are kept in
# BUILD_DIR/fuzz-findings/. With FUZZ_JOBS > 1 it stops at the end of the batch with the finding.
# usage: tests/fuzz/run.sh BUILD_DIR [SECONDS [NAME...]]   (docs/fuzzing.md)
# FUZZ_SEED (default 1) seeds libFuzzer's mutations, so that CI's runs repeat; vary it by hand.
# FUZZ_JOBS (default 1) harnesses run at a time, each on its own core.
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
# FUZZ_JOBS harnesses at a time (default 1; CI runs two, one a core). Reports in the names' order.
jobs=${FUZZ_JOBS:-1}
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || { echo "fuzz: FUZZ_JOBS=$jobs: give a whole number of harnesses to run at a time, 1 or more"; exit 2; }
# The seed folders of harness NAME, into the caller's array `seeds`.
seeds_of() {
  seeds=("$root/tests/fuzz/corpus/$1")
  if [ "$1" = world ]; then seeds+=("$root/worlds"); fi
}
# One harness: its summary line (or its finding's report) goes to $work/NAME.report; the status says
# whether it found something.
fuzz_one() {
  local name=$1 harness="$build/tests/fuzz/fuzz_$1" seeds
  seeds_of "$name"
  mkdir -p "$work/$name"
  touch "$work/$name.start"  # findings newer than this are this run's
  if "$harness" -seed="${FUZZ_SEED:-1}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 -close_fd_mask=2 \
      -artifact_prefix="$build/fuzz-findings/$name-" "$work/$name" "${seeds[@]}" >"$work/$name.log" 2>&1; then
    local runs
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$work/$name.log" | grep -o '[0-9]*$' || echo '?')
    echo "fuzz_$name: $seconds s, $runs inputs, no finding" >"$work/$name.report"
    return 0
  fi
  {
    echo "fuzz_$name: FINDING (inputs in $build/fuzz-findings/)"
    tail -n 60 "$work/$name.log"
    for input in "$build/fuzz-findings/$name-"*; do
      [ -f "$input" ] && [ "$input" -nt "$work/$name.start" ] || continue
      echo "fuzz_$name: $(basename "$input"), $(stat -c %s "$input") bytes, base64:"
      head -c 65536 "$input" | base64 -w 0
      echo
    done
  } >"$work/$name.report"
  return 1
}

# Check every harness and corpus before the first run.
for name in "${names[@]}"; do
  harness="$build/tests/fuzz/fuzz_$name"
  [ -x "$harness" ] || { echo "fuzz: $harness is missing: build the target fuzz_all (-DSTEREONAV_FUZZ=ON)"; exit 2; }
  seeds_of "$name"
  for dir in "${seeds[@]}"; do
    [ -n "$(ls -A "$dir" 2>/dev/null)" ] || { echo "fuzz: the seed corpus $dir is missing or empty: add a seed file there"; exit 2; }
  done
done

status=0
for ((at = 0; at < ${#names[@]}; at += jobs)); do
  batch=("${names[@]:at:jobs}")
  pids=()
  for name in "${batch[@]}"; do
    fuzz_one "$name" &
    pids+=($!)
  done
  for q in "${!batch[@]}"; do
    wait "${pids[$q]}" || status=1
    cat "$work/${batch[$q]}.report"
  done
  [ "$status" = 0 ] || exit 1
done
