#!/usr/bin/python3
"""Benchmark (prints, never fails): the stand-in fleet, one command per run, on the wall clock.

Runs test/fleet/fleet.test (four amigobot_emulator robots over TCP brought up by `fleet_launch`, judged from the
emulators' true states) for each pose source (pose_topic: the emulators' true poses as a motion-capture stand-in;
tf: the drivers' odometry) and each mode, and with --netns the same four robots each on its own machine
(test/fleet/netns_fleet.py: network namespaces, sshd, roslaunch machine tags; needs root). Prints per run:
convergence time per event, the max formation error after settle_time, the min centre distance, peak speeds,
how far apart the robots' controllers started, and how long after Ctrl-C the motors were disabled and roslaunch
had exited. Needs a built workspace with devel/setup.bash sourced.

  bench/fleet_benchmark.py [--runs 1] [--netns]
"""
import argparse
import glob
import os
import re
import subprocess
import sys
import tempfile
import time

REPO = os.path.abspath(os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..", ".."))
FLEET_TEST = os.path.join(REPO, "test", "fleet", "fleet.test")
NETNS = os.path.join(REPO, "test", "fleet", "netns_fleet.py")
CASES = [("pose_topic", "decentralized"), ("tf", "decentralized"), ("pose_topic", "centralized"),
         ("tf", "centralized")]


def parse(text):
    """The checker's and the Ctrl-C check's printed figures."""
    found = {"settle": [], "error": []}
    for settle, error in re.findall(r"below tolerance ([0-9.]+) s after the event, max error after settle_time "
                                    r"([0-9.]+)", text):
        found["settle"].append(float(settle))
        found["error"].append(float(error))
    match = re.search(r"min centre distance ([0-9.]+) m.*true peak \|v\| ([0-9.]+) m/s, \|omega\| ([0-9.]+)", text)
    if match:
        found["distance"], found["peak_v"], found["peak_w"] = (float(g) for g in match.groups())
    match = re.search(r"first running after the first broadcast:((?: \w+ -?[0-9.]+ s)+)", text)
    if match:
        starts = [float(v) for v in re.findall(r"(-?[0-9.]+) s", match.group(1))]
        found["start_spread"] = max(starts) - min(starts)
    match = re.search(r"Ctrl-C: roslaunch exited ([0-9.]+) s after SIGINT; motors disabled after (.*)", text)
    if match:
        found["exit"] = float(match.group(1))
        offs = [float(v) for v in re.findall(r"([0-9.]+) s", match.group(2))]
        found["motors_off"] = max(offs) if offs else float("nan")
    return found


def run_fleet_test(pose_source, mode):
    home = tempfile.mkdtemp(prefix="fleet_bench_")
    env = dict(os.environ, ROS_HOME=home)
    began = time.time()
    done = subprocess.run(["rostest", "--pkgdir=" + os.path.join(REPO, "src", "formation_control"),
                           "--package=formation_control", FLEET_TEST, "pose_source:=" + pose_source, "mode:=" + mode],
                          env=env, capture_output=True, text=True, timeout=600)
    text = done.stdout
    for path in glob.glob(os.path.join(home, "log", "*", "*stdout*.log")) + \
            glob.glob(os.path.join(home, "test_results", "*", "*.xml")):
        with open(path, errors="replace") as handle:
            text += handle.read()
    found = parse(text)
    found["passed"] = done.returncode == 0
    found["wall"] = time.time() - began
    return found


def run_netns():
    began = time.time()
    logs = tempfile.mkdtemp(prefix="fleet_bench_netns_")
    done = subprocess.run(["/usr/bin/python3", NETNS, "--keep-logs", logs], capture_output=True, text=True,
                          timeout=900)
    text = ""  # the logs hold everything the summary on stdout repeats
    for path in glob.glob(os.path.join(logs, "*.log")):
        with open(path, errors="replace") as handle:
            text += handle.read()
    found = parse(text)
    found["passed"] = done.returncode == 0
    found["wall"] = time.time() - began
    match = re.search(r"links: (.*)", done.stdout)
    found["links"] = match.group(1) if match else "?"
    return found


def row(name, found):
    def number(key, digits=3):
        value = found.get(key)
        return "-" if value is None else "%.*f" % (digits, value)

    settle = "/".join("%.1f" % v for v in found["settle"]) or "-"
    error = "/".join("%.3f" % v for v in found["error"]) or "-"
    return "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %.0f |" % (
        name, "yes" if found["passed"] else "NO", settle, error, number("distance", 2), number("peak_v", 2),
        number("start_spread", 2), number("motors_off", 2), number("exit", 2), found.get("links", "loopback"),
        found["wall"])


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=int, default=1)
    parser.add_argument("--netns", action="store_true", help="also each robot on its own machine (root)")
    args = parser.parse_args()
    print("| run | passed | settled after [s] per event | max error after settle | min distance [m] | peak v "
          "[m/s] | start spread [s] | motors off after Ctrl-C [s] | roslaunch exit [s] | links | wall [s] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for _ in range(args.runs):
        for pose_source, mode in CASES:
            print(row("%s, %s" % (pose_source, mode), run_fleet_test(pose_source, mode)))
            sys.stdout.flush()
        if args.netns:
            print(row("netns machines, pose_topic, decentralized", run_netns()))
            sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
