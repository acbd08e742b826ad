#!/usr/bin/python3
"""End-to-end test of the main job, shortened: runs `scripts/main_job.sh --short --no-build` into a temporary
results directory, then checks that every figure and rviz capture exists and is a real picture, that the track
run's animation is a GIF of more than 10 frames and under 5 MB, and that the numbers in summary.json are within
the bounds of the system rostests (test/formation.test with formation_control's formation_checker): final
formation error below the 0.05 m/rad tolerance, no collision, every command within the spec's limits, robots never
overlapping (centres farther apart than their diameter).

  /usr/bin/python3 test/main_job/test_main_job.py --junit build/test_results/main_job/main_job.xml [--keep DIR]

Writes a JUnit XML with one testcase per check and exits non-zero if any fails. The workspace it runs is
$MAIN_JOB_SETUP (default: devel/setup.bash of the repository, built by scripts/run_tests.sh).
"""

import argparse
import json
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
ROBOT_DIAMETER = 2 * 0.18  # [m] AMIGOBOT_RADIUS in amigobot_sim/amigobot_model.h: closer centres overlap
TIME_LIMIT = 240.0  # [s] wall for the shortened job

# What --short runs (scripts/main_job.sh) and must therefore produce.
SHORT_RUNS = [("paper_section4", "centralized"), ("paper_section4", "decentralized"), ("switch3", "decentralized"),
              ("room_track3", "decentralized")]
FIGURES = ["fig2_trajectories_centralized.png", "fig3_trajectories_decentralized.png",
           "fig4_states_centralized.png", "fig5_states_decentralized.png",
           "fig6_snapshots_centralized.png", "fig7_snapshots_decentralized.png",
           "fig8_switch3_decentralized.png", "formation_error.png",
           "fig_room_track3_top.png", "fig_room_track3_error.png",
           "fig_dropout_turn5_trajectories.png", "fig_dropout_turn5_error.png"]
ANIMATIONS = ["room_track3.gif"]
GIF_MAX_BYTES = 5 * 1024 * 1024
SHORT_TRACK_LAPS = (0.8, 1.3)  # room_track3's 60 s at 0.25 m/s on its 13.9 m track: about one lap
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


def gif_problem(path, min_frames=11, max_bytes=GIF_MAX_BYTES):
    """None if `path` is an animated GIF of at least `min_frames` frames, under `max_bytes`, with content."""
    if not os.path.isfile(path):
        return "missing"
    size = os.path.getsize(path)
    if size >= max_bytes or size < 20000:
        return "%d bytes, not in [20000, %d)" % (size, max_bytes)
    from PIL import Image

    with Image.open(path) as image:
        if image.format != "GIF":
            return "not a GIF (%s)" % image.format
        frames = getattr(image, "n_frames", 1)
        width, height = image.size
        if frames < min_frames:
            return "only %d frames" % frames
        if width < 300 or height < 200:
            return "only %d x %d pixels" % (width, height)
        image.seek(frames // 2)
        colours = len(image.convert("RGB").getcolors(maxcolors=1 << 16) or [])
    if colours < 10:
        return "only %d colours in the middle frame (blank?)" % colours
    return None


def number(value):
    try:
        return float(value)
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
    # Half the main job's 10x: the short runs leave little time after convergence, and a stall of a machine busy
    # with the other tests costs half the simulated time at 5x (paper_section4 once missed its last second at 10x).
    env.setdefault("MAIN_JOB_RATE_FACTOR", "5")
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
    for name in ANIMATIONS:
        problem = gif_problem(os.path.join(results, name))
        checks.check("gif_" + os.path.splitext(name)[0], problem is None, problem or
                     "ok, %d bytes" % os.path.getsize(os.path.join(results, name)))

    summary = os.path.join(results, "summary.json")
    try:
        with open(summary) as stream:
            metrics = json.load(stream)
    except (OSError, ValueError) as error:
        metrics = {}
        checks.check("summary_json_readable", False, "%s: %s" % (summary, error))
    checks.check("summary_exists", bool(metrics), summary)
    report = os.path.join(results, "summary.md")
    text = open(report).read() if os.path.isfile(report) else ""
    checks.check("summary_has_design_reports", "## Design reports" in text and "### paper_section4" in text and
                 "### switch3" in text and "### room_track3" in text)
    checks.check("summary_has_room_track3", "## room_track3" in text and "laps of the reference point" in text)
    for scenario, mode in SHORT_RUNS:
        m = metrics.get("%s/%s" % (scenario, mode))
        prefix = "%s_%s_" % (scenario, mode)
        if not checks.check(prefix + "in_summary", m is not None, "%s/%s in summary.json" % (scenario, mode)):
            continue
        final = number(m.get("final_error"))
        checks.check(prefix + "final_formation_error", final < TOLERANCE, "%.4f < %.2f" % (final, TOLERANCE))
        last = number(m.get("final_error_last_second"))
        checks.check(prefix + "formation_error_last_second", last < TOLERANCE, "%.4f < %.2f" % (last, TOLERANCE))
        conv = max((number(w.get("convergence_time")) for w in m.get("windows", [])), default=float("nan"))
        checks.check(prefix + "converged", math.isfinite(conv) and conv > 0.0, "%.2f s" % conv)
        checks.check(prefix + "no_collision", m.get("collisions") == 0, "%s collisions" % m.get("collisions"))
        distance = number(m.get("min_distance"))
        checks.check(prefix + "min_distance", distance > ROBOT_DIAMETER,
                     "%.3f m > %.2f m (no overlap)" % (distance, ROBOT_DIAMETER))
        violations = m.get("limit_violations")
        v, v_max = number(m.get("peak_v")), number(m.get("v_limit"))
        w, w_max = number(m.get("peak_omega")), number(m.get("omega_limit"))
        checks.check(prefix + "inputs_within_limits", violations == 0 and 0.0 < v <= v_max * (1 + 1e-6) and
                     w <= w_max * (1 + 1e-6), "%s above; |v| %.3f <= %.3f m/s, |omega| %.3f <= %.3f rad/s" %
                     (violations, v, v_max, w, w_max))
        if mode == "decentralized":
            observer = number(m.get("observer_error", {}).get("final"))
            checks.check(prefix + "observer_error_final", observer < TOLERANCE, "%.6f < %.2f" % (observer, TOLERANCE))
    track = metrics.get("room_track3/decentralized")
    if track:
        laps = number(track.get("laps"))
        checks.check("room_track3_laps", SHORT_TRACK_LAPS[0] <= laps <= SHORT_TRACK_LAPS[1],
                     "%.2f laps of %.2f m in [%.1f, %.1f]" % (laps, number(track.get("track_length")),
                                                              SHORT_TRACK_LAPS[0], SHORT_TRACK_LAPS[1]))
        # 3 robots x 8 transducers x 10 Hz over 60 s: 14400; the recorder misses none of them.
        readings = track.get("sonar_readings", 0)
        checks.check("room_track3_sonar_recorded", readings > 0.9 * 3 * 8 * 10 * 60, "%d readings" % readings)
        frames = track.get("animation_frames", 0)
        checks.check("room_track3_animation_frames", frames > 10, "%d frames" % frames)
    # The drop-out run (--short: robot3 fails at 10 s and is revived at 25 s): two designs, each running on every
    # robot of it within 0.5 s of the detection, all five robots again at the end and in formation, no collision.
    dropout = metrics.get("dropout")
    checks.check("summary_has_dropout", "## Drop-out run" in text and dropout is not None)
    if dropout:
        designs = dropout.get("designs", [])
        checks.check("dropout_two_designs", [len(d["robots"]) for d in designs] == [4, 5],
                     "robots per design: %s" % [len(d["robots"]) for d in designs])
        slow = [d["version"] for d in designs if not number(d.get("active_on_all")) < 0.5]
        checks.check("dropout_switch_latency", not slow,
                     "designs active on every robot within 0.5 s; slower: %s" % slow)
        final = number(dropout.get("final_error"))
        checks.check("dropout_re_formed", dropout.get("final_robots") == 5 and final < TOLERANCE,
                     "%s robots, final error %.4f < %.2f" % (dropout.get("final_robots"), final, TOLERANCE))
        distance = number(dropout.get("min_distance"))
        checks.check("dropout_no_collision", dropout.get("collisions") == 0 and distance > ROBOT_DIAMETER,
                     "%s collisions, min distance %.3f m" % (dropout.get("collisions"), distance))
    c, d = metrics.get("paper_section4/centralized"), metrics.get("paper_section4/decentralized")
    if c and d:
        # The paper's claim: the observers reproduce the centralized law once they have converged, so both reach
        # the formation; with an exact design the decentralized run is the slower one only by the observers.
        conv_c = max(number(w.get("convergence_time")) for w in c["windows"])
        conv_d = max(number(w.get("convergence_time")) for w in d["windows"])
        checks.check("paper_section4_both_converge_within_the_run", conv_c < 20.0 and conv_d < 20.0,
                     "centralized %.2f s, decentralized %.2f s" % (conv_c, conv_d))
    checks.write_junit(args.junit)
    failed = sum(1 for c in checks.cases if not c[1])
    print("main_job test: %d checks, %d failed, %.1f s wall (results in %s)"
          % (len(checks.cases), failed, wall, results))
    if not args.keep and failed == 0:
        shutil.rmtree(results, ignore_errors=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
