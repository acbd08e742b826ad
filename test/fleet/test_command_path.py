#!/usr/bin/env python3
"""What the robots execute (docs/amigobot_protocol.md, "Command resolution"; docs/simulator.md, "Command model").

One spec three ways: amigobot_sim with the command model, fleet_launch on amigobot_emulator robots (the real
protocol, wall clock, poses from the drivers' odometry through tf, safety layer on), and both again with the
remainder carrying off (each command rounded alone, as a driver without it does). With carrying the fleet settles
below 0.02 and within 0.01 of the simulator; without it both plateau, so the simulator predicts the robots. Then
turn5 and switch3 on the fleet settle below 0.02 within their settle_time, switch3 with robot2's driver connecting
5 s late: the schedule's clock starts with the formation, so every event comes at its time after the first
broadcast.

    /usr/bin/python3 test/fleet/test_command_path.py [--gtest_output=xml:FILE]
"""
import concurrent.futures
import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import stand_in_fleet  # noqa: E402  (after the path)

SETTLED = 0.02       # the fleet with carrying, every event
AGREEMENT = 0.01     # fleet vs simulator, with carrying
PLATEAU = 0.03       # without carrying, both stay above this
EVENT_TIMING = 0.25  # [s] an event's time after the first broadcast vs the schedule's


def describe(name, found):
    events = ", ".join("t %.2f s: settled after %.1f s, error %.4f" % (e["t"], e["settle"], e["error"])
                       for e in found["events"])
    return "%s: %s; min distance %s m, collisions %s, passed %s, %.0f s wall" % (
        name, events or "no events judged", found.get("distance"), found.get("collisions"), found["passed"],
        found["wall"])


class CommandPath(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        # The simulated runs (sync mode, seconds each), then the fleet's (wall clock), two at a time: a fleet run
        # takes little CPU, and each has its own master and ports.
        cls.sim = {carry: stand_in_fleet.run_sim("wedge3", carry=carry) for carry in (True, False)}
        runs = {
            "wedge3 carry": dict(spec="wedge3", carry=True, base_port=18301, state_port=18399),
            "wedge3 rounding": dict(spec="wedge3", carry=False, base_port=18311, state_port=18398),
            "turn5": dict(spec="turn5", carry=True, base_port=18321, state_port=18397),
            "switch3 late robot2": dict(spec="switch3", carry=True, base_port=18331, state_port=18396,
                                        late_robot="robot2", late_by=5.0),
        }
        with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
            futures = {name: pool.submit(stand_in_fleet.run_fleet, tolerance=SETTLED, **args)
                       for name, args in runs.items()}
            cls.fleet = {name: future.result() for name, future in futures.items()}
        for carry, found in cls.sim.items():
            print(describe("simulator wedge3 (command model, %s)" % ("carrying" if carry else "rounding"), found))
        for name, found in cls.fleet.items():
            print(describe("stand-in fleet " + name, found))

    def test_with_carrying_the_fleet_settles_and_agrees_with_the_simulator(self):
        fleet = stand_in_fleet.settled_error(self.fleet["wedge3 carry"])
        sim = stand_in_fleet.settled_error(self.sim[True])
        self.assertLess(fleet, SETTLED, describe("fleet", self.fleet["wedge3 carry"]))
        self.assertLess(abs(fleet - sim), AGREEMENT, "fleet %.4f vs simulator %.4f" % (fleet, sim))

    def test_without_carrying_both_plateau(self):
        fleet = stand_in_fleet.settled_error(self.fleet["wedge3 rounding"])
        sim = stand_in_fleet.settled_error(self.sim[False])
        self.assertGreater(fleet, PLATEAU, describe("fleet", self.fleet["wedge3 rounding"]))
        self.assertGreater(sim, PLATEAU, describe("simulator", self.sim[False]))

    def test_turn5_and_switch3_settle_on_the_fleet(self):
        for name in ("turn5", "switch3 late robot2"):
            found = self.fleet[name]
            self.assertTrue(found["events"], describe(name, found))
            self.assertLess(stand_in_fleet.settled_error(found), SETTLED, describe(name, found))
            self.assertEqual(found.get("collisions"), 0, describe(name, found))

    def test_the_schedule_starts_with_the_formation(self):
        found = self.fleet["switch3 late robot2"]
        times = [e["t"] for e in found["events"]]
        self.assertEqual(len(times), 4, describe("switch3", found))
        for got, scheduled in zip(times, (0.0, 40.0, 80.0, 120.0)):
            self.assertAlmostEqual(got, scheduled, delta=EVENT_TIMING, msg=describe("switch3", found))


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("formation_control", "test_command_path", CommandPath)
