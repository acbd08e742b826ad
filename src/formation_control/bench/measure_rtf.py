#!/usr/bin/python3
"""Measures the real-time factor of a running simulated system (sim seconds per wall second, from /clock) and
how many observer_state messages said the controller was running (a controller that cannot keep up stops on
its timeout). Prints one line.   measure_rtf.py --seconds 20 --label N=5"""
import argparse
import threading
import time

import rospy
from rosgraph_msgs.msg import Clock


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--label", default="")
    parser.add_argument("--robots", nargs="*", default=[])
    args = parser.parse_args(rospy.myargv()[1:])
    rospy.init_node("measure_rtf", anonymous=True)
    lock = threading.Lock()
    latest = {"clock": None}
    counts = {"running": 0, "stopped": 0}

    def on_clock(msg):
        with lock:
            latest["clock"] = msg.clock.to_sec()

    rospy.Subscriber("/clock", Clock, on_clock, queue_size=1)
    try:
        from formation_control.msg import ObserverState

        def on_state(msg):
            with lock:
                counts["running" if msg.running else "stopped"] += 1

        for robot in args.robots:
            rospy.Subscriber("/%s/observer_state" % robot, ObserverState, on_state, queue_size=50)
    except ImportError:
        pass
    while latest["clock"] is None or latest["clock"] < 2.0:  # past the start-up transient
        time.sleep(0.05)
    with lock:
        sim0, wall0 = latest["clock"], time.time()
        counts["running"] = counts["stopped"] = 0
    time.sleep(args.seconds)
    with lock:
        sim1, wall1 = latest["clock"], time.time()
        running, stopped = counts["running"], counts["stopped"]
    total = max(1, running + stopped)
    print("rtf %-6s %6.2f x real time (%.1f sim s in %.1f wall s); controller steps running %.1f %% of %d" %
          (args.label, (sim1 - sim0) / (wall1 - wall0), sim1 - sim0, wall1 - wall0, 100.0 * running / total,
           running + stopped), flush=True)


if __name__ == "__main__":
    main()
