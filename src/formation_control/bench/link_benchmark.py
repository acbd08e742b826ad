#!/usr/bin/python3
"""Benchmark (prints, never fails): a formation over a lossy wireless link, centralized and decentralized.

For every delay (default 0, 50, 100, 200 ms) and loss rate (default 0, 10, 30 %), one run of test/formation_link.test
per mode with link emulators on /platoon/state and on every robot's cmd_vel (docs/link_emulator.md): the mean delay,
a normal jitter of --jitter-ratio times it (0.4: 20 ms at 50 ms), the loss, seed --seed. The same checker judges it
as the system tests (ground truth, tolerance 0.05, settle_time x --settle-factor). Per run it takes the checker's
convergence time of each schedule event ("below tolerance X s after the event"), the final formation error (max |h|,
|theta_bar| at the last broadcast), the safety layers' intervention time (summed over the robots: it slows the
formation while robots are close), the controller stops the checker saw without a disturbance (broadcast stale) and
the verdict, and prints one table with the two modes side by side:

  delay  loss | centralized: converged [s] mean / max over the events, final error, ok | decentralized: ...

Every run is appended to OUT/results.jsonl; --report OUT/results.jsonl prints the table of an earlier (partial) run.
Needs a built workspace with devel/setup.bash sourced.

  bench/link_benchmark.py                                   (switch3, 24 runs, about 10 minutes on 2 cores)
  bench/link_benchmark.py --scenario wedge3 --delays 0 0.1 --losses 0 0.3 --timeout auto
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from perturbation_benchmark import checker_report, stop, test_verdict  # noqa: E402  (one parser of the checker)

REPO = os.path.abspath(os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..", ".."))
MODES = ["centralized", "decentralized"]


def link_report(stdout, log_dir):
    """The checker's report of a run, with the safety layers' time summed over the robots (it slows the formation
    while robots are close); None when there is no report."""
    report, _ = checker_report(stdout, log_dir)
    if report is not None:
        report["intervention"] = sum(v for v in report["intervention"].values() if v is not None)
    return report


def timeout_for(args, delay):
    """The controllers' broadcast timeout [s]: --timeout, or with "auto" the default 0.3 s raised to cover a link's
    delay, three standard deviations of its jitter and three periods (two broadcasts lost in a row)."""
    if args.timeout != "auto":
        return float(args.timeout)
    return max(0.3, delay + 3.0 * args.jitter_ratio * delay + 0.15)


def run_one(args, mode, delay, loss):
    tag = "%s_%s_d%03d_l%02d" % (args.scenario, mode, round(delay * 1000), round(loss * 100))
    run_dir = os.path.join(args.out, "runs", tag)
    os.makedirs(run_dir, exist_ok=True)
    cmd = ["rostest", "--text", "--package=formation_control",
           "--pkgdir=" + os.path.join(REPO, "src", "formation_control"),
           "--results-base-dir=" + os.path.join(run_dir, "test_results"),
           os.path.join(REPO, "test", "formation_link.test"),
           "scenario:=" + args.scenario, "mode:=" + mode, "link_delay:=%g" % delay,
           "link_jitter:=%g" % (args.jitter_ratio * delay), "link_loss:=%g" % loss, "link_seed:=%d" % args.seed,
           "settle_time_factor:=%g" % args.settle_factor, "rate_factor:=%g" % args.rate_factor,
           "timeout:=%g" % timeout_for(args, delay)]
    env = dict(os.environ, ROS_LOG_DIR=os.path.join(run_dir, "log"))
    start = time.time()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env,
                            start_new_session=True)
    try:
        stdout = proc.communicate(timeout=args.run_timeout)[0] or ""
    except subprocess.TimeoutExpired:
        stdout = stop(proc) + "\n[benchmark: stopped after %g s wall]\n" % args.run_timeout
    except KeyboardInterrupt:
        stop(proc)
        raise
    with open(os.path.join(run_dir, "rostest.log"), "w") as f:
        f.write(" ".join(cmd) + "\n" + stdout)
    ok, _ = test_verdict(os.path.join(run_dir, "test_results"), stdout)
    report = link_report(stdout, os.path.join(run_dir, "log"))
    return {"scenario": args.scenario, "mode": mode, "delay": delay, "loss": loss, "jitter_ratio": args.jitter_ratio,
            "timeout": timeout_for(args, delay), "ok": ok, "wall": time.time() - start, "report": report}


def cell(result):
    """'conv mean / max, final error, verdict' of one run; dashes for a run without a checker report."""
    if result is None:
        return "%-13s %-9s %-4s" % ("(not run)", "", "")
    report = result.get("report") or {}
    converged = [e["converged_after"] for e in report.get("events", [])]
    final = report.get("final_error")
    conv = "%.1f / %.1f" % (sum(converged) / len(converged), max(converged)) if converged else "-"
    err = "-" if final is None or math.isnan(final) else "%.4f" % final
    return "%-13s %-9s %-4s" % (conv, err, "ok" if result["ok"] else "FAIL")


def print_table(results, scenario, jitter_ratio):
    runs = {(r["mode"], r["delay"], r["loss"]): r for r in results}
    delays = sorted({r["delay"] for r in results})
    losses = sorted({r["loss"] for r in results})
    settle = next((r["report"]["settle_time"] for r in results if r.get("report")), float("nan"))
    print("\n%s over a lossy link (on /platoon/state and every cmd_vel, jitter %g x the delay): convergence time "
          "after each event [s] mean / max, final formation error, verdict at settle_time %.1f s" %
          (scenario, jitter_ratio, settle))
    print("| delay [ms] | loss [%] | timeout [s] | " + " | ".join(
        "%s: converged [s] | final error | safety [s] | stops | ok" % mode for mode in MODES) + " |")
    print("|" + "---|" * (3 + 5 * len(MODES)))
    for delay in delays:
        for loss in losses:
            cells = []
            for mode in MODES:
                r = runs.get((mode, delay, loss))
                if r is None:
                    cells += ["-"] * 5
                    continue
                report = r.get("report") or {}
                converged = [e["converged_after"] for e in report.get("events", [])]
                final = report.get("final_error")
                safety, stops = report.get("intervention"), report.get("spurious_stops")
                cells += ["%.1f / %.1f" % (sum(converged) / len(converged), max(converged)) if converged else "-",
                          "-" if final is None else "%.4f" % final, "-" if safety is None else "%.1f" % safety,
                          "-" if stops is None else "%d" % stops, "ok" if r["ok"] else "FAIL"]
            timeout = next((r.get("timeout") for r in results if r["delay"] == delay and r.get("timeout")), 0.3)
            print("| %d | %d | %.2f | %s |" % (round(delay * 1000), round(loss * 100), timeout, " | ".join(cells)))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenario", default="switch3", help="a spec name in scenarios/")
    parser.add_argument("--delays", type=float, nargs="+", default=[0.0, 0.05, 0.1, 0.2], help="[s] mean delays")
    parser.add_argument("--losses", type=float, nargs="+", default=[0.0, 0.1, 0.3], help="loss probabilities")
    parser.add_argument("--modes", nargs="+", default=MODES, choices=MODES)
    parser.add_argument("--jitter-ratio", type=float, default=0.4, help="jitter standard deviation / mean delay")
    parser.add_argument("--settle-factor", type=float, default=1.5, help="verdict at this x the scenario's settle_time")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--timeout", default="0.3",
                        help="[s] the controllers' broadcast timeout, or auto: max(0.3, delay + 3 jitter + 0.15)")
    parser.add_argument("--rate-factor", type=float, default=5.0, help="simulator speed-up (formation_link.test's)")
    parser.add_argument("--out", default="/tmp/formation_link_benchmark")
    parser.add_argument("--run-timeout", type=float, default=400.0, help="[s] wall per rostest before it is stopped")
    parser.add_argument("--report", metavar="RESULTS_JSONL", help="print the table of an earlier (partial) run")
    args = parser.parse_args()
    if args.report:
        with open(args.report) as f:
            results = [json.loads(line) for line in f if line.strip()]
        for r in results:  # the checker's report again from the run's kept output (the parser may be newer)
            run_dir = os.path.join(os.path.dirname(os.path.abspath(args.report)), "runs", "%s_%s_d%03d_l%02d" % (
                r["scenario"], r["mode"], round(r["delay"] * 1000), round(r["loss"] * 100)))
            log = os.path.join(run_dir, "rostest.log")
            if os.path.exists(log):
                with open(log, errors="replace") as f:
                    r["report"] = link_report(f.read(), os.path.join(run_dir, "log"))
        if results:
            print_table(results, results[0]["scenario"], results[0]["jitter_ratio"])
        return 0
    os.makedirs(args.out, exist_ok=True)
    results_file = os.path.join(args.out, "results.jsonl")
    open(results_file, "w").close()
    results = []
    try:
        for delay in args.delays:
            for loss in args.losses:
                for mode in args.modes:
                    result = run_one(args, mode, delay, loss)
                    results.append(result)
                    with open(results_file, "a") as f:
                        f.write(json.dumps(result) + "\n")
                    print("%-13s delay %3d ms loss %2d %%: %s  (%.0f s wall)" %
                          (mode, round(delay * 1000), round(loss * 100), cell(result), result["wall"]), flush=True)
    except KeyboardInterrupt:
        print("\ninterrupted: the runs so far", flush=True)
    if results:
        print_table(results, args.scenario, args.jitter_ratio)
    print("\nper run: %s" % results_file)
    return 0


if __name__ == "__main__":
    sys.exit(main())
