#!/usr/bin/env python3
"""The swimmer's global identification against scipy's differential evolution, on the same cost.

For a shipped swimmer dataset: `fitbench fit` (the card's global stage: multistart polished by Ceres)
with its evaluation count from the fit JSON (global.evaluations: one cost evaluation counts 1, one
Jacobian 1 + free parameters, as scipy counts its polish), and scipy.optimize.differential_evolution
(defaults, polish on, a seed) on fitbench.Objective, the same cost 1/2 sum w r^2 in the same bounds.
Prints one Markdown row per method: evaluations, wall time, best cost, and whether it lies within the
noise of the other's (2 delta cost <= 3.84).

  PYTHONPATH=build/python /usr/bin/python3 tools/swimmer_de.py datasets/swim_002_speed.json \\
      [--seed 1] [--maxiter 1000] [--fitbench build/fitbench]
"""
import argparse
import json
import subprocess
import sys
import tempfile
import time

import fitbench
import numpy as np
from scipy.optimize import differential_evolution


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("card")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--maxiter", type=int, default=1000, help="scipy's generation limit (its default: 1000)")
    ap.add_argument("--fitbench", default="build/fitbench")
    a = ap.parse_args()

    with tempfile.NamedTemporaryFile(suffix=".json") as out:
        t0 = time.perf_counter()
        # fitbench fit takes the data file; the card next to it (same stem) is found there.
        data = a.card[: -len(".json")] + ".csv" if a.card.endswith(".json") else a.card
        subprocess.run([a.fitbench, "fit", data, "-q", "-o", out.name], check=True)
        fb_time = time.perf_counter() - t0
        doc = json.load(open(out.name))
    fb_evals = doc["global"]["evaluations"]
    fb_cost = 0.5 * doc["metrics"]["chi2"]

    objective = fitbench.Objective(a.card)
    t0 = time.perf_counter()
    res = differential_evolution(objective, objective.bounds, seed=a.seed, maxiter=a.maxiter, polish=True)
    de_time = time.perf_counter() - t0
    print("| method | evaluations | wall time [s] | best cost ½χ² | within the noise of the other |")
    print("| --- | --- | --- | --- | --- |")
    print(f"| fitbench fit (card's global stage) | {fb_evals} | {fb_time:.1f} | {fb_cost:.6f} | "
          f"{'yes' if 2 * (fb_cost - res.fun) <= 3.84 else 'no'} |")
    print(f"| scipy differential_evolution (seed {a.seed}, maxiter {a.maxiter}) | {res.nfev} | {de_time:.1f} | "
          f"{res.fun:.6f} | {'yes' if 2 * (res.fun - fb_cost) <= 3.84 else 'no'} |")
    print(f"\nscipy: {res.message} ({res.nit} generations); fitbench.Objective counted {objective.evaluations} calls",
          file=sys.stderr)


if __name__ == "__main__":
    main()
