#!/usr/bin/env bash
# Offscreen rviz capture of a recorded run: rviz (rviz/formation.rviz, its top-down view re-centred on the run)
# under Xvfb, fed by the end of the bag replayed on a private master, then `import -window root`.
# The broadcaster's markers carry whole trails, so replaying the last seconds shows robots, trails, desired
# slots and the path line as they were at the end of the run.
#   scripts/capture_rviz.sh BAG OUT.png [--until SIM_TIME] [--fit-last SECONDS | --fit-map] [--no-trails] [--replay SECONDS]
#     --until     capture the run as it was at this sim time [s] (default: the bag's end)
#     --fit-last  fit the view to the robots' last SECONDS of motion (default: the whole run)
#     --fit-map   fit the view to the obstacles of the recorded /map (a room: its walls) and the robots
#     --no-trails hide the broadcaster's "trails" markers (laps of trails would cover the track line)
#     --replay    sim seconds replayed before the capture (default 4: two marker messages at rate_factor 10)
# Needs a sourced workspace (formation_control's messages) and Debian's rviz, xvfb, x11-utils, imagemagick.
set -euo pipefail
# shellcheck source=scripts/env.sh
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"

usage() { echo "usage: $0 BAG OUT.png [--until SIM_TIME] [--fit-last SECONDS | --fit-map] [--no-trails] [--replay SECONDS]" >&2; exit 2; }
[ $# -ge 2 ] || usage
bag="$(realpath "$1")"
out="$(realpath -m "$2")"
shift 2
fit_last=0   # 0: fit the whole run
fit_map=0    # 1: fit the map's obstacles too
trails=true  # false: the MarkerArray display hides the "trails" namespace
replay=4     # [s] of sim time replayed before the capture
until=0      # 0: the bag's end
while [ $# -gt 0 ]; do
  case "$1" in
    --fit-last) fit_last="$2"; shift 2 ;;
    --fit-map) fit_map=1; shift ;;
    --no-trails) trails=false; shift ;;
    --replay) replay="$2"; shift 2 ;;
    --until) until="$2"; shift 2 ;;
    *) usage ;;
  esac
done
[ -f "$bag" ] || { echo "capture_rviz: no bag $bag" >&2; exit 1; }
for tool in rviz xvfb-run xwininfo import roscore rosbag; do
  command -v "$tool" > /dev/null || { echo "capture_rviz: $tool not found (scripts/install_deps.sh)" >&2; exit 1; }
done

work="$(mktemp -d /tmp/capture_rviz.XXXXXX)"
pids=()
cleanup()
{
  for pid in "${pids[@]}"; do kill "$pid" 2> /dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2> /dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT

# The view: centre and scale (pixels per metre) that fit the ground truth of the run (or of its last seconds,
# or with the map's obstacles), and the replay start.
read -r centre_x centre_y scale start_offset < <(/usr/bin/python3 - "$bag" "$fit_last" "$replay" "$until" "$fit_map" \
  << 'EOF'
import sys
import rosbag
bag_path, fit_last, replay, until = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
fit_map = sys.argv[5] == "1"
points = []
obstacles = []  # (x, y) corners of the bounding box of the map's occupied cells
if fit_map:
    with rosbag.Bag(bag_path) as bag:
        for _, grid, _ in bag.read_messages(topics=["/map"]):
            info, width = grid.info, grid.info.width
            occupied = [k for k, v in enumerate(grid.data) if v > 50]
            if occupied:
                cols = [k % width for k in occupied]
                rows = [k // width for k in occupied]
                o, r = info.origin.position, info.resolution
                obstacles = [(o.x + min(cols) * r, o.y + min(rows) * r), (o.x + (max(cols) + 1) * r, o.y + (max(rows) + 1) * r)]
            break
    if not obstacles:
        sys.exit("capture_rviz: --fit-map: no occupied cell in a /map of %s" % bag_path)
with rosbag.Bag(bag_path) as bag:
    start, end = bag.get_start_time(), bag.get_end_time()
    topics = [t for t in bag.get_type_and_topic_info().topics if t.endswith("/ground_truth")]
    end = until if until > 0 else end
    for _, msg, stamp in bag.read_messages(topics=topics):
        if stamp.to_sec() <= end:
            points.append((stamp.to_sec(), msg.pose.pose.position.x, msg.pose.pose.position.y))
if not points:
    sys.exit("capture_rviz: no ground truth in %s before %.1f s" % (bag_path, end))
t_end = points[-1][0]
kept = [p for p in points if fit_last <= 0 or p[0] >= t_end - fit_last]
xs, ys = [p[1] for p in kept] + [o[0] for o in obstacles], [p[2] for p in kept] + [o[1] for o in obstacles]
margin = 0.5 if obstacles else 1.5   # [m] in all: 0.25 m each side around walls, 0.75 m around robots
width, height = max(xs) - min(xs) + margin, max(ys) - min(ys) + margin
# The render area of rviz's 1260 x 1000 window without its Displays panel: about 1240 x 910 pixels.
scale = min(1220.0 / width, 890.0 / height)
print(0.5 * (max(xs) + min(xs)), 0.5 * (max(ys) + min(ys)), scale, max(0.0, end - start - replay))
EOF
)

# rviz/formation.rviz with the view re-centred (the Current view's X, Y and Scale) and no Displays panel.
config="$work/formation.rviz"
/usr/bin/python3 - "$REPO_ROOT/rviz/formation.rviz" "$config" "$centre_x" "$centre_y" "$scale" "$trails" << 'EOF'
import sys
source, target, x, y, scale, trails = sys.argv[1:7]
lines, in_current, in_panels = [], False, False
for line in open(source):
    stripped = line.strip()
    if line.startswith("Panels:"):
        in_panels = True
        lines.append("Panels: []\n")
        continue
    if in_panels and line[:1] not in (" ", "-", "\n"):
        in_panels = False
    if in_panels:
        continue
    if stripped == "Current:":
        in_current = True
    elif stripped.startswith("Saved:"):
        in_current = False
    if in_current and stripped.split(":")[0] in ("X", "Y", "Scale"):
        key = stripped.split(":")[0]
        indent = line[: len(line) - len(line.lstrip())]
        line = "%s%s: %s\n" % (indent, key, {"X": x, "Y": y, "Scale": scale}[key])
    if trails == "false" and stripped == "Namespaces: {}":
        indent = line[: len(line) - len(line.lstrip())]
        line = "%sNamespaces:\n%s  trails: false\n" % (indent, indent)
    lines.append(line)
open(target, "w").write("".join(lines))
EOF

# A private master, so that a capture never meets another run (or another engineer's tests).
port="$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("", 0)); print(s.getsockname()[1])')"
export ROS_MASTER_URI="http://localhost:$port"
export ROS_HOME="$work/ros_home"
roscore -p "$port" > "$work/roscore.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do
  rosparam set /use_sim_time true > /dev/null 2>&1 && break
  sleep 0.2
done
rosparam get /use_sim_time > /dev/null 2>&1 || { echo "capture_rviz: roscore did not start" >&2; cat "$work/roscore.log" >&2; exit 1; }

export DISPLAY_SCRIPT="$work/display.sh"
cat > "$DISPLAY_SCRIPT" << EOF
#!/usr/bin/env bash
set -u
rviz -d "$config" > "$work/rviz.log" 2>&1 &
rviz_pid=\$!
# Wait (up to 60 s) for rviz's main window to be mapped.
for _ in \$(seq 300); do
  xwininfo -root -tree 2> /dev/null | grep -q 'formation.rviz' && break
  kill -0 \$rviz_pid 2> /dev/null || { echo "capture_rviz: rviz exited" >&2; cat "$work/rviz.log" >&2; exit 1; }
  sleep 0.2
done
xwininfo -root -tree | grep -q 'formation.rviz' || { echo "capture_rviz: no rviz window after 60 s" >&2; kill \$rviz_pid; exit 1; }
sleep 2   # rviz subscribes once its displays are up
# The latched map (published once at the start) and the last seconds of the run, on the bag's clock.
rosbag play --quiet --keep-alive "$bag" --topics /map /tf_static > /dev/null 2>&1 &
map_pid=\$!
rosbag play --quiet --clock -r 4 -s "$start_offset" -u "$replay" "$bag" > "$work/play.log" 2>&1
sleep 2   # two rviz frames at its 10 Hz
import -window root "$out.tmp.png"
status=\$?
kill \$map_pid \$rviz_pid 2> /dev/null
wait \$rviz_pid 2> /dev/null
exit \$status
EOF
chmod +x "$DISPLAY_SCRIPT"
# Software GL under Xvfb; -a picks a free display number.
LIBGL_ALWAYS_SOFTWARE=1 xvfb-run -a -s "-screen 0 1280x1024x24 +extension GLX +render -noreset" "$DISPLAY_SCRIPT"
mv "$out.tmp.png" "$out"
echo "capture_rviz: wrote $out (view centre $centre_x, $centre_y m, $scale px/m)"
