#pragma once
// `fitbench fit DATA [--card CARD] [-o OUT.json] [--plot OUT.svg] [--global ...] [--from FIT.json]`
// and `fitbench fit --joint A B ...`: one fit of the model a card names to its data file. Prints the
// report (on standard error when -o - or --plot - puts an output on standard output), writes the JSON
// parameter set and the plot atomically, together. Exit codes: 0 converged, 1 the fit ran but failed
// or did not converge (the JSON is still written), 2 bad input (InputError, nothing written).
//
// Both fit a card with core::fit_card (core/fit_card.h), as `fitbench run` does each dataset.
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "fitbench/core/fit_card.h"
#include "fitbench/io/card.h"
#include "fitbench/io/files.h"
#include "fitbench/models/model.h"

namespace fitbench::cli {

// Renders the plot of a fit (core::fit_card) to a temporary of `outputs` (committed with the
// command's other outputs).
void render_plot(const core::CardFit& out, const std::string& path, io::OutputSet& outputs);

// Registers the subcommand on `app`; the options live until the program ends.
CLI::App* add_fit_command(CLI::App& app);

// Runs it after app.parse(); returns the exit code. Throws InputError.
int run_fit_command();

}  // namespace fitbench::cli
