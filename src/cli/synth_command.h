#pragma once
// `fitbench synth MODEL -o OUT.csv [--param NAME=VALUE ...] [--const NAME=VALUE [UNIT] ...] [--range
// MIN MAX] [--points N] [--noise SIGMA] [--seed S] [--unit VAR=UNIT] ...`: a synthetic dataset of any
// registered model, the CSV and its card (OUT with extension .json, recording the true parameters,
// the seed and the command line), written together, atomically (fitbench/core/synth.h).
#include <CLI/CLI.hpp>

namespace fitbench::cli {

// Registers the subcommand on `app`; the options live until the program ends.
CLI::App* add_synth_command(CLI::App& app);

// Runs it after app.parse(); `argc`, `argv` are the command line, recorded in the card. Returns the
// exit code. Throws InputError.
int run_synth_command(int argc, char** argv);

}  // namespace fitbench::cli
