#!/bin/sh
# Scaling of a decay fit from 10^3 to 10^6 samples: time per fit and peak memory, with the fitted
# exponents (time ∝ n^a, memory ∝ n^b, by least squares on the log-log points from 10^4 up, where
# fixed costs no longer dominate). Needs a Release build: cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
set -eu
cd "$(dirname "$0")/.."
cmake --build build -j"$(nproc)" --target decay_scaling_bench >/dev/null
build/decay_scaling_bench --benchmark_format=json --benchmark_min_time=0.5 > build/scaling.json
/usr/bin/python3 - build/scaling.json <<'PY'
import json, math, sys
runs = [b for b in json.load(open(sys.argv[1]))["benchmarks"] if b.get("run_type") == "iteration"]
pts = [(int(b["name"].split("/")[1]), b["real_time"], b["above_baseline_MB"]) for b in runs]
def slope(xy):
    xs = [math.log10(x) for x, _ in xy]; ys = [math.log10(y) for _, y in xy]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    return sum((a - mx) * (b - my) for a, b in zip(xs, ys)) / sum((a - mx) ** 2 for a in xs)
print("| samples | time per fit (ms) | peak memory above the process baseline (MB) |")
print("|---|---|---|")
for n, t, m in pts:
    print("| %d | %.2f | %.1f |" % (n, t, m))
tail = [p for p in pts if p[0] >= 10000]
print()
print("time exponent %.2f, memory exponent %.2f (log-log slope over 10^4..10^6; 1 = linear)"
      % (slope([(n, t) for n, t, _ in tail]), slope([(n, m) for n, _, m in tail])))
PY
