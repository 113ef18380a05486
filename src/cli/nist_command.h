#pragma once
// `fitbench nist DIR [-o OUT.json]`: fits every NIST StRD nonlinear regression problem (*.dat) in DIR
// from both certified starts and prints the log relative error (LRE) of the parameters and of the
// residual sum of squares against the certified values (a problem-start passes at LRE ≥ 6; Lanczos1's
// residual sum of squares, certified at the data's rounding level, is not scored). A file that cannot
// be read is reported and skipped; the others still run (exit 2 at the end). Exit 1 if a fit failed.
//
// `fitbench bench [--nist DIR] [--datasets DIR] [--repeat R]`: in-process timings (median of R fits)
// of the NIST problems and of the shipped datasets, as JSON on stdout, for tools/peer_benchmark.py.
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace fitbench::cli {

// The *.dat files of `dir`, sorted; throws InputError when it is not a folder or holds none.
std::vector<std::filesystem::path> nist_files(const std::string& dir);

// Register the subcommands on `app`; the options live until the program ends.
CLI::App* add_nist_command(CLI::App& app);
CLI::App* add_bench_command(CLI::App& app);

// Run them after app.parse(); return the exit code. Throw InputError.
int run_nist_command();
int run_bench_command();

}  // namespace fitbench::cli
