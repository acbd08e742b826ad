#!/usr/bin/env bash
# Benchmarks of formation_control (print figures, never fail):
#   1. controller step cost per robot for N = 2, 5, 10, 20, 50 (bench_step_cost);
#   2. broadcast-to-cmd_vel latency inside one nodelet manager, N = 5 (turn5) and N = 20 (a generated line);
#   3. real-time factor of the whole simulated system (sim flat out, broadcaster, N controllers) for N = 5 and 20.
# Needs the workspace built (observer_design, amigobot_sim, formation_control) and its devel/setup.bash sourced.
#   src/formation_control/bench/bench_system.sh [seconds per RTF run, default 10]
set -uo pipefail
export PATH=/usr/bin:/bin:$PATH
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../../.." && pwd)"
seconds=${1:-10}
out=/tmp/formation_bench
mkdir -p "$out"
export ROS_HOME=${ROS_HOME:-$out/ros_home}

echo "## 1. step cost"
rosrun formation_control bench_step_cost

# A 20-robot line (chain, 1 m lanes), for the N = 20 figures.
/usr/bin/python3 - "$out/line20.yaml" <<'PY'
import sys, yaml
n = 20
spec = {"name": "line20", "robots": ["robot%d" % (i + 1) for i in range(n)], "nominal_speed": 0.25,
        "path_heading": 0.0, "platoon_functions": {"tree": "chain", "alpha": 0.0, "beta": 0.12},
        "shapes": {"line": [[0.0, (n - 1) / 2.0 - i] for i in range(n)]},
        "controller": {"method": "lqr", "q": 1.0, "r": [3.0, 20.0]}, "observer": {"method": "auto"},
        "limits": {"max_linear_speed": 0.75, "max_angular_speed": 1.5},
        "scenario": {"initial_poses": [[0.05 * (i % 3), (n - 1) / 2.0 - i + 0.05, 0.05] for i in range(n)],
                     "schedule": [{"t": 0.0, "shape": "line"}], "duration": 60.0, "settle_time": 40}}
yaml.safe_dump(spec, open(sys.argv[1], "w"), default_flow_style=None)
PY

design() {  # spec -> design file
  rosrun observer_design design_formation "$1" -o "$2" > "$out/design.log" 2>&1 || { echo "design of $1 failed:"; cat "$out/design.log"; return 1; }
}

run_roscore() {
  roscore -p 11411 > "$out/roscore.log" 2>&1 &
  core_pid=$!
  export ROS_MASTER_URI=http://localhost:11411
  for _ in $(seq 1 50); do rostopic list > /dev/null 2>&1 && return 0; sleep 0.2; done
  return 1
}

echo "## 2. broadcast -> cmd_vel latency inside one nodelet manager"
run_roscore
for spec in "$repo/scenarios/turn5.yaml" "$out/line20.yaml"; do
  name=$(basename "$spec" .yaml)
  design "$spec" "$out/$name.design.yaml" || continue
  roslaunch formation_control latency.launch design:="$out/$name.design.yaml" 2>&1 | grep "^latency"
done

echo "## 3. real-time factor of the simulated system (rate_factor 0 = simulator flat out; then fixed factors)"
echo "#    'running' = share of controller steps not stopped by the 0.3 s timeout, i.e. whether the loop keeps up"
for spec in "$repo/scenarios/turn5.yaml" "$out/line20.yaml"; do
  name=$(basename "$spec" .yaml)
  read -r -a robots <<< "$(/usr/bin/python3 -c "import yaml,sys; print(' '.join(yaml.safe_load(open(sys.argv[1]))['robots']))" "$spec")"
  n=${#robots[@]}
  for factor in ${RATE_FACTORS:-0 50 20 10}; do
    roslaunch "$repo/launch/sim_formation.launch" spec:="$spec" scenario:="$name" rate_factor:="$factor" sonar_rate:=0 \
      design:="$out/$name.design.yaml" > "$out/rtf_${name}_$factor.log" 2>&1 &
    launch_pid=$!
    /usr/bin/python3 "$here/measure_rtf.py" --seconds "$seconds" --label "N=$n,k=$factor" --robots "${robots[@]}"
    kill -INT $launch_pid; wait $launch_pid 2>/dev/null
  done
done
kill -INT $core_pid; wait $core_pid 2>/dev/null
