#!/usr/bin/python3
"""Benchmark (prints, never fails): the formation tests from randomly perturbed initial poses.

For each scenario, N copies of the spec with every initial pose perturbed uniformly by +-0.3 m in x and y and
+-0.3 rad in heading run through test/formation.test (the same checker and tolerances as the system tests); a run
succeeds when the test passes. A perturbed start is checked against the scenario's world and the other robots: a
robot whose disc would lie within --gap of a wall or box, whose way from its nominal start to the perturbed one
crosses an obstacle (so it stays in the room), or whose centre is within 2 r + --gap of another robot's is drawn
again. Scenarios whose spec has a world (the room scenarios) and cross3 run each copy twice, with the sonar safety
layer (safety:=true) and without it (safety:=false); the others once, with the layer (formation.test's default).

Per scenario and safety setting it prints the success rate, the runs with collisions and the total collisions,
the min centre distance, each event's convergence time (the checker's "below tolerance X s after the event") and
each robot's safety layer intervention time, then a table of the safety settings side by side. Every run is also
appended to OUT/results.jsonl; --report OUT/results.jsonl prints the tables of a (partial) earlier benchmark
without running anything. Needs a built workspace with devel/setup.bash sourced.

  bench/perturbation_benchmark.py --runs 20 --mode decentralized
  bench/perturbation_benchmark.py --runs 1 --scenarios room_track3 cross3      (smoke check)
"""
import argparse
import concurrent.futures
import glob
import json
import math
import os
import random
import re
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ElementTree

import yaml

REPO = os.path.abspath(os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..", ".."))
SCENARIO_DIR = os.path.join(REPO, "scenarios")
FIXTURE_DIR = os.path.join(REPO, "src", "formation_control", "test", "fixtures")
WORLD_DIR = os.path.join(REPO, "src", "amigobot_sim", "config", "worlds")
OLD_SCENARIOS = ["line2", "switch3", "turn5", "wedge3"]
# Compared with and without the safety layer besides the scenarios with a world (the crossing line of scenarios/).
SAFETY_COMPARED = ["cross3"]
ROBOT_RADIUS = 0.18  # m, formation_design::AMIGOBOT_RADIUS (the simulator's collision disc)
MIN_DISTANCE = 0.41  # m, formation.test's min_distance (centres closer fail the test)


def room_scenarios():
    """The specs of scenarios/ that name a world (scenario.world), sorted."""
    names = []
    for path in sorted(glob.glob(os.path.join(SCENARIO_DIR, "*.yaml"))):
        try:
            with open(path) as f:
                spec = yaml.safe_load(f) or {}
        except (OSError, yaml.YAMLError):
            continue
        if isinstance(spec, dict) and (spec.get("scenario") or {}).get("world"):
            names.append(os.path.splitext(os.path.basename(path))[0])
    return names


def spec_path(name):
    """A scenario name (scenarios/ first, then formation_control's test/fixtures) or a spec file path."""
    if name.endswith(".yaml") or os.sep in name:
        return os.path.abspath(name)
    for directory in (SCENARIO_DIR, FIXTURE_DIR):
        path = os.path.join(directory, name + ".yaml")
        if os.path.exists(path):
            return path
    raise SystemExit("no spec '%s' in %s or %s" % (name, SCENARIO_DIR, FIXTURE_DIR))


# ---- the world: walls and boxes of an amigobot_sim shapes file, as rectangles (docs/simulator.md, "Worlds") ----

def world_path(world, spec_dir):
    """amigobot_sim's rule (resolveWorldPath): a name without '/' and '.yaml' is config/worlds/<name>.yaml, anything
    else a path, a relative one relative to the spec's directory."""
    if "/" not in world and not world.endswith(".yaml"):
        path = os.path.join(WORLD_DIR, world + ".yaml")
        if not os.path.exists(path):
            try:
                package = subprocess.run(["rospack", "find", "amigobot_sim"], stdout=subprocess.PIPE,
                                         stderr=subprocess.DEVNULL, text=True).stdout.strip()
            except OSError:
                package = ""
            if package:
                path = os.path.join(package, "config", "worlds", world + ".yaml")
        return path
    return world if os.path.isabs(world) else os.path.normpath(os.path.join(spec_dir, world))


def load_world(spec, spec_dir):
    """Rectangles (cx, cy, half x, half y, yaw) of the spec's world; [] for no world, None when not checkable."""
    world = (spec.get("scenario") or {}).get("world")
    if not world:
        return []
    path = world_path(world, spec_dir)
    with open(path) as f:
        shapes = yaml.safe_load(f) or {}
    if "image" in shapes:
        print("warning: %s is an image world: perturbed starts are checked against the other robots only" % path,
              file=sys.stderr)
        return None
    rects = []
    for x0, y0, x1, y1, thickness in shapes.get("walls") or []:
        rects.append((0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * math.hypot(x1 - x0, y1 - y0), 0.5 * thickness,
                      math.atan2(y1 - y0, x1 - x0)))
    for x, y, size_x, size_y, yaw in shapes.get("boxes") or []:
        rects.append((x, y, 0.5 * size_x, 0.5 * size_y, yaw))
    return rects


def clearance(x, y, rects):
    """Distance [m] from (x, y) to the nearest rectangle (0 inside one; +inf without any)."""
    best = math.inf
    for cx, cy, hx, hy, yaw in rects:
        c, s = math.cos(yaw), math.sin(yaw)
        lx = c * (x - cx) + s * (y - cy)
        ly = -s * (x - cx) + c * (y - cy)
        best = min(best, math.hypot(max(abs(lx) - hx, 0.0), max(abs(ly) - hy, 0.0)))
    return best


def start_problem(pose, nominal, placed, rects, gap):
    """Why a perturbed start is not acceptable, or None."""
    x, y = pose[0], pose[1]
    if rects:
        if clearance(x, y, rects) < ROBOT_RADIUS + gap:
            return "wall"
        # The way from the nominal start must not cross an obstacle: the robot stays in the nominal start's room.
        steps = max(1, int(math.ceil(math.hypot(x - nominal[0], y - nominal[1]) / 0.01)))
        for k in range(1, steps):
            f = float(k) / steps
            if clearance(nominal[0] + f * (x - nominal[0]), nominal[1] + f * (y - nominal[1]), rects) <= 0.0:
                return "outside"
    for other in placed:
        if math.hypot(x - other[0], y - other[1]) < 2.0 * ROBOT_RADIUS + gap:
            return "robot"
    return None


def perturbed_spec(path, rng, position, heading, out_dir, tag, gap=0.05, redrawn=None):
    with open(path) as f:
        spec = yaml.safe_load(f)
    spec_dir = os.path.dirname(os.path.abspath(path))
    rects = load_world(spec, spec_dir)
    poses = spec["scenario"]["initial_poses"]
    placed = []
    for p in poses:
        for attempt in range(10000):
            q = [p[0] + rng.uniform(-position, position), p[1] + rng.uniform(-position, position),
                 p[2] + rng.uniform(-heading, heading)]
            problem = start_problem(q, p, placed, rects, gap)
            if problem is None:
                break
            if redrawn is not None:
                redrawn[problem] = redrawn.get(problem, 0) + 1
        else:
            raise SystemExit("%s: no acceptable perturbed start for %s after 10000 draws" % (path, p))
        placed.append(q)
    spec["scenario"]["initial_poses"] = placed
    # The copy lives elsewhere: paths relative to the spec's directory become absolute.
    world = spec["scenario"].get("world")
    if world and ("/" in world or world.endswith(".yaml")) and not os.path.isabs(world):
        spec["scenario"]["world"] = os.path.normpath(os.path.join(spec_dir, world))
    observer = spec.get("observer") or {}
    if isinstance(observer, dict) and observer.get("file") and not os.path.isabs(observer["file"]):
        observer["file"] = os.path.normpath(os.path.join(spec_dir, observer["file"]))
    out = os.path.join(out_dir, "%s_%s.yaml" % (spec["name"], tag))
    with open(out, "w") as f:
        yaml.safe_dump(spec, f, default_flow_style=None)
    return out


# ---- the checker's report (formation_checker.cpp, checkFormation) ----

ANSI = re.compile(r"\x1b\[[0-9;]*[A-Za-z]")
NUMBER = r"([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?inf|nan)"
HEADER = re.compile(r"formation check '([^']*)': (\d+) windows, tolerance " + NUMBER + r", settle_time " + NUMBER)
SAFETY = re.compile(r"safety layer intervention time:(.*)")
SAFETY_ROBOT = re.compile(r"(\S+) (?:\(no layer\)|" + NUMBER + r" s)")
EVENT = re.compile(r"event (\d+) at t = " + NUMBER + r" s, shape '([^']*)': below tolerance " + NUMBER +
                   r" s after the event, max error after settle_time " + NUMBER + r" \((\d+) samples\)")
DISTANCE = re.compile(r"min centre distance " + NUMBER + r" m, collisions (\d+)")
SPURIOUS = re.compile(r"controller stops without a disturbance \(loop did not keep up\): (\d+)")
WALL = re.compile(r"closest approach to a wall or box " + NUMBER + r" m")
EXPECTING = re.compile(r"expecting a collision: collisions (\d+), min centre distance " + NUMBER)
FINAL = re.compile(r"final formation error " + NUMBER)


def parse_checker(text):
    """The checker's numbers from a rostest output or log text; None when its report is not there."""
    text = ANSI.sub("", text)
    header = None
    for m in HEADER.finditer(text):
        header = m  # the last report (a log may hold the console's copy as well)
    if header is None:
        return None
    text = text[header.start():]
    report = {"tolerance": float(header.group(3)), "settle_time": float(header.group(4)), "events": [],
              "intervention": {}, "collisions": None, "min_distance": None, "spurious_stops": None,
              "wall_distance": None, "final_error": None}
    m = FINAL.search(text)
    if m:
        report["final_error"] = float(m.group(1))
    m = SPURIOUS.search(text)
    if m:
        report["spurious_stops"] = int(m.group(1))
    m = WALL.search(text)
    if m:
        report["wall_distance"] = float(m.group(1))
    m = SAFETY.search(text)
    if m:
        for robot in SAFETY_ROBOT.finditer(m.group(1)):
            report["intervention"][robot.group(1)] = None if robot.group(2) is None else float(robot.group(2))
    seen = set()
    for m in EVENT.finditer(text):
        k = int(m.group(1))
        if k in seen:
            break
        seen.add(k)
        report["events"].append({"k": k, "t": float(m.group(2)), "shape": m.group(3), "converged_after": float(
            m.group(4)), "max_error_settled": float(m.group(5)), "samples": int(m.group(6))})
    m = DISTANCE.search(text) or None
    if m:
        report["min_distance"], report["collisions"] = float(m.group(1)), int(m.group(2))
    else:
        m = EXPECTING.search(text)
        if m:
            report["collisions"], report["min_distance"] = int(m.group(1)), float(m.group(2))
    return report


def checker_report(stdout, log_dir):
    """From rostest --text's output (the test node's console), else from the run's log files."""
    report = parse_checker(stdout)
    if report is not None:
        return report, "stdout"
    for path in sorted(glob.glob(os.path.join(log_dir, "**", "*"), recursive=True)):
        if not os.path.isfile(path):
            continue
        try:
            with open(path, errors="replace") as f:
                report = parse_checker(f.read())
        except OSError:
            continue
        if report is not None:
            return report, os.path.relpath(path, log_dir)
    return None, None


# ---- running ----

def test_verdict(results_dir, stdout):
    """(passed, reason) of the test node: rostest --text exits 0 whatever the test did ("overall test result is not
    accurate when --text is enabled"), so the verdict is the node's gtest XML, else its console summary."""
    for path in sorted(glob.glob(os.path.join(results_dir, "**", "rosunit-*.xml"), recursive=True)):
        try:
            root = ElementTree.parse(path).getroot()
        except (OSError, ElementTree.ParseError):
            continue
        tests = int(root.get("tests", "0"))
        bad = int(root.get("failures", "0")) + int(root.get("errors", "0"))
        reasons = [" ".join((f.get("message") or f.text or "").split("\n")[1:2]).strip()
                   for f in root.iter() if f.tag in ("failure", "error")]
        return tests > 0 and bad == 0, "; ".join(r for r in reasons if r)
    text = ANSI.sub("", stdout)
    if re.search(r"\[  FAILED  \]", text):
        return False, "gtest failed (no XML)"
    if re.search(r"\[  PASSED  \] [1-9]", text):
        return True, ""
    return False, "no test result"


def stop(proc):
    """Ends a rostest (its own process group: roslaunch, master and nodes) and returns its output."""
    os.killpg(proc.pid, signal.SIGINT)
    try:
        return proc.communicate(timeout=20)[0] or ""
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        return proc.communicate()[0] or ""


def interrupt(signum, frame):
    raise KeyboardInterrupt


def run_test(name, path, safety, args, tag):
    run_dir = os.path.join(args.out, "runs", "%s_%s_%s" % (name, tag, "safe" if safety else "unsafe"))
    os.makedirs(run_dir, exist_ok=True)
    cmd = ["rostest", "--text", "--package=formation_control",
           "--pkgdir=" + os.path.join(REPO, "src", "formation_control"),
           "--results-base-dir=" + os.path.join(run_dir, "test_results"),
           os.path.join(REPO, "test", "formation.test"),
           "scenario:=" + name, "spec:=" + path, "mode:=" + args.mode,
           "rate_factor:=%g" % args.rate_factor, "safety:=%s" % ("true" if safety else "false")]
    if args.tolerance:
        cmd.append("tolerance:=%g" % args.tolerance)
    if args.design_dir:
        cmd.append("design:=" + os.path.join(args.design_dir, name + ".yaml"))
    env = dict(os.environ, ROS_LOG_DIR=os.path.join(run_dir, "log"))
    start = time.time()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env,
                            start_new_session=True)
    try:
        stdout, _ = proc.communicate(timeout=args.run_timeout)
        returncode = proc.returncode
    except subprocess.TimeoutExpired:
        stdout = stop(proc) + "\n[benchmark: stopped after %g s wall]\n" % args.run_timeout
        returncode = None
    except KeyboardInterrupt:
        stop(proc)
        raise
    with open(os.path.join(run_dir, "rostest.log"), "w") as f:
        f.write(" ".join(cmd) + "\n" + stdout)
    report, source = checker_report(stdout, os.path.join(run_dir, "log"))
    passed, reason = test_verdict(os.path.join(run_dir, "test_results"), stdout)
    if returncode != 0:
        passed, reason = False, reason or ("rostest exit code %s" % returncode)
    found = re.findall(r"(min centre distance.*|max error after settle_time [^ ]+)", ANSI.sub("", stdout))
    return {"scenario": name, "run": int(tag), "safety": safety, "ok": passed, "reason": reason,
            "returncode": returncode,
            "wall": time.time() - start, "spec": path, "report": report, "report_from": source,
            "detail": " | ".join(m.strip() for m in found)}


def fmt(values, digits=1):
    """'mean / max' of the values, '-' without any."""
    values = [v for v in values if v is not None and not math.isnan(v)]
    if not values:
        return "-"
    return "%.*f / %.*f" % (digits, sum(values) / len(values), digits, max(values))


def stats(results):
    """Rows (label, text) of one scenario and safety setting."""
    runs = len(results)
    passed = sum(r["ok"] for r in results)
    reports = [r["report"] for r in results if r["report"]]
    collisions = [rep["collisions"] for rep in reports if rep["collisions"] is not None]
    distances = [rep["min_distance"] for rep in reports if rep["min_distance"] is not None]
    rows = [("success (test passed)", "%d / %d = %.0f %%" % (passed, runs, 100.0 * passed / runs if runs else 0.0)),
            ("runs with collisions", "%d" % sum(c > 0 for c in collisions)),
            ("collisions (total)", "%d" % sum(collisions)),
            ("runs with centres <= %.2f m" % MIN_DISTANCE, "%d" % sum(d <= MIN_DISTANCE for d in distances)),
            ("min centre distance [m] min / mean",
             "%.3f / %.3f" % (min(distances), sum(distances) / len(distances)) if distances else "-")]
    walls = [rep.get("wall_distance") for rep in reports if rep.get("wall_distance") not in (None, math.inf)]
    if walls:
        rows.append(("closest wall approach [m] min (tracked to 0.2)", "%.3f" % min(walls)))
    events = sorted({e["k"] for rep in reports for e in rep["events"]})
    for k in events:
        window = [e for rep in reports for e in rep["events"] if e["k"] == k]
        settled = sum(e["samples"] > 0 and e["max_error_settled"] < rep_tolerance(reports) for e in window)
        rows.append(("event %d ('%s') convergence [s] mean / max" % (k, window[0]["shape"]),
                     fmt([e["converged_after"] for e in window])))
        rows.append(("event %d within tolerance after settle_time" % k, "%d / %d" % (settled, len(window))))
    robots = []
    for rep in reports:
        robots += [robot for robot in rep["intervention"] if robot not in robots]
    for robot in robots:
        rows.append(("intervention %s [s] mean / max" % robot,
                     fmt([rep["intervention"].get(robot) for rep in reports], 2)))
    stopped = [r for r in results if r["report"] and r["report"].get("spurious_stops")]
    rows.append(("runs with spurious stops (loop behind) / failed",
                 "%d / %d" % (len(stopped), sum(not r["ok"] for r in stopped))))
    rows.append(("runs without the checker's report", "%d" % (runs - len(reports))))
    rows.append(("wall time [s] per run mean / max", fmt([r["wall"] for r in results])))
    return rows


def rep_tolerance(reports):
    return reports[0]["tolerance"] if reports else 0.05


def print_summary(all_results, args):
    by_key = {}
    for r in all_results:
        by_key.setdefault(r["scenario"], {}).setdefault(r["safety"], []).append(r)
    print("\n# perturbation benchmark: +-%.2f m, +-%.2f rad, mode %s, seed %d" %
          (args.position, args.heading, args.mode, args.seed))
    for name, settings in by_key.items():
        for safety in sorted(settings, reverse=True):
            results = settings[safety]
            passed = sum(r["ok"] for r in results)
            failures = [os.path.basename(r["spec"]) for r in results if not r["ok"]]
            label = name if len(settings) == 1 and safety else "%s %s" % (name, "safety" if safety else "unsafe")
            print("%-20s success %2d / %2d = %5.1f %%   (%.0f s wall)%s" %
                  (label, passed, len(results), 100.0 * passed / len(results), sum(r["wall"] for r in results),
                   ("  failed specs: " + " ".join(failures)) if failures else ""))
    for name, settings in by_key.items():
        columns = [(safety, stats(settings[safety])) for safety in (True, False) if safety in settings]
        labels = []
        for _, rows in columns:
            labels += [label for label, _ in rows if label not in labels]
        runs = max(len(v) for v in settings.values())
        print("\n%s (%d perturbed starts)%s" % (name, runs, "" if len(columns) > 1 else ", safety layer on only"))
        print("  %-50s" % "" + "".join("%-22s" % ("safety:=true" if s else "safety:=false") for s, _ in columns))
        for label in labels:
            cells = [dict(rows).get(label, "-") for _, rows in columns]
            print("  %-50s" % label + "".join("%-22s" % c for c in cells))


def main():
    rooms = room_scenarios()
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--scenarios", nargs="+", default=OLD_SCENARIOS + rooms + SAFETY_COMPARED,
                        help="names in scenarios/ or formation_control's test/fixtures, or spec paths")
    parser.add_argument("--safety", default="auto", choices=["auto", "both", "on", "off"],
                        help="auto: on and off for the scenarios with a world (%s) and %s, on for the others" %
                        (", ".join(rooms), ", ".join(SAFETY_COMPARED)))
    parser.add_argument("--mode", default="decentralized", choices=["decentralized", "centralized"])
    parser.add_argument("--position", type=float, default=0.3, help="+- m")
    parser.add_argument("--heading", type=float, default=0.3, help="+- rad")
    parser.add_argument("--gap", type=float, default=0.05,
                        help="[m] a perturbed start's least surface gap to walls and other robots (0.05: centres "
                             "0.41 m apart, formation.test's min_distance)")
    parser.add_argument("--tolerance", type=float, default=0.0,
                        help="[m, rad] formation.test's tolerance; 0: the test's default (0.05)")
    parser.add_argument("--rate-factor", type=float, default=0.0,
                        help="formation.test's rate_factor (sync mode: an upper bound; 0, the default: flat out)")
    parser.add_argument("--jobs", type=int, default=2, help="runs at once (sync mode: the results do not depend on "
                        "the machine's load)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", default="/tmp/formation_perturbation")
    parser.add_argument("--run-timeout", type=float, default=400.0, help="[s] wall per rostest before it is stopped")
    parser.add_argument("--design-dir", default="",
                        help="take DIR/<scenario>.yaml as the design (initial poses do not change it) "
                             "instead of designing each copy at launch")
    parser.add_argument("--report", metavar="RESULTS_JSONL", help="print the tables of an earlier (partial) run")
    args = parser.parse_args()
    if args.report:
        with open(args.report) as f:
            results = [json.loads(line) for line in f if line.strip()]
        for r in results:  # the checker's report again from the run's kept output (the parser may be newer)
            run_dir = os.path.join(os.path.dirname(os.path.abspath(args.report)), "runs", "%s_%02d_%s" % (
                r["scenario"], r["run"], "safe" if r["safety"] else "unsafe"))
            log = os.path.join(run_dir, "rostest.log")
            if os.path.exists(log):
                with open(log, errors="replace") as f:
                    stdout = f.read()
                r["report"] = checker_report(stdout, os.path.join(run_dir, "log"))[0]
                r["ok"], r["reason"] = test_verdict(os.path.join(run_dir, "test_results"), stdout)
                r["ok"] = r["ok"] and r.get("returncode") == 0
        print_summary(results, args)
        return 0
    os.makedirs(args.out, exist_ok=True)
    results_file = os.path.join(args.out, "results.jsonl")
    open(results_file, "w").close()
    rng = random.Random(args.seed)
    signal.signal(signal.SIGTERM, interrupt)  # kill PID: the runs so far are summarised too
    all_results = []
    # Every start is drawn first, in order (the same table whatever --jobs), then run --jobs at a time.
    planned = []
    redrawn_by_name = {}
    for name in args.scenarios:
        spec = spec_path(name)
        name = os.path.splitext(os.path.basename(spec))[0]
        compared = name in rooms or name in SAFETY_COMPARED
        settings = {"auto": [True, False] if compared else [True], "both": [True, False], "on": [True],
                    "off": [False]}[args.safety]
        redrawn = redrawn_by_name.setdefault(name, {})
        for run in range(args.runs):
            path = perturbed_spec(spec, rng, args.position, args.heading, args.out, "%02d" % run, args.gap, redrawn)
            for safety in settings:
                planned.append((name, path, safety, run, len(settings)))

    def report_one(result, run, settings_count):
        all_results.append(result)
        with open(results_file, "a") as f:
            f.write(json.dumps(result) + "\n")
        rep = result["report"] or {}
        conv = " ".join("%.1f" % e["converged_after"] for e in rep.get("events", []))
        interv = " ".join("%.1f" % v for v in rep.get("intervention", {}).values() if v is not None)
        print("%-8s run %2d%s: %s  %s%s%s%s" %
              (result["scenario"], run, "" if settings_count == 1 else (" safety" if result["safety"] else " unsafe"),
               "ok  " if result["ok"] else "FAIL", result["detail"][:200],
               ("  | converged after [s] " + conv) if conv else "",
               ("  | intervention [s] " + interv) if interv else "",
               ("  | " + result["reason"][:160]) if result["reason"] else ""), flush=True)

    try:
        with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
            futures = [(pool.submit(run_test, name, path, safety, args, "%02d" % run), run, count)
                       for name, path, safety, run, count in planned]
            for future, run, count in futures:
                report_one(future.result(), run, count)
        for name, redrawn in redrawn_by_name.items():
            if any(redrawn.values()):
                print("%-8s redrawn starts: %s" % (name, ", ".join("%s %d" % kv for kv in sorted(redrawn.items()))),
                      flush=True)
    except KeyboardInterrupt:
        print("\ninterrupted: the runs so far", flush=True)
    if all_results:
        print_summary(all_results, args)
    print("\nper run: %s" % results_file)
    return 0


if __name__ == "__main__":
    sys.exit(main())
