#include "fit_command.h"

#include <filesystem>
#include <iostream>
#include <vector>

#include "fitbench/core/fit_card.h"
#include "fitbench/errors.h"
#include "fitbench/report/plot.h"
#include "command_support.h"
#include "joint_command.h"
#include "option_checks.h"

namespace fs = std::filesystem;

namespace fitbench::cli {

// Renders the plot to a temporary of `outputs` (committed with the command's other outputs).
void render_plot(const core::CardFit& out, const std::string& path, fitbench::io::OutputSet& outputs) {
  try {
    fitbench::report::plot_fit_svg(*out.model, out.dataset, out.result, outputs.rendered(path));
  } catch (const InputError& e) {
    outputs.rethrow_for_final(e);
  }
}

namespace {

int cmd_fit(const std::string& data, const std::string& card, const std::string& output, const std::string& plot,
            bool quiet, const fitbench::core::FitOptions& options, const fitbench::core::GlobalOptions* global,
            const std::string& from) {
  if (!plot.empty() && !fitbench::report::gnuplot_available()) {
    throw InputError(plot, "gnuplot not found: install it (Debian: apt-get install gnuplot-nox) or drop --plot");
  }
  if (!fs::exists(data)) throw InputError(data, "no such file");
  if (!card.empty() && !fs::exists(card)) throw InputError(card, "card not found (given with --card)");
  const auto [card_path, data_path] = locate(data, card);
  const fitbench::io::Card c = fitbench::io::read_card(card_path, data_path);
  fitbench::io::check_outputs({{"the data file", c.data_path}, {"the card", c.path}, {"--from", from}},
                              {{"-o", output}, {"--plot", plot}});
  core::GlobalOptions card_global;  // the card's "global" block, with progress lines unless --quiet
  if (!global && c.global) {
    card_global = core::global_options_for(*c.global, !quiet);
    global = &card_global;
  }
  const core::CardFit out = core::fit_card(c, options, global, from);
  fitbench::io::OutputSet written;
  if (!plot.empty()) render_plot(out, plot, written);
  if (!output.empty()) written.add(output, out.document.dump(2) + "\n");
  written.commit_all();
  if (!quiet) {
    // With -o - (or --plot -) that output alone is on standard output; the report goes to standard error.
    std::ostream& shown =
        fitbench::io::is_standard_output(output) || fitbench::io::is_standard_output(plot) ? std::cerr : std::cout;
    shown << out.result.report();
    if (out.global) shown << out.global->report();
    if (!output.empty() && !fitbench::io::is_standard_output(output)) shown << "\nwrote " << output << "\n";
    if (!plot.empty() && !fitbench::io::is_standard_output(plot)) shown << "wrote " << plot << "\n";
  }
  if (!out.result.converged()) {
    std::cerr << "fitbench: the fit " << (out.result.status == fitbench::core::FitStatus::kFailed ? "failed" : "did not converge")
              << ": " << out.result.solver_message << "\n";
    return fitbench::kExitFitFailed;
  }
  return fitbench::kExitSuccess;
}

struct FitCommandOptions {
  std::string data, card, output, plot, from_fit;
  bool quiet = false, use_global = false;
  core::GlobalOptions global_options;
  std::vector<std::string> joint_inputs;
};

FitCommandOptions& options() {
  static FitCommandOptions o;
  return o;
}

}  // namespace

CLI::App* add_fit_command(CLI::App& app) {
  FitCommandOptions& o = options();
  auto* fit = app.add_subcommand("fit", "fit the model a card names to its data file; print a report, write JSON");
  // DATA is required unless --joint is given (checked when dispatching).
  auto* data_option =
      fit->add_option("DATA", o.data, "data file (CSV/TSV; its card is DATA with extension .json) or a card naming its data");
  auto* card_option = fit->add_option("--card", o.card, "card file (default: DATA with extension .json)");
  fit->add_option("-o,--output", o.output, "write the JSON parameter set here (atomically)");
  fit->add_option("--plot", o.plot, "write an SVG plot (data and fit, residuals) here; needs gnuplot");
  fit->add_flag(
      "--global", o.use_global,
      "global stage first (NLopt population search within the card's bounds), then Ceres polish; reports basins");
  fit->add_option("--from", o.from_fit,
                  "take parameters another fit identified, fixed (e.g. ipmc's omega1, zeta1 from a decay fit's JSON)");
  fit->add_option("--joint", o.joint_inputs,
                  "joint fit of several datasets A B ... (data files or cards): parameters matched by name, shared or per experiment")
      ->expected(2, -1)
      ->excludes(data_option)
      ->excludes(card_option);
  fit->add_option("--method", o.global_options.method,
                  "global method: multistart (Ceres polishes from scrambled Sobol starts, stops when the lowest basin "
                  "is reached by --basin-hits starts), crs2 (controlled random search, DE-like), isres, mlsl")
      ->capture_default_str();
  fit->add_option("--basin-hits", o.global_options.basin_hits,
                  "multistart: polished starts in the lowest basin that end the search")
      ->capture_default_str()
      ->check(whole_number(1, 1000));
  fit->add_option("--seed", o.global_options.seed, "seed of the global stage (recorded in the JSON)")
      ->capture_default_str()
      ->check(whole_number(0, UINT64_MAX));
  fit->add_option("--max-evaluations", o.global_options.max_evaluations,
                  "evaluation budget of the global stage (0: 2000 x (free parameters + 1))")
      ->capture_default_str()
      ->check(whole_number(0, 100000000));
  fit->add_flag("-q,--quiet", o.quiet, "no report on stdout");
  add_solver_options(fit);
  return fit;
}

int run_fit_command() {
  FitCommandOptions& o = options();
  if (!o.joint_inputs.empty() && !o.from_fit.empty()) {
    throw InputError("fit --from", "not applied to joint fits: fix the parameters in the cards instead");
  }
  o.global_options.progress = !o.quiet;
  if (!o.joint_inputs.empty()) {
    return run_joint_fit(o.joint_inputs, o.output, o.plot, o.quiet, solver_options(),
                         o.use_global ? &o.global_options : nullptr);
  }
  if (o.data.empty()) throw InputError("fit", "DATA is required (a data file or a card), or --joint A B ... for a joint fit");
  return cmd_fit(o.data, o.card, o.output, o.plot, o.quiet, solver_options(), o.use_global ? &o.global_options : nullptr,
                 o.from_fit);
}

}  // namespace fitbench::cli
