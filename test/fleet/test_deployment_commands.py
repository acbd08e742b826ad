#!/usr/bin/env python3
"""Runs the commands of docs/deployment.md, read from the page itself, against emulated robots.

Sections 3 (each robot alone), 4 (the fleet file check) and 5 (starting the robots by hand): every command line
of their bash blocks is run as written, with the serial port replaced by an amigobot_emulator's TCP port, on a
master of this test's own. If the page changes, this test runs the new commands (or fails saying which block it
no longer understands).

    /usr/bin/python3 test/fleet/test_deployment_commands.py [--gtest_output=xml:FILE]
"""
import os
import re
import signal
import subprocess
import tempfile
import time
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, "..", ".."))
DOC = os.path.join(REPO, "docs", "deployment.md")
MASTER_PORT = 11521
EMULATOR_PORTS = {"robot1": 18131, "robot2": 18132}
# line2's initial poses: where each emulated robot truly starts.
START_POSES = {"robot1": "-0.4,-0.5,1.5708", "robot2": "-0.6,0.6,0.0"}
EMULATOR = os.path.join(REPO, "devel", "lib", "amigobot_driver", "amigobot_emulator")


def bash_blocks(section_title):
    """The command lines (comments stripped) of the bash blocks under the '## <section_title>' heading."""
    with open(DOC) as handle:
        text = handle.read()
    match = re.search(r"^## %s\n(.*?)(?=^## |\Z)" % re.escape(section_title), text, re.S | re.M)
    if not match:
        raise AssertionError("docs/deployment.md has no section '## %s'" % section_title)
    lines = []
    for block in re.findall(r"```bash\n(.*?)```", match.group(1), re.S):
        for line in block.splitlines():
            command = re.sub(r"\s+#.*$", "", line).strip()
            if command:
                lines.append(command)
    return lines


class Session:
    """A master of the test's own, emulators, and the commands started in the background."""

    def __init__(self):
        self.work = tempfile.mkdtemp(prefix="deployment_commands_")
        self.env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % MASTER_PORT, ROS_IP="127.0.0.1",
                        ROS_HOME=os.path.join(self.work, "ros_home"))
        self.env.pop("ROS_HOSTNAME", None)
        self.background = []

    def start(self, command):
        log = open(os.path.join(self.work, "log_%d.txt" % len(self.background)), "w")
        process = subprocess.Popen(["bash", "-c", command], cwd=REPO, env=self.env, stdout=log,
                                   stderr=subprocess.STDOUT, start_new_session=True)
        self.background.append((process, log))
        return process

    def run(self, command, timeout=30.0):
        """The finished command; a command still running after `timeout` s counts as failed (exit code -1)."""
        try:
            return subprocess.run(["bash", "-c", command], cwd=REPO, env=self.env, capture_output=True, text=True,
                                  timeout=timeout)
        except subprocess.TimeoutExpired as expired:
            return subprocess.CompletedProcess(command, -1, expired.stdout or "", "timed out after %g s" % timeout)

    def stop(self, process):
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGINT)
            try:
                process.wait(timeout=15)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()

    def close(self):
        for process, log in reversed(self.background):
            self.stop(process)
            log.close()

    def logs(self):
        out = []
        for process, log in self.background:
            log.flush()
            with open(log.name) as handle:
                out.append(handle.read()[-3000:])
        return "\n----\n".join(out)


def with_emulator_port(command, robot):
    return command.replace("/dev/ttyUSB0", "127.0.0.1:%d" % EMULATOR_PORTS[robot])


class DeploymentCommands(unittest.TestCase):
    def setUp(self):
        self.session = Session()
        self.session.start("roscore -p %d" % MASTER_PORT)
        for robot, port in EMULATOR_PORTS.items():
            self.session.start("%s --tcp %d --name %s --start %s --room 3 --quiet"
                               % (EMULATOR, port, robot, START_POSES[robot]))
        give_up = time.time() + 20
        while self.session.run("rostopic list", timeout=10).returncode != 0:
            self.assertLess(time.time(), give_up, "roscore did not start")
            time.sleep(0.3)

    def tearDown(self):
        self.session.close()

    def echo(self, command, timeout=15.0):
        done = self.session.run(command, timeout=timeout)
        why = "%s: %s %s\n%s" % (command, done.stdout, done.stderr, self.session.logs())
        self.assertEqual(done.returncode, 0, why)
        return done.stdout

    def test_3_each_robot_alone(self):
        lines = bash_blocks("3. Each robot alone")
        self.assertEqual(len(lines), 5, "section 3's commands changed: %s" % lines)
        launch, motors, teleop, odom, sonar = lines
        self.assertTrue(launch.startswith("roslaunch amigobot_driver") and "rostopic pub" in teleop, lines)
        self.session.start(with_emulator_port(launch, "robot1"))
        self.assertIn("data: True", self.echo(motors, 30.0))
        pub = self.session.start(teleop)
        time.sleep(3.0)
        moving = self.echo(odom)
        x = float(re.search(r"position:\s*\n\s*x: (\S+)", moving).group(1))
        speed = float(re.search(r"linear:\s*\n\s*x: (\S+)", moving).group(1))
        self.assertAlmostEqual(speed, 0.1, delta=0.01)
        self.assertGreater(x, 0.15, "robot1 did not drive forward in odom (from 0): x = %.3f m after 3 s" % x)
        self.assertRegex(self.echo(sonar), r"range: (inf|[0-9.]+)")
        self.session.stop(pub)
        time.sleep(1.0)  # the driver's cmd_vel timeout is 0.5 s
        still = self.echo(odom)
        self.assertAlmostEqual(float(re.search(r"linear:\s*\n\s*x: (\S+)", still).group(1)), 0.0, delta=1e-3)

    def test_4_fleet_file_check(self):
        (check,) = bash_blocks("4. The fleet file, checked against the spec")
        done = self.session.run(check)
        self.assertEqual(done.returncode, 0, done.stderr)
        self.assertIn("agree: 5 robots", done.stdout)

    def test_5_robots_started_by_hand(self):
        lines = [c for c in bash_blocks("5. The formation") if not c.startswith("rosrun formation_control")]
        self.assertEqual(len(lines), 2, "section 5's by-hand commands changed: %s" % lines)
        central, robot = lines
        self.session.start(central)
        self.session.start(with_emulator_port(robot, "robot1"))
        # robot2, as the page says for robot1 (its own port and pose from line2's scenario).
        second = robot.replace("robot1", "robot2").replace("[-0.4, -0.5, 1.5708]", "[-0.6, 0.6, 0.0]")
        self.session.start(with_emulator_port(second, "robot2"))
        # Judged from /diagnostics (standard messages): the broadcaster broadcasts and both controllers run.
        wanted = {"broadcaster": r'name: "formation_control: platoon broadcaster"\s+message: "broadcasting shape'}
        for robot in ("robot1", "robot2"):
            wanted[robot] = r'name: "formation_control: %s observer controller"\s+message: "running' % robot
        seen, give_up, last = set(), time.time() + 90, None
        while seen != set(wanted):
            last = self.session.run("rostopic echo -n 10 /diagnostics", timeout=30)
            seen |= {key for key, pattern in wanted.items() if re.search(pattern, last.stdout)}
            why = "not seen on /diagnostics: %s; last echo: exit %d, %s\n%s" % (
                ", ".join(sorted(set(wanted) - seen)), last.returncode, last.stderr[-500:], self.session.logs())
            self.assertLess(time.time(), give_up, why)


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("formation_control", "test_deployment_commands", DeploymentCommands)
