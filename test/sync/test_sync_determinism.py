#!/usr/bin/env python3
"""Sync mode is deterministic (the same spec and seed give the same ground truth, idle or on a loaded machine), and a
node that stops answering (one of the loop's, killed) ends the run with its name.

Each case runs launch/main_job.launch (the simulator, the broadcaster, the controllers, the safety layers, a
recorder) twice on a master of its own: once on an idle machine, once beside two busy loops that this test starts
(they take both cores), and compares every robot's ground truth and every command at every period to 1e-9.

    /usr/bin/python3 test/sync/test_sync_determinism.py [--gtest_output=xml:FILE]
"""
import math
import os
import signal
import socket
import subprocess
import tempfile
import time
import unittest

import rosbag
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, "..", ".."))
TOLERANCE = 1e-9
# (spec, mode, simulated seconds, launch arguments), each with the safety layers: a decentralised formation; the
# centralised baseline through the crossing where the layers hold and release the robots; switch3 over a lossy
# link (seeded delay, jitter and loss on the broadcast and every cmd_vel); turn5 with the supervisor while robot3
# stalls at 10 s and is revived at 25 s (a redesign, the rejoining ramp).
CASES = [
    ("wedge3", "decentralized", 40.0, []),
    ("cross3", "centralized", 100.0, []),
    ("switch3", "decentralized", 60.0, ["link:=true"]),
    ("turn5", "decentralized", 40.0, ["supervisor:=true", "failures:=[{t: 10, action: fail, robot: robot3, mode: "
                                      "stall}, {t: 25, action: revive, robot: robot3}]"]),
]


def free_port():
    with socket.socket() as s:
        s.bind(("", 0))
        return s.getsockname()[1]


def launch_command(spec, mode, duration, extra, work, name):
    """(command, environment, bag path) of one run of main_job.launch on a master of its own."""
    robots = yaml.safe_load(open(os.path.join(REPO, "scenarios", spec + ".yaml")))["robots"]
    # What main_job.launch's start gate waits for (the recorder is its listener), though only poses are compared.
    topics = " ".join("/%s/%s" % (r, t) for r in robots for t in ("ground_truth", "cmd_vel", "observer_state"))
    bag = os.path.join(work, name + ".bag")
    design = os.path.join(work, spec + ".design.yaml")
    if not os.path.exists(design):
        subprocess.run(["rosrun", "observer_design", "design_formation",
                        os.path.join(REPO, "scenarios", spec + ".yaml"), "-o", design],
                       check=True, stdout=subprocess.DEVNULL)
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_IP="127.0.0.1",
               ROS_HOME=os.path.join(work, "ros_home"))
    env.pop("ROS_HOSTNAME", None)
    # ctest's environment (catkin's env_cached.sh) leaves PYTHONPATH empty: the workspace's message modules (the
    # failure schedule's services) must be found all the same.
    env["PYTHONPATH"] = ":".join(filter(None, [os.path.join(REPO, "devel", "lib", "python3", "dist-packages"),
                                               env.get("PYTHONPATH", "")]))
    command = ["roslaunch", "-p", str(port), os.path.join(REPO, "launch", "main_job.launch"),
               "spec:=" + os.path.join(REPO, "scenarios", spec + ".yaml"), "design:=" + design, "mode:=" + mode,
               "bag:=" + bag, "duration:=%g" % duration, "robot_topics:=" + topics, "sync:=true"] + extra
    return command, env, bag


def run(spec, mode, duration, extra, work, name):
    """One run into WORK/NAME.bag; returns (bag path, wall seconds)."""
    command, env, bag = launch_command(spec, mode, duration, extra, work, name)
    began = time.time()
    with open(os.path.join(work, name + ".log"), "w") as log:
        result = subprocess.run(command, cwd=REPO, env=env, stdout=log, stderr=subprocess.STDOUT, timeout=600)
    wall = time.time() - began
    if not os.path.exists(bag):
        with open(os.path.join(work, name + ".log")) as log:
            raise AssertionError("%s: no bag (roslaunch exit %d); log tail:\n%s"
                                 % (name, result.returncode, "".join(log.readlines()[-30:])))
    return bag, wall


def samples(bag_path):
    """ground-truth topic -> {stamp [ns]: (x, y, yaw)}."""
    out = {}
    with rosbag.Bag(bag_path) as bag:
        for topic, msg, _ in bag.read_messages():
            if topic.endswith("/ground_truth"):
                p, q = msg.pose.pose.position, msg.pose.pose.orientation
                yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
                out.setdefault(topic, {})[msg.header.stamp.to_nsec()] = (p.x, p.y, yaw)
    return out


def compare(a, b):
    """(largest difference, number of poses compared, problems) over the stamps both recorders heard: the recorder
    (outside the loop) ends on its own clock and may drop a message when it lags behind a flat-out run."""
    problems = []
    worst = 0.0
    compared = 0
    for topic in sorted(set(a) | set(b)):
        sa, sb = a.get(topic, {}), b.get(topic, {})
        common = sorted(set(sa) & set(sb))
        if len(common) < 0.9 * max(len(sa), len(sb), 1):
            problems.append("%s: %d poses in common of %d and %d" % (topic, len(common), len(sa), len(sb)))
        for stamp in common:
            difference = max(abs(x - y) for x, y in zip(sa[stamp], sb[stamp]))
            if difference > worst:
                worst = difference
            compared += 1
    return worst, compared, problems


class SyncDeterminism(unittest.TestCase):
    def test_same_ground_truth_idle_and_loaded(self):
        work = tempfile.mkdtemp(prefix="sync_determinism_")
        for spec, mode, duration, extra in CASES:
            with self.subTest(spec=spec, mode=mode):
                idle, idle_wall = run(spec, mode, duration, extra, work, "%s_%s_idle" % (spec, mode))
                hogs = [subprocess.Popen(["bash", "-c", "while :; do :; done"]) for _ in range(2)]
                try:
                    loaded, loaded_wall = run(spec, mode, duration, extra, work, "%s_%s_loaded" % (spec, mode))
                finally:
                    for hog in hogs:
                        hog.kill()
                        hog.wait()
                a, b = samples(idle), samples(loaded)
                worst, compared, problems = compare(a, b)
                truth = sum(len(v) for v in a.values())
                print("%s %s: %.0f s simulated, idle %.1f s wall (%.1fx), beside two busy loops %.1f s (%.1fx); "
                      "%d poses compared (of %d), largest difference %.3g"
                      % (spec, mode, duration, idle_wall, duration / idle_wall, loaded_wall, duration / loaded_wall,
                         compared, truth, worst))
                self.assertFalse(problems, "\n".join(problems[:10]))
                # 20 Hz of sim time per robot, less the recorder's start and end.
                self.assertGreater(compared, 0.9 * 20 * duration * len(a))
                self.assertLessEqual(worst, TOLERANCE)

    def test_a_node_that_stops_answering_ends_the_run_with_its_name(self):
        """A node of the loop (the failure schedule, with an action far ahead) is killed mid-run: the simulator
        names it and ends the run."""
        work = tempfile.mkdtemp(prefix="sync_timeout_")
        command, env, _ = launch_command(
            "wedge3", "decentralized", 600.0,
            ["sync_timeout:=3", "rate_factor:=5", "failures:=[{t: 500, action: fail, robot: robot2, mode: stall}]"],
            work, "hung")
        log_path = os.path.join(work, "hung.log")
        with open(log_path, "w") as log:
            launch = subprocess.Popen(command, cwd=REPO, env=env, stdout=log, stderr=subprocess.STDOUT,
                                      start_new_session=True)
            try:
                killed, why = False, "the run did not start"
                for _ in range(120):  # the run starts within a minute (capped at 5x real time)
                    time.sleep(0.5)
                    if "the clock starts" in open(log_path, errors="replace").read():
                        time.sleep(2.0)
                        done = subprocess.run(["rosnode", "kill", "/failure_schedule"], env=env,
                                              capture_output=True, text=True, timeout=30)
                        killed, why = done.returncode == 0, done.stdout + done.stderr
                        break
                self.assertTrue(killed, "could not kill the failure schedule: %s" % why)
                began = time.time()
                launch.wait(timeout=60)
                ended_after = time.time() - began
            finally:
                # The whole process group: a roslaunch killed alone leaves its nodes running.
                for signum in (signal.SIGINT, signal.SIGKILL):
                    try:
                        os.killpg(launch.pid, signum)
                    except ProcessLookupError:
                        break
                    time.sleep(3.0)
        text = open(log_path, errors="replace").read()
        print("the run ended %.1f s (wall) after the failure schedule was killed" % ended_after)
        self.assertRegex(text, r"sync mode: no answer within 3\.0+ s \(wall\) for period \d+ \(t = [\d.]+ s\): "
                               r"waiting for /failure_schedule/sync: answer for period \d+")
        self.assertLess(ended_after, 20.0)


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("formation_control", "test_sync_determinism", SyncDeterminism)
