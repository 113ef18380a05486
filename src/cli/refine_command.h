#pragma once
// `fitbench refine DATA [--card CARD] [-o OUT.json] [--report OUT.md] [--plots DIR]`: fit, trace the
// structure left in the residual to a missing physical effect, add it and report the error before
// and after (fitbench/refine/refine.h). Outputs are written atomically, together. Exit codes: 0 the
// baseline fit converged (whatever the verdict), 1 it failed or did not converge, 2 bad input
// (InputError, nothing written).
//
// refine_outputs() is also what `fitbench run` refines each dataset with.
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "fitbench/core/dataset.h"
#include "fitbench/core/parameter_table.h"
#include "fitbench/io/files.h"
#include "fitbench/models/model.h"
#include "fitbench/refine/refine.h"

namespace fitbench::cli {

// A refine and the texts it writes.
struct RefineOutputs {
  refine::RefineResult result;
  std::string json_text, markdown;
  std::vector<std::string> plot_names;  // relative to the report's folder
};

// The refine plots of a data file, in the folder `plots_dir`: fit, residuals, autocorrelation.
std::vector<std::string> refine_plot_paths(const std::string& data_path, const std::string& plots_dir);

// Runs refine and renders its outputs: the JSON text, the Markdown report and (with plots_dir) the
// plots, rendered to temporaries of `pending` (committed by the caller).
RefineOutputs refine_outputs(const models::Model& model, const core::Dataset& dataset, const core::ParameterTable& table,
                             const refine::RefineOptions& options, const std::string& plots_dir,
                             const std::string& report_path, io::OutputSet& pending);

// Registers the subcommand on `app`; the options live until the program ends.
CLI::App* add_refine_command(CLI::App& app);

// Runs it after app.parse(); returns the exit code. Throws InputError.
int run_refine_command();

}  // namespace fitbench::cli
