#pragma once
// `fitbench profile FIT.json PARAM [--points N] [--range LO HI] [--out DIR] [-q]`: the profile
// likelihood of PARAM around the fit FIT.json (core/profile.h). The dataset and card are those of
// the fit's provenance (provenance.dataset and .card, as paths from the folder fitbench runs in; their
// SHA-256 must still be the recorded ones), loaded as `fitbench fit` loads them, with the parameters
// a `fit --from` took (provenance.from, its file checked the same way) taken again; the solver
// settings are the fit's (solver.settings). Writes DIR/<FIT stem>.profile_<PARAM>.json (schema
// "profile", schema/profile.schema.json) and, when gnuplot is installed, the plot
// DIR/<FIT stem>.profile_<PARAM>.svg (DIR: the fit's folder unless --out; created if absent), and
// prints the report. --range in SI. Refused (InputError, exit 2, nothing written): a fit that is not
// converged, a joint fit, a fit whose model is not its card's (refine's final fit with effects), a
// card or dataset that changed, and core::profile_likelihood's errors (an unknown PARAM is named).
// Exit 0 otherwise, whatever the profile says.
#include <CLI/CLI.hpp>

namespace fitbench::cli {

// Registers the subcommand on `app`; the options live until the program ends.
CLI::App* add_profile_command(CLI::App& app);

// Runs it after app.parse(); returns the exit code. Throws InputError.
int run_profile_command();

}  // namespace fitbench::cli
