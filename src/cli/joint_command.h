#pragma once
// `fitbench fit --joint A B [C …] [-o OUT.json] [-q] [--max-iterations N] [--global ...]`: one fit of several
// datasets with parameters shared across the experiments or held per experiment (the rules, names
// and errors are those of fitbench/core/joint.h). Each argument is a data file (its card is the file
// with extension .json) or a card naming its data file, as the plain `fitbench fit DATA` accepts.
//
// Prints one line per experiment (index, label, model, rows, card), a line naming the shared and the
// per-experiment parameters, then the FitResult report of the joint fit (every global parameter,
// statistics over all rows, derived values per experiment). -o writes the fit's JSON (as
// `fitbench fit`, with provenance.joint) atomically. Exit codes as `fitbench fit`: 0 converged, 1 the
// fit ran but failed or did not converge (the JSON is still written), 2 bad input (InputError,
// nothing written).
//
// With --global (`global`, not null; its settings as for `fitbench fit --global`: --method, --seed,
// --max-evaluations, --basin-hits) the global stage searches all the joint parameters, shared and
// per experiment, within their bounds, then polishes (core::fit_joint_global); the report adds the
// stage's report, the JSON its `global` and `basins` (core::add_global_members). The cards' own
// `global` blocks are not used by a joint fit: each one is named in a warning of the result, with
// the remedy (give --global).
//
// --plot is refused (InputError, exit 2): report::plot_fit_svg draws one curve over one input, and
// the joint model's curve grid has no `experiment` variable to say whose curve it is.
//
// Wiring in main.cc: the `fit` subcommand's option `--joint` (at least two values, excluding DATA
// and --card); when given:  return fitbench::cli::run_joint_fit(joint, output, plot, quiet, fit_options, global);
#include <string>
#include <vector>

#include "fitbench/core/fit.h"
#include "fitbench/core/global.h"

namespace fitbench::cli {

// Runs the joint fit of `inputs` (data files or cards); returns the exit code. Throws InputError.
int run_joint_fit(const std::vector<std::string>& inputs, const std::string& output, const std::string& plot, bool quiet,
                  const core::FitOptions& options, const core::GlobalOptions* global = nullptr);

}  // namespace fitbench::cli
