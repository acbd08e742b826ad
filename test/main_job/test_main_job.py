#!/usr/bin/python3
"""End-to-end test of the main job, shortened: runs `scripts/main_job.sh --short --no-build` into a temporary
results directory, then checks that every figure and rviz capture exists and is a real picture, and that the
numbers in summary.md are within the bounds of the system rostests (test/formation.test with
formation_control's formation_checker): final formation error below the 0.05 m/rad tolerance, no collision,
every command within the spec's limits, robots never on top of each other.

  /usr/bin/python3 test/main_job/test_main_job.py --junit build/test_results/main_job/main_job.xml [--keep DIR]

Writes a JUnit XML with one testcase per check and exits non-zero if any fails. The workspace it runs is
$MAIN_JOB_SETUP (default: devel/setup.bash of the repository, built by scripts/run_tests.sh).
"""

import argparse
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

REPO_ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
TOLERANCE = 0.05  # [m, rad] test/formation.test's default
TIME_LIMIT = 240.0  # [s] wall for the shortened job

# What --short runs (scripts/main_job.sh) and must therefore produce.
SHORT_RUNS = [("paper_section4", "centralized"), ("paper_section4", "decentralized"), ("switch3", "decentralized")]
FIGURES = ["fig2_trajectories_centralized.png", "fig3_trajectories_decentralized.png",
           "fig4_states_centralized.png", "fig5_states_decentralized.png",
           "fig6_snapshots_centralized.png", "fig7_snapshots_decentralized.png",
           "fig8_switch3_decentralized.png", "formation_error.png"]
CAPTURES = ["rviz_%s_%s.png" % run for run in SHORT_RUNS]


class Checks:
    """Collects named checks (each one JUnit testcase)."""

    def __init__(self):
        self.cases = []

    def check(self, name, ok, message="", seconds=0.0):
        self.cases.append((name, bool(ok), message, seconds))
        print("%s %s%s" % ("PASS" if ok else "FAIL", name, (": " + message) if message else ""))
        return ok

    def write_junit(self, path):
        failures = sum(1 for c in self.cases if not c[1])
        suite = ET.Element("testsuite", name="main_job", tests=str(len(self.cases)), failures=str(failures),
                           errors="0", time="%.3f" % sum(c[3] for c in self.cases))
        for name, ok, message, seconds in self.cases:
            case = ET.SubElement(suite, "testcase", classname="main_job", name=name, time="%.3f" % seconds)
            if not ok:
                ET.SubElement(case, "failure", message=message[:500]).text = message
            elif message:
                ET.SubElement(case, "system-out").text = message
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        ET.ElementTree(suite).write(path, encoding="utf-8", xml_declaration=True)


def png_problem(path, min_width=400, min_height=300):
    """None if `path` is a PNG picture with content, else what is wrong with it."""
    if not os.path.isfile(path):
        return "missing"
    with open(path, "rb") as stream:
        head = stream.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n":
        return "not a PNG"
    width, height = int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")
    if width < min_width or height < min_height:
        return "only %d x %d pixels" % (width, height)
    size = os.path.getsize(path)
    if size < 10000:
        return "only %d bytes" % size
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.image
    import numpy as np

    pixels = matplotlib.image.imread(path)[::3, ::3, :3]  # every 9th pixel is plenty
    # A drawing has many distinct colours; a blank or single-colour window has a handful.
    colours = len(np.unique((pixels * 255).astype(np.uint8).reshape(-1, 3), axis=0))
    if colours < 20:
        return "only %d distinct colours (blank?)" % colours
    return None


def parse_summary(path):
    """summary.md -> {scenario: {mode: {metric: text}}} from its per-scenario tables."""
    tables, scenario, modes = {}, None, None
    for line in open(path):
        line = line.rstrip("\n")
        heading = re.match(r"^## (\S+)\s*$", line)
        if heading:
            scenario, modes = heading.group(1), None
            continue
        if scenario and line.startswith("| metric |"):
            modes = [c.strip() for c in line.strip("|").split("|")[1:]]
            tables[scenario] = {mode: {} for mode in modes}
            continue
        if scenario and modes and line.startswith("|") and not line.startswith("|---"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            for mode, value in zip(modes, cells[1:]):
                tables[scenario][mode][cells[0]] = value
    return tables


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return float("nan")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--junit", required=True, help="JUnit XML output")
    parser.add_argument("--keep", help="results directory to keep (default: a temporary one, removed)")
    args = parser.parse_args()
    checks = Checks()
    results = os.path.abspath(args.keep) if args.keep else tempfile.mkdtemp(prefix="main_job_test.")
    env = dict(os.environ)
    env["PATH"] = "/usr/bin:/bin:/usr/sbin:/sbin:" + env.get("PATH", "")
    start = time.time()
    try:
        proc = subprocess.run(["bash", os.path.join(REPO_ROOT, "scripts", "main_job.sh"), "--short", "--no-build",
                               "--results", results], cwd=REPO_ROOT, env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, timeout=TIME_LIMIT, universal_newlines=True)
        output, rc = proc.stdout, proc.returncode
    except subprocess.TimeoutExpired as error:
        output, rc = (error.stdout or b"").decode() if isinstance(error.stdout, bytes) else (error.stdout or ""), -1
        output += "\n(timed out after %.0f s)" % TIME_LIMIT
    wall = time.time() - start
    sys.stdout.write(output)
    checks.check("main_job_short_runs", rc == 0, "exit %d after %.1f s wall%s" %
                 (rc, wall, "" if rc == 0 else ": " + output[-1500:]), wall)
    progress = re.findall(r"^\[(\d+)/(\d+)\] ", output, re.M)
    checks.check("progress_lines", len(progress) >= len(SHORT_RUNS) + 2,
                 "%d progress lines ([k/N] ...)" % len(progress))

    for name in FIGURES + CAPTURES:
        problem = png_problem(os.path.join(results, name))
        checks.check("png_" + os.path.splitext(name)[0], problem is None, problem or "ok")

    summary = os.path.join(results, "summary.md")
    tables = parse_summary(summary) if os.path.isfile(summary) else {}
    checks.check("summary_exists", bool(tables), summary)
    text = open(summary).read() if os.path.isfile(summary) else ""
    checks.check("summary_has_design_reports", "## Design reports" in text and "### paper_section4" in text and
                 "### switch3" in text)
    for scenario, mode in SHORT_RUNS:
        row = tables.get(scenario, {}).get(mode)
        prefix = "%s_%s_" % (scenario, mode)
        if not checks.check(prefix + "in_summary", row is not None, "column %s of table %s" % (mode, scenario)):
            continue
        final = number(row.get("final formation error [m, rad]"))
        checks.check(prefix + "final_formation_error", final < TOLERANCE, "%.4f < %.2f" % (final, TOLERANCE))
        last = number(row.get("formation error over the last 1 s [m, rad]"))
        checks.check(prefix + "formation_error_last_second", last < TOLERANCE, "%.4f < %.2f" % (last, TOLERANCE))
        conv = number(row.get("max convergence time [s]"))
        checks.check(prefix + "converged", math.isfinite(conv) and conv > 0.0, "%.2f s" % conv)
        collisions = number(row.get("collisions"))
        checks.check(prefix + "no_collision", collisions == 0, "%s collisions" % row.get("collisions"))
        distance = number(row.get("min distance between robots [m]"))
        checks.check(prefix + "min_distance", distance > 0.0, "%.3f m" % distance)
        violations = number(row.get("commands above the limits"))
        v, v_max = number(row.get("peak linear speed sent [m/s]")), number(row.get("linear speed limit [m/s]"))
        w, w_max = number(row.get("peak angular speed sent [rad/s]")), number(row.get("angular speed limit [rad/s]"))
        checks.check(prefix + "inputs_within_limits", violations == 0 and 0.0 < v <= v_max * (1 + 1e-6) and
                     w <= w_max * (1 + 1e-6), "%s above; |v| %.3f <= %.3f m/s, |omega| %.3f <= %.3f rad/s" %
                     (row.get("commands above the limits"), v, v_max, w, w_max))
        if mode == "decentralized":
            observer = number(row.get("observer error final [m, rad]"))
            checks.check(prefix + "observer_error_final", observer < TOLERANCE, "%.6f < %.2f" % (observer, TOLERANCE))
    paper = tables.get("paper_section4", {})
    if "centralized" in paper and "decentralized" in paper:
        # The paper's claim: the observers reproduce the centralized law once they have converged, so both reach
        # the formation; with an exact design the decentralized run is the slower one only by the observers.
        c = number(paper["centralized"].get("max convergence time [s]"))
        d = number(paper["decentralized"].get("max convergence time [s]"))
        checks.check("paper_section4_both_converge_within_the_run", c < 20.0 and d < 20.0,
                     "centralized %.2f s, decentralized %.2f s" % (c, d))
    checks.write_junit(args.junit)
    failed = sum(1 for c in checks.cases if not c[1])
    print("main_job test: %d checks, %d failed, %.1f s wall (results in %s)" % (len(checks.cases), failed, wall, results))
    if not args.keep and failed == 0:
        shutil.rmtree(results, ignore_errors=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
