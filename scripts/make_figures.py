#!/usr/bin/python3
"""Figures and summary of the main job, from the recorded bags (scripts/main_job.sh).

  make_figures.py --results DIR --run SCENARIO:MODE:SECONDS [--run ...] [--captures NAME.png ...] [--short]

Reads <bags>/<scenario>_<mode>.bag and <designs>/<scenario>.design.yaml (+ .report.txt), writes into <results>:
  fig2_trajectories_centralized.png, fig3_trajectories_decentralized.png   (paper_section4)
  fig4_states_centralized.png, fig5_states_decentralized.png               (theta_1, theta_2, h_1, h_2 against time)
  fig6_snapshots_centralized.png, fig7_snapshots_decentralized.png         (snapshots over [0, 15 s], desired dashed)
  fig8_switch3_<mode>.png                                                  (column -> circle -> line -> column)
  fig_<scenario>_top.png, fig_<scenario>_error.png, <scenario>.gif        (a run on a track: the laps in the room,
                                                                           the error in the track's frame, an
                                                                           animation; scripts/track_figures.py)
  formation_error.png                                                      (every run, log scale)
  summary.md, summary.json
Everything is judged from the simulator's ground truth, as formation_control's system rostests do: the formation
error is max(|h|, |theta_bar|) on ground-truth poses with the active shape and path segment.
Time axes: simulated time since the first controller command for the paper's example (t = 0 where its plots
start); the schedule's own clock (sim time) for scenarios with schedule events.
"""

import argparse
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import rosbag  # noqa: E402
import yaml  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from design_file import Design, wrap  # noqa: E402
import dropout_figures  # noqa: E402
import track_figures  # noqa: E402

TOLERANCE = 0.05  # [m, rad] formation tolerance of the system rostests (test/formation.test)
MODES = ("centralized", "decentralized")
ROBOT_COLOURS = ["tab:blue", "tab:red", "tab:green", "tab:purple", "tab:orange"]


def yaw_of(q):
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


class Run:
    """One recorded run: ground truth, broadcasts, commands and controller states, as numpy arrays."""

    def __init__(self, bag_path, design, mode, duration):
        self.bag_path = bag_path
        self.design = design
        self.mode = mode
        robots = design.robots
        index = {robot: i for i, robot in enumerate(robots)}
        truth = {robot: [] for robot in robots}
        commands = {robot: [] for robot in robots}
        states = {robot: [] for robot in robots}
        broadcasts = []
        self.collisions = 0
        topics = ["/platoon/state", "/amigobot_sim/collisions"]
        for robot in robots:
            topics += ["/%s/ground_truth" % robot, "/%s/cmd_vel" % robot, "/%s/observer_state" % robot,
                       "/%s/safety_intervention_time" % robot]
        # Cumulative intervention time of each robot's sonar safety layer (absent: no layer in the run).
        self.safety_time = {}
        with rosbag.Bag(bag_path) as bag:
            for topic, msg, stamp in bag.read_messages(topics=topics):
                if topic == "/platoon/state":
                    broadcasts.append(msg)
                    continue
                if topic == "/amigobot_sim/collisions":
                    self.collisions = max(self.collisions, int(msg.data))
                    continue
                robot, kind = topic.strip("/").split("/", 1)
                if robot not in index:
                    continue
                if kind == "ground_truth":
                    p = msg.pose.pose
                    truth[robot].append((msg.header.stamp.to_sec(), p.position.x, p.position.y, yaw_of(p.orientation)))
                elif kind == "cmd_vel":
                    commands[robot].append((stamp.to_sec(), msg.linear.x, msg.angular.z))
                elif kind == "observer_state":
                    states[robot].append(msg)
                elif kind == "safety_intervention_time":
                    self.safety_time[robot] = max(self.safety_time.get(robot, 0.0), float(msg.data))
        for robot in robots:
            if len(truth[robot]) < 2:
                raise RuntimeError("%s: no ground truth of %s recorded" % (bag_path, robot))
        if not broadcasts:
            raise RuntimeError("%s: no /platoon/state recorded" % bag_path)
        self.truth = {robot: np.array(truth[robot]) for robot in robots}
        self.commands = {robot: np.array(commands[robot]).reshape(-1, 3) for robot in robots}
        self.states = states
        self.broadcasts = broadcasts
        # Start: the first step of any controller (a running state, or a command that moves).
        starts = [m.header.stamp.to_sec() for robot in robots for m in states[robot] if m.running]
        starts += [c[0] for cmds in self.commands.values() for c in cmds if c[1] != 0.0 or c[2] != 0.0]
        if not starts:
            raise RuntimeError("%s: no controller ran (no running observer_state, no moving cmd_vel)" % bag_path)
        self.t0 = min(starts)
        # End: `duration` s after the start for a scenario with one schedule entry (the paper's plots start when
        # the control does); on the schedule's own clock (sim time) when events follow, as the rostests judge.
        schedule = design.scenario.get("schedule", []) or []
        self.time_origin = self.t0 if len(schedule) <= 1 else 0.0
        t_cut = self.time_origin + duration
        self.t_end = min([self.truth[robot][-1, 0] for robot in robots] + [t_cut])
        if self.t_end < t_cut - 0.5:
            print("make_figures: warning: %s ends at %.1f s, before the %.1f s asked for"
                  % (bag_path, self.t_end, t_cut))
        self._require_ground_truth_from_start()
        for robot in robots:
            self.commands[robot] = self.commands[robot][self.commands[robot][:, 0] <= self.t_end]
            states[robot] = [m for m in states[robot] if m.header.stamp.to_sec() <= self.t_end]
        self._evaluate_broadcast_times()

    def _require_ground_truth_from_start(self):
        """The simulator starts paused until the recorder listens (launch/main_job.launch), so every robot's ground
        truth is recorded from before the controllers' first step; a later start is a broken run, not a gap."""
        for robot in self.design.robots:
            first = self.truth[robot][0, 0]
            if first > self.t0 + 1e-6:
                raise RuntimeError("%s: ground truth of %s starts at %.3f s, after the controllers (%.3f s): the "
                                   "recorder did not listen from t = 0" % (self.bag_path, robot, first, self.t0))

    def poses_at(self, times):
        """Ground-truth poses interpolated at `times`: arrays (samples x robots) x, y, theta."""
        x, y, theta = [], [], []
        for robot in self.design.robots:
            track = self.truth[robot]
            x.append(np.interp(times, track[:, 0], track[:, 1]))
            y.append(np.interp(times, track[:, 0], track[:, 2]))
            theta.append(wrap(np.interp(times, track[:, 0], np.unwrap(track[:, 3]))))
        return np.array(x).T, np.array(y).T, np.array(theta).T

    def _evaluate_broadcast_times(self):
        """Formation error and S from ground truth at every broadcast (its shape and path segment)."""
        msgs = [m for m in self.broadcasts if not m.halt and m.header.stamp.to_sec() <= self.t_end]
        times = np.array([m.header.stamp.to_sec() for m in msgs])
        x, y, theta = self.poses_at(times)
        n_robots = len(self.design.robots)
        k = self.design.H.shape[0]
        self.t = times
        self.theta_bar = np.zeros((len(msgs), n_robots))
        self.h = np.zeros((len(msgs), k))
        self.xi = np.zeros((len(msgs), n_robots))
        self.eta = np.zeros((len(msgs), n_robots))
        self.shape = []
        self.segment = []
        self.event_id = np.array([m.event_id for m in msgs])
        # On a track the platoon functions live in its Frenet frame: the broadcast's theta_bar and h are exactly
        # those of the ground-truth poses (pose_source ground_truth), so they are taken as broadcast.
        self.on_track = bool(msgs) and msgs[0].on_track
        self.mode_index = np.array([m.mode for m in msgs])
        for j, m in enumerate(msgs):
            point = (m.path_point.x, m.path_point.y)
            if self.on_track:
                self.theta_bar[j], self.h[j] = m.theta_bar, m.h
            else:
                tb, h, xi, eta = self.design.evaluate(m.shape, m.path_heading, point, x[j], y[j], theta[j])
                self.theta_bar[j], self.h[j], self.xi[j], self.eta[j] = tb, h, xi, eta
            self.shape.append(m.shape)
            self.segment.append((m.path_heading, point))
        self.x, self.y, self.theta = x, y, theta
        self.error = np.maximum(np.abs(self.h).max(axis=1), np.abs(self.theta_bar).max(axis=1))
        # Schedule windows: the broadcast that applied an event starts one.
        self.windows = []
        for j in range(len(msgs)):
            if j == 0 or self.event_id[j] != self.event_id[j - 1]:
                self.windows.append({"start_index": j, "start": times[j], "shape": self.shape[j]})
        for w, nxt in zip(self.windows, self.windows[1:] + [None]):
            w["end_index"] = nxt["start_index"] if nxt else len(msgs)

    def state_vector(self, j):
        return np.concatenate([self.theta_bar[j], self.h[j]])

    def metrics(self, settle_time):
        """The numbers of summary.md for this run."""
        d = self.design
        result = {"mode": self.mode, "scenario": d.name, "t0": self.t0, "t_end": self.t_end}
        windows = []
        for w in self.windows:
            sl = slice(w["start_index"], w["end_index"])
            t, e = self.t[sl], self.error[sl]
            above = np.nonzero(e >= TOLERANCE)[0]
            # Like the checker: time of the last sample above tolerance, after the event (0 if never above).
            # The first window starts when the controllers do.
            start = max(w["start"], self.t0) if w is self.windows[0] else w["start"]
            converged = len(above) == 0 or above[-1] < len(t) - 1
            convergence = (t[above[-1] + 1] - start if len(above) else 0.0) if converged else float("nan")
            settled = t >= start + settle_time
            windows.append({
                "shape": w["shape"], "event_time": w["start"] - self.time_origin, "convergence_time": convergence,
                "max_error_after_settle": float(e[settled].max()) if settled.any() else float("nan"),
                "judged_samples": int(settled.sum())})
        result["windows"] = windows
        result["final_error"] = float(self.error[-1])
        last_second = self.t >= self.t[-1] - 1.0
        result["final_error_last_second"] = float(self.error[last_second].max())
        # Inputs: what was sent on cmd_vel (after the clamps) and what the laws asked for (before them).
        all_cmd = np.concatenate([c for c in self.commands.values() if len(c)]) if self.commands else np.zeros((0, 3))
        result["peak_v"] = float(np.abs(all_cmd[:, 1]).max()) if len(all_cmd) else 0.0
        result["peak_omega"] = float(np.abs(all_cmd[:, 2]).max()) if len(all_cmd) else 0.0
        v_limit, w_limit = d.limits["max_linear_speed"], d.limits["max_angular_speed"]
        result["v_limit"], result["omega_limit"] = v_limit, w_limit
        result["limit_violations"] = int(np.sum((np.abs(all_cmd[:, 1]) > v_limit * (1 + 1e-9)) |
                                                (np.abs(all_cmd[:, 2]) > w_limit * (1 + 1e-9)) |
                                                ~np.isfinite(all_cmd[:, 1:]).all(axis=1)))
        peak_demand_v, peak_demand_w = 0.0, 0.0
        clamped_intervals = []  # (start, end) of every clamped control period, any robot
        per_robot_clamp = {}
        for robot in d.robots:
            msgs = [m for m in self.states[robot] if m.running]
            clamp = 0.0
            for a, b in zip(msgs, msgs[1:] + [None]):
                peak_demand_v = max(peak_demand_v, abs(a.demand.linear.x))
                peak_demand_w = max(peak_demand_w, abs(a.demand.angular.z))
                if a.saturated:
                    ta = a.header.stamp.to_sec()
                    tb = b.header.stamp.to_sec() if b is not None else ta
                    tb = min(tb, ta + 0.2)  # a gap is not clamping
                    clamp += tb - ta
                    clamped_intervals.append((ta, tb))
            per_robot_clamp[robot] = clamp
        result["peak_demand_v"], result["peak_demand_omega"] = peak_demand_v, peak_demand_w
        result["clamp_time_per_robot"] = per_robot_clamp
        result["clamp_time_any"] = union_length(clamped_intervals)
        result["safety_time_per_robot"] = {robot: self.safety_time[robot] for robot in d.robots
                                           if robot in self.safety_time}
        # Distances between robots.
        min_distance = float("inf")
        n = len(d.robots)
        for i in range(n):
            for j in range(i + 1, n):
                min_distance = min(min_distance, float(np.hypot(self.x[:, i] - self.x[:, j],
                                                                self.y[:, i] - self.y[:, j]).min()))
        result["min_distance"] = min_distance if n > 1 else float("nan")
        result["collisions"] = self.collisions
        result["observer_error"] = self.observer_error()
        return result

    def observer_error(self):
        """|z_i - L_i S|_inf per robot. The published z is the state after the step, i.e. the estimate for the
        next step's time: it is compared with S from ground truth at the robot's next state stamp."""
        d = self.design
        if self.mode != "decentralized":
            return None
        series = {}
        for robot in d.robots:
            # On a track each control mode (the broadcast's `mode`) has its own observers: L of the mode in force at
            # both steps (a step across a mode switch is not compared).
            L_of = {0: d.L[robot]}
            L_of.update({mode: per_robot[robot] for mode, per_robot in d.mode_L.items() if robot in per_robot})
            if all(L.shape[0] == 0 for L in L_of.values()):
                continue
            msgs = [m for m in self.states[robot] if m.running and len(m.z) > 0]
            pairs = [(a, b) for a, b in zip(msgs, msgs[1:]) if a.event_id == b.event_id and
                     0.0 < (b.header.stamp - a.header.stamp).to_sec() < 0.2]
            if not pairs:
                continue
            t_next = np.array([b.header.stamp.to_sec() for _, b in pairs])
            t_prev = np.array([a.header.stamp.to_sec() for a, _ in pairs])
            j = np.clip(np.searchsorted(self.t, t_next), 0, len(self.t) - 1)
            i = np.clip(np.searchsorted(self.t, t_prev), 0, len(self.t) - 1)
            exact = (np.abs(self.t[j] - t_next) < 1e-6) & (self.mode_index[j] == self.mode_index[i])
            keep_t, keep_e = [], []
            for n, (a, _) in enumerate(pairs):
                L = L_of.get(int(self.mode_index[j[n]]))
                if not exact[n] or L is None or L.shape[0] != len(a.z):
                    continue
                keep_t.append(t_next[n])
                keep_e.append(float(np.abs(np.array(a.z) - L @ self.state_vector(j[n])).max()))
            if keep_t:
                series[robot] = (np.array(keep_t), np.array(keep_e))
        if not series:
            return {"orders": d.order, "series": {}, "initial": float("nan"), "peak": float("nan"),
                    "final": float("nan"), "settle_0p01": []}
        initial = max(float(e[0]) for _, e in series.values())
        peak = max(float(e.max()) for _, e in series.values())
        final = max(float(e[-1]) for _, e in series.values())
        # Per schedule window: how long after the event (the start, for the first) every observer error stays
        # below 0.01 until the next event.
        settle = []
        for k, w in enumerate(self.windows):
            start = max(w["start"], self.t0) if k == 0 else w["start"]
            end = self.windows[k + 1]["start"] if k + 1 < len(self.windows) else float("inf")
            worst = 0.0
            for t, e in series.values():
                inside = (t >= start) & (t < end)
                te, ee = t[inside], e[inside]
                above = np.nonzero(ee >= 0.01)[0]
                if not len(above):
                    continue
                worst = max(worst, te[above[-1] + 1] - start if above[-1] < len(te) - 1 else float("nan"))
            settle.append((w["shape"], worst))
        return {"orders": d.order, "series": series, "initial": initial, "peak": peak, "final": final,
                "settle_0p01": settle}

    def desired_positions(self, j_ref=None):
        """Desired slot positions over time (samples x robots, map frame): the formation nearest to the robots'
        positions on which every platoon function vanishes with theta_bar = 0 (projection onto the null space
        of H's position columns), along-track taken at each time, across-track at the window's last sample (the
        paper's example leaves the lateral separation to the dynamics: its desired lines are where it settles)."""
        d = self.design
        n = len(d.robots)
        H_pos = d.H[:, :2 * n]
        P = np.eye(2 * n) - np.linalg.pinv(H_pos) @ H_pos
        xs = np.zeros_like(self.x)
        ys = np.zeros_like(self.y)
        for w in self.windows:
            last = w["end_index"] - 1
            for j in range(w["start_index"], w["end_index"]):
                offsets = d.shapes[self.shape[j]]
                heading, point = self.segment[j]
                e_now = np.concatenate([self.xi[j] - offsets[:, 0], self.eta[j] - offsets[:, 1]]) @ P.T
                e_end = np.concatenate([self.xi[last] - offsets[:, 0], self.eta[last] - offsets[:, 1]]) @ P.T
                xi_d = e_now[:n] + offsets[:, 0]
                eta_d = e_end[n:] + offsets[:, 1]
                c, s = math.cos(heading), math.sin(heading)
                xs[j] = point[0] + c * xi_d - s * eta_d
                ys[j] = point[1] + s * xi_d + c * eta_d
        return xs, ys


def union_length(intervals):
    total, end = 0.0, -float("inf")
    for a, b in sorted(intervals):
        if b <= end:
            continue
        total += b - max(a, end)
        end = b
    return total


# ----------------------------------------------------------------------------------------------- figures

def robot_marker(ax, x, y, theta, colour, size, filled=True, zorder=3):
    """A dart pointing along theta (a robot's pose)."""
    c, s = math.cos(theta), math.sin(theta)
    pts = np.array([[1.2, 0.0], [-0.6, 0.6], [-0.2, 0.0], [-0.6, -0.6]]) * size
    rot = np.array([[c, -s], [s, c]])
    tri = pts @ rot.T + [x, y]
    ax.add_patch(plt.Polygon(tri, closed=True, facecolor=colour if filled else "none", edgecolor=colour, lw=1.2,
                             zorder=zorder))


def title_mode(mode):
    return "centralized control (u = F S)" if mode == "centralized" else "decentralized control (functional observers)"


def fig_trajectories(run, number, path):
    d = run.design
    fig, ax = plt.subplots(figsize=(9, 5.5))
    mask = run.t >= run.t0 - 1e-9
    xs_d, ys_d = run.desired_positions()
    span = max(np.ptp(run.x), np.ptp(run.y), 1.0)
    for i, robot in enumerate(d.robots):
        col = ROBOT_COLOURS[i % len(ROBOT_COLOURS)]
        ax.plot(run.x[mask, i], run.y[mask, i], "-", color=col, lw=1.6, label="%s (simulated)" % robot)
        ax.plot(xs_d[mask, i], ys_d[mask, i], "--", color=col, lw=1.0, alpha=0.8, label="%s desired" % robot)
        j0 = np.argmax(mask)
        robot_marker(ax, run.x[j0, i], run.y[j0, i], run.theta[j0, i], col, 0.025 * span, filled=False)
        robot_marker(ax, run.x[-1, i], run.y[-1, i], run.theta[-1, i], col, 0.025 * span)
    ax.plot([], [], "k^", mfc="none", label="start (t = 0)")
    ax.plot([], [], "k^", label="end (t = %.0f s)" % (run.t[-1] - run.t0))
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Figure %d: robot trajectories, %s\n%s, %.0f s simulated" %
                 (number, title_mode(run.mode), d.name, run.t[-1] - run.t0))
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fig_states(run, number, path):
    d = run.design
    t = run.t - run.time_origin
    mask = t >= -1e-9
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    for i, robot in enumerate(d.robots):
        ax1.plot(t[mask], run.theta_bar[mask, i], color=ROBOT_COLOURS[i],
                 label="theta_%d (%s heading)" % (i + 1, robot))
    for k in range(run.h.shape[1]):
        ax2.plot(t[mask], run.h[mask, k], color=ROBOT_COLOURS[(k + 2) % len(ROBOT_COLOURS)], label="h_%d" % (k + 1))
    ax1.set_ylabel("theta [rad]")
    ax2.set_ylabel("h [m]")
    ax2.set_xlabel("time [s]")
    for ax in (ax1, ax2):
        ax.axhline(0.0, color="k", lw=0.6)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=9)
    ax1.set_title("Figure %d: global states against time, %s\n%s (h_1 = x_1 - x_2 + 0.2 (theta_1 - theta_2), "
                  "h_2 = y_1 + y_2 + 0.5 (theta_1 + theta_2))" % (number, title_mode(run.mode), d.name), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fig_snapshots(run, number, path, t_max=15.0, step=3.0):
    d = run.design
    t = run.t - run.time_origin
    mask = (t >= -1e-9) & (t <= t_max + 1e-9)
    xs_d, ys_d = run.desired_positions()
    fig, ax = plt.subplots(figsize=(10, 6))
    span = max(np.ptp(run.x[mask]), np.ptp(run.y[mask]), 1.0)
    size = 0.03 * span
    for i, robot in enumerate(d.robots):
        col = ROBOT_COLOURS[i % len(ROBOT_COLOURS)]
        ax.plot(run.x[mask, i], run.y[mask, i], "-", color=col, lw=1.0, alpha=0.6, label="%s trajectory" % robot)
        ax.plot(xs_d[mask, i], ys_d[mask, i], "--", color=col, lw=1.2, label="%s desired trajectory" % robot)
    for k, ts in enumerate(np.arange(0.0, t_max + 1e-9, step)):
        j = int(np.argmin(np.abs(t - ts)))
        for i in range(len(d.robots)):
            col = ROBOT_COLOURS[i % len(ROBOT_COLOURS)]
            robot_marker(ax, run.x[j, i], run.y[j, i], run.theta[j, i], col, size)
            ax.plot(xs_d[j, i], ys_d[j, i], "o", mfc="none", mec=col, ms=6)
            ax.annotate("t%d" % k, (run.x[j, i], run.y[j, i]), textcoords="offset points", xytext=(6, 6),
                        fontsize=8, color=col)
    ax.plot([], [], "k^", label="robot at t_k (t_k = %.0f k s)" % step)
    ax.plot([], [], "ko", mfc="none", label="desired slot at t_k")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Figure %d: snapshots over [0, %.0f s], %s\n%s; time indices t0..t%d every %.0f s" %
                 (number, t_max, title_mode(run.mode), d.name, int(t_max / step), step))
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fig_switch(run, path):
    d = run.design
    t = run.t - run.time_origin
    mask = t >= -1e-9
    xs_d, ys_d = run.desired_positions()
    fig = plt.figure(figsize=(13, 10))
    grid = fig.add_gridspec(3, len(run.windows), height_ratios=[1.1, 1.2, 0.9])
    ax = fig.add_subplot(grid[0, :])
    for w_index, w in enumerate(run.windows):
        t_a = max(t[w["start_index"]], 0.0)
        t_b = t[w["end_index"] - 1]
        shade = "0.93" if w_index % 2 == 0 else "white"
        x_a = np.mean(run.x[w["start_index"]])
        x_b = np.mean(run.x[w["end_index"] - 1])
        ax.axvspan(x_a, x_b, color=shade, zorder=0)
        ax.text(0.5 * (x_a + x_b), 1.0, "%s\n%.0f-%.0f s" % (w["shape"], t_a, t_b), ha="center", va="bottom",
                fontsize=9, transform=ax.get_xaxis_transform())
    for i, robot in enumerate(d.robots):
        col = ROBOT_COLOURS[i % len(ROBOT_COLOURS)]
        ax.plot(run.x[mask, i], run.y[mask, i], "-", color=col, lw=1.4, label="%s" % robot)
        ax.plot(xs_d[mask, i], ys_d[mask, i], "--", color=col, lw=0.9, label="%s desired slot" % robot)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right", fontsize=8, ncol=len(d.robots))
    ax.set_title("Figure 8: three robots changing formation, %s (%s)\n\n" % (title_mode(run.mode), d.name),
                 fontsize=11)
    # One snapshot per shape, at the end of its window, in a frame moving with the formation.
    for w_index, w in enumerate(run.windows):
        sub = fig.add_subplot(grid[1, w_index])
        j = w["end_index"] - 1
        cx, cy = np.mean(xs_d[j]), np.mean(ys_d[j])
        back = max(w["start_index"], j - int(8.0 / max(np.median(np.diff(run.t)), 1e-3)))
        for i, robot in enumerate(d.robots):
            col = ROBOT_COLOURS[i % len(ROBOT_COLOURS)]
            sub.plot(run.x[back:j + 1, i] - cx, run.y[back:j + 1, i] - cy, "-", color=col, lw=0.8, alpha=0.5)
            robot_marker(sub, run.x[j, i] - cx, run.y[j, i] - cy, run.theta[j, i], col, 0.12)
            sub.add_patch(plt.Circle((xs_d[j, i] - cx, ys_d[j, i] - cy), 0.18, fill=False, ls="--", ec=col))
        sub.set_xlim(-1.3, 1.3)
        sub.set_ylim(-1.3, 1.3)
        sub.set_aspect("equal")
        sub.grid(True, alpha=0.3)
        sub.set_title("%s at t = %.0f s" % (w["shape"], t[j]), fontsize=10)
        sub.set_xlabel("x - x_c [m]")
        if w_index == 0:
            sub.set_ylabel("y - y_c [m]")
            sub.plot([], [], "k^", label="robot")
            sub.plot([], [], "ko", mfc="none", ms=10, ls="none", label="desired slot (dashed)")
            sub.plot([], [], "k-", alpha=0.5, label="last 8 s")
            sub.legend(loc="lower left", fontsize=7)
    err = fig.add_subplot(grid[2, :])
    err.semilogy(t[mask], np.maximum(run.error[mask], 1e-5), color="k", lw=1.0,
                 label="formation error max(|h|, |theta_bar|)")
    err.axhline(TOLERANCE, color="tab:red", ls=":", label="tolerance %.2f" % TOLERANCE)
    for w in run.windows[1:]:
        err.axvline(w["start"] - run.time_origin, color="0.5", ls="--", lw=0.8)
    err.set_xlabel("time [s]")
    err.set_ylabel("error [m, rad]")
    err.grid(True, alpha=0.3, which="both")
    err.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def fig_errors(runs, path):
    fig, axes = plt.subplots(len(runs), 1, figsize=(9, 3.2 * len(runs)), squeeze=False)
    for ax, ((scenario, _), pair) in zip(axes[:, 0], runs.items()):
        for mode, run in pair.items():
            t = run.t - run.time_origin
            mask = t >= -1e-9
            ax.semilogy(t[mask], np.maximum(run.error[mask], 1e-5), label="%s: formation error" % mode,
                        color="tab:blue" if mode == "centralized" else "tab:red")
            obs = run.metrics_cache["observer_error"] if hasattr(run, "metrics_cache") else None
            if obs and obs["series"]:
                for k, (robot, (ts, e)) in enumerate(obs["series"].items()):
                    ax.semilogy(ts - run.time_origin, np.maximum(e, 1e-6), lw=0.7, ls="-",
                                color=["tab:green", "tab:purple", "tab:brown", "tab:olive", "tab:cyan"][k % 5],
                                label="%s: observer error |z - L S| of %s" % (mode, robot))
        ax.axhline(TOLERANCE, color="k", ls=":", label="tolerance")
        ax.set_title("%s: centralized beside decentralized" % scenario, fontsize=10)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("error [m, rad]")
        ax.grid(True, alpha=0.3, which="both")
        ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


# ----------------------------------------------------------------------------------------------- summary

def fmt(value, digits=3):
    if value is None:
        return "n/a"
    if isinstance(value, float) and math.isnan(value):
        return "n/a"
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        return str(value)
    return ("%." + str(digits) + "f") % value


def summary_rows(m):
    """(label, value) rows of one run; the labels are what tests parse."""
    conv = [w["convergence_time"] for w in m["windows"]]
    settle = [w["max_error_after_settle"] for w in m["windows"]]
    obs = m["observer_error"]
    rows = [
        ("controllers started at [s sim]", fmt(m["t0"], 2)),
        ("simulated after start [s]", fmt(m["t_end"] - m["t0"], 1)),
        ("convergence time [s] (error < %.2f to the end, per event)" % TOLERANCE,
         ", ".join("%s %s" % (w["shape"], fmt(w["convergence_time"], 2)) for w in m["windows"])),
        ("max convergence time [s]", fmt(max(conv) if conv else float("nan"), 2)),
        ("final formation error [m, rad]", fmt(m["final_error"], 4)),
        ("formation error over the last 1 s [m, rad]", fmt(m["final_error_last_second"], 4)),
        ("max error after settle_time [m, rad]", fmt(max(settle) if settle else float("nan"), 4)),
        ("peak linear speed sent [m/s]", fmt(m["peak_v"], 3)),
        ("peak angular speed sent [rad/s]", fmt(m["peak_omega"], 3)),
        ("linear speed limit [m/s]", fmt(m["v_limit"], 3)),
        ("angular speed limit [rad/s]", fmt(m["omega_limit"], 3)),
        ("peak linear demand before clamps [m/s]", fmt(m["peak_demand_v"], 3)),
        ("peak angular demand before clamps [rad/s]", fmt(m["peak_demand_omega"], 3)),
        ("commands above the limits", fmt(m["limit_violations"])),
        ("clamp time, any robot [s]", fmt(m["clamp_time_any"], 2)),
        ("clamp time per robot [s]", ", ".join("%s %s" % (r, fmt(v, 2)) for r, v in m["clamp_time_per_robot"].items())),
        ("safety layer intervention time per robot [s]",
         ", ".join("%s %s" % (r, fmt(v, 2)) for r, v in m["safety_time_per_robot"].items()) or "n/a (no safety layer)"),
        ("observer orders",
         ", ".join("%s %d" % kv for kv in (obs["orders"].items() if obs else [])) or "n/a (no observers)"),
        ("observer error initial [m, rad]", fmt(obs["initial"], 4) if obs else "n/a"),
        ("observer error peak [m, rad]", fmt(obs["peak"], 4) if obs else "n/a"),
        ("observer error final [m, rad]", fmt(obs["final"], 6) if obs else "n/a"),
        ("observer error < 0.01 after each event [s]",
         ", ".join("%s %s" % (shape, fmt(v, 2)) for shape, v in obs["settle_0p01"]) if obs else "n/a"),
        ("min distance between robots [m]", fmt(m["min_distance"], 3)),
        ("collisions", fmt(m["collisions"])),
    ]
    if "laps" in m:  # a run on a track
        rows += [("track length [m]", fmt(m["track_length"], 2)), ("laps of the reference point", fmt(m["laps"], 2)),
                 ("max error on the straights after settle_time [m, rad]", fmt(m["max_error_straights"], 4)),
                 ("max error on the corners after settle_time [m, rad]", fmt(m["max_error_corners"], 4)),
                 ("sonar readings recorded", fmt(m["sonar_readings"])),
                 ("animation frames", fmt(m.get("animation_frames", 0)))]
    return rows


def write_summary(path, runs, metrics, designs, figures, captures, args, dropout=None):
    lines = ["# Main job results", "",
             "Simulated formations (amigobot_sim, ground-truth poses for the broadcaster, no odometry noise, "
             "sync mode: the same result on any machine; the robots' command path modelled, as a driver and the "
             "firmware execute cmd_vel, except for the paper's unconstrained example; docs/simulator.md), judged "
             "from ground truth as the system rostests do: formation error = max(|h|, |theta_bar|) with the active "
             "shape, tolerance %.2f m/rad. Times are simulated seconds: since the first "
             "controller command for the paper's example (its plots start there), on the schedule's clock (sim time) "
             "for scenarios with schedule events; convergence times count from each event (from the first command "
             "for the first). The observer error is |z_i - L_i S|_inf with S from ground truth and L_i from the "
             "run's design file (the published z is the estimate for the next step, compared with S there)."
             % TOLERANCE, ""]
    if args.short:
        lines += ["**Shortened run** (`--short`): durations cut, not the paper's full figures.", ""]
    for scenario, pair in runs.items():
        modes = [mode for mode in MODES if mode in pair]
        lines += ["## %s" % scenario, "", "| metric | " + " | ".join(modes) + " |",
                  "|---|" + "---|" * len(modes)]
        columns = [summary_rows(metrics[(scenario, mode)]) for mode in modes]
        for r in range(len(columns[0])):
            lines.append("| %s | %s |" % (columns[0][r][0], " | ".join(col[r][1] for col in columns)))
        lines.append("")
        if len(modes) == 2:
            c, d = metrics[(scenario, "centralized")], metrics[(scenario, "decentralized")]
            conv_c = max(w["convergence_time"] for w in c["windows"])
            conv_d = max(w["convergence_time"] for w in d["windows"])
            lines += ["Centralized beside decentralized: slowest convergence %s s vs %s s, final formation error %s vs "
                      "%s, peak |v| %s vs %s m/s, peak |omega| %s vs %s rad/s, clamped %s vs %s s; the observers' "
                      "error ends at %s." % (fmt(conv_c, 2), fmt(conv_d, 2), fmt(c["final_error"], 4),
                                             fmt(d["final_error"], 4), fmt(c["peak_v"], 2), fmt(d["peak_v"], 2),
                                             fmt(c["peak_omega"], 2), fmt(d["peak_omega"], 2),
                                             fmt(c["clamp_time_any"], 2), fmt(d["clamp_time_any"], 2),
                                             fmt(d["observer_error"]["final"], 6) if d["observer_error"] else "n/a"),
                      ""]
        for mode in modes:
            lines.append("- %s: bag `%s`" % (mode, os.path.relpath(pair[mode].bag_path, os.path.dirname(path))))
        lines.append("")
    if dropout is not None:
        lines += dropout.summary
    lines += ["## Files", ""]
    for name, what in figures + captures:
        lines.append("- `%s`: %s" % (name, what))
    lines += ["", "## Design reports", ""]
    for scenario, (design, report) in designs.items():
        v = design.verification
        lines += ["### %s" % scenario, "",
                  "Design `%s`: exact %s, spectral abscissa %s, observer orders %s." %
                  (os.path.relpath(design.path, os.path.dirname(path)), v.get("exact"),
                   fmt(float(v.get("spectral_abscissa", float("nan"))), 4),
                   ", ".join("%s %d" % kv for kv in design.order.items())), ""]
        if report:
            lines += ["```", report.rstrip(), "```", ""]
    with open(path + ".tmp", "w") as stream:
        stream.write("\n".join(lines) + "\n")
    os.replace(path + ".tmp", path)


def jsonable(m):
    out = dict(m)
    obs = out.get("observer_error")
    if obs:
        out["observer_error"] = {k: v for k, v in obs.items() if k != "series"}
    return out


def track_run_figures(run, m, out, spec_dir):
    """The figures and animation of a run on a track; adds the track's numbers to its metrics `m`."""
    tr = track_figures.TrackRun(run, spec_dir)
    m.update(tr.metrics())
    # The error after settle_time, on the straights (mode 0) and on the corners apart.
    settled = np.zeros(len(run.t), dtype=bool)
    settle = float(run.design.scenario.get("settle_time", 0.0))
    for k, w in enumerate(run.windows):
        start = max(w["start"], run.t0) if k == 0 else w["start"]
        settled[w["start_index"]:w["end_index"]] = run.t[w["start_index"]:w["end_index"]] >= start + settle
    for key, part in (("max_error_straights", tr.mode == 0), ("max_error_corners", tr.mode > 0)):
        m[key] = float(run.error[settled & part].max()) if (settled & part).any() else float("nan")
    suffix = "" if run.mode == "decentralized" else "_" + run.mode
    name = run.design.name + suffix
    files = []
    top, error, gif = "fig_%s_top.png" % name, "fig_%s_error.png" % name, "%s.gif" % name
    track_figures.fig_top(tr, os.path.join(out, top), ROBOT_COLOURS, title_mode)
    files.append((top, "top view of the laps in the room (walls from the world file, the track, ground-truth "
                       "trajectories per lap, robots and desired slots at a few instants), %s" % run.mode))
    track_figures.fig_error(tr, os.path.join(out, error), TOLERANCE, title_mode)
    files.append((error, "max |h| and max |theta_bar| in the track's frame against time, tolerance, shape switch, "
                         "corners shaded, %s" % run.mode))
    m["animation_frames"] = track_figures.animation(tr, os.path.join(out, gif), ROBOT_COLOURS)
    files.append((gif, "animation of the run (%d frames, 1.5 s of sim time each, 10x real time): robots, sonar "
                       "cones as long as their readings, desired slots, track, walls" % m["animation_frames"]))
    return files


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--results", required=True, help="output directory")
    parser.add_argument("--bags", help="bag directory (default: RESULTS/bags)")
    parser.add_argument("--designs", help="design directory (default: RESULTS/designs)")
    parser.add_argument("--run", action="append", default=[], metavar="SCENARIO:MODE:SECONDS",
                        help="a run to analyse, from bag SCENARIO_MODE.bag, over SECONDS of sim time (repeatable)")
    parser.add_argument("--captures", action="append", default=[], help="rviz capture PNGs (made after) to list")
    parser.add_argument("--spec-dir", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..",
                                                           "scenarios"),
                        help="where the specs are (a scenario.world path is relative to it)")
    parser.add_argument("--dropout", metavar="SCENARIO:MODE:SECONDS",
                        help="the drop-out run, from bag dropout_SCENARIO_MODE.bag (docs/dropout.md)")
    parser.add_argument("--short", action="store_true")
    args = parser.parse_args()
    bags = args.bags or os.path.join(args.results, "bags")
    design_dir = args.designs or os.path.join(args.results, "designs")
    if not args.run:
        parser.error("no --run given")
    runs, metrics, designs = {}, {}, {}
    figures = []
    for spec in args.run:
        try:
            scenario, mode, seconds = spec.split(":")
            duration = float(seconds)
        except ValueError:
            parser.error("--run %s: expected SCENARIO:MODE:SECONDS" % spec)
        if mode not in MODES or not duration > 0.0:
            parser.error("--run %s: mode must be one of %s and SECONDS > 0" % (spec, ", ".join(MODES)))
        bag = os.path.join(bags, "%s_%s.bag" % (scenario, mode))
        try:
            if scenario not in designs:
                design = Design(os.path.join(design_dir, scenario + ".design.yaml"))
                report_path = os.path.join(design_dir, scenario + ".report.txt")
                report = open(report_path).read() if os.path.exists(report_path) else ""
                designs[scenario] = (design, report)
            design = designs[scenario][0]
            settle = float(design.scenario.get("settle_time", 0.0))
            run = Run(bag, design, mode, duration)
            metrics[(scenario, mode)] = run.metrics(settle)
        except (OSError, KeyError, ValueError, RuntimeError, rosbag.ROSBagException, yaml.YAMLError) as error:
            sys.exit("make_figures: run %s (bag %s): %s: %s" % (spec, bag, type(error).__name__, error))
        runs.setdefault(scenario, {})[mode] = run
        run.metrics_cache = metrics[(scenario, mode)]
        print("make_figures: %s %s: final formation error %.4f, convergence %s s" %
              (scenario, mode, metrics[(scenario, mode)]["final_error"],
               ", ".join(fmt(w["convergence_time"], 2) for w in metrics[(scenario, mode)]["windows"])))
    if not runs:
        sys.exit("make_figures: no bags found in %s" % bags)
    out = args.results
    paper = runs.get("paper_section4", {})
    numbers = {"centralized": (2, 4, 6), "decentralized": (3, 5, 7)}
    for mode, run in paper.items():
        n_traj, n_states, n_snap = numbers[mode]
        name = "fig%d_trajectories_%s.png" % (n_traj, mode)
        fig_trajectories(run, n_traj, os.path.join(out, name))
        figures.append((name, "Figure %d, robot trajectories under %s control" % (n_traj, mode)))
        name = "fig%d_states_%s.png" % (n_states, mode)
        fig_states(run, n_states, os.path.join(out, name))
        figures.append((name, "Figure %d, theta_1, theta_2, h_1, h_2 against time, %s" % (n_states, mode)))
        name = "fig%d_snapshots_%s.png" % (n_snap, mode)
        fig_snapshots(run, n_snap, os.path.join(out, name))
        figures.append((name, "Figure %d, snapshots over [0, 15 s], desired trajectories dashed, %s" % (n_snap, mode)))
    for mode, run in runs.get("switch3", {}).items():
        name = "fig8_switch3_%s.png" % mode
        fig_switch(run, os.path.join(out, name))
        figures.append((name, "Figure 8, column -> circle -> line -> column, %s" % mode))
    for scenario, pair in runs.items():
        for mode, run in pair.items():
            if run.on_track:
                figures += track_run_figures(run, metrics[(scenario, mode)], out, args.spec_dir)
    fig_errors({(s, 0): pair for s, pair in runs.items()}, os.path.join(out, "formation_error.png"))
    figures.append(("formation_error.png", "formation and observer errors against time, every run"))
    captures = []
    for c in args.captures:
        what = "offscreen rviz capture (robots, trails, desired slots, path line) at the end of the run"
        if os.path.basename(c).startswith("rviz_paper_section4"):
            what += ("; robots drawn with a 0.8 m radius to be seen 30 m apart; "
                     "the paper's shape has zero offsets, so the "
                     "broadcaster draws both desired slots at the formation's reference point on the path line")
        if os.path.basename(c).startswith("rviz_room_track3"):
            what += "; the view fits the room: its map (walls black) from the simulator's latched /map; trails hidden"
        captures.append((os.path.basename(c), what))
    dropout = None
    if args.dropout:
        try:
            scenario, mode, seconds = args.dropout.split(":")
            bag = os.path.join(bags, "dropout_%s_%s.bag" % (scenario, mode))
            design = Design(os.path.join(design_dir, scenario + ".design.yaml"))
            dropout = dropout_figures.DropoutRun(bag, design, float(seconds))
        except (OSError, KeyError, ValueError, RuntimeError, rosbag.ROSBagException, yaml.YAMLError) as error:
            sys.exit("make_figures: drop-out run %s: %s: %s" % (args.dropout, type(error).__name__, error))
        files = dropout_figures.dropout_figures(dropout, out, ROBOT_COLOURS, TOLERANCE)
        settle = float(design.scenario.get("settle_time", 0.0))
        dropout.summary = dropout_figures.summary_lines(dropout, settle, files,
                                                        os.path.relpath(bag, out))
        figures += files
        print("make_figures: drop-out run: %d designs, longest hold %.2f s, collisions %d"
              % (len(dropout.updates), dropout.longest_hold, dropout.collisions))
    write_summary(os.path.join(out, "summary.md"), runs, metrics, designs, figures, captures, args, dropout)
    numbers = {"%s/%s" % key: jsonable(m) for key, m in metrics.items()}
    if dropout is not None:
        numbers["dropout"] = dropout.metrics(float(dropout.design.scenario.get("settle_time", 0.0)))
    with open(os.path.join(out, "summary.json"), "w") as stream:
        json.dump(numbers, stream, indent=1, default=float)
    print("make_figures: wrote %d figures and summary.md to %s" % (len(figures), out))


if __name__ == "__main__":
    main()
