// fitbench command line. Exit codes: 0 success, 1 a fit ran but failed or did not converge,
// 2 bad input, configuration or usage (nothing written), 3 internal error.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <thread>

#include <csignal>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <glog/logging.h>

#include "fitbench/json_number.h"
#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/core/take_from.h"
#include "fitbench/core/global.h"
#include "fitbench/core/nist_run.h"
#include "fitbench/core/noise.h"
#include "fitbench/core/synth.h"
#include "fitbench/errors.h"
#include "fitbench/io/card.h"
#include "fitbench/io/files.h"
#include "fitbench/io/nist.h"
#include "fitbench/io/units.h"
#include "fitbench/models/registry.h"
#include "fitbench/models/row_threads.h"
#include "fitbench/refine/refine.h"
#include "fitbench/report/refine_report.h"
#include "fitbench/report/plot.h"
#include "fitbench/version.h"
#include "global_bench_command.h"
#include "hydro_command.h"
#include "joint_command.h"
#include "option_checks.h"
#include "predict_command.h"
#include "simulate_command.h"
#include "tables_command.h"

namespace fs = std::filesystem;
using fitbench::InputError;

namespace {

const fitbench::models::Model& find_model(const std::string& name, const std::string& where) {
  const auto& registry = fitbench::models::Registry::instance();
  const auto* model = registry.find(name);
  if (!model) throw InputError(where, "unknown model '" + name + "' (known models: " + registry.names() + ")");
  return *model;
}

// Resolves DATA [--card CARD] into (card path, data path). DATA may itself be a card (.json) that
// names its data file.
std::pair<std::string, std::string> locate(const std::string& data, const std::string& card) {
  if (!card.empty()) return {card, data};
  if (fs::path(data).extension() == ".json") return {data, ""};
  return {fitbench::io::default_card_path(data), data};
}

struct FitOutcome {
  const fitbench::models::Model* model = nullptr;
  fitbench::core::Dataset dataset;
  fitbench::core::FitResult result;
  std::optional<fitbench::core::GlobalResult> global;  // with --global
  std::string json_text;
};

// The basin catalogue of a global search, for the human report.
std::string basin_report(const fitbench::core::GlobalResult& g, const fitbench::models::Model& model) {
  std::ostringstream o;
  o << "\nGlobal stage: " << g.method << ", seed " << g.seed << ", " << g.evaluations << " evaluations (budget "
    << g.max_evaluations << "), " << (g.converged ? "converged" : "not converged") << "\n  " << g.message << "\n";
  o << "  Basins (distinct local minima after polishing, by cost):\n";
  std::size_t k = 0;
  for (const auto& b : g.basins) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", b.cost);
    o << "  " << ++k << ". cost " << buf << ", reached by " << b.hits << " start" << (b.hits == 1 ? "" : "s") << ":";
    for (std::size_t i = 0; i < b.parameters.size() && i < model.spec.parameters.size(); ++i) {
      std::snprintf(buf, sizeof buf, "%.6g", b.parameters[i]);
      o << " " << model.spec.parameters[i].name << " = " << buf;
    }
    o << "\n";
  }
  return o.str();
}

// Renders the plot to a temporary of `outputs` (committed with the command's other outputs).
void render_plot(const FitOutcome& out, const std::string& path, fitbench::io::OutputSet& outputs) {
  try {
    fitbench::report::plot_fit_svg(*out.model, out.dataset, out.result, outputs.rendered(path));
  } catch (const InputError& e) {
    outputs.rethrow_for_final(e);
  }
}

FitOutcome run_fit(const fitbench::io::Card& card, const fitbench::core::FitOptions& options,
                   const fitbench::core::GlobalOptions* global_options = nullptr, const std::string& from = "") {
  const auto& model = find_model(card.model, "card " + card.path + ": model");
  FitOutcome out;
  out.model = &model;
  out.dataset = fitbench::core::load_dataset(card, model);
  fitbench::core::ParameterTable table = fitbench::core::make_parameter_table(model, out.dataset);
  nlohmann::json taken = nullptr;
  if (!from.empty()) {
    // Parameters another fit supplies, read and checked by core/take_from.h.
    const auto file = fitbench::io::read_input_file(from, "fit JSON (given with --from)", fitbench::io::kMaxJsonFileBytes);
    taken = fitbench::core::take_from_fit(model, table, fitbench::io::parse_json(file.bytes, from), from, file.sha256);
  }
  if (global_options) {
    out.global = fitbench::core::fit_global(model, out.dataset, table, *global_options, options);
    out.result = out.global->best;
  } else {
    out.result = fitbench::core::fit(model, out.dataset, table, options);
  }
  out.result.provenance = fitbench::core::make_provenance(out.dataset, options);
  if (!taken.is_null()) out.result.provenance["from"] = taken;
  nlohmann::json j = out.result.to_json();
  if (out.global) {
    j["global"] = out.global->to_json();
    j["basins"] = j["global"]["basins"];
    j["global"]["settings"] = global_options->to_json();
    j["provenance"]["global"] = global_options->to_json();
  }
  out.json_text = j.dump(2) + "\n";
  return out;
}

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
  const FitOutcome out = run_fit(c, options, global, from);
  fitbench::io::OutputSet written;
  if (!plot.empty()) render_plot(out, plot, written);
  if (!output.empty()) written.add(output, out.json_text);
  written.commit_all();
  if (!quiet) {
    // With -o - (or --plot -) that output alone is on standard output; the report goes to standard error.
    std::ostream& shown =
        fitbench::io::is_standard_output(output) || fitbench::io::is_standard_output(plot) ? std::cerr : std::cout;
    shown << out.result.report();
    if (out.global) shown << basin_report(*out.global, *out.model);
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

struct RefineOutputs {
  fitbench::refine::RefineResult result;
  std::string json_text, markdown;
  std::vector<std::string> plot_names;  // relative to the report's folder
};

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
  r = fitbench::refine::refine(model, dataset, table, options);
  r.provenance = fitbench::core::make_provenance(dataset, options.fit);
  r.baseline.provenance = r.final_fit.provenance = r.provenance;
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
  const fitbench::core::ParameterTable table = fitbench::core::make_parameter_table(model, dataset);
  if (model.spec.inputs.size() != 1 && !plots_dir.empty()) {
    throw InputError(plots_dir, "plots support models with one input variable");
  }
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

std::string fmt(double v, int digits = 5) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

// Fits every card under `dir`, writes <out>/<relative name>.json and .txt, prints a summary table.
int cmd_run(const std::string& dir, const std::string& out_dir, const fitbench::core::FitOptions& options, bool with_refine) {
  if (!fs::is_directory(dir)) throw InputError(dir, "not a folder of datasets");
  {
    // The outputs must stay out of the datasets folder: their .json files would be read as cards by
    // the next run, and a fit JSON would replace the card it came from.
    const auto normal = [](const std::string& p) {
      std::error_code ec;
      const fs::path absolute = fs::absolute(p, ec);
      fs::path n = fs::weakly_canonical(absolute, ec);
      n = (ec ? absolute : n).lexically_normal();
      return n.filename().empty() ? n.parent_path() : n;
    };
    const fs::path in = normal(dir), out = normal(out_dir);
    if (std::mismatch(in.begin(), in.end(), out.begin(), out.end()).first == in.end()) {
      throw InputError(out_dir, std::string(out == in ? "-o is the datasets folder " : "-o is inside the datasets folder ") +
                                    dir + ": the fit JSONs would replace the cards or be read as cards by the next run; "
                                    "choose an output folder outside it");
    }
  }
  std::vector<fs::path> cards;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    // *.truth.json files record how synthetic data were generated and what is in them; they are not
    // cards, and no fit reads them.
    const std::string name = entry.path().filename().string();
    const bool truth_file = name.size() > 11 && name.compare(name.size() - 11, 11, ".truth.json") == 0;
    if (entry.is_regular_file() && entry.path().extension() == ".json" && !truth_file) cards.push_back(entry.path());
  }
  std::sort(cards.begin(), cards.end());
  if (cards.empty()) throw InputError(dir, "no dataset cards (*.json) found");

  struct Row {
    std::string name, model, status, headline, rmse, truth = "-", refine = "-";
  };
  std::vector<Row> rows;
  int exit_code = fitbench::kExitSuccess;
  const bool with_plots = fitbench::report::gnuplot_available();
  if (!with_plots) std::cerr << "fitbench run: gnuplot not found: no plots (Debian: apt-get install gnuplot-nox)\n";
  std::size_t done = 0;
  // Where each dataset's data are and what the run will write, checked for every dataset at once before
  // anything is written: no output may replace an input, or another dataset's output (two cards naming
  // one data file would share refine plots; a card "x.refine.json" would get card x's refine JSON).
  // The data file sits next to the card, or the card names it with "data" (for example measurements
  // under ../shared/realdata); the latter is skipped, visibly, when absent.
  std::vector<std::string> data_paths;
  std::vector<fitbench::io::RolePath> inputs, outputs;
  for (const auto& card_file : cards) {
    std::string data_path;
    for (const char* ext : {".csv", ".tsv", ".txt", ".dat"}) {
      fs::path candidate = card_file;
      candidate.replace_extension(ext);
      if (fs::exists(candidate)) {
        data_path = candidate.string();
        break;
      }
    }
    data_paths.push_back(data_path);
    std::string named_data = data_path;
    if (named_data.empty()) {
      try {
        named_data = fitbench::io::read_card(card_file.string(), "").data_path;
      } catch (const InputError&) {
        // reported on its row below
      }
    }
    const std::string rel = fs::relative(card_file, dir).replace_extension("").string();
    const std::string base = (fs::path(out_dir) / rel).string();
    inputs.push_back({"the card", card_file.string()});
    if (!named_data.empty()) inputs.push_back({"the data file", named_data});
    const std::pair<const char*, const char*> written[] = {{".json", "the fit JSON"},        {".txt", "the report"},
                                                           {".svg", "the plot"},             {".refine.json", "the refine JSON"},
                                                           {".refine.md", "the refine report"}};
    for (const auto& [ext, role] : written) outputs.push_back({role + std::string(" of ") + rel, base + ext});
    if (with_refine && with_plots && !named_data.empty()) {
      for (const auto& p : refine_plot_paths(named_data, fs::path(base).parent_path().string())) {
        outputs.push_back({"a refine plot of " + rel, p});
      }
    }
  }
  outputs.push_back({"the summary", (fs::path(out_dir) / "summary.txt").string()});
  fitbench::io::check_outputs(inputs, outputs);

  for (std::size_t k = 0; k < cards.size(); ++k) {
    const fs::path& card_file = cards[k];
    const std::string& data_path = data_paths[k];
    const std::string rel = fs::relative(card_file, dir).replace_extension("").string();
    std::cerr << "[" << ++done << "/" << cards.size() << "] " << fitbench::printable(rel) << "\n";
    Row row{fitbench::printable(rel), "", "", "", ""};
    try {
      const auto card = fitbench::io::read_card(card_file.string(), data_path);
      if (data_path.empty() && !fs::exists(card.data_path)) {
        row.status = "skipped";
        row.headline = "data absent: " + fitbench::printable(card.data_path);
        std::cerr << "fitbench run: SKIPPED " << fitbench::printable(rel) << ": its data file "
                  << fitbench::printable(card.data_path) << " is not on this machine\n";
        rows.push_back(row);
        continue;
      }
      const fs::path base = fs::path(out_dir) / rel;
      const FitOutcome out = run_fit(card, options);
      const auto& r = out.result;
      row.model = r.model;
      row.status = fitbench::core::to_string(r.status);
      std::string headline;
      for (const auto& e : r.parameters) {
        // The headline names the physics: a decay's initial state (x0, v0) and offset are the record's, not the beam's.
        if (e.parameter.fixed || e.parameter.name == "x0" || e.parameter.name == "v0" || e.parameter.name == "offset") continue;
        headline += (headline.empty() ? "" : ", ") + e.parameter.name + " = " + fmt(e.parameter.value) +
                    (e.stderr_value ? " ± " + fmt(*e.stderr_value, 2) : "") +
                    (e.parameter.unit == "1" ? "" : " " + e.parameter.unit);
      }
      for (const auto& d : r.derived) {
        if (d.name == "T_d") headline += ", T_d = " + fmt(d.value) + " s";
      }
      row.headline = headline;
      // Synthetic data record the parameters they were generated with: say whether the 95%
      // intervals cover them.
      const auto& truth = out.result.provenance["data_provenance"].value("true_parameters", nlohmann::json::object());
      if (!truth.empty()) {
        std::string outside;
        for (const auto& e : r.parameters) {
          if (e.parameter.fixed || !truth.contains(e.parameter.name)) continue;
          const double t = truth[e.parameter.name].value("value", 0.0);
          if (!(e.ci95_low && e.ci95_high && *e.ci95_low <= t && t <= *e.ci95_high)) {
            outside += (outside.empty() ? "" : ",") + e.parameter.name;
          }
        }
        row.truth = outside.empty() ? "covered" : "MISSED " + outside;
      }
      row.rmse = fmt(r.metrics.rmse, 3) + " " + r.output_unit;
      fitbench::io::OutputSet written;
      written.add(base.string() + ".json", out.json_text);
      written.add(base.string() + ".txt", r.report());
      if (with_plots) render_plot(out, base.string() + ".svg", written);
      if (!r.converged()) exit_code = std::max(exit_code, fitbench::kExitFitFailed);
      if (with_refine && r.converged()) {
        // Close the loop: <name>.refine.json, .refine.md and the refine plots next to the fit.
        fitbench::refine::RefineOptions ro;
        ro.fit = options;
        fitbench::core::Dataset dataset_copy = out.dataset;
        const fitbench::core::ParameterTable table = fitbench::core::make_parameter_table(*out.model, dataset_copy);
        const std::string md_path = base.string() + ".refine.md";
        const RefineOutputs ref = refine_outputs(*out.model, out.dataset, table, ro,
                                                 with_plots ? base.parent_path().string() : "", md_path, written);
        written.add(base.string() + ".refine.json", ref.json_text);
        written.add(md_path, ref.markdown);
        row.refine = ref.result.verdict;
        for (const auto& e : ref.result.effects_added) row.refine += " +" + e;
      }
      written.commit_all();
    } catch (const InputError& e) {
      row.status = "bad input";
      row.headline = fitbench::printable(e.what());
      std::cerr << "fitbench run: " << rel << ": " << fitbench::printable(e.what()) << "\n";
      exit_code = fitbench::kExitBadInput;
    }
    rows.push_back(row);
  }

  std::ostringstream table;
  std::size_t wn = 7, wm = 5, ws = 6, wr = 4, wt = 5, wf = 6;
  for (const auto& r : rows) {
    wn = std::max(wn, r.name.size());
    wm = std::max(wm, r.model.size());
    ws = std::max(ws, r.status.size());
    wr = std::max(wr, r.rmse.size());
    wt = std::max(wt, r.truth.size());
    wf = std::max(wf, r.refine.size());
  }
  auto cell = [](const std::string& s, std::size_t w) { return s + std::string(w + 2 - std::min(w, s.size()), ' '); };
  table << cell("dataset", wn) << cell("model", wm) << cell("status", ws) << cell("rmse", wr) << cell("truth", wt)
        << cell("refine", wf) << "parameters (SI, ± standard error)\n";
  table << std::string(wn + wm + ws + wr + wt + wf + 12 + 34, '-') << "\n";
  for (const auto& r : rows) {
    table << cell(r.name, wn) << cell(r.model, wm) << cell(r.status, ws) << cell(r.rmse, wr) << cell(r.truth, wt)
          << cell(r.refine, wf) << r.headline << "\n";
  }
  table << "\ntruth: for synthetic datasets, whether the 95% intervals cover the parameters the data were generated with\n";
  if (with_refine) {
    table << "refine: the verdict of fitbench refine (white: nothing to explain; explained +effect: the effect added and the\n"
             "        residual is white; unexplained: structure remains that no known effect explains); see <name>.refine.md\n";
  }
  std::cout << table.str();
  fitbench::io::write_output((fs::path(out_dir) / "summary.txt").string(), table.str());
  std::cout << "\nwrote " << out_dir << "/ (per dataset: .json parameter set, .txt report" << (with_plots ? ", .svg plot" : "")
            << "; summary.txt)\n";
  return exit_code;
}

std::vector<fs::path> nist_files(const std::string& dir) {
  if (!fs::is_directory(dir)) throw InputError(dir, "not a folder of NIST StRD .dat files");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".dat") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(dir, "no .dat files");
  return files;
}

// Lanczos1's certified residual sum of squares is at the rounding level of the data: only its
// parameters can be scored.
bool ssr_scored(const std::string& name) { return name != "Lanczos1"; }

int cmd_nist(const std::string& dir, const std::string& output, const fitbench::core::FitOptions& options) {
  const auto files = nist_files(dir);
  std::vector<fitbench::io::RolePath> inputs;
  for (const auto& f : files) inputs.push_back({"the problem file", f.string()});
  fitbench::io::check_outputs(inputs, {{"-o", output}});
  nlohmann::json problems = nlohmann::json::array();
  std::ostringstream table;
  char line[200];
  std::snprintf(line, sizeof line, "%-10s %5s %10s %8s %12s %10s  %s\n", "problem", "start", "LRE param", "LRE SSR",
                "evaluations", "time [ms]", "status");
  table << line << std::string(75, '-') << "\n";
  int passed = 0, total = 0;
  bool any_failed = false;
  std::vector<std::string> unreadable;  // a bad file is reported and skipped; the others still run
  for (const auto& file : files) {
    fitbench::io::NistProblem problem;
    try {
      problem = fitbench::io::read_nist(file.string());
    } catch (const InputError& e) {
      unreadable.push_back(fitbench::printable(e.what()));
      std::snprintf(line, sizeof line, "%-10s  not run: bad input (below)\n", file.stem().string().substr(0, 10).c_str());
      table << line;
      problems.push_back({{"file", file.string()}, {"error", fitbench::printable(e.what())}, {"passed", false}});
      continue;
    }
    for (int start : {1, 2}) {
      const auto outcome = fitbench::core::run_nist(problem, start, options);
      const bool ok = outcome.lre_params >= 6.0 && (!ssr_scored(problem.name) || outcome.lre_ssr >= 6.0);
      passed += ok;
      ++total;
      any_failed = any_failed || outcome.status == fitbench::core::FitStatus::kFailed;
      std::snprintf(line, sizeof line, "%-10s %5d %10.1f %8s %12d %10.2f  %s%s\n", problem.name.c_str(), start,
                    outcome.lre_params, ssr_scored(problem.name) ? (std::to_string(outcome.lre_ssr).substr(0, 4)).c_str() : "n/a",
                    outcome.evaluations, outcome.seconds * 1e3, fitbench::core::to_string(outcome.status), ok ? "" : "  < 6");
      table << line;
      nlohmann::json j = fitbench::core::to_json(outcome);
      j["ssr_scored"] = ssr_scored(problem.name);
      j["passed"] = ok;
      problems.push_back(j);
    }
  }
  table << "\n" << passed << "/" << total << " problem-starts at LRE >= 6 (parameters, and the residual sum of squares"
        << " except for Lanczos1)\n";
  for (const auto& message : unreadable) table << "not run: " << message << "\n";
  nlohmann::json out = {{"problems", problems},
                        {"passed", passed},
                        {"total", total},
                        {"threshold", 6},
                        {"settings", options.to_json()},
                        {"fitbench_version", fitbench::kVersion}};
  if (!output.empty()) fitbench::io::write_output(output, out.dump(2) + "\n");
  (fitbench::io::is_standard_output(output) ? std::cerr : std::cout) << table.str();
  if (!output.empty() && !fitbench::io::is_standard_output(output)) std::cout << "wrote " << output << "\n";
  if (!unreadable.empty()) {
    std::cerr << "fitbench: error: " << unreadable.size() << " of " << files.size() << " problem files could not be read: "
              << unreadable.front() << (unreadable.size() > 1 ? " (and more: see the table)" : "") << "\n";
    return fitbench::kExitBadInput;
  }
  return any_failed ? fitbench::kExitFitFailed : fitbench::kExitSuccess;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
}

template <typename F>
double median_seconds(int repeat, F&& f) {
  std::vector<double> t;
  for (int r = 0; r < repeat; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return median(t);
}

// In-process timings for tools/peer_benchmark.py (JSON on stdout).
int cmd_bench(const std::string& nist_dir, const std::string& datasets_dir, int repeat,
              const fitbench::core::FitOptions& options) {
  nlohmann::json out;
  out["repeat"] = repeat;
  out["nist"] = nlohmann::json::array();
  if (!nist_dir.empty() && fs::is_directory(nist_dir)) {
    for (const auto& file : nist_files(nist_dir)) {
      const auto problem = fitbench::io::read_nist(file.string());
      for (int start : {1, 2}) {
        fitbench::core::NistOutcome outcome;
        const double seconds = median_seconds(repeat, [&] { outcome = fitbench::core::run_nist(problem, start, options); });
        nlohmann::json j = fitbench::core::to_json(outcome);
        j["seconds"] = seconds;
        out["nist"].push_back(j);
      }
    }
  }
  out["datasets"] = nlohmann::json::array();
  std::vector<fs::path> csvs;
  for (const auto& e : fs::directory_iterator(datasets_dir)) {
    if (e.path().extension() == ".csv") csvs.push_back(e.path());
  }
  std::sort(csvs.begin(), csvs.end());
  for (const auto& csv : csvs) {
    const auto card = fitbench::io::read_card(fitbench::io::default_card_path(csv.string()), csv.string());
    const auto& model = find_model(card.model, "card " + card.path + ": model");
    fitbench::core::Dataset ds = fitbench::core::load_dataset(card, model);
    const auto table = fitbench::core::make_parameter_table(model, ds);
    fitbench::core::FitResult result;
    const double seconds = median_seconds(repeat, [&] { result = fitbench::core::fit(model, ds, table, options); });
    out["datasets"].push_back({{"name", csv.stem().string()}, {"seconds", seconds}, {"fit", result.to_json()}});
  }

  std::cout << out.dump(2) << "\n";
  return fitbench::kExitSuccess;
}

int cmd_models(bool as_json) {
  const auto& registry = fitbench::models::Registry::instance();
  nlohmann::json j = nlohmann::json::array();
  std::ostringstream o;
  for (const auto& m : registry.all()) {
    const auto& s = m.spec;
    nlohmann::json mj = {{"name", s.name}, {"title", s.title}, {"equation", s.equation}, {"reference", s.reference}};
    o << s.name << ": " << s.title << "\n  " << s.equation << "   (" << s.reference << ")\n";
    o << "  variables:";
    for (const auto& v : s.inputs) {
      o << " " << v.name << " [" << v.si_unit << "] (input, " << v.description << ");";
      mj["variables"].push_back({{"name", v.name}, {"unit", v.si_unit}, {"role", "input"}, {"description", v.description}});
    }
    o << " " << s.output.name << " [" << (s.output.si_unit.empty() ? "any" : s.output.si_unit) << "] (output, "
      << s.output.description << ")";
    mj["variables"].push_back({{"name", s.output.name}, {"unit", s.output.si_unit.empty() ? "any" : s.output.si_unit},
                               {"role", "output"}, {"description", s.output.description}});
    if (!s.channels.empty()) {
      // A multi-output model: the card maps each channel, not the output.
      std::string names;
      for (const auto& c : s.channels) {
        names += (names.empty() ? "" : ", ") + c.name;
        mj["channels"].push_back({{"name", c.name}, {"unit", c.si_unit}, {"description", c.description}});
      }
      o << "\n  channels: " << names << " (one column each in the card's columns; stacked as " << s.output.name
        << ", with " << s.channel_variable << " = 1.." << s.channels.size() << ")";
    }
    o << "\n";
    o << "  parameters:\n";
    for (const auto& p : s.parameters) {
      const std::string unit = p.unit == "{" + s.output.name + "}" ? "unit of " + s.output.name : p.unit;
      o << "    " << p.name << " [" << unit << "] " << p.description << ", bounds [" << fmt(p.lower) << ", "
        << fmt(p.upper) << "]" << (p.output_level ? ", a rest level (refine keeps it within the data's range)" : "")
        << "\n";
      mj["parameters"].push_back({{"name", p.name}, {"unit", unit}, {"description", p.description},
                                  {"min", fitbench::number_or_null(p.lower)},
                                  {"max", fitbench::number_or_null(p.upper)},
                                  {"output_level", p.output_level}});
    }
    if (!s.constants.empty()) {
      o << "  constants:\n";
      for (const auto& c : s.constants) {
        o << "    " << c.name << " [" << c.si_unit << "] " << c.description << (c.required ? " (required)" : " (optional)")
          << "\n";
        mj["constants"].push_back({{"name", c.name}, {"unit", c.si_unit}, {"required", c.required}, {"description", c.description}});
      }
    }
    const auto effects = registry.effects_for(s.name);
    if (!effects.empty()) o << "  effects (fitbench refine; {" << s.output.name << "} is the unit of " << s.output.name << "):\n";
    mj["effects"] = nlohmann::json::array();
    for (const auto* e : effects) {
      const auto& es = e->spec;
      o << "    " << es.name << ": " << es.title << "   " << es.equation << "\n";
      const bool limit = static_cast<bool>(e->implausible);
      nlohmann::json ej = {{"name", es.name}, {"title", es.title}, {"equation", es.equation}, {"physics", es.physics},
                           {"multimodal", es.multimodal}, {"physical_limit", limit}, {"parameters", nlohmann::json::array()}};
      if (limit) o << "      (refine also checks the fitted size against the data: a physical limit beyond the bounds)\n";
      for (const auto& p : es.parameters) {
        const std::string& unit = p.unit;
        o << "      " << p.name << " [" << unit << "] " << p.description << ", null " << fmt(p.default_initial)
          << ", bounds [" << fmt(p.lower) << ", " << fmt(p.upper) << "]" << (p.periodic ? " (one turn: periodic)" : "") << "\n";
        ej["parameters"].push_back({{"name", p.name}, {"unit", unit}, {"description", p.description},
                                    {"null", p.default_initial},
                                    {"min", fitbench::number_or_null(p.lower)},
                                    {"max", fitbench::number_or_null(p.upper)},
                                    {"periodic", p.periodic}});
      }
      mj["effects"].push_back(ej);
    }
    // Noise models (core/noise.h): the card's "noise" block; AR noise needs a sampled record.
    const bool ar_possible = s.time_series && s.channels.empty();
    const bool oscillator = ar_possible && fitbench::core::oscillator_indices(m).first >= 0;
    mj["noise_models"] = oscillator    ? nlohmann::json{"white", "ar", "ambient_forcing"}
                         : ar_possible ? nlohmann::json{"white", "ar"}
                                       : nlohmann::json{"white"};
    if (ar_possible) {
      o << "  noise models (card \"noise\"; refine tries them when the card has none):\n"
        << "    white: independent errors (default)\n"
        << "    ar: n_t = sum_j a_j n_(t-j) + e_t; {\"model\": \"ar\", \"order\": p | \"bic\", \"max_order\": 8} fitted with the\n"
        << "        model, {\"model\": \"ar\", \"rest\": [t0, t1]} estimated from the record at rest (time column's unit),\n"
        << "        {\"model\": \"ar\", \"coefficients\": [a1, ...], \"sigma\": s} fixed (sigma: innovation std. dev.)\n";
    }
    if (oscillator) {
      o << "    ambient_forcing: the oscillator shaken by white force noise plus white measurement noise;\n"
        << "        {\"model\": \"ambient_forcing\", \"lambda\": 1} (intensity fitted from lambda)\n";
    }
    o << "\n";
    j.push_back(mj);
  }
  std::cout << (as_json ? j.dump(2) + "\n" : o.str());
  return fitbench::kExitSuccess;
}

// "name=value" or "name=value unit" pairs.
std::pair<std::string, double> parse_assignment(const std::string& text, const std::string& option,
                                                const std::string& si_unit_hint = "") {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError(option + " " + text, "expected NAME=VALUE");
  const std::string name = text.substr(0, eq), rest = text.substr(eq + 1);
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(rest, &used);
  } catch (...) {
    throw InputError(option + " " + text, "the value '" + rest + "' is not a number");
  }
  if (!std::isfinite(v)) throw InputError(option + " " + text, "the value '" + rest + "' is not a finite number");
  std::string unit = rest.substr(used);
  unit.erase(0, unit.find_first_not_of(' '));
  if (!unit.empty() && !si_unit_hint.empty()) {
    v = fitbench::io::Units::instance().to_si(unit, si_unit_hint, option + " " + text)(v);
  } else if (!unit.empty()) {
    throw InputError(option + " " + text, "give the value in SI (no unit)");
  }
  return {name, v};
}

}  // namespace

int main(int argc, char** argv) {
  // Ceres logs through glog; what it reports (e.g. a covariance it cannot invert) reaches the user
  // as the fit status, warnings and covariance message instead.
  // Plots are drawn by gnuplot through a pipe: if it dies early, a write must fail (and be reported
  // through its exit status) rather than kill fitbench with SIGPIPE.
  std::signal(SIGPIPE, SIG_IGN);
  // An interrupted run leaves no temporary file behind (io/files.h).
  fitbench::io::remove_temporaries_on_signals();
  google::InitGoogleLogging(argv[0]);
  FLAGS_minloglevel = google::GLOG_FATAL;
  FLAGS_logtostderr = true;
  CLI::App app{"fitbench: identify the parameters of physical models of biomimetic swimming robots"};
  app.set_version_flag("--version", std::string(fitbench::kVersion));
  app.require_subcommand(1);

  fitbench::core::FitOptions fit_options;
  auto add_solver_options = [&](CLI::App* sub) {
    sub->add_option("--max-iterations", fit_options.max_iterations, "Ceres iteration budget")
        ->capture_default_str()
        ->check(fitbench::cli::whole_number(1, 100000000));
    sub->add_option("--linear-solver", fit_options.linear_solver,
                    "how each step is solved: qr (dense QR of the Jacobian), cholesky (normal equations: less "
                    "memory and time on long records) or auto (qr up to 100000 rows, cholesky above)")
        ->capture_default_str()
        ->check(CLI::IsMember({fitbench::core::kLinearSolverAuto, fitbench::core::kLinearSolverQr,
                               fitbench::core::kLinearSolverCholesky}));
  };

  std::string data, card, output, plot;
  bool quiet = false;
  auto* fit = app.add_subcommand("fit", "fit the model a card names to its data file; print a report, write JSON");
  // DATA is required unless --joint is given (checked when dispatching).
  auto* data_option =
      fit->add_option("DATA", data, "data file (CSV/TSV; its card is DATA with extension .json) or a card naming its data");
  auto* card_option = fit->add_option("--card", card, "card file (default: DATA with extension .json)");
  fit->add_option("-o,--output", output, "write the JSON parameter set here (atomically)");
  fit->add_option("--plot", plot, "write an SVG plot (data and fit, residuals) here; needs gnuplot");
  bool use_global = false;
  fitbench::core::GlobalOptions global_options;
  auto* global_flag = fit->add_flag(
      "--global", use_global,
      "global stage first (NLopt population search within the card's bounds), then Ceres polish; reports basins");
  std::string from_fit;
  fit->add_option("--from", from_fit,
                  "take parameters another fit identified, fixed (e.g. ipmc's omega1, zeta1 from a decay fit's JSON)");
  std::vector<std::string> joint_inputs;
  fit->add_option("--joint", joint_inputs,
                  "joint fit of several datasets A B ... (data files or cards): parameters matched by name, shared or per experiment")
      ->expected(2, -1)
      ->excludes(data_option)
      ->excludes(card_option)
      ->excludes(global_flag);
  fit->add_option("--method", global_options.method,
                  "global method: multistart (Ceres polishes from scrambled Sobol starts, stops when the lowest basin "
                  "is reached by --basin-hits starts), crs2 (controlled random search, DE-like), isres, mlsl")
      ->capture_default_str();
  fit->add_option("--basin-hits", global_options.basin_hits,
                  "multistart: polished starts in the lowest basin that end the search")
      ->capture_default_str()
      ->check(fitbench::cli::whole_number(1, 1000));
  fit->add_option("--seed", global_options.seed, "seed of the global stage (recorded in the JSON)")
      ->capture_default_str()
      ->check(fitbench::cli::whole_number(0, UINT64_MAX));
  fit->add_option("--max-evaluations", global_options.max_evaluations,
                  "evaluation budget of the global stage (0: 2000 x (free parameters + 1))")
      ->capture_default_str()
      ->check(fitbench::cli::whole_number(0, 100000000));
  fit->add_flag("-q,--quiet", quiet, "no report on stdout");
  add_solver_options(fit);

  std::string run_dir = "datasets", run_out = "fits";
  bool run_no_refine = false;
  auto* run = app.add_subcommand("run", "fit and refine every dataset card under a folder; write the JSON, reports and plots");
  run->add_flag("--no-refine", run_no_refine, "fit only: no refine (no .refine.json/.refine.md)");
  run->add_option("DIR", run_dir, "folder of datasets")->capture_default_str();
  run->add_option("-o,--output", run_out, "output folder")->capture_default_str();
  add_solver_options(run);

  std::string nist_dir, nist_out;
  auto* nist = app.add_subcommand("nist", "fit the NIST StRD nonlinear regression problems from both starts; LRE table");
  nist->add_option("DIR", nist_dir, "folder of NIST .dat files (e.g. ../shared/nist)")->required();
  nist->add_option("-o,--output", nist_out, "write the results as JSON here");
  add_solver_options(nist);

  std::string bench_nist, bench_datasets = "datasets";
  int bench_repeat = 20;
  auto* bench = app.add_subcommand("bench", "in-process timings for tools/peer_benchmark.py (JSON on stdout)");
  bench->add_option("--nist", bench_nist, "folder of NIST .dat files");
  bench->add_option("--datasets", bench_datasets, "folder of shipped datasets")->capture_default_str();
  bench->add_option("--repeat", bench_repeat, "fits per problem (median time)")
      ->capture_default_str()
      ->check(fitbench::cli::whole_number(1, 100000));

  std::string refine_data, refine_card, refine_output, refine_report, refine_plots;
  bool refine_quiet = false;
  fitbench::refine::RefineOptions refine_options;
  auto* refine = app.add_subcommand(
      "refine", "fit, trace structure left in the residual to a missing physical effect, add it, report before/after");
  refine->add_option("DATA", refine_data, "data file (its card is DATA with extension .json) or a card naming its data")
      ->required();
  refine->add_option("--card", refine_card, "card file (default: DATA with extension .json)");
  refine->add_option("-o,--output", refine_output, "write the JSON (baseline, final, candidates, before/after, verdict) here");
  refine->add_option("--report", refine_report, "write a Markdown report here");
  refine->add_option("--plots", refine_plots, "write SVG plots into this folder (fit, residuals, autocorrelation); needs gnuplot");
  refine->add_option("--max-effects", refine_options.max_effects, "effects added at most")
      ->capture_default_str()
      ->check(fitbench::cli::whole_number(0, 20));
  refine->add_option("--alpha", refine_options.alpha, "family significance level of one round's acceptance test")
      ->capture_default_str()
      ->check(fitbench::cli::finite_number())
      ->check(CLI::Range(1e-12, 0.5));
  refine->add_flag("-q,--quiet", refine_quiet, "no report on stdout, no progress on stderr");
  bool refine_white_only = false;
  refine->add_flag("--white-noise-only", refine_white_only,
                   "do not try AR or ambient-forcing noise models (a card's noise block still applies)");
  bool refine_keep_every_row = false;
  refine->add_flag("--no-free-decay-check", refine_keep_every_row,
                   "keep every row: do not look for where a free decay begins (as the card's "
                   "\"refine\": {\"free_decay_check\": false})");
  add_solver_options(refine);

  bool models_json = false;
  auto* models = app.add_subcommand("models", "list the models: variables, parameters, constants and units");
  models->add_flag("--json", models_json, "as JSON");

  std::string synth_model, synth_out, synth_title, synth_source;
  std::vector<std::string> synth_params, synth_consts, synth_units;
  std::vector<double> synth_range;
  fitbench::core::SynthOptions synth_options;
  auto* synth = app.add_subcommand("synth", "write a synthetic dataset (CSV + card) from any registered model");
  synth->add_option("MODEL", synth_model, "model name (see fitbench models)")->required();
  synth->add_option("-o,--output", synth_out, "CSV file to write; the card goes next to it as .json")->required();
  synth->add_option("--param", synth_params, "NAME=VALUE (SI), default: the model's example")->take_all();
  synth->add_option("--const", synth_consts, "NAME=VALUE [UNIT], default: the model's example");
  synth->add_option("--range", synth_range, "MIN MAX of the input variable (SI), MIN < MAX")
      ->expected(2)
      ->check(fitbench::cli::finite_number());
  synth->add_option("--points", synth_options.points, "number of rows")
      ->check(fitbench::cli::whole_number(2, fitbench::core::kMaxSynthPoints));
  synth->add_option("--noise", synth_options.noise_sigma, "output noise std. dev. (SI)")->check(fitbench::cli::finite_number());
  synth->add_option("--seed", synth_options.seed, "random seed")
      ->capture_default_str()
      ->check(fitbench::cli::whole_number(0, UINT64_MAX));
  synth->add_option("--unit", synth_units, "VAR=UNIT: write a column in this unit (e.g. F=mN)");
  synth->add_option("--output-unit", synth_options.output_unit, "SI unit of a free-dimension output (e.g. m, V)");
  synth->add_option("--title", synth_title, "card title");
  synth->add_option("--source", synth_source, "what the data imitates (recorded in the card)");

  auto* simulate = fitbench::cli::add_simulate_command(app);
  auto* tables = fitbench::cli::add_tables_command(app);
  auto* bench_global = fitbench::cli::add_global_bench_command(app);
  auto* hydro = fitbench::cli::add_hydro_command(app);
  auto* predict = fitbench::cli::add_predict_command(app);

  // Every command evaluates its rows on all cores unless told otherwise; the values do not depend
  // on the thread count (models/row_threads.h).
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  for (auto* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    sub->add_option("--threads", threads,
                    "threads that evaluate the rows of a fit (default: all cores); the results do not depend on it")
        ->capture_default_str()
        ->check(fitbench::cli::whole_number(1, 1024));
  }

  // A misspelt command deserves better than CLI11's "A subcommand is required".
  if (argc > 1 && argv[1][0] != '-') {
    const std::string command = argv[1];
    bool known = false;
    std::string list;
    for (const auto* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      known = known || sub->get_name() == command;
      list += (list.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::cerr << "fitbench: error: unknown command '" << command << "' (commands: " << list
                << "; see fitbench --help)\n";
      return fitbench::kExitBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);  // --help, --version
    std::cerr << fitbench::cli::parse_error_line(e, argc > 1 && argv[1][0] != '-' ? argv[1] : "") << "\n";
    return fitbench::kExitBadInput;
  }

  fitbench::models::set_row_threads(threads);
  try {
    fitbench::cli::refuse_empty_paths(app);
    if (*fit) {
      if (!joint_inputs.empty() && !from_fit.empty()) {
        throw InputError("fit --from", "not applied to joint fits: fix the parameters in the cards instead");
      }
      if (!joint_inputs.empty()) return fitbench::cli::run_joint_fit(joint_inputs, output, plot, quiet, fit_options);
      if (data.empty()) throw InputError("fit", "DATA is required (a data file or a card), or --joint A B ... for a joint fit");
      global_options.progress = !quiet;
      return cmd_fit(data, card, output, plot, quiet, fit_options, use_global ? &global_options : nullptr, from_fit);
    }
    if (*run) return cmd_run(run_dir, run_out, fit_options, !run_no_refine);
    if (*refine) {
      refine_options.fit = fit_options;
      refine_options.noise_models = !refine_white_only;
      refine_options.free_decay_check = !refine_keep_every_row;
      return cmd_refine(refine_data, refine_card, refine_output, refine_report, refine_plots, refine_quiet, refine_options);
    }
    if (*models) return cmd_models(models_json);
    if (*simulate) return fitbench::cli::run_simulate_command();
    if (*tables) return fitbench::cli::run_tables_command();
    if (*bench_global) return fitbench::cli::run_global_bench_command();
    if (*hydro) return fitbench::cli::run_hydro_command();
    if (*predict) return fitbench::cli::run_predict_command();
    if (*nist) return cmd_nist(nist_dir, nist_out, fit_options);
    if (*bench) return cmd_bench(bench_nist, bench_datasets, bench_repeat, fit_options);
    if (*synth) {
      const auto& model = find_model(synth_model, "synth MODEL");
      for (const auto& s : synth_params) {
        if (!synth_options.parameters.insert(parse_assignment(s, "--param")).second) {
          throw InputError("--param " + s, "the parameter is given twice: give each --param once");
        }
      }
      for (const auto& s : synth_consts) {
        const auto name = s.substr(0, s.find('='));
        std::string si;
        for (const auto& c : model.spec.constants) if (c.name == name) si = c.si_unit;
        if (!synth_options.constants.insert(parse_assignment(s, "--const", si)).second) {
          throw InputError("--const " + s, "the constant is given twice: give each --const once");
        }
      }
      for (const auto& s : synth_units) {
        const auto eq = s.find('=');
        if (eq == std::string::npos) throw InputError("--unit " + s, "expected VAR=UNIT");
        synth_options.units[s.substr(0, eq)] = s.substr(eq + 1);
      }
      if (synth_range.size() == 2) {
        synth_options.input_range = {{synth_range[0], synth_range[1]}};
      }
      synth_options.title = synth_title;
      synth_options.source = synth_source;
      std::string command = "fitbench";
      for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a.find(' ') != std::string::npos) a = "'" + a + "'";
        command += " " + a;
      }
      synth_options.command_line = command;
      if (fitbench::io::is_standard_output(synth_out)) {
        throw InputError("synth -o " + synth_out, "must name a file: the card is written next to it");
      }
      fitbench::io::check_outputs({}, {{"-o", synth_out}, {"the card", fitbench::io::default_card_path(synth_out)}});
      const auto out = fitbench::core::synthesize(model, synth_options, fs::path(synth_out).filename().string());
      fitbench::io::OutputSet written;
      written.add(synth_out, out.csv);
      written.add(fitbench::io::default_card_path(synth_out), out.card.dump(2) + "\n");
      written.commit_all();
      std::cout << "wrote " << synth_out << " and " << fitbench::io::default_card_path(synth_out) << "\n";
      return fitbench::kExitSuccess;
    }
  } catch (const InputError& e) {
    std::cerr << "fitbench: error: " << fitbench::printable(e.what()) << "\n";
    return fitbench::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "fitbench: internal error: " << fitbench::printable(e.what()) << " (please report this)\n";
    return fitbench::kExitInternal;
  }
  return fitbench::kExitBadInput;
}
