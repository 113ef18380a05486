#pragma once
// Internal to src/cli: what several commands share. The model name of a card resolved through the
// registry, DATA [--card CARD] resolved into a card and a data file, the solver options every fitting
// command takes (one FitOptions for the whole process, set by whichever command is parsed), and the
// short number format of the tables the commands print.
#include <string>
#include <utility>

#include <CLI/CLI.hpp>

#include "fitbench/core/fit.h"
#include "fitbench/models/model.h"

namespace fitbench::cli {

// The registered model `name`; throws InputError(where, "unknown model ... (known models: ...)").
const models::Model& find_model(const std::string& name, const std::string& where);

// DATA [--card CARD] as (card path, data path). DATA may itself be a card (.json) naming its data
// file; the data path is then empty (the card names it).
std::pair<std::string, std::string> locate(const std::string& data, const std::string& card);

// `v` with `digits` significant digits (%g).
std::string fmt(double v, int digits = 5);

// The solver options of this process (--max-iterations, --linear-solver), added to `sub`.
core::FitOptions& solver_options();
void add_solver_options(CLI::App* sub);

}  // namespace fitbench::cli
