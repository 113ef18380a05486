#!/usr/bin/env python3
"""Whole-process time of `fitbench refine` on every shipped dataset, for one or two builds.

Usage: tools/refine_bench.py [--repeat N] LABEL=FITBENCH [LABEL=FITBENCH]

Runs `FITBENCH refine DATA -q -o OUT` for every datasets/*.csv that has a card (and each card in
datasets/external/ when ../shared is there), N times per build, the builds alternating run by run,
and prints a Markdown table of the median wall times (seconds). With two builds it adds their
ratio and whether the two refines took the same DECISIONS: the verdict, the effects added, the
final model, the window adopted and, per candidate, its round, fit, acceptance, guard and reason
with the numbers in it left out (numbers may differ in their last digits between builds).
Standard library only; run from anywhere.
"""
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def datasets():
    out = []
    folder = os.path.join(ROOT, "datasets")
    for name in sorted(os.listdir(folder)):
        stem, ext = os.path.splitext(name)
        if ext == ".csv" and os.path.exists(os.path.join(folder, stem + ".json")):
            out.append((stem, os.path.join(folder, name)))
    external = os.path.join(folder, "external")
    if os.path.isdir(os.path.join(ROOT, "..", "shared")) and os.path.isdir(external):
        for name in sorted(os.listdir(external)):
            if name.endswith(".json"):
                out.append(("external/" + name[:-5], os.path.join(external, name)))
    else:
        print("refine_bench: ../shared not found: the real records in datasets/external are skipped", file=sys.stderr)
    return out


def decisions(path):
    with open(path) as f:
        d = json.load(f)
    numbers = re.compile(r"[-+]?\d[\d.]*(e[-+]?\d+)?")
    cands = [(c["round"], c["effect"], c["fitted"], c["accepted"], c["added"], c.get("guard"),
              c.get("removed_in_round"), numbers.sub("#", c.get("reason") or "")) for c in d["candidates"]]
    window = d.get("free_decay") or {}
    return (d["verdict"], d["effects_added"], d["final_model"], window.get("adopted"), window.get("start_index"), cands)


def main(argv):
    repeat = 3
    builds = []
    i = 0
    while i < len(argv):
        if argv[i] == "--repeat":
            repeat = int(argv[i + 1])
            i += 2
            continue
        label, _, path = argv[i].partition("=")
        if not path or not os.access(path, os.X_OK):
            sys.exit(f"refine_bench: {argv[i]!r}: expected LABEL=PATH to a fitbench executable")
        builds.append((label, os.path.abspath(path)))
        i += 1
    if not 1 <= len(builds) <= 2 or repeat < 1:
        sys.exit(__doc__)
    tmp = tempfile.mkdtemp(prefix="refine_bench.")
    rows = []
    for stem, data in datasets():
        times = {label: [] for label, _ in builds}
        outs = {}
        for _ in range(repeat):
            for label, exe in builds:
                out = os.path.join(tmp, f"{label}.{stem.replace('/', '_')}.json")
                start = time.perf_counter()
                subprocess.run([exe, "refine", data, "-q", "-o", out], check=True, cwd=ROOT)
                times[label].append(time.perf_counter() - start)
                outs[label] = out
        medians = [statistics.median(times[label]) for label, _ in builds]
        same = None
        if len(builds) == 2:
            same = decisions(outs[builds[0][0]]) == decisions(outs[builds[1][0]])
        rows.append((stem, medians, same))
        print(f"refine_bench: {stem}: " + ", ".join(f"{l} {m:.3f} s" for (l, _), m in zip(builds, medians)),
              file=sys.stderr)
    head = "| dataset | " + " | ".join(f"{label} (s)" for label, _ in builds)
    rule = "|---|" + "---|" * len(builds)
    if len(builds) == 2:
        head += f" | {builds[1][0]} / {builds[0][0]} | same decisions"
        rule += "---|---|"
    print(head + " |")
    print(rule)
    for stem, medians, same in rows:
        line = f"| {stem} | " + " | ".join(f"{m:.3f}" for m in medians)
        if len(builds) == 2:
            line += f" | {medians[1] / medians[0]:.2f} | {'yes' if same else 'NO'}"
        print(line + " |")
    totals = [sum(r[1][k] for r in rows) for k in range(len(builds))]
    line = "| all | " + " | ".join(f"{t:.2f}" for t in totals)
    if len(builds) == 2:
        line += f" | {totals[1] / totals[0]:.2f} | {sum(1 for r in rows if r[2])} of {len(rows)}"
    print(line + " |")
    print(f"\nmedians of {repeat} whole-process runs per build, builds alternating")


if __name__ == "__main__":
    main(sys.argv[1:])
