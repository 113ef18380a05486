#include "refine_command.h"

#include <filesystem>
#include <iostream>

#include "fitbench/errors.h"
#include "fitbench/io/card.h"
#include "fitbench/report/plot.h"
#include "fitbench/report/refine_report.h"
#include "command_support.h"
#include "option_checks.h"

namespace fs = std::filesystem;

namespace fitbench::cli {

// The refine plots of a data file, in the folder `plots_dir`: fit, residuals, autocorrelation.
std::vector<std::string> refine_plot_paths(const std::string& data_path, const std::string& plots_dir) {
  const std::string stem = fs::path(data_path).stem().string();
  std::vector<std::string> paths;
  for (const char* kind : {"_refine_fit.svg", "_refine_residuals.svg", "_refine_acf.svg"}) {
    paths.push_back((fs::path(plots_dir) / (stem + kind)).string());
  }
  return paths;
}

// Runs refine and renders its outputs: the JSON text, the Markdown report and (with plots_dir) the
// plots, rendered to temporaries of `pending` (committed by the caller).
RefineOutputs refine_outputs(const fitbench::models::Model& model, const fitbench::core::Dataset& dataset,
                             const fitbench::core::ParameterTable& table, const fitbench::refine::RefineOptions& options,
                             const std::string& plots_dir, const std::string& report_path,
                             fitbench::io::OutputSet& pending) {
  RefineOutputs o;
  auto& r = o.result;
  r = fitbench::refine::refine_with_provenance(model, dataset, table, options);
  if (!plots_dir.empty()) {
    const std::vector<std::string> plot_paths = refine_plot_paths(dataset.card.data_path, plots_dir);
    fitbench::report::RefinePlotPaths paths;
    paths.fit = pending.rendered(plot_paths[0]);
    paths.residuals = pending.rendered(plot_paths[1]);
    paths.autocorrelation = pending.rendered(plot_paths[2]);
    try {
      fitbench::report::plot_refine_svgs(dataset, r, paths);
    } catch (const InputError& e) {
      pending.rethrow_for_final(e);
    }
    const fs::path report_dir = report_path.empty() || fitbench::io::is_standard_output(report_path)
                                    ? fs::current_path()
                                    : fs::absolute(report_path).parent_path();
    for (const auto& p : plot_paths) o.plot_names.push_back(fs::relative(fs::absolute(p), report_dir).generic_string());
  }
  o.json_text = r.to_json().dump(2) + "\n";
  const std::string& title = dataset.card.title;
  o.markdown = fitbench::report::refine_markdown(r, title.empty() ? dataset.card.data_path : title, o.plot_names);
  return o;
}

namespace {

int cmd_refine(const std::string& data, const std::string& card, const std::string& output, const std::string& report_path,
               const std::string& plots_dir, bool quiet, fitbench::refine::RefineOptions options) {
  if (!plots_dir.empty() && !fitbench::report::gnuplot_available()) {
    throw InputError(plots_dir, "gnuplot not found: install it (Debian: apt-get install gnuplot-nox) or drop --plots");
  }
  if (!fs::exists(data)) throw InputError(data, "no such file");
  if (!card.empty() && !fs::exists(card)) throw InputError(card, "card not found (given with --card)");
  if (!plots_dir.empty() && fs::exists(plots_dir) && !fs::is_directory(plots_dir)) {
    throw InputError(plots_dir, "--plots must name a folder (it is a file)");
  }
  const auto [card_path, data_path] = locate(data, card);
  const fitbench::io::Card c = fitbench::io::read_card(card_path, data_path);
  std::vector<fitbench::io::RolePath> outputs = {{"-o", output}, {"--report", report_path}};
  if (!plots_dir.empty()) {
    for (const auto& p : refine_plot_paths(c.data_path, plots_dir)) outputs.push_back({"--plots", p});
  }
  fitbench::io::check_outputs({{"the data file", c.data_path}, {"the card", c.path}}, outputs);
  const auto& model = find_model(c.model, "card " + c.path + ": model");
  fitbench::core::Dataset dataset = fitbench::core::load_dataset(c, model);
  if (model.spec.inputs.size() != 1 && !plots_dir.empty()) {
    throw InputError(plots_dir, "plots support models with one input variable");
  }
  const fitbench::core::ParameterTable table = fitbench::refine::refine_start(c, model, dataset, options.fit, !quiet);
  if (!quiet) options.progress = &std::cerr;
  fitbench::io::OutputSet pending;
  const RefineOutputs outs = refine_outputs(model, dataset, table, options, plots_dir, report_path, pending);
  const auto& r = outs.result;
  const auto& plot_names = outs.plot_names;
  if (!report_path.empty()) pending.add(report_path, outs.markdown);
  if (!output.empty()) pending.add(output, outs.json_text);
  pending.commit_all();
  if (!quiet) {
    // With -o - or --report - that output alone is on standard output; the report goes to standard error.
    const bool to_stdout = fitbench::io::is_standard_output(output) || fitbench::io::is_standard_output(report_path);
    std::ostream& shown = to_stdout ? std::cerr : std::cout;
    shown << r.report();
    if (!output.empty() && !fitbench::io::is_standard_output(output)) shown << "\nwrote " << output << "\n";
    if (!report_path.empty() && !fitbench::io::is_standard_output(report_path)) shown << "wrote " << report_path << "\n";
    if (!plots_dir.empty()) shown << "wrote " << plots_dir << "/ (" << plot_names.size() << " plots)\n";
  }
  if (!r.baseline.converged()) {
    std::cerr << "fitbench: the baseline fit " << (r.baseline.status == fitbench::core::FitStatus::kFailed ? "failed" : "did not converge")
              << ": " << r.baseline.solver_message << "\n";
    return fitbench::kExitFitFailed;
  }
  return fitbench::kExitSuccess;
}

struct RefineCommandOptions {
  std::string data, card, output, report, plots;
  bool quiet = false, white_only = false, keep_every_row = false;
  refine::RefineOptions refine;
};

RefineCommandOptions& options() {
  static RefineCommandOptions o;
  return o;
}

}  // namespace

CLI::App* add_refine_command(CLI::App& app) {
  RefineCommandOptions& o = options();
  auto* refine = app.add_subcommand(
      "refine", "fit, trace structure left in the residual to a missing physical effect, add it, report before/after");
  refine->add_option("DATA", o.data, "data file (its card is DATA with extension .json) or a card naming its data")
      ->required();
  refine->add_option("--card", o.card, "card file (default: DATA with extension .json)");
  refine->add_option("-o,--output", o.output, "write the JSON (baseline, final, candidates, before/after, verdict) here");
  refine->add_option("--report", o.report, "write a Markdown report here");
  refine->add_option("--plots", o.plots, "write SVG plots into this folder (fit, residuals, autocorrelation); needs gnuplot");
  refine->add_option("--max-effects", o.refine.max_effects, "effects added at most")
      ->capture_default_str()
      ->check(whole_number(0, 20));
  refine->add_option("--alpha", o.refine.alpha, "family significance level of one round's acceptance test")
      ->capture_default_str()
      ->check(finite_number())
      ->check(CLI::Range(1e-12, 0.5));
  refine->add_flag("-q,--quiet", o.quiet, "no report on stdout, no progress on stderr");
  refine->add_flag("--white-noise-only", o.white_only,
                   "do not try AR or ambient-forcing noise models (a card's noise block still applies)");
  refine->add_flag("--no-free-decay-check", o.keep_every_row,
                   "keep every row: do not look for where a free decay begins (as the card's "
                   "\"refine\": {\"free_decay_check\": false})");
  add_solver_options(refine);
  return refine;
}

int run_refine_command() {
  RefineCommandOptions& o = options();
  o.refine.fit = solver_options();
  o.refine.noise_models = !o.white_only;
  o.refine.free_decay_check = !o.keep_every_row;
  return cmd_refine(o.data, o.card, o.output, o.report, o.plots, o.quiet, o.refine);
}

}  // namespace fitbench::cli
