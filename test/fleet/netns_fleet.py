#!/usr/bin/env python3
"""The stand-in fleet with every robot's part on its own machine (docs/deployment.md, "Testing a fleet").

Each robot machine is a Linux network namespace with one veth link to a bridge on this (the central) machine,
a private address (10.231.0.1x/24), an sshd of its own and the robot itself (an amigobot_emulator on the
namespace's 127.0.0.1:18101, as a serial adapter would be local to the robot's laptop). fleet_launch runs here
with a fleet file whose robots name those addresses, so roslaunch starts each robot's driver, controller and
safety layer over ssh through scripts/robot_env.sh, and every message between the central machine and the robots
crosses the links (TCPROS, the real transport). Where the kernel has sch_netem, each link gets delay, jitter and
loss (tc netem); where it has not, a token bucket limits each link's rate (tc tbf; real queueing, no loss) and the
script says so. Judged like test/fleet/fleet.test: formation_checker from the emulators' true states, then Ctrl-C
(fleet_shutdown_check). Every namespace, link, bridge and process it makes is removed at the end, also on failure
or SIGTERM; leftovers of an earlier, killed run are removed first.

    sudo /usr/bin/python3 test/fleet/netns_fleet.py [--junit FILE] [--keep-logs DIR]

Needs root, iproute2, openssh-server (sshd, ssh-keygen), python3-paramiko and a built workspace.
"""
import argparse
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, "..", ".."))
SPEC = os.path.join(HERE, "diamond4.yaml")
ROBOTS = ["robot1", "robot2", "robot3", "robot4"]
START_POSES = ["0.3,0.2,0.1", "-0.7,0.9,-0.2", "-1.0,-0.5,0.3", "-1.9,0.2,0.0"]
PREFIX = "fleetnet"
BRIDGE = PREFIX + "br0"
SUBNET = "10.231.0"
CENTRAL = SUBNET + ".1"
MASTER_PORT = 11411
STATE_PORT = 18200
EMULATOR_PORT = 18101
NETEM = "delay 20ms 10ms loss 2%"  # per direction: 40 ms round trip, jitter, 2 % of packets lost
TBF = "rate 2mbit burst 32kbit latency 200ms"


def robot_address(index):
    return "%s.%d" % (SUBNET, 11 + index)


def namespace(index):
    return "%s_%d" % (PREFIX, index + 1)


def run(command, check=True, **kwargs):
    return subprocess.run(command, check=check, capture_output=True, text=True, **kwargs)


class Fleet:
    def __init__(self, work, logs):
        self.work = work
        self.logs = logs
        self.processes = []
        self.link_shaping = ""

    def start(self, name, command, env=None, netns=None):
        if netns:
            command = ["ip", "netns", "exec", netns] + command
        log = open(os.path.join(self.logs, name + ".log"), "w")
        process = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True)
        self.processes.append((name, process, log))
        return process

    # -- the network ------------------------------------------------------------------------------------------
    def remove_network(self):
        listed = run(["ip", "netns", "list"], check=False).stdout.split()
        for name in listed:
            if name.startswith(PREFIX + "_"):
                # Processes left in it (an earlier run killed hard) go first, or the namespace lingers.
                pids = run(["ip", "netns", "pids", name], check=False).stdout.split()
                for pid in pids:
                    try:
                        os.kill(int(pid), signal.SIGKILL)
                    except (ProcessLookupError, ValueError):
                        pass
                run(["ip", "netns", "del", name], check=False)
        run(["ip", "link", "del", BRIDGE], check=False)
        for index in range(len(ROBOTS)):
            run(["ip", "link", "del", "%sv%d" % (PREFIX, index + 1)], check=False)

    def make_network(self):
        run(["ip", "link", "add", BRIDGE, "type", "bridge"])
        run(["ip", "addr", "add", CENTRAL + "/24", "dev", BRIDGE])
        run(["ip", "link", "set", BRIDGE, "up"])
        netem = run(["ip", "link", "add", PREFIX + "probe", "type", "dummy"], check=False).returncode == 0 and run(
            ["tc", "qdisc", "add", "dev", PREFIX + "probe", "root", "netem", "delay", "1ms"], check=False
        ).returncode == 0
        run(["ip", "link", "del", PREFIX + "probe"], check=False)
        shaping = ("netem " + NETEM) if netem else ("tbf " + TBF)
        self.link_shaping = shaping + ("" if netem else " (this kernel has no sch_netem: no delay or loss)")
        for index in range(len(ROBOTS)):
            ns, outside = namespace(index), "%sv%d" % (PREFIX, index + 1)
            run(["ip", "netns", "add", ns])
            run(["ip", "link", "add", outside, "type", "veth", "peer", "name", "eth0", "netns", ns])
            run(["ip", "link", "set", outside, "master", BRIDGE])
            run(["ip", "link", "set", outside, "up"])
            inside = ["ip", "netns", "exec", ns]
            run(inside + ["ip", "addr", "add", robot_address(index) + "/24", "dev", "eth0"])
            run(inside + ["ip", "link", "set", "eth0", "up"])
            run(inside + ["ip", "link", "set", "lo", "up"])
            # Both directions of the robot's link: towards the robot, and from it.
            run(["tc", "qdisc", "add", "dev", outside, "root"] + shaping.split())
            run(inside + ["tc", "qdisc", "add", "dev", "eth0", "root"] + shaping.split())

    # -- ssh: one sshd per robot machine, a client identity the central machine's roslaunch uses ---------------
    def make_ssh(self):
        home = os.path.join(self.work, "home")
        ssh_dir = os.path.join(home, ".ssh")
        os.makedirs(ssh_dir, mode=0o700)
        run(["ssh-keygen", "-q", "-t", "ed25519", "-N", "", "-f", os.path.join(ssh_dir, "id_ed25519")])
        shutil.copy(os.path.join(ssh_dir, "id_ed25519.pub"), os.path.join(self.work, "authorized_keys"))
        os.makedirs("/run/sshd", exist_ok=True)  # sshd's privilege separation directory
        known_hosts = []
        for index in range(len(ROBOTS)):
            host_key = os.path.join(self.work, "host_key_%d" % index)
            run(["ssh-keygen", "-q", "-t", "ed25519", "-N", "", "-f", host_key])
            with open(host_key + ".pub") as handle:
                key_type, key = handle.read().split()[:2]
            known_hosts.append("%s %s %s\n" % (robot_address(index), key_type, key))
            config = os.path.join(self.work, "sshd_config_%d" % index)
            with open(config, "w") as handle:
                handle.write("ListenAddress %s\nPort 22\nHostKey %s\nPidFile %s\nAuthorizedKeysFile %s\n"
                             "PermitRootLogin prohibit-password\nPasswordAuthentication no\nUsePAM no\n"
                             "StrictModes no\nAcceptEnv LANG\n"
                             % (robot_address(index), host_key, os.path.join(self.work, "sshd_%d.pid" % index),
                                os.path.join(self.work, "authorized_keys")))
            self.start("sshd_%s" % ROBOTS[index], ["/usr/sbin/sshd", "-D", "-e", "-f", config], netns=namespace(index))
        with open(os.path.join(ssh_dir, "known_hosts"), "w") as handle:
            handle.writelines(known_hosts)
        return home

    def stop_all(self):
        for name, process, log in reversed(self.processes):
            if process.poll() is None:
                try:
                    os.killpg(process.pid, signal.SIGINT if name.startswith("fleet_launch") else signal.SIGTERM)
                except ProcessLookupError:
                    pass
        deadline = time.time() + 20.0
        for name, process, log in reversed(self.processes):
            try:
                process.wait(timeout=max(0.1, deadline - time.time()))
            except subprocess.TimeoutExpired:
                try:
                    os.killpg(process.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                process.wait()
            log.close()


def wait_for_port(netns, address, port, timeout):
    """True once something accepts TCP connections on address:port inside netns."""
    probe = "import socket; socket.create_connection(('%s', %d), 1).close()" % (address, port)
    give_up = time.time() + timeout
    while time.time() < give_up:
        if run(["ip", "netns", "exec", netns, "/usr/bin/python3", "-c", probe], check=False).returncode == 0:
            return True
        time.sleep(0.2)
    return False


def write_junit(path, cases):
    failures = sum(1 for c in cases if c[1] is not None)
    suite = ET.Element("testsuite", name="fleet_netns", tests=str(len(cases)), failures=str(failures), errors="0")
    for name, failure, seconds in cases:
        case = ET.SubElement(suite, "testcase", classname="fleet_netns", name=name, time="%.3f" % seconds)
        if failure is not None:
            ET.SubElement(case, "failure", message=failure[:400]).text = failure
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    ET.ElementTree(suite).write(path, encoding="utf-8", xml_declaration=True)


def fleet_file(path):
    lines = ["# Written by test/fleet/netns_fleet.py: each robot on its own machine (a network namespace).\n",
             "name: netns4\n", "pose_source: pose_topic\n", 'pose_topic_pattern: "{robot}/true_pose"\n',
             "master: {address: %s, port: %d}\n" % (CENTRAL, MASTER_PORT),
             "env_loader: %s\n" % os.path.join(REPO, "scripts", "robot_env.sh"), "robots:\n"]
    for index, robot in enumerate(ROBOTS):
        lines.append('  - {name: %s, port: "127.0.0.1:%d", subtype: amigo-sh, machine: %s}\n'
                     % (robot, EMULATOR_PORT, robot_address(index)))
    with open(path, "w") as handle:
        handle.writelines(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--junit", default="")
    parser.add_argument("--keep-logs", default="")
    args = parser.parse_args()
    cases = []
    if os.geteuid() != 0 or not shutil.which("sshd") or not shutil.which("ip"):
        message = "needs root, sshd and iproute2 (scripts/install_deps.sh installs them)"
        print("netns_fleet: " + message)
        if args.junit:
            write_junit(args.junit, [("setup", message, 0.0)])
        return 1

    # SIGTERM (ctest's timeout, a person) must still clean up.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    work = tempfile.mkdtemp(prefix="netns_fleet_")
    logs = args.keep_logs or os.path.join(work, "logs")
    os.makedirs(logs, exist_ok=True)
    fleet = Fleet(work, logs)
    results = os.path.join(work, "results")
    started = time.time()
    try:
        fleet.remove_network()
        fleet.make_network()
        home = fleet.make_ssh()
        print("netns_fleet: %d robot machines %s..%s, links: %s"
              % (len(ROBOTS), robot_address(0), robot_address(len(ROBOTS) - 1), fleet.link_shaping))
        env = dict(os.environ, ROS_MASTER_URI="http://%s:%d" % (CENTRAL, MASTER_PORT), ROS_IP=CENTRAL,
                   ROS_HOME=os.path.join(work, "ros_home"))
        env.pop("ROS_HOSTNAME", None)
        design = os.path.join(work, "diamond4.design.yaml")
        run(["rosrun", "observer_design", "design_formation", SPEC, "-o", design], env=env)
        fleet.start("roscore", ["roscore", "-p", str(MASTER_PORT)], env=env)
        for index, robot in enumerate(ROBOTS):
            fleet.start("emulator_" + robot, [
                os.path.join(REPO, "devel", "lib", "amigobot_driver", "amigobot_emulator"), "--tcp",
                str(EMULATOR_PORT), "--name", robot, "--start", START_POSES[index], "--report-state",
                "%s:%d" % (CENTRAL, STATE_PORT), "--quiet"], netns=namespace(index))
        for index in range(len(ROBOTS)):
            if not wait_for_port(namespace(index), robot_address(index), 22, 10.0):
                raise RuntimeError("the sshd of %s did not start (see %s)" % (ROBOTS[index], logs))
            if not wait_for_port(namespace(index), "127.0.0.1", EMULATOR_PORT, 10.0):
                raise RuntimeError("the emulator of %s did not start" % ROBOTS[index])
        time.sleep(2.0)  # roscore up
        fleet.start("emulator_state_bridge", [
            "rosrun", "amigobot_driver", "emulator_state_bridge", "_robots:=[%s]" % ",".join(ROBOTS),
            "_port:=%d" % STATE_PORT], env=env)
        fleet_yaml = os.path.join(work, "netns4.yaml")
        fleet_file(fleet_yaml)
        pid_file = os.path.join(work, "fleet.pid")
        fleet.start("fleet_launch", ["rosrun", "formation_control", "fleet_launch", fleet_yaml, SPEC,
                                     "--pid=" + pid_file], env=dict(env, HOME=home))
        cases.append(("setup", None, time.time() - started))

        for name, node, extra in (
                ("formation", "formation_checker", ["_design:=" + design, "_check_true_speeds:=true",
                                                    "_start_timeout:=90"]),
                ("ctrl_c", "fleet_shutdown_check", ["_robots:=[%s]" % ",".join(ROBOTS), "_pid_file:=" + pid_file])):
            began = time.time()
            xml = os.path.join(results, name + ".xml")
            done = subprocess.run(["rosrun", "formation_control", node, "--gtest_output=xml:" + xml,
                                   "__name:=netns_" + name] + extra, env=env, capture_output=True, text=True,
                                  timeout=240)
            with open(os.path.join(logs, name + ".log"), "w") as handle:
                handle.write(done.stdout + done.stderr)
            summary = [line for line in done.stdout.splitlines()
                       if line.startswith(("formation check", "  event", "  min centre", "Ctrl-C"))]
            print("\n".join(summary))
            failure = None if done.returncode == 0 else "%s failed (exit %d):\n%s" % (
                node, done.returncode, "\n".join(done.stdout.splitlines()[-40:]))
            cases.append((name, failure, time.time() - began))
    except (RuntimeError, subprocess.CalledProcessError, subprocess.TimeoutExpired, OSError) as error:
        detail = getattr(error, "stderr", "") or ""
        cases.append(("setup" if not cases else "run", "%s %s" % (error, detail), time.time() - started))
    finally:
        began = time.time()
        fleet.stop_all()
        fleet.remove_network()
        left = [n for n in run(["ip", "netns", "list"], check=False).stdout.split() if n.startswith(PREFIX)]
        if run(["ip", "link", "show", BRIDGE], check=False).returncode == 0:
            left.append(BRIDGE)
        cases.append(("cleanup", ("left behind: " + ", ".join(left)) if left else None, time.time() - began))
        if not args.keep_logs:
            shutil.rmtree(work, ignore_errors=True)
    for name, failure, seconds in cases:
        print("netns_fleet: %-9s %s (%.1f s)%s" % (name, "ok" if failure is None else "FAILED", seconds,
                                                   "" if failure is None else "\n" + failure))
    if args.junit:
        write_junit(args.junit, cases)
    return 0 if all(failure is None for _, failure, _ in cases) else 1


if __name__ == "__main__":
    sys.exit(main())
