#pragma once
// `fitbench bench-global [--datasets DIR] [--nist DIR] [--seeds N] [--methods LIST]`: the global
// stage on multimodal problems whose card starts are far from the optimum, for
// tools/global_benchmark.py, which runs scipy's differential_evolution on the same problems and
// writes the side-by-side table (BENCHMARKS.md). Prints one JSON document on stdout:
//   {seeds, problems: [{name, description, kind, parameters, lower, upper, start, t?, y?, nist_file?,
//     local: {cost, values, status}, reference: {cost, values},
//     methods: [{method, runs: [{seed, evaluations, next_basin_cost, cost, values, converged, seconds}]}]}]}
// Every cost is ½ Σ r² (no sigma: the peers minimise the same sum). `reference` is the lowest
// polished cost seen by any run or by the local fit from the generating (decay) or certified (NIST)
// values; `kind` says which model the peer evaluates ("decay", "decay+second_mode", "nist"), and
// decay problems carry their data (t [s], y [m]) so that the peer fits the same numbers.
// The problems (core/global_benchmark.h holds them; each needs its file; one whose file is absent is left out with a message
// on stderr):
//   decay_000_ipmc_water   decay, start omega = 420 rad/s, zeta = 0.7 (the rest from the data);
//                          bounds x0 [-0.01, 0.01] m, zeta [0, 0.9], omega [1, 500] rad/s,
//                          v0 [-5, 5] m/s, offset [-1e-4, 1e-4] m
//   decay_103+second_mode  the shipped record with a second bending mode, the decay with its
//                          second_mode effect fitted globally: the decay from the data-driven
//                          start, the effect from A2 = 0.1 mm, zeta2 = 0.3, ratio = 10, phi2 = 0
//                          (its truth: 0.15 mm, 0.022, 6.3); the decay's bounds as above, the
//                          effect's own with A2 <= 0.01 m
//   NIST <name>            from NIST start 1 clamped into bounds one decade wide around the
//                          certified values ([c/√10, c·√10] for c > 0, mirrored for c < 0), the
//                          problems of --nist-problems (default: Eckerle4, Hahn1 and MGH10, the
//                          ones of the 27 where the local fit from that start misses the
//                          certified minimum; Lanczos1's 2e-4 of a cost of 7e-26 is rounding)
// Input errors (unknown method) throw fitbench::InputError naming "bench-global --methods".
#include <CLI/CLI.hpp>

namespace fitbench::cli {

CLI::App* add_global_bench_command(CLI::App& app);
int run_global_bench_command();

}  // namespace fitbench::cli
