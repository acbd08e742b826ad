#!/usr/bin/env bash
# The main job: install, build, then reproduce the paper's figures in simulation, headless, into results/:
# the two-robot example of Section 4 (scenarios/paper_section4.yaml) under centralized and decentralized
# control (Figures 2-7), the three-robot formation change of Figure 8 (scenarios/switch3.yaml, both modes) and
# three robots lapping a closed track in a room (scenarios/room_track3.yaml, decentralized, with sonar) and a
# drop-out run (scenarios/turn5.yaml with the supervisor: robot3 fails and rejoins; docs/dropout.md), each run
# recorded to a bag, the figures, the track run's animation and summary.md made from the bags
# (scripts/make_figures.py), one offscreen rviz capture per run (scripts/capture_rviz.sh).
#   bash scripts/main_job.sh [--short] [--results DIR] [--no-build] [--no-rviz]
#     --short     shortened runs (the test's version): paper 20 s, switch3 decentralized only and shorter,
#                 room_track3 one lap, the drop-out run 58 s
#     --results   output directory (default: results/)
#     --no-build  skip install and build; use the workspace in $MAIN_JOB_SETUP (default devel/setup.bash)
#     --no-rviz   skip the rviz captures
set -euo pipefail
# shellcheck source=scripts/env.sh
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "$REPO_ROOT" || exit 1

short=false
build=true
rviz=true
results="$REPO_ROOT/results"
while [ $# -gt 0 ]; do
  case "$1" in
    --short) short=true; shift ;;
    --results) results="$(realpath -m "$2")"; shift 2 ;;
    --no-build) build=false; shift ;;
    --no-rviz) rviz=false; shift ;;
    *) echo "usage: $0 [--short] [--results DIR] [--no-build] [--no-rviz]" >&2; exit 2 ;;
  esac
done

job_start=$(date +%s%N)
if $build; then
  bash scripts/install_deps.sh
  build_workspace
  source_workspace
else
  setup="${MAIN_JOB_SETUP:-$REPO_ROOT/devel/setup.bash}"
  [ -f "$setup" ] || { echo "main_job: no workspace at $setup (build first, or drop --no-build)" >&2; exit 1; }
  set +u
  # shellcheck disable=SC1090
  source "$setup"
  set -u
fi

# The runs: scenario, mode, simulated seconds. They run in sync mode (docs/simulator.md), flat out (a cap of
# MAIN_JOB_RATE_FACTOR times real time if set), as the system rostests do: the same result on any machine.
rate_factor="${MAIN_JOB_RATE_FACTOR:-0}"
if $short; then
  runs=("paper_section4 centralized 20" "paper_section4 decentralized 20" "switch3 decentralized 70"
        "room_track3 decentralized 60")
else
  runs=("paper_section4 centralized 25" "paper_section4 decentralized 25"
        "switch3 centralized 160" "switch3 decentralized 160" "room_track3 decentralized 140")
fi
# The drop-out run: five robots, robot3 stalls (an obstacle) and is revived where it stalled.
if $short; then
  dropout_run="turn5 decentralized 58"   # ends before turn5's heading event at 60 s
  dropout_failures="[{t: 10, action: fail, robot: robot3, mode: stall}, {t: 25, action: revive, robot: robot3}]"
else
  dropout_run="turn5 decentralized 150"
  dropout_failures="[{t: 30, action: fail, robot: robot3, mode: stall}, {t: 80, action: revive, robot: robot3}]"
fi
scenarios=()
for r in "${runs[@]}" "$dropout_run"; do
  s="${r%% *}"
  [[ " ${scenarios[*]} " == *" $s "* ]] || scenarios+=("$s")
done
stages=$((1 + ${#runs[@]} + 2))
$rviz && stages=$((stages + ${#runs[@]}))
stage=0
progress() { stage=$((stage + 1)); printf '[%d/%d] %s\n' "$stage" "$stages" "$*"; }
elapsed() { awk -v a="$1" -v b="$(date +%s%N)" 'BEGIN { printf "%.1f", (b - a) / 1e9 }'; }  # [s] since $1 [ns]

mkdir -p "$results/bags" "$results/designs" "$results/logs"
rm -f "$results"/fig*.png "$results"/rviz_*.png "$results"/formation_error.png "$results"/summary.md \
  "$results"/summary.json "$results"/bags/*.bag "$results"/*.gif "$results"/*.mp4 "$results"/fig_dropout_*.png

progress "designing ${scenarios[*]} (observer_design) ..."
for s in "${scenarios[@]}"; do
  rosrun observer_design design_formation "scenarios/$s.yaml" -o "$results/designs/$s.design.yaml" \
    --report "$results/designs/$s.report.txt" > "$results/logs/design_$s.log" 2>&1 ||
    { echo "main_job: design of $s failed:" >&2; cat "$results/logs/design_$s.log" >&2; exit 1; }
done

# Each run on a private master (a free port), so that it never meets another run or a test.
free_port() { /usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("", 0)); print(s.getsockname()[1])'; }
launch_pids=()
stop_launches()
{
  for pid in "${launch_pids[@]}"; do kill -INT "$pid" 2> /dev/null || true; done
  for pid in "${launch_pids[@]}"; do wait "$pid" 2> /dev/null || true; done
  launch_pids=()
}
trap stop_launches EXIT
run_failed()
{
  echo "main_job: run $1 failed: $2 (log $results/logs/$1.log):" >&2
  tail -n 30 "$results/logs/$1.log" >&2 2> /dev/null
  exit 1
}
# simulate NAME SCENARIO MODE SECONDS [launch arguments...]: one run into $results/bags/NAME.bag.
simulate()
{
  local name="$1" s="$2" mode="$3" duration="$4"
  shift 4
  local t_run bag record_sonar robot_topics marker_radius port
  t_run=$(date +%s%N)
  bag="$results/bags/$name.bag"
  # The sonar (on for the safety layer) is recorded for a run in a world (scenario.world): the animation's cones.
  record_sonar=0
  /usr/bin/python3 -c 'import sys, yaml
sys.exit(0 if (yaml.safe_load(open(sys.argv[1])).get("scenario") or {}).get("world") else 1)' "scenarios/$s.yaml" &&
    record_sonar=1
  robot_topics="$(/usr/bin/python3 -c 'import sys, yaml
kinds = ["ground_truth", "cmd_vel", "observer_state", "safety_intervention_time"]
kinds += ["sonar/%d" % k for k in range(8)] if sys.argv[2] == "1" else []
print(" ".join("/%s/%s" % (r, t) for r in yaml.safe_load(open(sys.argv[1]))["robots"] for t in kinds))' \
    "scenarios/$s.yaml" "$record_sonar")"
  marker_radius=0.18   # AmigoBot-sized footprints in rviz; the paper's example is 30 m wide: draw them 0.8 m
  [ "$s" = paper_section4 ] && marker_radius=0.8
  # The paper's example is no AmigoBot (2 m/s, unconstrained): cmd_vel executed exactly; every other run with the
  # robots' command path (docs/simulator.md, "Command model").
  command_model=protocol
  [ "$s" = paper_section4 ] && command_model=ideal
  port="$(free_port)"
  export ROS_MASTER_URI="http://localhost:$port"
  # One launch: the simulator holds the clock at 0 until the recorder and every controller listen, and the
  # recorder (required) ends the launch after `duration` s of sim time.
  roslaunch -p "$port" launch/main_job.launch spec:="$REPO_ROOT/scenarios/$s.yaml" \
    design:="$results/designs/$s.design.yaml" mode:="$mode" marker_radius:="$marker_radius" command_model:="$command_model" \
    bag:="$bag" duration:="$duration" robot_topics:="$robot_topics" "$@" > "$results/logs/$name.log" 2>&1 &
  launch_pids=($!)
  wait "${launch_pids[0]}" || true   # roslaunch ends when the required recorder does, or when a node fails
  launch_pids=()
  grep -q "gave up after" "$results/logs/$name.log" && run_failed "$name" "the nodes did not all come up"
  [ -f "$bag" ] || run_failed "$name" "no bag (the recorder did not finish: see the log)"
  echo "      done in $(elapsed "$t_run") s wall"
}
for r in "${runs[@]}"; do
  read -r s mode duration <<< "$r"
  progress "$s $mode: simulating $duration s in sync mode ..."
  simulate "${s}_${mode}" "$s" "$mode" "$duration" sync:=true rate_factor:="$rate_factor"
done
read -r s mode duration <<< "$dropout_run"
progress "$s $mode with the supervisor, robot3 failing and rejoining: simulating $duration s in sync mode ..."
simulate "dropout_${s}_${mode}" "$s" "$mode" "$duration" supervisor:=true failures:="$dropout_failures" sync:=true \
  rate_factor:="$rate_factor"

progress "figures and summary from the bags (scripts/make_figures.py) ..."
run_flags=()
captures=()
for r in "${runs[@]}"; do
  read -r s mode duration <<< "$r"
  run_flags+=(--run "$s:$mode:$duration")
  $rviz && captures+=(--captures "rviz_${s}_${mode}.png")
done
short_flag=()
$short && short_flag=(--short)
/usr/bin/python3 scripts/make_figures.py --results "$results" "${run_flags[@]}" "${captures[@]}" \
  --dropout "$(tr ' ' ':' <<< "$dropout_run")" "${short_flag[@]}"

if $rviz; then
  for r in "${runs[@]}"; do
    read -r s mode _ <<< "$r"
    progress "$s $mode: offscreen rviz capture ..."
    t_cap=$(date +%s%N)
    # At the end of the analysed stretch (summary.json's t_end), not of the bag's start margin.
    until="$(/usr/bin/python3 -c 'import json, sys
print(json.load(open(sys.argv[1]))[sys.argv[2]]["t_end"])' "$results/summary.json" "$s/$mode")"
    fit=()
    [ "$s" = switch3 ] && fit=(--fit-last 25)   # a 40 m run: show its end, robots big enough to see
    [ "$s" = room_track3 ] && fit=(--fit-map --no-trails)   # the whole room and the track line, laps of trails hidden
    bash scripts/capture_rviz.sh "$results/bags/${s}_${mode}.bag" "$results/rviz_${s}_${mode}.png" \
      --until "$until" "${fit[@]}" > "$results/logs/rviz_${s}_${mode}.log" 2>&1 ||
      { echo "main_job: rviz capture of $s $mode failed (log $results/logs/rviz_${s}_${mode}.log):" >&2;
        tail -n 20 "$results/logs/rviz_${s}_${mode}.log" >&2; exit 1; }
    echo "      done in $(elapsed "$t_cap") s wall"
  done
fi
echo "main_job: results in $results (summary.md), $(elapsed "$job_start") s wall in all"
