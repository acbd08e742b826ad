#!/usr/bin/python3
"""Benchmark (prints, never fails): the stand-in fleet, one command per run, on the wall clock.

Runs test/fleet/fleet.test (four amigobot_emulator robots over TCP brought up by `fleet_launch`, judged from the
emulators' true states) for each pose source (pose_topic: the emulators' true poses as a motion-capture stand-in;
tf: the drivers' odometry) and each mode, and with --netns the same four robots each on its own machine
(test/fleet/netns_fleet.py: network namespaces, sshd, roslaunch machine tags; needs root). Prints per run:
convergence time per event, the max formation error after settle_time, the min centre distance, peak speeds,
how far apart the robots' controllers started, and how long after Ctrl-C the motors were disabled and roslaunch
had exited. Needs a built workspace with devel/setup.bash sourced.

With --command-path instead: for wedge3, turn5 and switch3, the settled error and settling time in the simulator
with exact commands (command_model ideal), in the simulator with the robots' command path (protocol: whole mm/s
and deg/s with the driver's remainder carrying, one SIP cycle of latency, the firmware's accelerations), and on
the stand-in fleet (emulators, tf, safety layer), side by side (docs/simulator.md, "Command model").

  bench/fleet_benchmark.py [--runs 1] [--netns] [--command-path]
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
sys.path.insert(0, os.path.join(REPO, "test", "fleet"))
import stand_in_fleet  # noqa: E402  (after the path)

COMMAND_PATH_SPECS = ["wedge3", "turn5", "switch3"]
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


def command_path():
    """The three ways of executing a command, side by side."""
    def cell(found):
        errors = [e["error"] for e in found["events"]]
        settles = [e["settle"] for e in found["events"]]
        if not errors:
            return "- | -"
        return "%.4f | %.1f" % (max(errors), max(settles))

    print("| spec | sim ideal: error | settled after [s] | sim command model: error | settled after [s] | "
          "stand-in fleet: error | settled after [s] |")
    print("|---|---|---|---|---|---|---|")
    for spec in COMMAND_PATH_SPECS:
        ideal = stand_in_fleet.run_sim(spec, command_model="ideal")
        model = stand_in_fleet.run_sim(spec, command_model="protocol")
        fleet = stand_in_fleet.run_fleet(spec)
        print("| %s | %s | %s | %s |" % (spec, cell(ideal), cell(model), cell(fleet)))
        sys.stdout.flush()
    print("(error: the largest over the events of the max formation error after settle_time; settled after: the "
          "largest over the events of the time after the event from which the error stays below 0.05)")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=int, default=1)
    parser.add_argument("--netns", action="store_true", help="also each robot on its own machine (root)")
    parser.add_argument("--command-path", action="store_true", help="sim ideal, sim command model and fleet")
    args = parser.parse_args()
    if args.command_path:
        for _ in range(args.runs):
            command_path()
        return 0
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
