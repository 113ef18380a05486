#!/usr/bin/python3
"""Whole-process benchmark: `fitbench fit` against a Python + scipy script (tools/peer_decay_fit.py)
on free-decay records of 10^3 to 10^6 samples, run as a user runs them (one process per fit, reading
the CSV, writing the result), alternating the programs, with medians and peak memory.

    tools/whole_process_benchmark.py [--fitbench build/fitbench] [--before OLD_BINARY]
                                     [--sizes 1000,10000,100000,1000000] [--repeat 5]
                                     [--markdown BENCHMARKS.md]

The records are written by `fitbench synth decay` (seed 1, noise 5 um, the model's example:
x0 = 1 mm, zeta = 0.14, omega = 54 rad/s over 0.6 s) into a temporary folder, with y in mm and the
card's sigma. fitbench runs with its defaults on one thread and on every core (--threads), and with
the QR step forced (--linear-solver qr; the default, auto, takes the normal equations above 10^5
rows); --before adds an older
fitbench binary (one thread and every core) so that a speed-up is measured in the same run.
Time: wall clock of the whole process (median of --repeat runs; GNU time's own start-up, about a
millisecond, included for every program alike); memory: the process's peak resident set (GNU time's
%M). The fitted values of every fitbench run are compared with
scipy's (largest relative difference over the five parameters).
"""
import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

from peer_benchmark import cpu_model, write_markdown  # same folder

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
NAMES = ("x0", "zeta", "omega", "v0", "offset")


GNU_TIME = "/usr/bin/time"  # Debian's `time` package


def run_measured(argv, env=None):
    """Runs argv to completion; returns (wall seconds, peak resident set in MB, stdout). The peak comes
    from GNU time (-f %M) where it is installed: a child forked from this Python process would count
    Python's own pages until it execs; otherwise from getrusage of the children (the largest so far: an upper bound)."""
    with tempfile.NamedTemporaryFile(prefix="fitbench-wp-rss-") as rss:
        timed = [GNU_TIME, "-f", "%M", "-o", rss.name] + argv if os.path.exists(GNU_TIME) else argv
        start = time.perf_counter()
        proc = subprocess.Popen(timed, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
        out, err = proc.communicate()
        seconds = time.perf_counter() - start
        if proc.returncode != 0:
            sys.exit("%s failed (%d): %s" % (" ".join(argv), proc.returncode, err.decode(errors="replace")))
        if timed is argv:
            return seconds, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0, out
        return seconds, int(open(rss.name).read().split()[-1]) / 1024.0, out


def fitted_values(json_path):
    """(values, standard errors) of the fit JSON, in NAMES order."""
    fit = json.load(open(json_path))
    return ([fit["parameters"][k]["value"] for k in NAMES], [fit["parameters"][k]["stderr"] for k in NAMES])


def differences(fitted, reference):
    """Largest relative difference of the values from the reference's, and largest difference in units
    of fitbench's standard error (a parameter near zero, such as the offset, has a large relative
    difference at any precision the data support)."""
    values, errors = fitted
    relative = max(abs(x - y) / max(abs(y), 1e-300) for x, y in zip(values, reference))
    in_errors = max(abs(x - y) / e for x, y, e in zip(values, reference, errors))
    return relative, in_errors


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fitbench", default=os.path.join(ROOT, "build", "fitbench"))
    ap.add_argument("--before", default="", help="an older fitbench binary, measured alongside")
    ap.add_argument("--sizes", default="1000,10000,100000,1000000")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--markdown", default="")
    args = ap.parse_args()
    cores = os.cpu_count() or 1
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    peer = [sys.executable if sys.executable.startswith("/usr/bin/") else "/usr/bin/python3",
            os.path.join(ROOT, "tools", "peer_decay_fit.py")]
    programs = [("fitbench, 1 thread", [args.fitbench], ["--threads", "1"]),
                ("fitbench, %d threads" % cores, [args.fitbench], ["--threads", str(cores)]),
                ("fitbench --linear-solver qr, %d threads" % cores, [args.fitbench],
                 ["--threads", str(cores), "--linear-solver", "qr"])]
    if args.before:
        help_text = subprocess.run([args.before, "fit", "--help"], capture_output=True, text=True).stdout
        if "--threads" in help_text:
            programs += [("before, 1 thread", [args.before], ["--threads", "1"]),
                         ("before, %d threads" % cores, [args.before], ["--threads", str(cores)])]
        else:  # from before --threads: one thread
            programs += [("before", [args.before], [])]
    rows = []
    with tempfile.TemporaryDirectory(prefix="fitbench-wp-") as tmp:
        for n in [int(s) for s in args.sizes.split(",")]:
            csv = os.path.join(tmp, "decay_%d.csv" % n)
            card = os.path.join(tmp, "decay_%d.json" % n)
            subprocess.run([args.fitbench, "synth", "decay", "-o", csv, "--points", str(n), "--noise", "5e-6",
                            "--seed", "1", "--unit", "y=mm"], check=True, stdout=subprocess.DEVNULL)
            times = {name: [] for name, _, _ in programs}
            times["scipy"] = []
            memory = {name: 0.0 for name in times}
            values = {}
            for rep in range(args.repeat):
                # Alternate the programs, and their order from one repetition to the next.
                order = list(programs) + [("scipy", None, None)]
                if rep % 2:
                    order.reverse()
                for name, binary, extra in order:
                    if binary is None:
                        s, mb, out = run_measured(peer + [csv, card], env)
                        values["scipy"] = json.loads(out)["x"]
                    else:
                        out_json = os.path.join(tmp, "fit.json")
                        argv = binary + ["fit", csv, "-o", out_json] + extra
                        s, mb, _ = run_measured(argv, env)
                        values[name] = fitted_values(out_json)
                    times[name].append(s)
                    memory[name] = max(memory[name], mb)
                print("n = %d, repetition %d of %d done" % (n, rep + 1, args.repeat), file=sys.stderr)
            rows.append((n, {k: statistics.median(v) for k, v in times.items()}, memory,
                         {k: differences(v, values["scipy"]) for k, v in values.items() if k != "scipy"}))
    names = [name for name, _, _ in programs]
    lines = ["Machine: %s. Command: `tools/whole_process_benchmark.py --repeat %d%s`." %
             (cpu_model(), args.repeat, " --before OLD" if args.before else ""), "",
             "Whole process, wall clock, median of %d alternating runs (s); peak resident memory (MB); "
             "ratio = fitbench time / scipy time; difference = largest difference of the fitted values "
             "from scipy's, relative and in standard errors." % args.repeat, ""]
    # One table per program against scipy: rows are sizes.
    for name in names:
        lines += ["**%s** against scipy" % name, "",
                  "| samples | scipy s | %s s | ratio | scipy MB | %s MB | difference (relative; in standard errors) |"
                  % (name, name), "|---|---|---|---|---|---|---|"]
        for n, t, mem, diff in rows:
            relative, in_errors = diff[name]
            lines.append("| %d | %.3f | %.3f | %.2f | %.0f | %.0f | %.1e; %.1e |" %
                         (n, t["scipy"], t[name], t[name] / t["scipy"], mem["scipy"], mem[name], relative, in_errors))
        lines.append("")
    text = "\n".join(lines)
    print(text)
    if args.markdown:
        write_markdown(args.markdown, text, "whole-process")
    return 0


if __name__ == "__main__":
    sys.exit(main())
