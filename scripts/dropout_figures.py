#!/usr/bin/python3
"""Figures and numbers of the main job's drop-out run (docs/dropout.md), for scripts/make_figures.py: a robot
fails, the others re-form on the supervisor's design for them, the robot is revived and rejoins.

Drawn from the bag: every robot's ground truth (a failed robot's goes silent: the gap is its failure), the
broadcasts (the robots and design version in force, shape and path), the supervisor's DesignUpdates on
/platoon/design (each version's design file, the detection time, the reason) and the controllers' observer_state
(when each robot runs which version). The formation error is the one of the system tests, of the robots in the
design in force: max(|h|, |theta_bar|) of that design's functions evaluated on their ground truth.
"""

import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import rosbag  # noqa: E402

from design_file import Design  # noqa: E402

FAILURE_GAP = 0.5  # [s] a robot's ground truth silent this long: it failed (the simulator's ~fail_robot)


class DropoutRun:
    """One recorded drop-out run."""

    def __init__(self, bag_path, design, duration):
        self.bag_path = bag_path
        self.design = design  # the launch design (version 0): the whole team
        self.team = list(design.robots)
        self.designs = {0: design}
        self.updates = []
        truth = {robot: [] for robot in self.team}
        states = {robot: [] for robot in self.team}
        broadcasts = []
        self.collisions = 0
        topics = ["/platoon/state", "/platoon/design", "/amigobot_sim/collisions"]
        topics += ["/%s/%s" % (r, k) for r in self.team for k in ("ground_truth", "observer_state")]
        with rosbag.Bag(bag_path) as bag:
            for topic, msg, _ in bag.read_messages(topics=topics):
                if topic == "/platoon/state":
                    broadcasts.append(msg)
                elif topic == "/platoon/design":
                    if msg.version not in self.designs:
                        self.designs[msg.version] = Design("%s:/platoon/design v%d" % (bag_path, msg.version),
                                                           text=msg.design_yaml)
                        self.updates.append(msg)
                elif topic == "/amigobot_sim/collisions":
                    self.collisions = max(self.collisions, int(msg.data))
                else:
                    robot, kind = topic.strip("/").split("/", 1)
                    if kind == "ground_truth":
                        p = msg.pose.pose
                        q = p.orientation
                        yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
                        truth[robot].append((msg.header.stamp.to_sec(), p.position.x, p.position.y, yaw))
                    else:
                        states[robot].append((msg.header.stamp.to_sec(), msg.running, msg.design_version))
        if not broadcasts:
            raise RuntimeError("%s: no /platoon/state recorded" % bag_path)
        self.truth = {r: np.array(truth[r]).reshape(-1, 4) for r in self.team}
        self.t_end = min(duration, broadcasts[-1].header.stamp.to_sec())
        # Failures: the gaps in a robot's ground truth (start = failure, end = revival).
        self.failures = []
        for robot in self.team:
            t = self.truth[robot][:, 0]
            for k in np.nonzero(np.diff(t) > FAILURE_GAP)[0]:
                self.failures.append({"robot": robot, "failed": float(t[k]), "revived": float(t[k + 1])})
        # Schedule events (a shape or heading change starts its own settling, as in the system tests).
        self.events = []
        for a, b in zip(broadcasts, broadcasts[1:]):
            if b.event_id != a.event_id and b.event_stamp.to_sec() <= self.t_end:
                self.events.append((b.event_stamp.to_sec(), "schedule event %d (%s)" % (b.event_id, b.shape)))
        # The formation error of the robots in the design in force, at every broadcast.
        self.t, self.error, self.active = [], [], []
        for m in broadcasts:
            t = m.header.stamp.to_sec()
            if t > self.t_end or m.halt or m.design_version not in self.designs:
                continue
            d = self.designs[m.design_version]
            poses = [self.pose_at(r, t) for r in m.robots]
            if any(p is None for p in poses):
                continue
            x, y, theta = (np.array([[p[k] for p in poses]]) for k in range(3))
            tb, h, _, _ = d.evaluate(m.shape, m.path_heading, (m.path_point.x, m.path_point.y), x, y, theta)
            self.t.append(t)
            self.error.append(max(float(np.abs(h).max()), float(np.abs(tb).max())))
            self.active.append(len(m.robots))
        self.t, self.error, self.active = np.array(self.t), np.array(self.error), np.array(self.active)
        gaps = np.diff(self.t)
        self.longest_hold = float(gaps.max()) if len(gaps) else float("nan")
        # Per design version: when each robot of it first ran it.
        self.latency = []
        for u in self.updates:
            first = []
            for robot in u.robots:
                runs = [t for t, running, version in states[robot] if running and version == u.version]
                first.append(min(runs) if runs else float("nan"))
            detected = u.detected.to_sec()
            self.latency.append({"version": u.version, "robots": list(u.robots), "reason": u.reason,
                                 "detected": detected, "design_seconds": u.design_seconds,
                                 "active_on_all": max(first) - detected})
        self.min_distance = self._min_distance()

    def pose_at(self, robot, t):
        """Ground truth of `robot` at t (nearest sample within 0.1 s), or None."""
        track = self.truth[robot]
        if not len(track):
            return None
        k = int(np.argmin(np.abs(track[:, 0] - t)))
        return tuple(track[k, 1:]) if abs(track[k, 0] - t) <= 0.1 else None

    def _min_distance(self):
        """Smallest centre distance between any two robots, a failed one where it stopped (sampled at 10 Hz)."""
        best = float("inf")
        for t in np.arange(0.0, self.t_end, 0.1):
            places = []
            for robot in self.team:
                track = self.truth[robot]
                before = track[track[:, 0] <= t]
                if len(before):
                    places.append(before[-1, 1:3])
            for i in range(len(places)):
                for j in range(i + 1, len(places)):
                    best = min(best, float(np.hypot(*(places[i] - places[j]))))
        return best

    def windows(self, settle_time):
        """After each failure, revival and schedule event: the time until the error of the active robots stays
        below the tolerance, and the largest error settle_time after it (until the next one)."""
        marks = sorted([(f["failed"], "%s fails" % f["robot"]) for f in self.failures] +
                       [(f["revived"], "%s revived" % f["robot"]) for f in self.failures] + self.events)
        out = []
        for k, (start, what) in enumerate(marks):
            end = marks[k + 1][0] if k + 1 < len(marks) else self.t_end
            inside = (self.t >= start) & (self.t < end)
            t, e = self.t[inside], self.error[inside]
            above = np.nonzero(e >= 0.05)[0]
            settled = t >= start + settle_time
            out.append({"start": start, "what": what,
                        "below_after": float(t[above[-1]] - start) if len(above) else 0.0,
                        "max_after_settle": float(e[settled].max()) if settled.any() else float("nan")})
        return out

    def metrics(self, settle_time):
        """The numbers of summary.json's "dropout" entry."""
        return {"scenario": self.design.name, "designs": self.latency, "failures": self.failures,
                "windows": self.windows(settle_time), "longest_hold": self.longest_hold,
                "min_distance": self.min_distance, "collisions": self.collisions,
                "final_error": float(self.error[-1]) if len(self.error) else float("nan"),
                "final_robots": int(self.active[-1]) if len(self.active) else 0}


def fig_trajectories(run, path, colours):
    fig, ax = plt.subplots(figsize=(10, 5.2))
    for i, robot in enumerate(run.team):
        track = run.truth[robot]
        track = track[track[:, 0] <= run.t_end]
        # Broken where the robot's ground truth was silent (failed), so no line jumps across the gap.
        breaks = np.nonzero(np.diff(track[:, 0]) > FAILURE_GAP)[0] + 1
        for k, piece in enumerate(np.split(track, breaks)):
            ax.plot(piece[:, 1], piece[:, 2], color=colours[i % len(colours)], lw=1.4,
                    label=robot if k == 0 else None)
        for t_mark in np.arange(0.0, run.t_end + 1e-9, 20.0):
            p = run.pose_at(robot, t_mark)
            if p is not None:
                ax.plot(p[0], p[1], "o", color=colours[i % len(colours)], ms=3)
    for f in run.failures:
        p = run.pose_at(f["robot"], f["failed"])
        ax.plot(p[0], p[1], "x", color="black", ms=12, mew=2.5, zorder=5)
        ax.annotate("%s fails (t = %.0f s),\nrevived here at t = %.0f s" % (f["robot"], f["failed"], f["revived"]),
                    (p[0], p[1]), xytext=(10, -32), textcoords="offset points", fontsize=9)
    for u in run.latency:
        for f in run.failures:
            if f["robot"] in u["robots"] and u["detected"] >= f["revived"]:
                p = run.pose_at(f["robot"], u["detected"])
                if p is not None:
                    ax.plot(p[0], p[1], "s", mfc="none", mec="black", ms=11, mew=1.8, zorder=5)
                    ax.annotate("rejoins (design v%d, t = %.1f s)" % (u["version"], u["detected"]), (p[0], p[1]),
                                xytext=(10, 8), textcoords="offset points", fontsize=9)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9)
    ax.set_title("%s with the supervisor: ground-truth trajectories (dots every 20 s)" % run.design.name)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fig_error(run, path, tolerance):
    fig, (ax, ax_n) = plt.subplots(2, 1, figsize=(10, 5.6), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    ax.semilogy(run.t, np.maximum(run.error, 1e-6), color="tab:blue", lw=1.2,
                label="formation error of the robots in the design in force")
    ax.axhline(tolerance, color="tab:red", ls="--", lw=1, label="tolerance %.2f" % tolerance)
    for f in run.failures:
        for a in (ax, ax_n):
            a.axvline(f["failed"], color="black", lw=1)
            a.axvline(f["revived"], color="tab:green", lw=1)
        top = ax.get_xaxis_transform()  # x in data, y in axes fraction
        ax.text(f["failed"], 0.98, " %s fails" % f["robot"], va="top", ha="right", fontsize=9, transform=top)
        ax.text(f["revived"], 0.98, " revived", va="top", ha="right", fontsize=9, color="tab:green", transform=top)
    for t_event, what in run.events:
        ax.axvline(t_event, color="tab:orange", ls="--", lw=1)
        ax.text(t_event, 0.9, " " + what, fontsize=8, color="tab:orange", transform=ax.get_xaxis_transform())
    for u in run.latency:
        ax.axvline(u["detected"], color="tab:gray", ls=":", lw=1)
        ax.text(u["detected"], 0.03, " design v%d" % u["version"], fontsize=8, color="tab:gray",
                transform=ax.get_xaxis_transform())
    ax.set_ylabel("max |h|, |theta_bar|")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="upper right", bbox_to_anchor=(1.0, 0.9), fontsize=9)
    ax.set_title("%s: formation error of the active robots (dotted: a new design detected and designed)"
                 % run.design.name)
    ax_n.step(run.t, run.active, where="post", color="tab:purple")
    ax_n.set_ylabel("robots")
    ax_n.set_ylim(0, len(run.team) + 0.5)
    ax_n.set_xlabel("t [s] (sim time)")
    ax_n.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def summary_lines(run, settle_time, files, bag_rel):
    fmt = (lambda v, d=3: "n/a" if v != v else ("%%.%df" % d) % v)  # noqa: E731  (NaN-safe)
    lines = ["## Drop-out run (%s, decentralized, supervisor on)" % run.design.name, "",
             "Robot failures from the simulator's `~fail_robot` / `~revive_robot` (a failed robot's ground truth "
             "is silent), designs from the supervisor's `/platoon/design`; the formation error is the one of the "
             "robots in the design in force (docs/dropout.md).", "",
             "| design | robots | why | detected at [s] | designed in [s] | on every robot after [s] |",
             "|---|---|---|---|---|---|"]
    for lat in run.latency:
        lines.append("| v%d | %s | %s | %s | %s | %s |" % (
            lat["version"], ", ".join(lat["robots"]), lat["reason"], fmt(lat["detected"], 2),
            fmt(lat["design_seconds"], 4), fmt(lat["active_on_all"], 2)))
    lines += ["", "| after | error below 0.05 after [s] | max error %.0f s after it |" % settle_time, "|---|---|---|"]
    for w in run.windows(settle_time):
        lines.append("| %s at %s s | %s | %s |" % (
            w["what"], fmt(w["start"], 1), fmt(w["below_after"], 1), fmt(w["max_after_settle"], 4)))
    lines += ["", "Longest hold (no broadcast) %s s; min centre distance %s m (a failed robot counted where it "
              "stopped); collisions %d." % (fmt(run.longest_hold, 2), fmt(run.min_distance, 2), run.collisions),
              "", "- bag `%s`" % bag_rel, ""]
    lines += ["- `%s`: %s" % f for f in files]
    return lines + [""]


def dropout_figures(run, out, colours, tolerance):
    """Writes the two figures; returns [(file, what)]."""
    name = run.design.name
    files = []
    top, error = "fig_dropout_%s_trajectories.png" % name, "fig_dropout_%s_error.png" % name
    fig_trajectories(run, os.path.join(out, top), colours)
    files.append((top, "trajectories of the drop-out run, the failure (x) and the rejoining (square) marked"))
    fig_error(run, os.path.join(out, error), tolerance)
    files.append((error, "formation error of the active robots against time, failure, revival and designs marked, "
                         "and how many robots are in the design in force"))
    return files
