#!/usr/bin/env bash
# The stereonav command line as a user meets it: the happy paths produce their files, and bad input
# gives one line on stderr naming the problem, a non-zero exit, and no output left behind.
# usage: cli_test.sh path/to/stereonav basic|shared shared_data_dir
#   basic:  needs nothing outside the repository
#   shared: the real-data checks (exits 77, "skipped", without ../shared/data)
set -u
bin=$1
mode=$2
data=${STEREONAV_SHARED_DATA:-$3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

# expect_error NAME PATTERN OUTDIR -- ARGS...: non-zero exit, exactly one stderr line matching PATTERN,
# and OUTDIR (if not "-") does not exist afterwards.
expect_error() {
  local name=$1 pattern=$2 outdir=$3
  shift 4
  "$bin" "$@" >"$work/out.txt" 2>"$work/err.txt"
  local rc=$? lines
  lines=$(wc -l <"$work/err.txt")
  if [ $rc -eq 0 ]; then bad "$name: exit 0"; return; fi
  if [ "$lines" -ne 1 ]; then bad "$name: $lines lines on stderr: $(cat "$work/err.txt")"; return; fi
  if ! grep -qE -- "$pattern" "$work/err.txt"; then bad "$name: '$(cat "$work/err.txt")' lacks /$pattern/"; return; fi
  if [ "$outdir" != "-" ] && [ -e "$outdir" ]; then bad "$name: left $outdir behind"; return; fi
  ok
}

if [ "$mode" = shared ] && [ ! -d "$data/calib/opencv_stereo_chessboard" ]; then
  echo "SKIP: shared data not found at $data"
  exit 77
fi

if [ "$mode" = basic ]; then
# Happy path: the demo (no input files), then stereo and stereo-eval on what it wrote.
if "$bin" demo --out "$work/demo" >"$work/demo.txt" 2>&1 &&
  [ -s "$work/demo/disparity.pfm" ] && [ -s "$work/demo/points.ply" ] && [ -s "$work/demo/overview.png" ] &&
  grep -q "world 'room'" "$work/demo.txt" && grep -q "^  stereonav " "$work/demo.txt"; then
  ok
else
  bad "demo: $(tail -3 "$work/demo.txt")"
fi
expect_error "demo world" "world 'nowhere': no such file" "$work/demo2" -- demo --world nowhere --out "$work/demo2"
expect_error "demo tilt" "--tilt 100" "$work/demo2" -- demo --tilt 100 --out "$work/demo2"
if "$bin" stereo "$work/demo/left.png" "$work/demo/right.png" --out "$work/s" --baseline-m 0.12 --focal-px 492.8 \
  --robust >"$work/s.txt" 2>&1 && [ -s "$work/s/depth.pfm" ] && [ -s "$work/s/disparity.png" ] &&
  grep -q "SAD matching" "$work/s.txt"; then
  ok
else
  bad "stereo: $(tail -3 "$work/s.txt")"
fi
# Semi-global matching: the same products, denser than SAD on the rendered room's painted walls.
if "$bin" stereo "$work/demo/left.png" "$work/demo/right.png" --out "$work/sg" --baseline-m 0.12 --focal-px 492.8 \
  --matcher sgm --num-disp 128 >"$work/sg.txt" 2>&1 && [ -s "$work/sg/depth.pfm" ] && grep -q "SGM costs" "$work/sg.txt" &&
  "$bin" stereo "$work/demo/left.png" "$work/demo/right.png" --out "$work/sa" --num-disp 128 >"$work/sa.txt" 2>&1 &&
  [ "$(grep -o '[0-9.]*% of pixels matched' "$work/sg.txt" | cut -d. -f1)" -gt \
    "$(grep -o '[0-9.]*% of pixels matched' "$work/sa.txt" | cut -d. -f1)" ]; then
  ok
else
  bad "stereo --matcher sgm: $(tail -3 "$work/sg.txt") / $(tail -1 "$work/sa.txt")"
fi
if "$bin" stereo-eval "$work/s/disparity.pfm" "$work/demo/disparity_gt.pfm" >"$work/e.txt" 2>&1 &&
  grep -q "all with GT" "$work/e.txt"; then
  ok
else
  bad "stereo-eval: $(cat "$work/e.txt")"
fi

# The simulator: render, show, drive; and its bad input.
if "$bin" sim render --world table_ramp --pose 1,3,0 --pan 10 --tilt 15 --out "$work/sim" >"$work/sr.txt" 2>&1 &&
  [ -s "$work/sim/left.png" ] && [ -s "$work/sim/disp_gt.pfm" ] && [ -s "$work/sim/depth_gt.pfm" ]; then ok; else bad "sim render: $(cat "$work/sr.txt")"; fi
if "$bin" sim show --world random:4:hard --out "$work/show/w.png" >"$work/ss.txt" 2>&1 && [ -s "$work/show/w.png" ]; then ok; else bad "sim show: $(cat "$work/ss.txt")"; fi
printf 'duration_s,left_mps,right_mps\n2,0.2,0.2\n1,-0.1,0.1\n' >"$work/cmds.csv"
if "$bin" sim drive --world room --commands "$work/cmds.csv" --out "$work/drv" >"$work/sd.txt" 2>&1 &&
  [ "$(wc -l <"$work/drv/trajectory.csv")" -gt 20 ] && head -1 "$work/drv/sensors.csv" | grep -q compass_yaw &&
  [ -s "$work/drv/track.png" ]; then ok; else bad "sim drive: $(cat "$work/sd.txt")"; fi
printf 'name: bad\nbounds: [0, 0, 5, 5]\nstart: {x: 1, y: 1}\ngoal: {x: 4, y: 4}\nobjects:\n  - box: {center: [2, 2], size: [1, 1, -0.5]}\n' >"$work/bad_world.yaml"
expect_error "world negative size" "bad_world.yaml' line 6: objects\[0\].box.size" "$work/sw" -- sim render --world "$work/bad_world.yaml" --out "$work/sw"
expect_error "world unknown" "no such file and no built-in world" "$work/sw" -- sim render --world atlantis --out "$work/sw"
expect_error "pose outside" "lies outside world 'room'" "$work/sw" -- sim render --world room --pose 30,1,0 --out "$work/sw"
expect_error "pose format" "--pose '1;2'" "$work/sw" -- sim render --world room --pose "1;2" --out "$work/sw"
printf '2,0.2\n' >"$work/bad_cmds.csv"
expect_error "commands row" "bad_cmds.csv' line 1" "$work/sw" -- sim drive --world room --commands "$work/bad_cmds.csv" --out "$work/sw"
expect_error "drive bad Ed" "errors.ed = 1.3" "$work/sw" -- sim drive --world hall --square 2 --ed 1.3 --out "$work/sw"
expect_error "random difficulty" "must be easy, default, hard, trap or crowd" "$work/sw" -- sim show --world random:2:brutal --out "$work/sw/w.png"

# Positioning evaluation: a short run, its files and its bad input.
if "$bin" positioning-eval --world ferrous --seeds 2 --min-distance 8 --out "$work/pe" >"$work/pe.txt" 2>&1 &&
  head -1 "$work/pe/1.csv" | grep -qx "t,dist,true_x,true_y,true_yaw,dr_x,dr_y,dr_yaw,compass_x,compass_y,compass_yaw,complex_x,complex_y,complex_yaw,ekf_x,ekf_y,ekf_yaw" &&
  grep -q '"complex"' "$work/pe/summary.json" && [ -s "$work/pe/tracks.png" ] && grep -q "^complex" "$work/pe.txt"; then
  ok
else
  bad "positioning-eval: $(cat "$work/pe.txt")"
fi
expect_error "eval route" "--route 'circle:3'" "$work/pe2" -- positioning-eval --world room --route circle:3 --out "$work/pe2"
expect_error "eval seeds" "--seeds 0" "$work/pe2" -- positioning-eval --world room --seeds 0 --out "$work/pe2"
expect_error "eval square leaves" "the square leaves world" "$work/pe2" -- positioning-eval --world room --route square:20 --out "$work/pe2"
expect_error "eval gate" "--gate-deg" "$work/pe2" -- positioning-eval --world ferrous --gate-deg 0 --out "$work/pe2"
# The iron oracle (a diagnostic): it withholds some readings on the ferrous route, and says how many.
if "$bin" positioning-eval --world ferrous --seeds 1 --min-distance 8 --oracle-iron-deg 5 --out "$work/po" >"$work/po.txt" 2>&1 &&
  grep -Eq '^oracle: [1-9][0-9.]* % of the compass readings' "$work/po.txt" && grep -q '"oracle": {"iron_deg": 5' "$work/po/summary.json"; then
  ok
else
  bad "positioning-eval --oracle-iron-deg: $(cat "$work/po.txt")"
fi
expect_error "eval oracle" "--oracle-iron-deg" "$work/pe2" -- positioning-eval --world ferrous --oracle-iron-deg 0 --out "$work/pe2"
# With the camera: complex_vo's and ekf_vo's three columns and rows; the frame interval checked.
if "$bin" positioning-eval --world ferrous --route square:1 --seeds 1 --min-distance 2 --visual --out "$work/pv" >"$work/pv.txt" 2>&1 &&
  head -1 "$work/pv/1.csv" | grep -q ",ekf_yaw,complex_vo_x,complex_vo_y,complex_vo_yaw,ekf_vo_x,ekf_vo_y,ekf_vo_yaw$" &&
  grep -q '"complex_vo"' "$work/pv/summary.json" && grep -q '"ekf_vo"' "$work/pv/summary.json" &&
  grep -q '"frames_measured"' "$work/pv/summary.json" && grep -q "^complex_vo" "$work/pv.txt" && grep -q "^ekf_vo" "$work/pv.txt"; then
  ok
else
  bad "positioning-eval --visual: $(cat "$work/pv.txt")"
fi
expect_error "eval frame interval" "--frame-interval" "$work/pe2" -- positioning-eval --world ferrous --visual --frame-interval 0 --out "$work/pe2"
expect_error "run averaging" "averaging_distance" "$work/rg" -- run --averaging-distance -1 --out "$work/rg"
expect_error "run estimator" "--estimator 'kalman': use one of .*complex_vo" "$work/rg" -- run --estimator kalman --out "$work/rg"
expect_error "run matcher" "--matcher 'bm': use sad or sgm" "$work/rg" -- run --matcher bm --out "$work/rg"
expect_error "run planner" "--planner 'fancy': use global or paper" "$work/rp" -- run --planner fancy --out "$work/rp"
expect_error "bench-nav planner" "--planner 'fancy': use global or paper" "$work/bp" -- bench-nav --worlds random:1..2 --planner fancy --out "$work/bp"

# Odometry calibration recovers the simulator's Ed and Eb (their deviations from 1) within 10 %.
if "$bin" calibrate-odometry --ed 1.004 --eb 1.01 --slip 0.0005 --runs 5 >"$work/co.txt" 2>&1 &&
  awk '/Ed = / { ed = $3; eb = $6 } END { de = (ed - 1.004) / 0.004; db = (eb - 1.01) / 0.01;
         exit !(de < 0.1 && de > -0.1 && db < 0.1 && db > -0.1) }' "$work/co.txt"; then
  ok
else
  bad "calibrate-odometry: $(tail -3 "$work/co.txt")"
fi
printf 'direction,dx_m,dy_m\ncw,-0.1,0.02\nccw,0.1,-0.02\n' >"$work/umb.csv"
if "$bin" calibrate-odometry --recorded "$work/umb.csv" --side 4 >"$work/cr.txt" 2>&1 && grep -q "Ed = 1.0" "$work/cr.txt"; then ok; else bad "calibrate-odometry --recorded: $(cat "$work/cr.txt")"; fi
# The robot config: calibration writes the corrected odometry into it, the commands read it.
if "$bin" calibrate-odometry --recorded "$work/umb.csv" --side 4 --write-config "$work/robot.yaml" >"$work/cw.txt" 2>&1 &&
  grep -q "^  wheel_base_m: 0.2" "$work/robot.yaml" && ! grep -q "^estimator" "$work/robot.yaml" &&
  printf 'estimator: ekf\n' >>"$work/robot.yaml" &&
  "$bin" calibrate-odometry --recorded "$work/umb.csv" --side 4 --write-config "$work/robot.yaml" >>"$work/cw.txt" 2>&1 &&
  grep -q "^estimator: ekf" "$work/robot.yaml" &&
  "$bin" positioning-eval --world ferrous --seeds 1 --min-distance 8 --config "$work/robot.yaml" --out "$work/pc" >>"$work/cw.txt" 2>&1 &&
  grep -q "^complex" "$work/cw.txt"; then
  ok
else
  bad "robot config: $(tail -3 "$work/cw.txt")"
fi
printf 'complex:\n  gaet_deg: 4\n' >"$work/bad_config.yaml"
expect_error "config unknown key" "bad_config.yaml' line 2: complex.gaet_deg: unknown key" "$work/rc" -- run --config "$work/bad_config.yaml" --out "$work/rc"
expect_error "config missing" "config '$work/none.yaml': no such file" "$work/rc" -- bench-nav --worlds random:1..2 --config "$work/none.yaml" --out "$work/rc"
expect_error "config and flag" "excludes" "$work/rc" -- run --config "$work/robot.yaml" --gate-deg 10 --out "$work/rc"
cp "$work/bad_config.yaml" "$work/bad_copy.yaml"
expect_error "config not overwritten" "gaet_deg" - -- calibrate-odometry --recorded "$work/umb.csv" --write-config "$work/bad_config.yaml"
if cmp -s "$work/bad_config.yaml" "$work/bad_copy.yaml"; then ok; else bad "calibrate-odometry rewrote a broken config"; fi
printf 'cw,-0.1,0.02\n' >"$work/umb1.csv"
expect_error "umbmark one direction" "needs runs in both directions" - -- calibrate-odometry --recorded "$work/umb1.csv"
printf 'sideways,1,2\n' >"$work/umb_bad.csv"
expect_error "umbmark bad row" "umb_bad.csv' line 1" - -- calibrate-odometry --recorded "$work/umb_bad.csv"

# Mapping and planning: a simulated frame, then the same frame from the files sim render writes.
if "$bin" map --world room --out "$work/map" >"$work/map.txt" 2>&1 && [ -s "$work/map/local_map.png" ] &&
  [ -s "$work/map/world_map.png" ] && [ -s "$work/map/window_map.png" ] && [ "$(wc -l <"$work/map/arcs.csv")" -eq 24 ] &&
  grep -q "^arcs: .* of 23 feasible" "$work/map.txt" && grep -q "^remembered window (3 frames fused.*arcs: .* of 23 feasible" "$work/map.txt"; then
  ok
else
  bad "map --world: $(tail -3 "$work/map.txt")"
fi
if "$bin" sim render --world table_ramp --tilt 30 --out "$work/frame" >/dev/null 2>&1 &&
  "$bin" map --frame "$work/frame" --goal 8,3 --out "$work/mapf" >"$work/mapf.txt" 2>&1 && [ -s "$work/mapf/local_map.png" ]; then
  ok
else
  bad "map --frame: $(tail -3 "$work/mapf.txt")"
fi
if "$bin" map-eval --world room --poses 2 --seeds 1 --out "$work/me" >"$work/me.txt" 2>&1 &&
  grep -q '"obstacle_recall": 0\.[0-9]\|"obstacle_recall": 1\.0' "$work/me/summary.json" &&
  grep -q '"false_obstacle_rate"' "$work/me/summary.json" && grep -q '"unknown_share"' "$work/me/summary.json" &&
  grep -q '"obstacle_recall_left_view"' "$work/me/summary.json" &&
  head -1 "$work/me/misses.csv" | grep -qx 'world,seed,pose,robot_x,robot_y,robot_yaw_deg,pan_deg,cell_x,cell_y,forward_m,left_m,class,points'; then
  ok
else
  bad "map-eval: $(tail -3 "$work/me.txt")"
fi
# The cells under table_ramp's low table count in the recall: in single frames at 30 degrees the
# top is mostly out of view, and the floor seen under it is Passable by the paper's rule, Unknown
# by the clearance rule.
low_top_passable() { grep -o '"low_top_missed_as_passable": [0-9.]*' "$1/summary.json" | head -1 | awk '{print $2}'; }
if "$bin" map-eval --world table_ramp --poses 10 --first-seed 2 --seeds 1 --out "$work/mel" >"$work/mel.txt" 2>&1 &&
  "$bin" map-eval --world table_ramp --poses 10 --first-seed 2 --seeds 1 --require-clearance --out "$work/mer" >"$work/mer.txt" 2>&1 &&
  grep -q '"low_top_cells": [1-9]' "$work/mel/summary.json" && grep -q "visible cells under low tops" "$work/mel.txt" &&
  awk -v a="$(low_top_passable "$work/mel")" -v b="$(low_top_passable "$work/mer")" 'BEGIN { exit !(a > 0.2 && b == 0) }'; then
  ok
else
  bad "map-eval low tops: $(tail -3 "$work/mel.txt") / $(low_top_passable "$work/mel") $(low_top_passable "$work/mer")"
fi
expect_error "map pose in obstacle" "inside an obstacle" "$work/mo1" -- map --world room --pose 3,2.2,0 --out "$work/mo1"
expect_error "map pose outside" "lies outside world" "$work/mo2" -- map --world room --pose 30,2,0 --out "$work/mo2"
expect_error "map limits crossed" "overhang_limit_m" "$work/mo3" -- map --world room --step-limit 0.8 --out "$work/mo3"
expect_error "map negative cell" "map.cell_m = -1" "$work/mo4" -- map --world room --cell -1 --out "$work/mo4"
expect_error "map no source" "give either --world" "$work/mo5" -- map --out "$work/mo5"
expect_error "map bad frame" "frame file .* no such file" "$work/mo6" -- map --frame "$work/none" --goal 1,1 --out "$work/mo6"
expect_error "map-eval poses" "--poses 0" - -- map-eval --poses 0

# The mission: a short one in a small world, its report, and bad input caught before anything is written.
printf 'bounds: [0, 0, 5, 4]\nstart: {x: 1, y: 2, yaw_deg: 0}\ngoal: {x: 3.5, y: 2}\n' >"$work/small_world.yaml"
mkdir -p "$work/run/frames" && touch "$work/run/frames/999_left.png" "$work/run/frames/notes.txt"  # a previous run's frame; the user's file
if "$bin" run --world "$work/small_world.yaml" --out "$work/run" >"$work/run.txt" 2>&1 &&
  grep -q '"success": true' "$work/run/report.json" && grep -q '"goal_error_m"' "$work/run/report.json" &&
  [ -s "$work/run/map.png" ] && [ -s "$work/run/report.md" ] && [ -s "$work/run/frames/001_local_map.png" ] &&
  [ ! -e "$work/run/frames/999_left.png" ] && [ -e "$work/run/frames/notes.txt" ] && [ ! -e "$work/run/frames.partial" ] &&
  head -1 "$work/run/trajectory.csv" | grep -q '^t,true_x,true_y,true_yaw,est_x,est_y,est_yaw'; then
  ok
else
  bad "run: $(tail -5 "$work/run.txt")"
fi
# Ctrl-C during a mission stops the robot and still writes complete reports (exit 0, status stopped).
printf 'bounds: [0, 0, 40, 4]\nstart: {x: 1, y: 2, yaw_deg: 0}\ngoal: {x: 39, y: 2}\n' >"$work/long_world.yaml"
"$bin" run --world "$work/long_world.yaml" --out "$work/int" >"$work/int.txt" 2>&1 &
int_pid=$!
for _ in $(seq 1 100); do [ -s "$work/int/frames.partial/001_left.png" ] && break; sleep 0.1; done
kill -INT "$int_pid"
wait "$int_pid"
int_rc=$?
if [ "$int_rc" -eq 0 ] && grep -q '"status": "stopped"' "$work/int/report.json" && [ -s "$work/int/map.png" ] &&
  [ -s "$work/int/report.md" ] && [ "$(wc -l <"$work/int/trajectory.csv")" -ge 2 ]; then
  ok
else
  bad "run interrupted: exit $int_rc, $(tail -3 "$work/int.txt")"
fi
three="$work/small_world.yaml,$work/small_world.yaml,$work/small_world.yaml"
if "$bin" bench-nav --worlds "$three" --jobs 2 --out "$work/bn" >"$work/bn.txt" 2>&1 &&
  grep -q '"missions": 3' "$work/bn/summary.json" && grep -q '"success_rate": 1.0000' "$work/bn/summary.json" &&
  [ "$(wc -l <"$work/bn/results.csv")" -eq 4 ]; then
  ok
else
  bad "bench-nav: $(tail -5 "$work/bn.txt")"
fi
# The same run in two shards, merged: the whole run's rows and summary. The stack's own timings
# (mean_cycle_ms, worst_cycle_ms, wall_s: columns 15-17) differ between any two runs. Shard 1 and the
# merge run through docs/cluster.md's Slurm scripts, with the variables Slurm would set.
slurm="$(dirname "$0")/../../scripts/slurm"
if "$bin" bench-nav --worlds "$three" --jobs 1 --shard 2/2 --out "$work/bn2" >"$work/bn2.txt" 2>&1 &&
  SLURM_ARRAY_TASK_ID=1 SLURM_ARRAY_TASK_COUNT=2 STEREONAV="$bin" WORLDS="$three" SHARDS_DIR="$work/shards" \
    bash "$slurm/bench-nav-shards.sbatch" >"$work/bn1.txt" 2>&1 &&
  grep -q '"shard": "2/2"' "$work/bn2/summary.json" && [ "$(wc -l <"$work/bn2/results.csv")" -eq 2 ] &&
  mv "$work/bn2" "$work/shards/2" &&
  STEREONAV="$bin" SHARDS_DIR="$work/shards" MERGED_DIR="$work/bnm" bash "$slurm/bench-nav-merge.sbatch" >"$work/bnm.txt" 2>&1 &&
  diff <(cut -d, -f1-14 "$work/bn/results.csv") <(cut -d, -f1-14 "$work/bnm/results.csv") >"$work/bnm.diff" &&
  diff <(grep -v cycle_ms "$work/bn/summary.json") <(grep -v cycle_ms "$work/bnm/summary.json") >>"$work/bnm.diff"; then
  ok
else
  bad "bench-nav shards merged: $(tail -3 "$work/bnm.txt" "$work/bn1.txt" "$work/bnm.diff" 2>&1)"
fi
# Faults between the simulator and the stack: the mission still reaches its goal and says what was
# injected; its log holds what the stack sensed, so that the replay makes the same decisions.
if "$bin" run --world "$work/small_world.yaml" --fault compass_spike:share=0.2 --fault camera_drop:share=0.3 \
  --fault command_latency --record "$work/flt.mcap" --out "$work/flt" >"$work/flt.txt" 2>&1 &&
  grep -q '"success": true' "$work/flt/report.json" && grep -q "^faults injected" "$work/flt.txt" &&
  "$bin" replay "$work/flt.mcap" --out "$work/fltr" >"$work/fltr.txt" 2>&1 && grep -q "identical to the recording" "$work/fltr.txt"; then
  ok
else
  bad "run with faults: $(tail -5 "$work/flt.txt" "$work/fltr.txt" 2>&1)"
fi
expect_error "fault unknown kind" "unknown fault kind 'compas'; the kinds: compass_spike" "$work/fe1" -- run --fault compas --out "$work/fe1"
expect_error "fault bad share" "share 2 must be in \\(0, 1\\]" "$work/fe2" -- bench-nav --worlds random:1..2 --fault camera_drop:share=2 --out "$work/fe2"
expect_error "faults file missing" "--faults '$work/none.yaml': no such file" "$work/fe3" -- run --faults "$work/none.yaml" --out "$work/fe3"
printf 'faults:\n  - {kind: camera_black, from_s: 9, to_s: 3}\n' >"$work/bad_faults.yaml"
expect_error "faults file bad window" "bad_faults.yaml.*line 2.*need 0 <= from_s < to_s" "$work/fe4" -- run --faults "$work/bad_faults.yaml" --out "$work/fe4"
# The fault matrix on one world, one kind at one severity: the baseline and the faulted case, its files.
if "$bin" fault-matrix --worlds "$work/small_world.yaml" --kinds camera_drop --severity high --jobs 2 --out "$work/fm" >"$work/fm.txt" 2>&1 &&
  [ "$(wc -l <"$work/fm/missions.csv")" -eq 3 ] && [ "$(wc -l <"$work/fm/matrix.csv")" -eq 3 ] &&
  grep -q '^camera_drop,high,camera_drop:share=0.5,1,1.0000' "$work/fm/matrix.csv" && grep -q '"fault": "none"' "$work/fm/matrix.json" &&
  [ -s "$work/fm/matrix.png" ]; then
  ok
else
  bad "fault-matrix: $(tail -5 "$work/fm.txt")"
fi
expect_error "fault-matrix bad kind" "--kinds: 'compass' is not a fault kind" "$work/fm1" -- fault-matrix --kinds compass --out "$work/fm1"
expect_error "fault-matrix bad severity" "--severity 'medium': write low, high or both" "$work/fm2" -- fault-matrix --severity medium --out "$work/fm2"
# A soak: two random legs in the small world, then its files; bad input refused before DIR exists.
if "$bin" soak --world "$work/small_world.yaml" --goals random:2 --duration 10min --sample-period 10 --out "$work/soak" >"$work/soak.txt" 2>&1 &&
  grep -q '"verdict": "passed"' "$work/soak/summary.json" && grep -q '"legs": 2' "$work/soak/summary.json" &&
  [ "$(wc -l <"$work/soak/legs.csv")" -eq 3 ] && [ "$(wc -l <"$work/soak/samples.csv")" -ge 3 ] &&
  [ -s "$work/soak/soak.png" ] && [ -s "$work/soak/map.png" ] && grep -q '^verdict  *passed' "$work/soak.txt"; then
  ok
else
  bad "soak: $(tail -5 "$work/soak.txt")"
fi
expect_error "soak bad goals" "--goals '1,2': a patrol needs two waypoints" "$work/sk1" -- soak --goals 1,2 --out "$work/sk1"
expect_error "soak bad duration" "--duration '2days': give a simulated duration" "$work/sk2" -- soak --duration 2days --out "$work/sk2"
expect_error "soak waypoint in a wall" "--goals \\(9, 9\\) lies outside world" "$work/sk3" -- soak --world "$work/small_world.yaml" --goals "2,2;9,9" --out "$work/sk3"
expect_error "bench-nav bad shard" "--shard '3/2': write K/N" "$work/bs1" -- bench-nav --worlds random:1..2 --shard 3/2 --out "$work/bs1"
expect_error "merge missing shard" "shard 1/2 is missing" "$work/bs2" -- bench-nav merge "$work/shards/2" --out "$work/bs2"
expect_error "merge a whole run" "is a whole bench-nav run" "$work/bs3" -- bench-nav merge "$work/bn" "$work/shards/2" --out "$work/bs3"
expect_error "serve bad port" "--serve '99999': write \[ADDR:\]PORT" "$work/sv1" -- run --serve 99999 --out "$work/sv1"
expect_error "serve open address" "non-loopback address needs --token" "$work/sv2" -- run --serve 0.0.0.0:0 --out "$work/sv2"
expect_error "foxglove open address" "Foxglove bridge has no token" "$work/fx1" -- run --foxglove 0.0.0.0:0 --out "$work/fx1"
expect_error "token without serve" "--token is for --serve" "$work/sv3" -- run --token abc --out "$work/sv3"
expect_error "serve speed" "--speed 0: must be in" "$work/sv4" -- run --serve 0 --speed 0 --out "$work/sv4"
expect_error "run goal outside" "lies outside world" "$work/ro1" -- run --goal 50,50 --out "$work/ro1"
expect_error "run goal in obstacle" "inside an obstacle" "$work/ro2" -- run --goal 3,2.2 --out "$work/ro2"
expect_error "run pixel outside" "outside the 640x480 left image" "$work/ro3" -- run --goal-pixel 700,10 --out "$work/ro3"
expect_error "run pixel no disparity" "no valid disparity" "$work/ro4" -- run --goal-pixel 5,5 --out "$work/ro4"
expect_error "run pixel malformed" "write u,v" "$work/ro5" -- run --goal-pixel 5 --out "$work/ro5"
truncate -s 10G "$work/huge_world.yaml"  # sparse: a 10 GB world file is refused before it is read
expect_error "run world too large" "world '$work/huge_world.yaml': 10737418240 bytes; such a file is at most 16 MB" "$work/ro7" -- run --world "$work/huge_world.yaml" --out "$work/ro7"
rm -f "$work/huge_world.yaml"
expect_error "run world unreadable" "no such file" "$work/ro6" -- run --world "$work/nope.yaml" --out "$work/ro6"
expect_error "run bad threshold" "goal.threshold_m" "$work/ro7" -- run --goal-threshold -1 --out "$work/ro7"
expect_error "bench-nav bad range" "random:FIRST..LAST" "$work/bo1" -- bench-nav --worlds random:5..x --out "$work/bo1"

# Bad input.
img="$work/demo/left.png"
head -c 100 "$img" >"$work/truncated.png"
{ printf 'P5\n200 100\n255\n'; head -c 20000 /dev/zero | tr '\0' '\200'; } >"$work/small.png"  # a 200x100 grey PGM
expect_error "missing file" "cannot read image '.*nope.png'" "$work/o1" -- stereo "$work/nope.png" "$img" --out "$work/o1"
expect_error "not an image" "truncated.png" "$work/o2" -- stereo "$work/truncated.png" "$img" --out "$work/o2"
expect_error "sizes differ" "is 200x100 but .* is 640x480" "$work/o0" -- stereo "$work/small.png" "$img" --out "$work/o0"
expect_error "even block" "block_size = 8" "$work/o3" -- stereo "$img" "$img" --out "$work/o3" --block 8
expect_error "block > image" "block_size = 251: must be no larger than the image" "$work/o4" -- stereo "$work/small.png" "$work/small.png" --out "$work/o4" --block 251 --num-disp 16
expect_error "num-disp 0" "num_disparities = 0" "$work/o5" -- stereo "$img" "$img" --out "$work/o5" --num-disp 0
expect_error "num-disp too wide" "<= the image width 640" "$work/o6" -- stereo "$img" "$img" --out "$work/o6" --num-disp 700
expect_error "bad prefilter" "prefilter" "$work/o7" -- stereo "$img" "$img" --out "$work/o7" --prefilter sharp
expect_error "bad matcher" "--matcher.*use sad or sgm" "$work/o7" -- stereo "$img" "$img" --out "$work/o7" --matcher bm
expect_error "sgm p2 < p1" "p2 = 5: must be >= p1 = 7" "$work/o7" -- stereo "$img" "$img" --out "$work/o7" --matcher sgm --p2 5
expect_error "sgm even window" "block_size = 4: must be odd" "$work/o7" -- stereo "$img" "$img" --out "$work/o7" --matcher sgm --census-window 4
expect_error "sgm paths" "paths = 6: must be 4 or 8" "$work/o7" -- stereo "$img" "$img" --out "$work/o7" --matcher sgm --paths 6
expect_error "sgm range too wide" "<= the image width 640" "$work/o7" -- stereo "$img" "$img" --out "$work/o7" --matcher sgm --num-disp 240 --min-disp 500
expect_error "unknown flag" "see stereonav --help" "$work/o8" -- stereo "$img" "$img" --out "$work/o8" --frobnicate
printf '%%YAML:1.0\n---\nimage_width: 640\n' >"$work/bad_calib.yml"
expect_error "calib lacks field" "lacks field 'M1'" "$work/o9" -- stereo "$img" "$img" --out "$work/o9" --calib "$work/bad_calib.yml"
expect_error "eval missing" "no such file" - -- stereo-eval "$work/none.pfm" "$work/demo/disparity_gt.pfm"
expect_error "calibrate glob" "matches no file" "$work/c.yaml" -- calibrate --left "$work/zz*.jpg" --right "$work/zz*.jpg" --square-mm 25 --out "$work/c.yaml"
expect_error "calibrate board" "--board '9by6'" "$work/c.yaml" -- calibrate --left "$img" --right "$img" --board 9by6 --square-mm 25 --out "$work/c.yaml"

fi

# Calibration on the real chessboards, then a raw pair rectified with it.
cb="$data/calib/opencv_stereo_chessboard"
if [ "$mode" = shared ]; then
  if "$bin" calibrate --left "$cb/left*.jpg" --right "$cb/right*.jpg" --board 9x6 --square-mm 25 \
    --out "$work/cal/calib.yaml" >"$work/c.txt" 2>&1 && [ -s "$work/cal/calib.yaml" ] &&
    [ -s "$work/cal/calib_rectified.png" ] && grep -q "RMS reprojection error" "$work/c.txt"; then
    ok
  else
    bad "calibrate: $(tail -3 "$work/c.txt")"
  fi
  if "$bin" stereo "$cb/left01.jpg" "$cb/right01.jpg" --calib "$work/cal/calib.yaml" --out "$work/raw" \
    --num-disp 64 >"$work/r.txt" 2>&1 && [ -s "$work/raw/points.ply" ] && grep -q rectify "$work/r.txt"; then
    ok
  else
    bad "stereo --calib: $(tail -3 "$work/r.txt")"
  fi
  expect_error "calib for another size" "calibration is for 640x480 images but the pair is" "$work/o10" -- \
    stereo "$data/stereo/middlebury2001/tsukuba/left.png" "$data/stereo/middlebury2001/tsukuba/right.png" \
    --calib "$work/cal/calib.yaml" --out "$work/o10"
  mkdir -p "$work/noboard"
  for i in 1 2 3; do
    cp "$data/stereo/middlebury2001/tsukuba/left.png" "$work/noboard/l$i.png"
    cp "$data/stereo/middlebury2001/tsukuba/right.png" "$work/noboard/r$i.png"
  done
  expect_error "board never found" "found in both views of only 0" "$work/c2.yaml" -- calibrate \
    --left "$work/noboard/l*.png" --right "$work/noboard/r*.png" --square-mm 25 --out "$work/c2.yaml"
  # vo-eval on the first frames of the KITTI excerpt, then bad input.
  kitti="$data/sequences/kitti_odometry_excerpt_a"
  if "$bin" vo-eval --sequence "$kitti" --max-frames 8 --cross-check --out "$work/vo" >"$work/vo.txt" 2>&1 &&
    grep -q "placed 8 of 8 frames" "$work/vo.txt" && grep -q '"placed": 8' "$work/vo/summary.json" &&
    [ "$(wc -l <"$work/vo/frames.csv")" -eq 9 ] && [ -s "$work/vo/tracks.png" ]; then ok; else
    bad "vo-eval: $(cat "$work/vo.txt")"
  fi
  expect_error "vo-eval no sequence" "no such sequence directory" "$work/vo2" -- vo-eval --sequence "$work/none" --out "$work/vo2"
  expect_error "vo-eval first frame" "--first-frame 60: the sequence has 51 frames" "$work/vo2" -- \
    vo-eval --sequence "$kitti" --first-frame 60 --out "$work/vo2"
  expect_error "vo-eval noise" "--encoder-noise" "$work/vo2" -- vo-eval --sequence "$kitti" --encoder-noise 2 --out "$work/vo2"
  mkdir -p "$work/kshort/left" "$work/kshort/right"
  cp "$kitti/calib.txt" "$kitti/poses.txt" "$work/kshort/"
  cp "$kitti/left/000000.png" "$kitti/left/000001.png" "$work/kshort/left/"
  cp "$kitti/right/000000.png" "$kitti/right/000001.png" "$work/kshort/right/"
  expect_error "vo-eval poses" "51 poses for 2 image pairs" "$work/vo2" -- vo-eval --sequence "$work/kshort" --out "$work/vo2"
  rm "$work/kshort/right/000001.png"
  expect_error "vo-eval right" "000001.png: missing" "$work/vo2" -- vo-eval --sequence "$work/kshort" --out "$work/vo2"
fi

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
