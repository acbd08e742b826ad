#!/usr/bin/env python3
"""fleet_launch's checks of a fleet file against a spec, and the launch file it writes (no robots needed).

    python3 test_fleet_launch.py [--gtest_output=xml:FILE]
"""
import importlib.machinery
import importlib.util
import io
import os
import subprocess
import sys
import tempfile
import unittest
from contextlib import redirect_stdout

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.normpath(os.path.join(HERE, "..", "..", "scripts", "fleet_launch"))
REPO = os.path.normpath(os.path.join(HERE, "..", "..", "..", ".."))
SPEC = os.path.join(REPO, "test", "fleet", "diamond4.yaml")


def load_fleet_launch():
    loader = importlib.machinery.SourceFileLoader("fleet_launch", SCRIPT)
    spec = importlib.util.spec_from_loader("fleet_launch", loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


fleet_launch = load_fleet_launch()


def fleet_of(**changes):
    data = {
        "name": "lab",
        "pose_source": "tf",
        "env_loader": "/home/lab/ws/scripts/robot_env.sh",
        "robots": [
            {"name": "robot1", "port": "/dev/ttyUSB0", "machine": "10.0.0.11"},
            {"name": "robot2", "port": "10.0.0.52:8101", "machine": "local", "subtype": "amigo"},
            {"name": "robot3", "port": "/dev/ttyUSB0", "machine": "10.0.0.13", "initial_pose": "from_localisation"},
            {"name": "robot4", "port": "tcp:10.0.0.54", "initial_pose": [-1.9, 0.21, 0.0]},
        ],
    }
    data.update(changes)
    return data


def spec():
    with open(SPEC) as handle:
        return yaml.safe_load(handle)


class FleetChecks(unittest.TestCase):
    def checked(self, data, spec_data=None):
        fleet = fleet_launch.parse_fleet(data)
        fleet_launch.check_against_spec(fleet, spec_data or spec())
        return fleet

    def refused(self, data, *fragments, spec_data=None):
        with self.assertRaises(fleet_launch.FleetError) as caught:
            self.checked(data, spec_data)
        message = str(caught.exception)
        for fragment in fragments + ("docs/fleet_file.md",):
            self.assertIn(fragment, message)
        return message

    def test_a_valid_fleet_takes_missing_poses_from_the_spec(self):
        fleet = self.checked(fleet_of())
        self.assertEqual([r["initial_pose"] for r in fleet["robots"]],
                         [[0.3, 0.2, 0.1], [-0.7, 0.9, -0.2], "from_localisation", [-1.9, 0.21, 0.0]])
        self.assertEqual(fleet["rate"], 20.0)
        self.assertTrue(fleet["safety"])

    def test_robots_must_be_the_specs_in_the_same_order(self):
        data = fleet_of()
        data["robots"][0], data["robots"][1] = data["robots"][1], data["robots"][0]
        self.refused(data, "robots:", "same order", "robot2, robot1, robot3, robot4")
        data = fleet_of()
        del data["robots"][3]
        self.refused(data, "missing in the fleet: robot4")
        data = fleet_of()
        data["robots"][3]["name"] = "robot9"
        self.refused(data, "missing in the fleet: robot4", "not in the spec: robot9")

    def test_a_pose_far_from_the_specs_is_refused(self):
        data = fleet_of()
        data["robots"][3]["initial_pose"] = [-1.7, 0.2, 0.0]
        message = self.refused(data, "robots[3].initial_pose", "scenario.initial_poses[3]")
        self.assertIn("0.200 m", message)
        data["robots"][3]["initial_pose"] = [-1.9, 0.2, 0.1]
        self.refused(data, "robots[3].initial_pose", "0.100 rad")

    def test_a_robot_needs_a_pose_from_somewhere(self):
        spec_data = spec()
        del spec_data["scenario"]["initial_poses"]
        self.refused(fleet_of(), "robots[0].initial_pose", "missing", "from_localisation", spec_data=spec_data)

    def test_bad_values_name_their_key_path(self):
        data = fleet_of()
        data["robots"][1]["port"] = "10.0.0.52:99999"
        self.refused(data, "robots[1].port", "1..65535")
        data = fleet_of()
        data["robots"][2]["machnie"] = "10.0.0.13"
        self.refused(data, "robots[2].machnie", "unknown key")
        data = fleet_of()
        data["robots"][3]["initial_pose"] = [1.0, 2.0]
        self.refused(data, "robots[3].initial_pose", "[x, y, theta]")
        self.refused(fleet_of(rate="fast"), "rate", "positive number")
        self.refused(fleet_of(safety="yes"), "safety", "true or false")
        self.refused(fleet_of(pose_source="gps"), "pose_source", "tf, pose_topic, odometry_topic")
        self.refused(fleet_of(pose_topic_pattern="/mocap/pose"), "pose_topic_pattern", "{robot}")
        self.refused(fleet_of(master={"address": "10.0.0.1", "port": "11311"}), "master.port")
        data = fleet_of()
        data["robots"][1]["subtype"] = "pioneer"
        self.refused(data, "robots[1].subtype", "amigo, amigo-sh")

    def test_an_emulated_link_goes_on_the_broadcast_and_the_central_commands(self):
        self.refused(fleet_of(link={"loss": 1.5}), "link.loss", "[0, 1]")
        self.refused(fleet_of(link={"delay": "50ms"}), "link.delay", "seconds")
        self.refused(fleet_of(link={"outages": [[1.0]]}), "link.outages", "[start, duration]")
        self.refused(fleet_of(link={"latency": 0.1}), "link.latency", "unknown key")
        fleet = self.checked(fleet_of(link={"delay": 0.05, "jitter": 0.02, "loss": 0.1, "seed": 7}))
        central = fleet_launch.launch_xml(fleet, SPEC, os.path.join(REPO, "launch"), {"mode": "centralized"})
        self.assertIn('<arg name="link_loss" value="0.1"/>', central)
        self.assertIn('<arg name="command_link" value="true"/>', central)
        self.assertEqual(central.count('type="link_emulator" name="command_link"'), 4)  # one link per robot's command
        self.assertIn('<remap from="out" to="safety_demand"/>', central)
        self.assertIn('<param name="seed" value="11"/>', central)  # robot4: seed + 1 + 3
        decentralized = fleet_launch.launch_xml(fleet, SPEC, os.path.join(REPO, "launch"), {})
        self.assertIn('<arg name="command_link" value="false"/>', decentralized)
        self.assertNotIn('type="link_emulator"', decentralized)  # each robot's command stays on its machine

    def test_remote_robots_need_an_environment_loader(self):
        data = fleet_of()
        del data["env_loader"]
        self.refused(data, "env_loader", "another machine")

    def test_one_port_per_machine(self):
        data = fleet_of()
        data["robots"][2]["machine"] = "10.0.0.11"
        self.refused(data, "robots[2].port", "robot1's port")

    def test_the_launch_file_puts_each_robot_on_its_machine(self):
        fleet = self.checked(fleet_of(ssh_user="lab"))
        xml = fleet_launch.launch_xml(fleet, SPEC, os.path.join(REPO, "launch"), {"mode": "centralized"})
        self.assertIn('<machine name="robot1_machine" address="10.0.0.11" '
                      'env-loader="/home/lab/ws/scripts/robot_env.sh" default="never" timeout="20" user="lab"/>', xml)
        self.assertNotIn('name="robot2_machine"', xml)
        self.assertEqual(xml.count("robot_formation.launch"), 4)
        self.assertIn('<arg name="controller" value="false"/>', xml)  # centralized: the baseline drives them
        # robot3 is localised: no static map -> odom from the driver.
        robot3 = xml[xml.index('value="robot3"'):xml.index('value="robot4"')]
        self.assertIn('<arg name="publish_map_transform" value="false"/>', robot3)
        self.assertIn('<arg name="machine" value="robot3_machine"/>', robot3)


class FleetCommand(unittest.TestCase):
    """The command itself: exit codes, messages, and a launch file that roslaunch loads."""

    def run_command(self, data, *arguments):
        with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as handle:
            yaml.safe_dump(data, handle)
        try:
            return subprocess.run([sys.executable, SCRIPT, handle.name, SPEC] + list(arguments),
                                  capture_output=True, text=True, timeout=60)
        finally:
            os.remove(handle.name)

    def test_check_and_refusal_exit_codes(self):
        done = self.run_command(fleet_of(), "--check")
        self.assertEqual(done.returncode, 0, done.stderr)
        self.assertIn("agree: 4 robots", done.stdout)
        data = fleet_of()
        data["robots"][1]["port"] = ""
        done = self.run_command(data, "--check")
        self.assertEqual(done.returncode, 2)
        self.assertIn("fleet_launch: ", done.stderr)
        self.assertIn("robots[1].port", done.stderr)
        done = self.run_command(fleet_of(), "mode:=distributed")
        self.assertEqual(done.returncode, 2)
        self.assertIn("mode:=distributed", done.stderr)
        done = self.run_command(fleet_of(), "supervisor:=maybe")
        self.assertEqual(done.returncode, 2)
        self.assertIn("supervisor:=maybe: must be true or false", done.stderr)

    def test_roslaunch_loads_the_launch_file(self):
        done = self.run_command(fleet_of(), "--print", "record:=true", "supervisor:=true")
        self.assertEqual(done.returncode, 0, done.stderr)
        import roslaunch.config
        import roslaunch.xmlloader
        with tempfile.NamedTemporaryFile("w", suffix=".launch", delete=False) as handle:
            handle.write(done.stdout)
        try:
            with redirect_stdout(io.StringIO()):
                config = roslaunch.config.ROSLaunchConfig()
                roslaunch.xmlloader.XmlLoader().load(handle.name, config, verbose=False)
        finally:
            os.remove(handle.name)
        names = sorted(n.namespace + n.name for n in config.nodes)
        for robot in ("robot1", "robot2", "robot3", "robot4"):
            self.assertIn("/%s/amigobot_driver" % robot, names)
            self.assertIn("/%s/observer_controller" % robot, names)
            self.assertIn("/%s/safety_layer" % robot, names)
        self.assertIn("/platoon_broadcaster", names)
        self.assertIn("/record", names)
        machines = {n.namespace + n.name: n.machine_name for n in config.nodes}
        self.assertEqual(machines["/robot1/amigobot_driver"], "robot1_machine")
        self.assertEqual(machines["/robot2/amigobot_driver"], "local")
        self.assertEqual(config.params["/robot4/amigobot_driver/port"].value, "tcp:10.0.0.54")
        self.assertEqual(config.params["/robot3/amigobot_driver/publish_map_transform"].value, False)
        self.assertIn("# Formation design", config.params["/formation/design_yaml"].value)
        # The supervisor on the central machine, watching the drivers' odometry (the poses come from tf).
        self.assertEqual(machines["/formation_supervisor"], "local")
        self.assertEqual(config.params["/formation_supervisor/pose_source"].value, "odometry_topic")
        self.assertEqual(config.params["/formation_supervisor/odometry_topic_pattern"].value, "{robot}/odom")


class FleetLaunch(FleetChecks, FleetCommand):
    """Both, for one result file."""


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("formation_control", "test_fleet_launch", FleetLaunch)
