#!/usr/bin/env python3
"""The supervisor's link-loss input, with the real driver and its emulator (supervisor_link.test). Judged from the
supervisor's log on /rosout (rosgraph_msgs only: the workspace's Python message modules are not importable in
every environment rostest runs in)."""
import subprocess
import time
import unittest

import rosgraph_msgs.msg
import rospy
import rostest


class SupervisorLink(unittest.TestCase):
    def setUp(self):
        self.log = []
        rospy.Subscriber("/rosout", rosgraph_msgs.msg.Log, lambda m: self.log.append(m.msg))
        self.emulator = None

    def tearDown(self):
        if self.emulator and self.emulator.poll() is None:
            self.emulator.kill()
            self.emulator.wait()

    def start_emulator(self):
        port = str(rospy.get_param("~port"))
        binary = subprocess.check_output(["catkin_find", "--first-only", "amigobot_driver", "amigobot_emulator"],
                                         text=True).strip()
        self.emulator = subprocess.Popen([binary, "--tcp", port], stdout=subprocess.DEVNULL,
                                         stderr=subprocess.DEVNULL)

    def wait_for(self, what, predicate, timeout):
        deadline = time.time() + timeout
        while time.time() < deadline and not rospy.is_shutdown():
            if predicate():
                return True
            time.sleep(0.05)
        self.fail("%s: not within %.0f s; supervisor said: %s" % (what, timeout, self.log[-10:]))

    def test_a_robot_whose_driver_loses_it_is_lost_and_rejoins_when_it_is_back(self):
        self.start_emulator()
        # robot2 and robot3 have no driver: lost for stale poses; robot1 stays, so a design for robot1 alone.
        self.wait_for("a design for robot1 alone",
                      lambda: any("design version 1 for robot1 published" in m for m in self.log), 20.0)
        self.emulator.kill()
        self.emulator.wait()
        killed = time.time()
        self.wait_for("robot1 lost through its driver",
                      lambda: any("robot1 lost: its driver reports the connection lost" in m for m in self.log), 10.0)
        print("robot1 lost %.2f s after its robot went away" % (time.time() - killed))
        self.start_emulator()
        self.wait_for("robot1 rejoined", lambda: any("robot1 rejoined" in m for m in self.log), 20.0)
        # Nobody was left to design for while robot1 was lost (the formation stopped); back, the design for robot1
        # alone is still the one in force: no new one.
        time.sleep(1.0)
        self.assertFalse([m for m in self.log if "design version 2" in m], "no second design")


if __name__ == "__main__":
    rospy.init_node("test_supervisor_link")
    rostest.rosrun("formation_supervisor", "supervisor_link", SupervisorLink)
