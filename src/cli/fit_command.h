#pragma once
// `fitbench fit DATA [--card CARD] [-o OUT.json] [--plot OUT.svg] [--global ...] [--from FIT.json]`
// and `fitbench fit --joint A B ...`: one fit of the model a card names to its data file. Prints the
// report (on standard error when -o - or --plot - puts an output on standard output), writes the JSON
// parameter set and the plot atomically, together. Exit codes: 0 converged, 1 the fit ran but failed
// or did not converge (the JSON is still written), 2 bad input (InputError, nothing written).
//
// run_fit() is also what `fitbench run` fits each dataset with.
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "fitbench/core/fit_card.h"
#include "fitbench/io/card.h"
#include "fitbench/io/files.h"
#include "fitbench/models/model.h"

namespace fitbench::cli {

// One fit (core/fit_card.h) and the JSON text it writes.
struct FitOutcome : core::CardFit {
  std::string json_text;
};

// core::fit_card(), and the JSON text. Throws InputError for bad input; the fit's own outcome is its
// status.
FitOutcome run_fit(const io::Card& card, const core::FitOptions& options,
                   const core::GlobalOptions* global_options = nullptr, const std::string& from = "");

// Renders the fit's plot to a temporary of `outputs` (committed with the command's other outputs).
void render_plot(const FitOutcome& out, const std::string& path, io::OutputSet& outputs);

// Registers the subcommand on `app`; the options live until the program ends.
CLI::App* add_fit_command(CLI::App& app);

// Runs it after app.parse(); returns the exit code. Throws InputError.
int run_fit_command();

}  // namespace fitbench::cli
