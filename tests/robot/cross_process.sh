#!/usr/bin/env bash
# A whole mission across two processes: `stereonav sim board` (the simulator behind a pseudo-terminal,
# its camera on a Unix socket) and `stereonav run --robot serial:PTY --camera sim:SOCKET`, in the
# room at the wall clock's pace: it reaches the goal with no collision (the emulator's truth);
# a second run on the same port is refused while the first holds it; the run's log replays bit for
# bit; with 1 % of the board's lines garbled (the port and camera from the robot config this time)
# it still reaches the goal and reports the dropped lines.
# A board that falls silent mid-mission ends it (the survive layer's sensor time-out), counted.
# Bad input: a camera socket nobody serves, --camera without a serial robot.
#   cross_process.sh STEREONAV_BIN WORK_DIR
set -euo pipefail
bin=$1
work=$2
rm -rf "$work"
mkdir -p "$work"
cd "$work"
fail() { echo "FAIL: $*"; exit 1; }
board_pid=
trap '[ -n "$board_pid" ] && kill -KILL "$board_pid" 2>/dev/null; rm -f /tmp/stereonav-xp-$$-*.sock' EXIT

start_board() {  # NAME NOISE
  "$bin" sim board --world room --noise "$2" --truth "$1.truth.json" \
    --camera-socket "/tmp/stereonav-xp-$$-$1.sock" >"$1.board.log" 2>&1 &
  board_pid=$!
  for _ in $(seq 100); do grep -q '^camera: ' "$1.board.log" && break; sleep 0.1; done
  dev=$(sed -n 's/^serial: //p' "$1.board.log")
  sock=$(sed -n 's/^camera: //p' "$1.board.log")
  [ -n "$dev" ] && [ -n "$sock" ] || fail "the emulator printed no device: $(cat "$1.board.log")"
}
stop_board() {
  kill -TERM "$board_pid"
  wait "$board_pid" || fail "the emulator did not end cleanly: $(cat "$1.board.log")"
  board_pid=
}
json() {  # FILE KEY: a number or string value of a flat JSON file
  sed -n "s/^ *\"$2\": *\"\{0,1\}\([^\",]*\)\"\{0,1\},\{0,1\}$/\1/p" "$1" | head -1
}
check_reached() {  # NAME
  [ "$(json "$1/report.json" status)" = reached ] || fail "$1: not reached: $(cat "$1.run.log")"
  [ "$(json "$1.truth.json" collision)" = "" ] || fail "$1: collided with $(json "$1.truth.json" collision)"
  local x y
  x=$(json "$1.truth.json" x_m)
  y=$(json "$1.truth.json" y_m)
  awk -v x="$x" -v y="$y" 'BEGIN { d = sqrt((x - 7) ^ 2 + (y - 5) ^ 2); print "true distance from the goal: " d " m"; exit !(d < 0.3) }' ||
    fail "$1: the robot stopped ($x, $y), not at the goal (7, 5)"
}

echo "== clean line, recorded"
start_board clean 0
"$bin" run --robot "serial:$dev" --camera "sim:$sock" --world room --out clean --record clean.mcap >clean.run.log 2>&1 &
run_pid=$!
sleep 2
if "$bin" run --robot "serial:$dev" --camera "sim:$sock" --world room --out busy >busy.log 2>&1; then fail "a second host on a busy port ran"; fi
grep -q "in use by another program" busy.log || fail "busy port: $(cat busy.log)"
[ ! -e busy ] || fail "a refused run left its output directory"
wait "$run_pid" || fail "the run failed: $(cat clean.run.log)"
stop_board clean
check_reached clean
grep '^link' clean.run.log
[ "$(json clean/link.json dropped)" = 0 ] || fail "clean line: lines dropped"

echo "== the serial run's log replays bit for bit"
"$bin" replay clean.mcap --out replay >replay.log 2>&1 || fail "replay: $(cat replay.log)"
grep -q "identical to the recording" replay.log || fail "replay differs: $(cat replay.log)"

echo "== 1 % of the board's lines garbled"
start_board noisy 0.01
# The devices from the robot config this time.
printf 'robot:\n  port: %s\n  baud: 115200\n  camera: sim:%s\n' "$dev" "$sock" >robot.yaml
"$bin" run --robot serial --config robot.yaml --world room --out noisy >noisy.run.log 2>&1 ||
  fail "the noisy run failed: $(cat noisy.run.log)"
stop_board noisy
check_reached noisy
grep '^link' noisy.run.log
dropped=$(json noisy/link.json dropped)
garbled=$(json noisy.truth.json garbled)
# Every garbled line the host read is dropped; the emulator also garbles the few lines it sends
# after the host has gone (before it is stopped), which nobody reads.
[ "$dropped" -gt 0 ] && [ "$dropped" -le "$garbled" ] && [ "$dropped" -ge $((garbled - 3)) ] ||
  fail "dropped $dropped lines, the emulator garbled $garbled"

echo "== a board that falls silent mid-mission (the emulator stopped)"
start_board silent 0
"$bin" run --robot "serial:$dev" --camera "sim:$sock" --world room --out silent >silent.run.log 2>&1 &
run_pid=$!
sleep 12
kill -STOP "$board_pid"
stopped_at=$SECONDS
wait "$run_pid" || fail "the run on a silent board failed: $(cat silent.run.log)"
[ $((SECONDS - stopped_at)) -le 10 ] || fail "the mission took $((SECONDS - stopped_at)) s to notice the silence"
kill -CONT "$board_pid"
stop_board silent
[ "$(json silent/report.json status)" = sensor_fault ] || fail "silent board: $(cat silent.run.log)"
grep -q "encoders silent for longer than the sensor timeout" silent.run.log || fail "$(cat silent.run.log)"
late=$(json silent/link.json late_cycles)
[ "$late" -ge 3 ] || fail "only $late late cycles counted"
grep '^reason\|^link' silent.run.log

echo "== bad input"
if "$bin" run --robot serial:/dev/null --camera sim:/tmp/none.sock --out bad1 >bad1.log 2>&1; then fail "/dev/null taken for a board"; fi
grep -q "not a serial device" bad1.log || fail "$(cat bad1.log)"
start_board gone 0
if "$bin" run --robot "serial:$dev" --camera "sim:/tmp/stereonav-xp-$$-nobody.sock" --out bad2 >bad2.log 2>&1; then fail "a camera nobody serves"; fi
grep -q "nobody serves it" bad2.log || fail "$(cat bad2.log)"
stop_board gone
if "$bin" run --camera "sim:$sock" --out bad3 >bad3.log 2>&1; then fail "--camera without --robot"; fi
grep -q "give --robot serial:PATH too" bad3.log || fail "$(cat bad3.log)"
[ ! -e bad1 ] && [ ! -e bad2 ] && [ ! -e bad3 ] || fail "a refused run left its output directory"
echo "PASS"
