#!/usr/bin/python3
"""Benchmark (prints, never fails): success rate of the formation tests from randomly perturbed initial poses.

For each AmigoBot scenario, N copies of the spec with every initial pose perturbed uniformly by +-0.3 m in x and y
and +-0.3 rad in heading run through test/formation.test (the same checker and tolerances as the system tests);
a run succeeds when the test passes. Needs a built workspace with devel/setup.bash sourced.

  bench/perturbation_benchmark.py --runs 20 --mode decentralized
"""
import argparse
import os
import random
import re
import subprocess
import sys
import time

import yaml

REPO = os.path.abspath(os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..", ".."))


def perturbed_spec(path, rng, position, heading, out_dir, tag):
    with open(path) as f:
        spec = yaml.safe_load(f)
    poses = spec["scenario"]["initial_poses"]
    spec["scenario"]["initial_poses"] = [
        [p[0] + rng.uniform(-position, position), p[1] + rng.uniform(-position, position),
         p[2] + rng.uniform(-heading, heading)] for p in poses]
    out = os.path.join(out_dir, "%s_%s.yaml" % (spec["name"], tag))
    with open(out, "w") as f:
        yaml.safe_dump(spec, f, default_flow_style=None)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--scenarios", nargs="+", default=["line2", "switch3", "turn5", "wedge3"])
    parser.add_argument("--mode", default="decentralized", choices=["decentralized", "centralized"])
    parser.add_argument("--position", type=float, default=0.3, help="+- m")
    parser.add_argument("--heading", type=float, default=0.3, help="+- rad")
    parser.add_argument("--rate-factor", type=float, default=10.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", default="/tmp/formation_perturbation")
    parser.add_argument("--design-dir", default="",
                        help="take DIR/<scenario>.yaml as the design (initial poses do not change it) "
                             "instead of designing each copy at launch")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    rng = random.Random(args.seed)
    summary = []
    for name in args.scenarios:
        spec = os.path.join(REPO, "scenarios", name + ".yaml")
        passed = 0
        failures = []
        start = time.time()
        for run in range(args.runs):
            path = perturbed_spec(spec, rng, args.position, args.heading, args.out, "%02d" % run)
            cmd = ["rostest", "--text", "--package=formation_control",
                   "--pkgdir=" + os.path.join(REPO, "src", "formation_control"),
                   os.path.join(REPO, "test", "formation.test"),
                   "scenario:=" + name, "spec:=" + path, "mode:=" + args.mode,
                   "rate_factor:=%g" % args.rate_factor]
            if args.design_dir:
                cmd.append("design:=" + os.path.join(args.design_dir, name + ".yaml"))
            result = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            ok = result.returncode == 0
            passed += ok
            found = re.findall(r"(min centre distance.*|max error after settle_time [^ ]+)", result.stdout)
            detail = " | ".join(m.strip() for m in found)
            print("%-8s run %2d: %s  %s" % (name, run, "ok  " if ok else "FAIL", detail[:200]), flush=True)
            if not ok:
                failures.append(path)
        summary.append((name, passed, args.runs, time.time() - start, failures))
    print("\n# perturbation benchmark: +-%.2f m, +-%.2f rad, mode %s, seed %d" %
          (args.position, args.heading, args.mode, args.seed))
    for name, passed, runs, seconds, failures in summary:
        print("%-8s success %2d / %2d = %5.1f %%   (%.0f s wall)%s" %
              (name, passed, runs, 100.0 * passed / runs, seconds,
               ("  failed specs: " + " ".join(failures)) if failures else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
