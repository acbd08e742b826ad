#!/usr/bin/env python3
"""Sync mode's speed (docs/simulator.md, "Sync mode"): the real-time factor of the whole simulated loop, flat out,
and where the time goes per period, for line2, wedge3, turn5, room_track5 (sonar and safety layer on) and chains of
N = 10 and 20 robots. Prints figures; never fails on time.

    /usr/bin/python3 src/formation_control/bench/bench_sync.py [--seconds 60] [--only NAME ...]

Each run is launch/main_job.launch on a master of its own (simulator, broadcaster, sequencer, one observer
controller and one safety layer per robot, a recorder of the ground truth), decentralised; the figures are the
simulator's own (its log line "sync: ... periods"), from the first period to the last, without the start-up.
"""
import argparse
import os
import re
import socket
import subprocess
import sys
import tempfile

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
LINE = re.compile(r"sync: (\d+) periods \(([\d.]+) s simulated\) in ([\d.]+) s wall: ([\d.]+)x real time; per period "
                  r"\[ms\]: simulator step \(physics, sonar\) ([\d.]+), publishing ([\d.]+), waiting for the answers "
                  r"([\d.]+); the nodes' compute per period \[ms\], all robots: (.*?)\x1b?\[?0?m?$")


def chain(n, work):
    """A line of n robots, 0.6 m apart, chain functions, from a perturbed start."""
    spec = {"name": "chain%d" % n, "robots": ["robot%d" % (i + 1) for i in range(n)], "nominal_speed": 0.25,
            "path_heading": 0.0, "platoon_functions": {"tree": "chain", "alpha": 0.0, "beta": 0.12},
            "shapes": {"line": [[0.0, 0.6 * ((n - 1) / 2.0 - i)] for i in range(n)]},
            "controller": {"method": "lqr", "q": 1.0, "r": [3.0, 20.0]}, "observer": {"method": "auto"},
            "limits": {"max_linear_speed": 0.75, "max_angular_speed": 1.5},
            "scenario": {"initial_poses": [[0.05 * (i % 3), 0.6 * ((n - 1) / 2.0 - i) + 0.03, 0.05] for i in range(n)],
                         "schedule": [{"t": 0.0, "shape": "line"}], "duration": 60.0, "settle_time": 40}}
    path = os.path.join(work, "chain%d.yaml" % n)
    with open(path, "w") as handle:
        yaml.safe_dump(spec, handle, default_flow_style=None)
    return path


def free_port():
    with socket.socket() as s:
        s.bind(("", 0))
        return s.getsockname()[1]


def run(name, spec, seconds, work):
    design = os.path.join(work, name + ".design.yaml")
    subprocess.run(["rosrun", "observer_design", "design_formation", spec, "-o", design], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    robots = yaml.safe_load(open(spec))["robots"]
    topics = " ".join("/%s/%s" % (r, t) for r in robots for t in ("ground_truth", "cmd_vel", "observer_state"))
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_IP="127.0.0.1",
               ROS_HOME=os.path.join(work, "ros_home"))
    env.pop("ROS_HOSTNAME", None)
    log = os.path.join(work, name + ".log")
    with open(log, "w") as handle:
        subprocess.run(["roslaunch", "-p", str(port), os.path.join(REPO, "launch", "main_job.launch"), "spec:=" + spec,
                        "design:=" + design, "bag:=" + os.path.join(work, name + ".bag"),
                        "duration:=%g" % seconds, "robot_topics:=" + topics, "sync:=true"],
                       cwd=REPO, env=env, stdout=handle, stderr=subprocess.STDOUT, timeout=900)
    found = None
    for line in open(log, errors="replace"):
        match = LINE.search(line.rstrip())
        if match:
            found = match
    return len(robots), found, log


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="simulated seconds per run")
    parser.add_argument("--only", nargs="*", default=None,
                        help="run only these (line2 wedge3 turn5 room_track5 chain10 chain20)")
    args = parser.parse_args()
    work = tempfile.mkdtemp(prefix="bench_sync_")
    runs = [(s, os.path.join(REPO, "scenarios", s + ".yaml")) for s in ("line2", "wedge3", "turn5", "room_track5")]
    runs += [("chain%d" % n, chain(n, work)) for n in (10, 20)]
    if args.only:
        runs = [r for r in runs if r[0] in args.only]
    print("sync mode, flat out, decentralised, sonar and safety layer on, %g s simulated per run; per period [ms] "
          "of wall time (0.05 s of sim time); the nodes' compute summed over all robots" % args.seconds)
    print("| run | N | real-time factor | simulator step | publishing | waiting for the answers | of it the nodes' "
          "compute |")
    print("|---|---|---|---|---|---|---|")
    for name, spec in runs:
        n, found, log = run(name, spec, args.seconds, work)
        if not found:
            print("| %s | %d | no figures (see %s) | | | | |" % (name, n, log))
            continue
        nodes = found.group(8).replace("/{robot}/", "").replace("/sync", "").replace("/", "")
        figures = (name, n, float(found.group(4)), found.group(5), found.group(6), found.group(7), nodes)
        print("| %s | %d | %.1fx | %s | %s | %s | %s |" % figures)
        sys.stdout.flush()


if __name__ == "__main__":
    main()
