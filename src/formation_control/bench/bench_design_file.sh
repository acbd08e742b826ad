#!/usr/bin/env bash
# Design file benchmark (prints figures, never fails on time): for chains of N robots, the wall time of the
# whole design_formation process (best of 5), the design file's size, and how long each robot's controller
# takes to be ready once it has the design text (bench_design_load).
#   bash src/formation_control/bench/bench_design_file.sh [N...]     (default: 10 20 50 100)
set -euo pipefail
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(10 20 50 100)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

chain_spec() {  # N -> a chain of N robots in a line across the path (as observer_design's tests make)
  local n=$1 robots="" offsets="" i
  for ((i = 0; i < n; i++)); do
    robots+="${robots:+, }robot$((i + 1))"
    offsets+="${offsets:+, }[0.0, $i.0]"
  done
  printf 'name: chain%d\nrobots: [%s]\nnominal_speed: 2.0\nplatoon_functions: {tree: chain, alpha: 0.2, beta: 0.5}\n' "$n" "$robots"
  printf 'shapes:\n  line: [%s]\ncontroller: {method: lqr, q: 1.0, r: [1.0, 1.0]}\nobserver: {method: auto}\n' "$offsets"
}

# The binary itself, not rosrun (whose Python start-up would dominate the figure).
design_formation=""
IFS=: read -r -a prefixes <<< "${CMAKE_PREFIX_PATH:-}"
for prefix in "${prefixes[@]}"; do
  if [ -x "$prefix/lib/observer_design/design_formation" ]; then
    design_formation="$prefix/lib/observer_design/design_formation"
    break
  fi
done
[ -n "$design_formation" ] || { echo "design_formation not found: source devel/setup.bash first" >&2; exit 1; }

TIMEFORMAT=%R
printf '%6s %22s %12s   (load: %s)\n' N "design_formation [s]" "file [kB]" "$(cut -d' ' -f1-3 /proc/loadavg)"
designs=()
for n in "${sizes[@]}"; do
  chain_spec "$n" > "$work/chain$n.yaml"
  times=()
  for _ in 1 2 3 4 5; do
    times+=("$({ time "$design_formation" "$work/chain$n.yaml" -o "$work/chain$n.design.yaml" > /dev/null 2>&1; } 2>&1)")
  done
  best=$(printf '%s\n' "${times[@]}" | sort -g | head -n 1)
  printf '%6d %22s %12s\n' "$n" "$best" "$(( $(stat -c %s "$work/chain$n.design.yaml") / 1024 ))"
  designs+=("$work/chain$n.design.yaml")
done
echo
rosrun formation_control bench_design_load "${designs[@]}"
