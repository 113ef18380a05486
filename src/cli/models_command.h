#pragma once
// `fitbench models [--json]`: every registered model with its variables, channels, parameters (units,
// bounds), constants, the effects refine may add to it and the noise models it accepts; as text or
// as JSON on stdout (the JSON is core::model_catalogue(), fitbench/core/model_catalogue.h).
#include <CLI/CLI.hpp>

namespace fitbench::cli {

// Registers the subcommand on `app`; the options live until the program ends.
CLI::App* add_models_command(CLI::App& app);

// Runs it after app.parse(); returns the exit code (kExitSuccess).
int run_models_command();

}  // namespace fitbench::cli
