#pragma once
// `fitbench simulate STEM [--seed S] [-o OUT.csv] [--truth PATH] [--list]`: writes one simulated lab
// experiment of the scenario table (fitbench/sim/scenarios.h): the CSV, its card next to it (.json)
// and the truth file (default <folder of OUT>/truth/<stem>.truth.json), each atomically.
// The card and data do not depend on the output paths: `-o datasets/<stem>.csv` with the
// scenario's default seed reproduces the shipped files byte for byte.
//
// Wiring in main.cc:  auto* simulate = fitbench::cli::add_simulate_command(app);
//                     ...  if (*simulate) return fitbench::cli::run_simulate_command();
// run_simulate_command() throws fitbench::InputError for an unknown stem (the message lists the
// known ones), a missing -o, or an output named .json; nothing is written then.
#include <CLI/CLI.hpp>

namespace fitbench::cli {

// Registers the subcommand on `app`; the options live until the program ends.
CLI::App* add_simulate_command(CLI::App& app);

// Runs it after app.parse(); returns the exit code (kExitSuccess).
int run_simulate_command();

}  // namespace fitbench::cli
