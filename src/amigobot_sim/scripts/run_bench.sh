#!/usr/bin/env bash
# Runs amigobot_sim_bench against a private ROS master on a free port (started and stopped here).
# Usage: run_bench.sh [bench args...]. Without --world: two runs, the package's 16 m arena (arena layout) and the
# 8 m x 6 m room room_8x6 (room layout: a 0.6 m grid that fits 50 robots), same other arguments.
set -euo pipefail
export PATH=/usr/bin:$PATH
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bench="$(command -v amigobot_sim_bench || true)"
if [ -z "$bench" ]; then
  bench="$(catkin_find --first-only amigobot_sim amigobot_sim_bench 2>/dev/null || true)"
fi
[ -n "$bench" ] || { echo "amigobot_sim_bench not found: build the package and source devel/setup.bash" >&2; exit 1; }
port=$((20000 + RANDOM % 20000))
export ROS_MASTER_URI=http://localhost:$port
rosmaster --core -p "$port" >/dev/null 2>&1 &
master=$!
trap 'kill $master 2>/dev/null || true; wait $master 2>/dev/null || true' EXIT
sleep 1.5
if printf '%s\n' "$@" | grep -q -- '--world'; then
  "$bench" "$@"
else
  "$bench" "$@" --world "$here/config/worlds/arena16.yaml" --layout arena
  echo
  "$bench" "$@" --world "$here/config/worlds/room_8x6.yaml" --layout room
fi
