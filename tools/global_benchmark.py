#!/usr/bin/python3
"""The global stage against scipy.optimize.differential_evolution, side by side.

Runs `fitbench bench-global` (the problems, their bounds and far starts, and fitbench's global
stage over seeds 0..N-1, in process), then scipy's differential_evolution with its defaults
(polish on) over the same seeds on the same problems: the same data, the same bounds, the same
cost 1/2 sum r^2. Prints a Markdown table and, with --markdown FILE, writes it into FILE between
<!-- global-benchmark:begin --> and <!-- global-benchmark:end -->.

A run reached the global basin when its cost is within 1% of the lowest cost any run or reference
fit found, and reached the minimum when within 1e-6 (the same tests for both tools; the table
gives the lowest cost of any other basin fitbench found, to show that 1% cannot be another
basin). differential_evolution's own polish often stops inside the right basin short of its
minimum, which the first test counts as a success. Evaluations: what each tool reports, differential_evolution's
nfev (its L-BFGS-B polish differentiates by forward differences, n + 1 evaluations per gradient)
and fitbench's global.evaluations (a Ceres Jacobian counts 1 + free parameters, the same price).

Usage: tools/global_benchmark.py [--fitbench build/fitbench] [--seeds 50] [--markdown BENCHMARKS.md]
Needs python3-scipy (Debian).
"""
import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time

import numpy as np
from scipy.optimize import differential_evolution

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from peer_benchmark import cpu_model, read_nist, write_markdown  # noqa: E402


def decay(b, t):
    x0, z, w, v0, off = b[:5]
    wd = w * np.sqrt(1 - z * z)
    return off + np.exp(-z * w * t) * (x0 * np.cos(wd * t) + (v0 + z * w * x0) * np.sin(wd * t) / wd)


def problem_model(p):
    """The prediction as a function of the parameter vector, the same model fitbench fits."""
    if p["kind"] == "nist":
        nist = read_nist(p["nist_file"])
        return (lambda b: nist["model"](b, nist["x"])), nist["y"]
    t, y = np.array(p["t"]), np.array(p["y"])
    if p["kind"] == "decay":
        return (lambda b: decay(b, t)), y
    if p["kind"] == "decay+second_mode":
        def model(b):
            a2, z2, ratio, phi2 = b[5:9]
            w2 = ratio * b[2]
            return decay(b, t) + a2 * np.exp(-z2 * w2 * t) * np.cos(w2 * np.sqrt(1 - z2 * z2) * t + phi2)
        return model, y
    raise ValueError("unknown problem kind " + p["kind"])


BASIN = 1e-2    # relative cost above the minimum that still counts as its basin
MINIMUM = 1e-6  # ... and as the minimum itself


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(here)
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fitbench", default=os.path.join(root, "build", "fitbench"))
    ap.add_argument("--datasets", default=os.path.join(root, "datasets"))
    ap.add_argument("--nist", default=os.path.join(root, "..", "shared", "nist"))
    ap.add_argument("--seeds", type=int, default=50)
    ap.add_argument("--markdown", default="")
    args = ap.parse_args()

    bench = json.loads(subprocess.run(
        [args.fitbench, "bench-global", "--datasets", args.datasets, "--nist", args.nist, "--seeds", str(args.seeds)],
        check=True, capture_output=True, text=True).stdout)

    rows = []
    for p in bench["problems"]:
        model, y = problem_model(p)
        lo, hi = np.array(p["lower"], dtype=float), np.array(p["upper"], dtype=float)

        def residual(b):
            return model(b) - y

        def cost(b):
            with np.errstate(all="ignore"):
                v = 0.5 * float(np.sum(residual(b) ** 2))
            return v if np.isfinite(v) else 1e300

        de = []
        for seed in range(args.seeds):
            t0 = time.perf_counter()
            with np.errstate(all="ignore"):
                res = differential_evolution(cost, list(zip(lo, hi)), seed=seed, polish=True)
            de.append({"evaluations": int(res.nfev), "x": res.x, "cost": float(res.fun),
                       "seconds": time.perf_counter() - t0})
        # The lowest cost any run or reference fit found.
        costs = [p["reference"]["cost"], p["local"]["cost"]] + [r["cost"] for r in de]
        others = []
        for m in p["methods"]:
            costs += [r["cost"] for r in m["runs"]]
            others += [r["next_basin_cost"] for r in m["runs"] if r["next_basin_cost"] is not None]
        target = min(costs)

        def within(c, tol):
            return c <= target * (1 + tol) + 1e-300

        local = p["local"]["cost"]
        other = min(others) if others else None
        entry = {"problem": p["name"], "description": p["description"], "n": len(p["parameters"]),
                 "minimum": target, "other": other,
                 "local": "reaches it" if within(local, BASIN) else "misses it (%.3g x the minimum)" % (local / target),
                 "tools": []}
        for m in p["methods"]:
            runs = m["runs"]
            entry["tools"].append({
                "tool": "fitbench --global --method %s" % m["method"],
                "basin": sum(within(r["cost"], BASIN) for r in runs),
                "minimum": sum(within(r["cost"], MINIMUM) for r in runs),
                "evaluations": statistics.median(r["evaluations"] for r in runs),
                "max_evaluations": max(r["evaluations"] for r in runs),
                "seconds": statistics.median(r["seconds"] for r in runs)})
        entry["tools"].append({
            "tool": "scipy differential_evolution (defaults, polish)",
            "basin": sum(within(r["cost"], BASIN) for r in de),
            "minimum": sum(within(r["cost"], MINIMUM) for r in de),
            "evaluations": statistics.median(r["evaluations"] for r in de),
            "max_evaluations": max(r["evaluations"] for r in de),
            "seconds": statistics.median(r["seconds"] for r in de)})
        rows.append(entry)
        print("global_benchmark: %s done" % p["name"], file=sys.stderr)

    out = []
    out.append("### Global stage against differential evolution (%d seeds per tool and problem)" % args.seeds)
    out.append("")
    out.append("Machine: %s, Python %s, scipy %s. Command: `tools/global_benchmark.py --seeds %d`. "
               "Basin: the run's cost within 1%% of the lowest cost found; minimum: within 1e-6 (the same tests "
               "for both tools). Evaluations: medians; a Jacobian counts 1 + free parameters for fitbench, as "
               "forward differences cost differential_evolution's polish. Times: medians in process (fitbench "
               "in C++ via `fitbench bench-global`, scipy in Python)."
               % (cpu_model(), platform.python_version(), __import__("scipy").__version__, args.seeds))
    out.append("")
    out.append("| problem | free parameters | local fit from the card's start | tool | reached the basin | "
               "reached the minimum | median evaluations | max evaluations | ratio to differential_evolution | "
               "median ms |")
    out.append("|---|---|---|---|---|---|---|---|---|---|")
    for e in rows:
        de = e["tools"][-1]
        for t in e["tools"]:
            ratio = "%.3f" % (t["evaluations"] / de["evaluations"]) if t is not de else "1"
            out.append("| %s | %d | %s | %s | %d/%d | %d/%d | %d | %d | %s | %.1f |" % (
                e["problem"], e["n"], e["local"], t["tool"], t["basin"], args.seeds, t["minimum"], args.seeds,
                t["evaluations"], t["max_evaluations"], ratio, t["seconds"] * 1e3))
    out.append("")
    for e in rows:
        other = ("; the lowest other basin fitbench found costs %.3g x the minimum" % (e["other"] / e["minimum"])
                 if e["other"] else "; fitbench found no other basin")
        out.append("- %s: %s%s." % (e["problem"], e["description"], other))
    text = "\n".join(out)
    print(text)
    if args.markdown:
        write_markdown(args.markdown, text, "global-benchmark")


if __name__ == "__main__":
    sys.exit(main())
