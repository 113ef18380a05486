#!/usr/bin/python3
"""Side-by-side benchmark of fitbench against scipy.optimize.least_squares and lmfit.

Fits the same problems from the same starts:
  * the 27 NIST StRD nonlinear regression problems (../shared/nist), both starts;
  * the shipped datasets of each model (datasets/*.csv with their cards);
and prints one Markdown table per group with accuracy (LRE for NIST, error against the generating
parameters for the synthetic datasets) and in-process time per fit, and the time ratio
fitbench/peer. fitbench is timed inside its own process by `fitbench bench` (no process start-up);
the peers are timed in this process with time.perf_counter over the same number of repeats.

With --global it also runs tools/global_benchmark.py: the global stage against
scipy.optimize.differential_evolution on multimodal problems from far starts (success over seeds,
evaluations, time); with --whole-process, tools/whole_process_benchmark.py.

Usage: tools/peer_benchmark.py [--fitbench build/fitbench] [--nist ../shared/nist] [--repeat 20]
                               [--markdown BENCHMARKS.md]
Peers come from Debian packages: apt-get install python3-scipy python3-lmfit.
"""
import argparse
import json
import math
import os
import platform
import re
import statistics
import subprocess
import sys
import time

import numpy as np
from scipy.optimize import least_squares

try:
    import lmfit
except ImportError:  # pragma: no cover - reported in the table
    lmfit = None

# ----------------------------------------------------------------------------------------------
# NIST problems: the model text of each .dat file, turned into a numpy expression.


def read_nist(path):
    with open(path, newline="") as f:
        lines = [line.rstrip("\r\n") for line in f]
    text = "\n".join(lines)
    name = os.path.splitext(os.path.basename(path))[0]
    # Model block: from "Model:" to the starting values table.
    start = next(i for i, l in enumerate(lines) if l.startswith("Model:"))
    end = next(i for i, l in enumerate(lines) if "Starting values" in l or "Starting Values" in l and i > start)
    model_lines = [l.strip() for l in lines[start + 1:end] if l.strip()]
    npar = int(re.search(r"(\d+)\s+Parameters", text).group(1))
    eq_lines = []
    constants = {}
    for l in model_lines:
        if re.match(r"^\d+\s+Parameters", l) or l.endswith("Class") or "Class" in l.split()[-1:]:
            continue
        m = re.match(r"^(pi)\s*=\s*([0-9.E+-]+)$", l)
        if m:
            constants["pi"] = float(m.group(2))
            continue
        if "=" in l or eq_lines:
            eq_lines.append(l)
    equation = " ".join(eq_lines)
    lhs, rhs = equation.split("=", 1)
    rhs = re.sub(r"\+\s*e\s*$", "", rhs.strip())
    expr = rhs.replace("[", "(").replace("]", ")")
    expr = re.sub(r"\barctan\b", "np.arctan", expr)
    expr = re.sub(r"\bexp\b", "np.exp", expr)
    expr = re.sub(r"\bcos\b", "np.cos", expr)
    expr = re.sub(r"\bsin\b", "np.sin", expr)
    if "pi" not in constants:
        expr = re.sub(r"\bpi\b", "np.pi", expr)
    log_response = lhs.strip().startswith("log")
    # Starting values and certified values.
    starts, certified = [], []
    for l in lines:
        m = re.match(r"^\s*b(\d+)\s*=\s*(\S+)\s+(\S+)\s+(\S+)\s+(\S+)", l)
        if m and int(m.group(1)) <= npar and len(starts) < npar:
            starts.append((float(m.group(2)), float(m.group(3))))
            certified.append(float(m.group(4)))
    ssr = float(re.search(r"Residual Sum of Squares:\s+(\S+)", text).group(1))
    data_at = next(i for i, l in enumerate(lines) if l.startswith("Data:") and ("y" in l.split()[1:2] or "y" in l))
    # The data block starts after the last "Data:" header line (the first one describes the data).
    data_at = max(i for i, l in enumerate(lines) if l.startswith("Data:"))
    rows = [list(map(float, l.split())) for l in lines[data_at + 1:] if l.strip()]
    data = np.array(rows)
    y = data[:, 0]
    x = data[:, 1:]
    names = ["x"] if x.shape[1] == 1 else ["x%d" % (k + 1) for k in range(x.shape[1])]
    code = compile(expr, name, "eval")

    def model(b, xs):
        env = {"np": np, "pi": constants.get("pi", math.pi)}
        for k in range(npar):
            env["b%d" % (k + 1)] = b[k]
        for k, n in enumerate(names):
            env[n] = xs[:, k]
        return eval(code, env)  # noqa: S307 - our own parsed model text

    yy = np.log(y) if log_response else y
    return {"name": name, "npar": npar, "starts": starts, "certified": certified, "ssr": ssr,
            "x": x, "y": yy, "model": model}


def lre(value, certified):
    if certified == 0:
        return 11.0 if value == 0 else -math.log10(abs(value))
    if value == certified:
        return 11.0
    return max(0.0, min(11.0, -math.log10(abs(value - certified) / abs(certified))))


def time_fit(fit, repeat):
    times = []
    result = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fit()
        times.append(time.perf_counter() - t0)
    return result, statistics.median(times)


def scipy_fit(problem, start, method, tight):
    f = problem["model"]
    x, y = problem["x"], problem["y"]
    b0 = np.array([s[start - 1] for s in problem["starts"]])
    kwargs = {"method": method}
    if tight:
        kwargs.update(ftol=1e-15, xtol=1e-15, gtol=1e-15, max_nfev=100000)
    def run():
        with np.errstate(all="ignore"):
            return least_squares(lambda b: f(b, x) - y, b0, **kwargs)
    return run


def lmfit_fit(problem, start):
    f = problem["model"]
    x, y = problem["x"], problem["y"]
    params = lmfit.Parameters()
    for k, s in enumerate(problem["starts"]):
        params.add("b%d" % (k + 1), value=s[start - 1])
    def residual(p):
        b = [p["b%d" % (k + 1)].value for k in range(problem["npar"])]
        return f(b, x) - y
    def run():
        with np.errstate(all="ignore"):
            return lmfit.minimize(residual, params, method="leastsq")
    return run


def nist_peers(problem, start, repeat):
    out = {}
    for label, method, tight in [("scipy lm", "lm", False), ("scipy lm tight", "lm", True),
                                 ("scipy trf", "trf", False), ("scipy trf tight", "trf", True)]:
        try:
            res, seconds = time_fit(scipy_fit(problem, start, method, tight), repeat)
            b = res.x
            r = problem["model"](b, problem["x"]) - problem["y"]
            ssr = float(np.sum(r * r))
            out[label] = {"lre": min(lre(v, c) for v, c in zip(b, problem["certified"])),
                          "lre_ssr": lre(ssr, problem["ssr"]), "seconds": seconds, "evaluations": int(res.nfev)}
        except Exception as e:  # a peer that crashes scores 0
            out[label] = {"lre": 0.0, "lre_ssr": 0.0, "seconds": float("nan"), "evaluations": 0, "error": str(e)}
    if lmfit is not None:
        try:
            res, seconds = time_fit(lmfit_fit(problem, start), repeat)
            b = [res.params["b%d" % (k + 1)].value for k in range(problem["npar"])]
            r = problem["model"](b, problem["x"]) - problem["y"]
            ssr = float(np.sum(r * r))
            out["lmfit"] = {"lre": min(lre(v, c) for v, c in zip(b, problem["certified"])),
                            "lre_ssr": lre(ssr, problem["ssr"]), "seconds": seconds, "evaluations": int(res.nfev)}
        except Exception as e:
            out["lmfit"] = {"lre": 0.0, "lre_ssr": 0.0, "seconds": float("nan"), "evaluations": 0, "error": str(e)}
    return out


# ----------------------------------------------------------------------------------------------
# Shipped datasets: the same models in numpy, from the start fitbench used.

def read_csv_columns(path, card):
    import csv
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(l for l in f if not l.startswith("#"))]
    header = rows[0]
    data = np.array([[float(c) for c in r] for r in rows[1:] if r])
    return {h: data[:, i] for i, h in enumerate(header)}


UNIT_TO_SI = {"m/s": 1.0, "cm/s": 1e-2, "N": 1.0, "mN": 1e-3, "s": 1.0, "m": 1.0, "mm": 1e-3, "V": 1.0,
              "m^2": 1.0, "kg/m^3": 1.0, "kg/m": 1.0, "um": 1e-6, "1": 1.0}


def dataset_problem(csv_path, fit_json):
    card = json.load(open(os.path.splitext(csv_path)[0] + ".json"))
    cols = read_csv_columns(csv_path, card)
    var = {v: cols[m["column"]] * UNIT_TO_SI[m["unit"]] for v, m in card["columns"].items()}
    const = {k: c["value"] * UNIT_TO_SI[c["unit"]] for k, c in card.get("constants", {}).items()}
    names = list(fit_json["parameters"].keys())
    order = {"drag": ["C_D"], "decay": ["x0", "zeta", "omega", "v0", "offset"]}[card["model"]]
    start = np.array([fit_json["parameters"][n]["initial"] for n in order])
    true_parameters = dict(card["provenance"]["true_parameters"])
    if card["model"] == "decay" and "x0" not in true_parameters:
        # A card written with the former (y0, phi) parameters: x0 = y0 cos phi, v0 = -y0 (zeta omega cos phi + omega_d sin phi).
        y0, phi = true_parameters["y0"]["value"], true_parameters["phi"]["value"]
        z, w = true_parameters["zeta"]["value"], true_parameters["omega"]["value"]
        wd = w * np.sqrt(1 - z * z)
        true_parameters["x0"] = {"value": y0 * np.cos(phi)}
        true_parameters["v0"] = {"value": -y0 * (z * w * np.cos(phi) + wd * np.sin(phi))}
    truth = np.array([true_parameters[n]["value"] for n in order])
    lo = np.array([fit_json["parameters"][n]["min"] if fit_json["parameters"][n]["min"] is not None else -np.inf for n in order])
    hi = np.array([fit_json["parameters"][n]["max"] if fit_json["parameters"][n]["max"] is not None else np.inf for n in order])
    if card["model"] == "drag":
        k = 0.5 * const["rho"] * const["S"]
        def model(b, v=var):
            return k * b[0] * v["U"] ** 2
        y = var["F"]
    else:
        def model(b, v=var):
            # fitbench's decay for zeta < 1 (the benchmark bounds zeta to [0, 0.9]).
            x0, z, w, v0, off = b
            wd = w * np.sqrt(1 - z * z)
            t = v["t"]
            return off + np.exp(-z * w * t) * (x0 * np.cos(wd * t) + (v0 + z * w * x0) * np.sin(wd * t) / wd)
        y = var["y"]
    return {"name": os.path.splitext(os.path.basename(csv_path))[0], "model": model, "y": y, "start": start,
            "truth": truth, "lo": lo, "hi": hi, "order": order, "stderr": np.array(
                [fit_json["parameters"][n]["stderr"] for n in order])}


def dataset_peers(p, repeat):
    out = {}
    def err(b):  # max over parameters of |error| / fitbench's standard error
        return float(np.max(np.abs((np.asarray(b) - p["truth"]) / p["stderr"])))
    bounded = np.isfinite(p["lo"]).any() or np.isfinite(p["hi"]).any()
    for label, method, tight in [("scipy lm", "lm", False), ("scipy lm tight", "lm", True),
                                 ("scipy trf", "trf", False), ("scipy trf tight", "trf", True)]:
        kwargs = {"method": method}
        if method == "trf" and bounded:
            kwargs["bounds"] = (p["lo"], p["hi"])
        if tight:
            kwargs.update(ftol=1e-15, xtol=1e-15, gtol=1e-15, max_nfev=100000)
        def run(kwargs=kwargs):
            return least_squares(lambda b: p["model"](b) - p["y"], p["start"], **kwargs)
        res, seconds = time_fit(run, repeat)
        out[label] = {"error": err(res.x), "seconds": seconds, "evaluations": int(res.nfev)}
    if lmfit is not None:
        params = lmfit.Parameters()
        for n, s, lo, hi in zip(p["order"], p["start"], p["lo"], p["hi"]):
            params.add(n, value=s, min=lo, max=hi)
        def residual(q):
            return p["model"]([q[n].value for n in p["order"]]) - p["y"]
        res, seconds = time_fit(lambda: lmfit.minimize(residual, params, method="leastsq"), repeat)
        out["lmfit"] = {"error": err([res.params[n].value for n in p["order"]]), "seconds": seconds,
                        "evaluations": int(res.nfev)}
    return out


# ----------------------------------------------------------------------------------------------

def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(here)
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fitbench", default=os.path.join(root, "build", "fitbench"))
    ap.add_argument("--nist", default=os.path.join(root, "..", "shared", "nist"))
    ap.add_argument("--datasets", default=os.path.join(root, "datasets"))
    ap.add_argument("--repeat", type=int, default=20)
    ap.add_argument("--seeds", type=int, default=50, help="seeds of the global-stage comparison (--global)")
    ap.add_argument("--global", dest="global_stage", action="store_true",
                    help="also run tools/global_benchmark.py (the global stage against differential_evolution)")
    ap.add_argument("--markdown", default="")
    ap.add_argument("--whole-process", action="store_true",
                    help="also run tools/whole_process_benchmark.py (10^3..10^6 samples, whole process, against scipy)")
    args = ap.parse_args()
    if args.whole_process:
        argv = [sys.executable, os.path.join(here, "whole_process_benchmark.py"), "--fitbench", args.fitbench]
        subprocess.run(argv + (["--markdown", args.markdown] if args.markdown else []), check=True)

    if args.global_stage:
        argv = [sys.executable, os.path.join(here, "global_benchmark.py"), "--fitbench", args.fitbench,
                "--datasets", args.datasets, "--nist", args.nist, "--seeds", str(args.seeds)]
        subprocess.run(argv + (["--markdown", args.markdown] if args.markdown else []), check=True)

    bench = json.loads(subprocess.run(
        [args.fitbench, "bench", "--nist", args.nist, "--datasets", args.datasets, "--repeat", str(args.repeat)],
        check=True, capture_output=True, text=True).stdout)

    out = []
    out.append("Machine: %s, %s, Python %s, scipy %s, lmfit %s. Command: `tools/peer_benchmark.py --repeat %d`."
               % (platform.processor() or platform.machine(), cpu_model(), platform.python_version(),
                  __import__("scipy").__version__, lmfit.__version__ if lmfit else "absent", args.repeat))
    out.append("")
    out.append("Times are medians over %d fits inside one process (fitbench: `fitbench bench`, C++; peers: this "
               "script, Python), in milliseconds; ratio = fitbench time / peer time (below 1: fitbench faster)." % args.repeat)
    out.append("")

    # NIST.
    peers_order = ["scipy lm", "scipy lm tight", "scipy trf", "scipy trf tight", "lmfit"]
    out.append("### NIST StRD (LRE: certified digits, min over parameters / of the residual sum of squares, capped at 11)")
    out.append("")
    out.append("| problem | start | fitbench LRE | fitbench ms | " + " | ".join(
        "%s LRE | %s ms | ratio" % (p, p) for p in peers_order) + " |")
    out.append("|" + "---|" * (4 + 3 * len(peers_order)))
    totals = {"fitbench": [0, 0.0]}
    for p in peers_order:
        totals[p] = [0, 0.0]
    problems = {}
    for entry in bench["nist"]:
        name, start = entry["name"], entry["start"]
        if name not in problems:
            problems[name] = read_nist(os.path.join(args.nist, name + ".dat"))
        prob = problems[name]
        peers = nist_peers(prob, start, args.repeat)
        fb_lre = min(entry["lre_params"], 11 if name == "Lanczos1" else entry["lre_ssr"])
        row = "| %s | %d | %.1f | %.3f |" % (name, start, fb_lre, entry["seconds"] * 1e3)
        totals["fitbench"][0] += fb_lre >= 6
        totals["fitbench"][1] += entry["seconds"]
        for p in peers_order:
            r = peers.get(p)
            if r is None:
                row += " - | - | - |"
                continue
            l = min(r["lre"], 11 if name == "Lanczos1" else r["lre_ssr"])
            totals[p][0] += l >= 6
            totals[p][1] += r["seconds"] if math.isfinite(r["seconds"]) else 0.0
            row += " %.1f | %.3f | %.2f |" % (l, r["seconds"] * 1e3, entry["seconds"] / r["seconds"]
                                               if r["seconds"] > 0 else float("nan"))
        out.append(row)
    n = len(bench["nist"])
    out.append("| **at LRE >= 6** | | **%d/%d** | %.1f |" % (totals["fitbench"][0], n, totals["fitbench"][1] * 1e3) +
               "".join(" **%d/%d** | %.1f | %.2f |" % (totals[p][0], n, totals[p][1] * 1e3,
                                                        totals["fitbench"][1] / totals[p][1] if totals[p][1] else float("nan"))
                       for p in peers_order))
    out.append("")

    # Shipped datasets.
    out.append("### Shipped datasets (error: max over parameters of |estimate − truth| / fitbench's standard error)")
    out.append("")
    out.append("| dataset | fitbench error | fitbench ms | " + " | ".join("%s error | %s ms | ratio" % (p, p) for p in peers_order) + " |")
    out.append("|" + "---|" * (3 + 3 * len(peers_order)))
    for entry in bench["datasets"]:
        csv_path = os.path.join(args.datasets, entry["name"] + ".csv")
        p = dataset_problem(csv_path, entry["fit"])
        peers = dataset_peers(p, args.repeat)
        fb = np.array([entry["fit"]["parameters"][n]["value"] for n in p["order"]])
        fb_err = float(np.max(np.abs((fb - p["truth"]) / p["stderr"])))
        row = "| %s | %.2f | %.3f |" % (entry["name"], fb_err, entry["seconds"] * 1e3)
        for q in peers_order:
            r = peers.get(q)
            row += " %.2f | %.3f | %.2f |" % (r["error"], r["seconds"] * 1e3, entry["seconds"] / r["seconds"]) if r else " - | - | - |"
        out.append(row)
    out.append("")

    text = "\n".join(out)
    print(text)
    if args.markdown:
        write_markdown(args.markdown, text)


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip() + ", %d cores" % os.cpu_count()
    except OSError:
        pass
    return "%d cores" % os.cpu_count()


def write_markdown(path, table, marker="peer-benchmark"):
    """Replaces the block between <!-- MARKER:begin --> and <!-- MARKER:end --> in path (appends it
    when absent), atomically."""
    begin, end = "<!-- %s:begin -->" % marker, "<!-- %s:end -->" % marker
    old = open(path).read() if os.path.exists(path) else ""
    block = begin + "\n" + table + "\n" + end
    if begin in old and end in old:
        new = old[:old.index(begin)] + block + old[old.index(end) + len(end):]
    else:
        new = old + ("\n" if old else "") + block + "\n"
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(new)
    os.replace(tmp, path)


if __name__ == "__main__":
    sys.exit(main())
