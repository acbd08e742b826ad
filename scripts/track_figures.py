#!/usr/bin/python3
"""Figures of a run on a closed track in a world (scenario.track, scenario.world), for scripts/make_figures.py:
a top view of the laps in the room, the formation error against time and an animated GIF of the run.

What they are drawn from: the world file the spec names (walls and boxes of a shapes file; the recorded /map
for a map_server world), the track as the broadcaster draws it (the "path" LINE_STRIP of /platoon/markers,
sampled uniformly in arc length from s = 0), the desired slots on that polyline from each broadcast's
reference_arc_length and shape (as the broadcaster's trackSlot: the slot of offset (p, q) is the track point at
s_ref + p, moved q along the left normal), the robots from ground truth and the sonar cones from the recorded
sensor_msgs/Range readings (transducer poses from /tf_static).
"""

import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.patches as patches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import rosbag  # noqa: E402
import yaml  # noqa: E402

REPO_ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
ROBOT_RADIUS = 0.18  # [m] AMIGOBOT_RADIUS in amigobot_sim
# The AmigoBot's transducers (docs/simulator.md): x [m] forward, y [m] left, heading [rad]; /tf_static overrides.
SONAR_POSES = [(0.076, 0.100, 90), (0.125, 0.075, 41), (0.150, 0.030, 15), (0.150, -0.030, -15),
               (0.125, -0.075, -41), (0.076, -0.100, -90), (-0.140, -0.058, -145), (-0.140, 0.058, 145)]
SONAR_POSES = [(x, y, math.radians(a)) for x, y, a in SONAR_POSES]


def resolve_world(world, spec_dir):
    """The world file a spec's scenario.world names, as the simulator resolves it (amigobot_sim/scenario.h,
    resolveWorldPath): a name (no '/', not ending in .yaml) is amigobot_sim/config/worlds/<name>.yaml, anything
    else a path, relative to the spec's directory."""
    if "/" not in world and not world.endswith(".yaml"):
        try:
            import rospkg

            package = rospkg.RosPack().get_path("amigobot_sim")
        except Exception:  # no ROS environment: the source tree
            package = os.path.join(REPO_ROOT, "src", "amigobot_sim")
        return os.path.join(package, "config", "worlds", world + ".yaml")
    return world if os.path.isabs(world) else os.path.normpath(os.path.join(spec_dir, world))


class World:
    """Walls and boxes of a shapes file as polygons, or the occupied cells of a grid."""

    def __init__(self, path, grid=None):
        self.path = path
        self.polygons = []  # each an (n x 2) array [m]
        self.grid = None  # (occupied mask, extent) of a map_server world, from the recorded /map
        with open(path) as stream:
            doc = yaml.safe_load(stream) or {}
        if "image" in doc:
            self.grid = grid
            return
        for x0, y0, x1, y1, thickness in doc.get("walls", []) or []:
            length = math.hypot(x1 - x0, y1 - y0)
            ux, uy = ((x1 - x0) / length, (y1 - y0) / length) if length > 0 else (1.0, 0.0)
            nx, ny = -uy * thickness / 2, ux * thickness / 2
            self.polygons.append(np.array([[x0 + nx, y0 + ny], [x1 + nx, y1 + ny], [x1 - nx, y1 - ny],
                                           [x0 - nx, y0 - ny]]))
        for cx, cy, w, h, yaw in doc.get("boxes", []) or []:
            c, s = math.cos(yaw), math.sin(yaw)
            corners = np.array([[w, h], [-w, h], [-w, -h], [w, -h]]) / 2
            self.polygons.append(corners @ np.array([[c, s], [-s, c]]) + [cx, cy])

    def draw(self, ax, label=True):
        for k, polygon in enumerate(self.polygons):
            ax.add_patch(patches.Polygon(polygon, closed=True, fc="0.35", ec="0.2", lw=0.5, zorder=1,
                                         label="walls (%s)" % os.path.basename(self.path) if label and k == 0
                                         else None))
        if self.grid is not None:
            occupied, extent = self.grid
            ax.imshow(np.where(occupied, 0.35, 1.0), cmap="gray", vmin=0, vmax=1, origin="lower", extent=extent,
                      zorder=0)

    def extent(self):
        if self.polygons:
            points = np.concatenate(self.polygons)
            return points[:, 0].min(), points[:, 0].max(), points[:, 1].min(), points[:, 1].max()
        if self.grid is not None:
            return self.grid[1]
        return None


class Track:
    """The broadcaster's track polyline, with arc length."""

    def __init__(self, points, closed):
        self.points = np.asarray(points, dtype=float)
        steps = np.hypot(*np.diff(self.points, axis=0).T)
        self.s = np.concatenate([[0.0], np.cumsum(steps)])
        self.length = float(self.s[-1])
        self.closed = closed
        # The tangent at each vertex (central differences, one-sided at the ends of an open track), unwrapped, so
        # that a heading interpolated along the chords follows the arcs.
        ahead = np.roll(self.points, -1, axis=0) if closed else np.vstack([self.points[1:], self.points[-1:]])
        behind = np.roll(self.points, 1, axis=0) if closed else np.vstack([self.points[:1], self.points[:-1]])
        if closed:  # the first and last samples are the same point
            ahead[-1], behind[0] = self.points[1], self.points[-2]
        self.heading = np.unwrap(np.arctan2(ahead[:, 1] - behind[:, 1], ahead[:, 0] - behind[:, 0]))

    def at(self, s):
        """(x, y, heading) at arc lengths s (wrapped on a closed track, clamped on an open one)."""
        s = np.mod(s, self.length) if self.closed else np.clip(s, 0.0, self.length)
        x = np.interp(s, self.s, self.points[:, 0])
        y = np.interp(s, self.s, self.points[:, 1])
        return x, y, np.interp(s, self.s, self.heading)

    def slots(self, s_ref, offsets):
        """Desired slot positions (robots x 2) for a reference arc length and the shape's offsets (p, q)."""
        x, y, heading = self.at(s_ref + offsets[:, 0])
        return np.stack([x - offsets[:, 1] * np.sin(heading), y + offsets[:, 1] * np.cos(heading)], axis=1)


class TrackRun:
    """What the track figures need beyond make_figures.Run: the track, the world, sonar and the broadcasts'
    reference arc length, mode and shape."""

    def __init__(self, run, spec_dir):
        self.run = run
        d = run.design
        track_spec = d.scenario.get("track") or {}
        robots = d.robots
        path_points, grid, sonar_frames = None, None, {}
        sonar = {(r, k): [] for r in robots for k in range(8)}
        topics = ["/platoon/markers", "/map", "/tf_static"] + ["/%s/sonar/%d" % key for key in sonar]
        with rosbag.Bag(run.bag_path) as bag:
            for topic, msg, _ in bag.read_messages(topics=topics):
                if topic == "/platoon/markers":
                    if path_points is None:
                        for marker in msg.markers:
                            if marker.ns == "path" and len(marker.points) >= 2:
                                path_points = [(p.x, p.y) for p in marker.points]
                elif topic == "/map":
                    if grid is None:
                        info = msg.info
                        cells = np.array(msg.data, dtype=np.int16).reshape(info.height, info.width)
                        o, r = info.origin.position, info.resolution
                        grid = (cells > 50, (o.x, o.x + info.width * r, o.y, o.y + info.height * r))
                elif topic == "/tf_static":
                    for t in msg.transforms:
                        robot, _, frame = t.child_frame_id.partition("/")
                        if frame.startswith("sonar_") and robot in robots:
                            q = t.transform.rotation
                            yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
                            sonar_frames[(robot, int(frame[6:]))] = (t.transform.translation.x,
                                                                     t.transform.translation.y, yaw)
                else:
                    robot, _, k = topic.strip("/").split("/")
                    sonar[(robot, int(k))].append((msg.header.stamp.to_sec(), msg.range, msg.field_of_view))
        if path_points is None:
            raise RuntimeError("%s: no \"path\" marker on /platoon/markers (the track)" % run.bag_path)
        self.track = Track(path_points, bool(track_spec.get("closed", False)))
        world = d.scenario.get("world")
        self.world = World(resolve_world(str(world), spec_dir), grid) if world else None
        self.sonar = {key: np.array(v).reshape(-1, 3) for key, v in sonar.items()}
        self.sonar_poses = {key: sonar_frames.get(key, SONAR_POSES[key[1]]) for key in sonar}
        msgs = [m for m in run.broadcasts if not m.halt and m.header.stamp.to_sec() <= run.t_end]
        self.s_ref = np.array([m.reference_arc_length for m in msgs])
        self.mode = np.array([m.mode for m in msgs])
        self.laps = (self.s_ref - self.s_ref[0]) / self.track.length if self.track.closed else None

    def slots_at(self, j):
        """Desired slots (robots x 2) at broadcast j."""
        return self.track.slots(self.s_ref[j], self.run.design.shapes[self.run.shape[j]])

    def metrics(self):
        return {"track_length": self.track.length, "laps": float(self.laps[-1]) if self.laps is not None else 0.0,
                "sonar_readings": int(sum(len(v) for v in self.sonar.values()))}


def _frame_axes(ax, tr, margin=0.3):
    extent = tr.world.extent() if tr.world else None
    if extent is None:
        p = tr.track.points
        extent = (p[:, 0].min() - 1, p[:, 0].max() + 1, p[:, 1].min() - 1, p[:, 1].max() + 1)
    ax.set_xlim(extent[0] - margin, extent[1] + margin)
    ax.set_ylim(extent[2] - margin, extent[3] + margin)
    ax.set_aspect("equal")


def _robot(ax, x, y, theta, colour, zorder=4, alpha=1.0):
    ax.add_patch(plt.Circle((x, y), ROBOT_RADIUS, fc=colour, ec="k", lw=0.6, alpha=alpha, zorder=zorder))
    ax.plot([x, x + ROBOT_RADIUS * math.cos(theta)], [y, y + ROBOT_RADIUS * math.sin(theta)], "-", color="w",
            lw=1.5, zorder=zorder + 0.1)


def _lap_windows(tr, min_fraction=0.25):
    """(first index, last index, title) per lap of the formation's reference point; a last lap shorter than
    `min_fraction` of the track joins the one before."""
    run = tr.run
    if tr.laps is None:
        return [(0, len(run.t) - 1, "the run")]
    lap = np.floor(tr.laps + 1e-9).astype(int)
    out = []
    for n in range(lap.max() + 1):
        idx = np.nonzero(lap == n)[0]
        if len(idx) > 1:
            out.append([idx[0], idx[-1], n + 1, n + 1])
    if len(out) > 1 and tr.laps[out[-1][1]] - tr.laps[out[-1][0]] < min_fraction:
        out[-2][1], out[-2][3] = out[-1][1], out[-1][3]
        out.pop()
    return [(a, b, "lap %d" % first if first == last else "laps %d-%d" % (first, last)) for a, b, first, last in out]


def fig_top(tr, path, colours, title_mode):
    """The laps in the room, one panel per lap: walls, track, trajectories, robots and slots at a few instants."""
    run, d = tr.run, tr.run.design
    laps = _lap_windows(tr)
    size = (max(5.2 * len(laps), 8.5), 5.2 if len(laps) > 1 else 7.0)
    fig, axes = plt.subplots(1, len(laps), figsize=size, squeeze=False)
    t = run.t - run.time_origin
    for ax, (a, b, lap_title) in zip(axes[0], laps):
        if tr.world:
            tr.world.draw(ax)
        ax.plot(tr.track.points[:, 0], tr.track.points[:, 1], "--", color="tab:orange", lw=1.1, zorder=3.5,
                label="track (reference line)")
        for i, robot in enumerate(d.robots):
            ax.plot(run.x[a:b + 1, i], run.y[a:b + 1, i], "-", color=colours[i], lw=1.3, zorder=3,
                    label="%s trajectory (ground truth)" % robot)
        for k, j in enumerate(np.linspace(a, b, 4).astype(int)[:3] if b > a else [a]):
            slots = tr.slots_at(j)
            for i in range(len(d.robots)):
                ax.add_patch(plt.Circle(slots[i], ROBOT_RADIUS, fill=False, ls="--", ec=colours[i], lw=1.0, zorder=5))
                _robot(ax, run.x[j, i], run.y[j, i], run.theta[j, i], colours[i], alpha=0.85)
            centre = slots.mean(axis=0)
            # The time label inside the track, towards the room's centre.
            inward = -centre / max(np.hypot(*centre), 1e-6)
            ax.annotate("t = %.0f s\n%s" % (t[j], run.shape[j]), centre, xytext=centre + 1.1 * inward, fontsize=7,
                        ha="center", va="center", color="0.15",
                        arrowprops={"arrowstyle": "-", "color": "0.5", "lw": 0.6})
        _frame_axes(ax, tr)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        shapes = sorted(set(run.shape[a:b + 1]), key=run.shape[a:b + 1].index)
        ax.set_title("%s: t = %.0f-%.0f s (%s)" % (lap_title, t[a], t[b], " -> ".join(shapes)), fontsize=10)
        ax.grid(True, alpha=0.25)
    handles, labels = axes[0][0].get_legend_handles_labels()
    handles += [plt.Line2D([], [], marker="o", ls="none", mfc="0.6", mec="k", ms=10),
                plt.Line2D([], [], marker="o", ls="none", mfc="none", mec="k", ms=10)]
    labels += ["robot at the labelled time (white line: heading)", "its desired slot then (dashed circle)"]
    fig.legend(handles, labels, loc="lower center", ncol=4 if len(laps) > 1 else 2, fontsize=8, frameon=False,
               bbox_to_anchor=(0.5, 0.0))
    fig.suptitle("%s, %s:\n%.1f laps of the %.1f m track in the room, %.0f s simulated"
                 % (d.name, title_mode(run.mode), tr.laps[-1] if tr.laps is not None else 0.0, tr.track.length,
                    t[-1]), fontsize=11)
    fig.tight_layout(rect=(0, 0.15 if len(laps) > 1 else 0.16, 1, 0.93))
    fig.savefig(path, dpi=100)
    plt.close(fig)


def fig_error(tr, path, tolerance, title_mode):
    """max |h| and max |theta_bar| (the broadcast's, on ground truth in the track's frame) against time."""
    run, d = tr.run, tr.run.design
    t = run.t - run.time_origin
    mask = t >= -1e-9
    fig, ax = plt.subplots(figsize=(10, 5.2))
    curved = tr.mode > 0
    starts = np.nonzero(np.diff(np.concatenate([[0], curved.astype(int), [0]])) == 1)[0]
    ends = np.nonzero(np.diff(np.concatenate([[0], curved.astype(int), [0]])) == -1)[0] - 1
    for k, (a, b) in enumerate(zip(starts, ends)):
        ax.axvspan(t[a], t[b], color="0.9", zorder=0, label="on a corner (curved control mode)" if k == 0 else None)
    h_max = np.abs(run.h).max(axis=1)
    tb_max = np.abs(run.theta_bar).max(axis=1)
    ax.semilogy(t[mask], np.maximum(h_max[mask], 1e-5), color="tab:blue", lw=1.0, label="max_k |h_k| [m]")
    ax.semilogy(t[mask], np.maximum(tb_max[mask], 1e-5), color="tab:red", lw=1.0,
                label="max_i |theta_bar_i| [rad] (heading error to the track's tangent)")
    ax.axhline(tolerance, color="k", ls=":", lw=1.2, label="tolerance %.2f m / rad" % tolerance)
    for w in run.windows[1:]:
        te = w["start"] - run.time_origin
        ax.axvline(te, color="tab:purple", ls="--", lw=1.2)
        ax.text(te, 0.97, " shape switch %s -> %s at t = %.0f s" % (run.shape[w["start_index"] - 1], w["shape"], te),
                transform=ax.get_xaxis_transform(), fontsize=8, color="tab:purple", ha="left", va="top")
    if tr.laps is not None:
        lap = np.floor(tr.laps + 1e-9).astype(int)
        for j in np.nonzero(np.diff(lap) > 0)[0] + 1:
            ax.axvline(t[j], color="tab:orange", ls="-", lw=0.8, alpha=0.7)
            ax.text(t[j], 0.02, " lap %d" % (lap[j] + 1), transform=ax.get_xaxis_transform(), fontsize=7,
                    color="tab:orange", va="bottom")
    ax.set_xlabel("time [s] (simulated)")
    ax.set_ylabel("formation error [m, rad] (log)")
    ax.set_xlim(0, t[-1])
    ax.grid(True, alpha=0.3, which="both")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2, fontsize=8, frameon=False)
    ax.set_title("%s, %s: formation error in the track's Frenet frame, from ground truth"
                 % (d.name, title_mode(run.mode)), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def animation(tr, path, colours, frame_step=1.5, speed_up=10.0, width=5.6):
    """An animated GIF of the run: one frame per `frame_step` s of sim time, played `speed_up` times faster than
    real time; robots, their sonar cones (each cone as long as its latest reading), desired slots, track, walls."""
    from PIL import Image

    run, d = tr.run, tr.run.design
    t_axis = run.t - run.time_origin
    times = np.arange(max(t_axis[0], 0.0), t_axis[-1] + 1e-9, frame_step)
    fig, ax = plt.subplots(figsize=(width, width * 0.82))
    if tr.world:
        tr.world.draw(ax, label=False)
    ax.plot(tr.track.points[:, 0], tr.track.points[:, 1], "--", color="tab:orange", lw=1.0, zorder=2)
    _frame_axes(ax, tr, margin=0.15)
    ax.set_xlabel("x [m]", fontsize=8)
    ax.set_ylabel("y [m]", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.set_title("%s: robots, sonar cones (yellow), desired slots (dashed), track (orange)" % d.name, fontsize=7.5)
    fig.tight_layout()
    dynamic = []
    frames = []
    for t_frame in times:
        for artist in dynamic:
            artist.remove()
        dynamic = []
        j = int(np.clip(np.searchsorted(t_axis, t_frame), 0, len(t_axis) - 1))
        t_sim = t_frame + run.time_origin
        x, y, theta = run.poses_at(np.array([t_sim]))
        slots = tr.slots_at(j)
        for i, robot in enumerate(d.robots):
            xi, yi, thi = x[0, i], y[0, i], theta[0, i]
            c, s = math.cos(thi), math.sin(thi)
            for k in range(8):
                readings = tr.sonar[(robot, k)]
                if not len(readings):
                    continue
                r = int(np.searchsorted(readings[:, 0], t_sim, side="right")) - 1
                if r < 0 or t_sim - readings[r, 0] > 1.0 or not math.isfinite(readings[r, 1]):
                    continue  # not fired yet, or no echo
                sx, sy, syaw = tr.sonar_poses[(robot, k)]
                half = math.degrees(readings[r, 2]) / 2
                heading = math.degrees(thi + syaw)
                wedge = patches.Wedge((xi + c * sx - s * sy, yi + s * sx + c * sy), readings[r, 1], heading - half,
                                      heading + half, fc=(1.0, 0.8, 0.0, 0.22), ec=(0.8, 0.6, 0.0, 0.6), lw=0.4,
                                      zorder=3)
                dynamic.append(ax.add_patch(wedge))
            dynamic.append(ax.add_patch(plt.Circle(slots[i], ROBOT_RADIUS, fill=False, ls="--", ec=colours[i],
                                                   lw=1.0, zorder=4)))
            dynamic.append(ax.add_patch(plt.Circle((xi, yi), ROBOT_RADIUS, fc=colours[i], ec="k", lw=0.5, zorder=5)))
            dynamic += ax.plot([xi, xi + ROBOT_RADIUS * c], [yi, yi + ROBOT_RADIUS * s], "-", color="w", lw=1.3,
                               zorder=6)
        dynamic.append(ax.text(0.02, 0.97, "t = %5.1f s   %s   (%gx real time)" % (t_frame, run.shape[j], speed_up),
                               transform=ax.transAxes, fontsize=8, va="top", family="monospace",
                               bbox={"fc": "w", "ec": "0.6", "alpha": 0.85}, zorder=7))
        fig.canvas.draw()
        rgb = np.asarray(fig.canvas.buffer_rgba())[:, :, :3]
        image = Image.fromarray(rgb)
        # One palette for every frame (the first's), so that colours do not flicker.
        frames.append(image.quantize(colors=64, method=Image.Quantize.MEDIANCUT) if not frames
                      else image.quantize(palette=frames[0], dither=Image.Dither.NONE))
    plt.close(fig)
    if not frames:
        raise RuntimeError("no animation frame (the run has no broadcast after t = 0)")
    frames[0].save(path, save_all=True, append_images=frames[1:], optimize=True, loop=0,
                   duration=int(round(1000.0 * frame_step / speed_up)))
    return len(frames)
