#!/usr/bin/env bash
# Every benchmark of the workspace; each prints its figures and none fails on time.
#   bash scripts/bench.sh            (builds first if needed)
set -uo pipefail
# shellcheck source=scripts/env.sh
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "$REPO_ROOT" || exit 1
build_workspace >/dev/null || { echo "build failed"; exit 1; }
source_workspace

section() { printf '\n==== %s ====\n' "$1"; }

designs=$(mktemp -d)
trap 'rm -rf "$designs"' EXIT
section "observer_design: design time per stage and of the whole process, chains N = 2..100 (best of 5)"
rosrun observer_design design_bench --keep "$designs"

section "amigobot_sim: real-time factor, N = 1, 10, 50, all sonars at 10 Hz, 100 Hz physics"
bash src/amigobot_sim/scripts/run_bench.sh

section "amigobot_driver: parser throughput, command-to-wire latency, CPU at the SIP rate"
rosrun amigobot_driver amigobot_driver_benchmark
roslaunch amigobot_driver benchmark.launch

section "formation_control: the designs above: file size, whole read, each robot's controller ready time"
mapfile -t design_files < <(ls -v "$designs"/*.design.yaml)
rosrun formation_control bench_design_load "${design_files[@]}"

section "sync mode: real-time factor of the whole simulated loop, flat out, and where a period's time goes"
/usr/bin/python3 src/formation_control/bench/bench_sync.py

section "formation_control: step cost, broadcast-to-cmd_vel latency, system real-time factor"
bash src/formation_control/bench/bench_system.sh
