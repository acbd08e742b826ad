"""One spec on the stand-in fleet, run as a user does: one `amigobot_emulator --tcp` robot per robot of the spec
(at the spec's initial pose), their state reports bridged to ROS, `fleet_launch FLEET SPEC` (safety layer on, poses
from the drivers' odometry through tf by default), judged by formation_checker from the emulators' true states.

The launch file is generated (the spec decides how many robots), run with rostest on a master of its own, and the
checker's printed figures are returned. Also the simulated counterpart (test/formation.test), so that a test or a
benchmark can put the simulator and the fleet side by side. Used by test/fleet/test_command_path.py and
src/formation_control/bench/fleet_benchmark.py --command-path.
"""
import glob
import os
import re
import subprocess
import tempfile
import time

import yaml
from xml.sax.saxutils import quoteattr

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
PKGDIR = os.path.join(REPO, "src", "formation_control")


def spec_path(spec):
    return spec if spec.endswith(".yaml") else os.path.join(REPO, "scenarios", spec + ".yaml")


def write_fleet(spec, work, base_port, pose_source="tf", safety=True):
    """The fleet file of one emulator per robot on 127.0.0.1:base_port + i; returns its path."""
    robots = yaml.safe_load(open(spec_path(spec)))["robots"]
    fleet = {"name": "stand_in", "pose_source": pose_source, "safety": safety,
             "robots": [{"name": name, "port": "127.0.0.1:%d" % (base_port + i), "subtype": "amigo-sh",
                         "machine": "local"} for i, name in enumerate(robots)]}
    if pose_source == "pose_topic":
        fleet["pose_topic_pattern"] = "{robot}/true_pose"
    path = os.path.join(work, "fleet.yaml")
    with open(path, "w") as out:
        yaml.safe_dump(fleet, out)
    return path


def write_test(spec, work, carry=True, pose_source="tf", tolerance=0.05, base_port=18301, state_port=18399,
               late_robot=None, late_by=0.0):
    """A rostest file: the emulators, the bridge, fleet_launch and the checker. late_robot's emulator starts late_by
    seconds after the others (its driver keeps retrying, so it connects late)."""
    spec_file = spec_path(spec)
    loaded = yaml.safe_load(open(spec_file))
    robots = loaded["robots"]
    poses = loaded["scenario"]["initial_poses"]
    fleet = write_fleet(spec, work, base_port, pose_source)
    lines = ["<launch>\n"]
    for i, (name, pose) in enumerate(zip(robots, poses)):
        args = "--tcp %d --name %s --start %r,%r,%r --report-state 127.0.0.1:%d --quiet" % (
            base_port + i, name, pose[0], pose[1], pose[2], state_port)
        prefix = ""
        if name == late_robot and late_by > 0.0:
            prefix = ' launch-prefix="bash -c \'sleep %r; $0 $@\'"' % late_by
        lines.append('  <node name="emulator_%s" pkg="amigobot_driver" type="amigobot_emulator" args=%s%s/>\n'
                     % (name, quoteattr(args), prefix))
    lines.append('  <node name="emulator_state_bridge" pkg="amigobot_driver" type="emulator_state_bridge">\n'
                 '    <rosparam param="robots">[%s]</rosparam>\n    <param name="port" value="%d"/>\n  </node>\n'
                 % (", ".join(robots), state_port))
    lines.append('  <node name="fleet" pkg="formation_control" type="fleet_launch" output="screen" args=%s/>\n'
                 % quoteattr("%s %s carry_remainder:=%s --pid=%s" % (
                     fleet, spec_file, "true" if carry else "false", os.path.join(work, "fleet.pid"))))
    lines.append('  <param name="/formation/design_yaml" command=%s/>\n'
                 % quoteattr("rosrun observer_design design_formation %s -o -" % spec_file))
    duration = float(loaded["scenario"].get("duration", 60.0))
    lines.append('  <test test-name="stand_in_fleet" pkg="formation_control" type="formation_checker" '
                 'time-limit="%d">\n' % int(duration + 120))
    lines.append('    <param name="check_true_speeds" value="true"/>\n    <param name="start_timeout" value="60"/>\n'
                 '    <param name="tolerance" value="%r"/>\n  </test>\n</launch>\n' % tolerance)
    path = os.path.join(work, "stand_in_fleet.test")
    with open(path, "w") as out:
        out.write("".join(lines))
    return path


def parse_checker(text):
    """The checker's figures: per event its time (relative to the first broadcast on the wall clock), settling time
    and max error after settle_time; the min centre distance; the collisions."""
    found = {"events": []}
    # The checker's report appears in rostest's output and again in the logs: read the first one.
    begin = text.find("formation check '")
    if begin >= 0:
        end = text.find("formation check '", begin + 1)
        text = text[begin:end if end > 0 else len(text)]
    first = re.search(r"first broadcast at t = (-?[0-9.]+) s", text)
    origin = float(first.group(1)) if first else 0.0
    for start, settle, error in re.findall(r"event \d+ at t = (-?[0-9.]+) s, shape '[^']*': below tolerance "
                                           r"([0-9.]+) s after the event, max error after settle_time ([0-9.]+)",
                                           text):
        found["events"].append({"t": float(start) - origin, "settle": float(settle), "error": float(error)})
    match = re.search(r"min centre distance ([0-9.]+) m, collisions (\d+)", text)
    if match:
        found["distance"], found["collisions"] = float(match.group(1)), int(match.group(2))
    return found


def rostest(test_file, args, work):
    """Runs rostest on a master of its own; returns (return code, everything it and its nodes printed)."""
    env = dict(os.environ, ROS_HOME=os.path.join(work, "ros_home"))
    done = subprocess.run(["/usr/bin/python3", "/usr/bin/rostest", "--pkgdir=" + PKGDIR,
                           "--package=formation_control", "--results-base-dir", os.path.join(work, "results"),
                           test_file] + args, env=env, capture_output=True, text=True, timeout=900)
    text = done.stdout + done.stderr
    for path in glob.glob(os.path.join(work, "ros_home", "log", "**", "*.log"), recursive=True):
        with open(path, errors="replace") as handle:
            text += handle.read()
    return done.returncode, text


def run_fleet(spec, carry=True, pose_source="tf", tolerance=0.05, late_robot=None, late_by=0.0, base_port=18301,
              state_port=18399):
    """One run (ports: base_port + i for the robots, state_port for their reports; two runs at once need others)."""
    work = tempfile.mkdtemp(prefix="stand_in_fleet_")
    began = time.time()
    code, text = rostest(write_test(spec, work, carry, pose_source, tolerance, base_port, state_port, late_robot,
                                    late_by), [], work)
    found = parse_checker(text)
    found.update(passed=code == 0, wall=time.time() - began, log=text)
    return found


def run_sim(spec, command_model="protocol", carry=True, tolerance=0.05, mode="decentralized"):
    work = tempfile.mkdtemp(prefix="sim_command_path_")
    began = time.time()
    code, text = rostest(os.path.join(REPO, "test", "formation.test"),
                         ["scenario:=" + os.path.splitext(os.path.basename(spec))[0], "mode:=" + mode,
                          "command_model:=" + command_model, "command_carry:=" + ("true" if carry else "false"),
                          "tolerance:=%r" % tolerance], work)
    found = parse_checker(text)
    found.update(passed=code == 0, wall=time.time() - began, log=text)
    return found


def settled_error(found):
    """The largest max-error-after-settle_time over the events (inf when the checker printed none)."""
    errors = [e["error"] for e in found["events"]]
    return max(errors) if errors else float("inf")
