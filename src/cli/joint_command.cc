#include "joint_command.h"

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>

#include "fitbench/core/joint.h"
#include "fitbench/errors.h"
#include "fitbench/io/card.h"
#include "fitbench/io/files.h"

namespace fitbench::cli {
namespace {

namespace fs = std::filesystem;

// A data file (its card next to it) or a card naming its data file, as `fitbench fit DATA`.
io::Card read_input(const std::string& input) {
  if (!fs::exists(input)) throw InputError(input, "no such file");
  if (fs::path(input).extension() == ".json") return io::read_card(input, "");
  return io::read_card(io::default_card_path(input), input);
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

// The lines printed before the fit's report: the experiments, then the shared and per-experiment
// parameters.
std::string experiments_report(const core::JointProblem& problem) {
  std::ostringstream o;
  o << "fitbench fit --joint: " << problem.experiments.size() << " experiments\n";
  for (std::size_t e = 0; e < problem.experiments.size(); ++e) {
    const auto& x = problem.experiments[e];
    o << "  [" << e + 1 << "] " << problem.labels[e] << "  model " << x.model.spec.name << ", " << x.dataset.size()
      << " rows  (card " << x.dataset.card.path << ")\n";
  }
  std::vector<std::string> per_experiment;  // in the models' order
  for (const auto& x : problem.experiments) {
    for (const auto& ps : x.model.spec.parameters) {
      if (ps.per_experiment && std::find(per_experiment.begin(), per_experiment.end(), ps.name) == per_experiment.end()) {
        per_experiment.push_back(ps.name);
      }
    }
  }
  o << "  shared: " << (problem.shared.empty() ? "none" : join(problem.shared))
    << "; per experiment: " << (per_experiment.empty() ? "none" : join(per_experiment)) << "\n\n";
  return o.str();
}

}  // namespace

int run_joint_fit(const std::vector<std::string>& inputs, const std::string& output, const std::string& plot, bool quiet,
                  const core::FitOptions& options, const core::GlobalOptions* global) {
  if (!plot.empty()) {
    throw InputError("fit --plot " + plot, "not available with --joint yet: the plot draws one model's curve over one "
                                           "input, and a joint fit has one curve per experiment (plot an experiment "
                                           "with a plain fit of its card, its shared parameters fixed at the joint values)");
  }
  std::vector<io::Card> cards;
  for (const auto& input : inputs) cards.push_back(read_input(input));
  std::vector<io::RolePath> read;
  for (const auto& c : cards) {
    read.push_back({"the card", c.path});
    read.push_back({"the data file", c.data_path});
  }
  io::check_outputs(read, {{"-o", output}});
  const core::JointProblem problem = core::make_joint_problem(cards);
  std::optional<core::GlobalResult> stage;
  if (global) stage = core::fit_joint_global(problem, *global, options);
  core::FitResult result = stage ? stage->best : core::fit_joint(problem, options);
  for (const auto& c : cards) {
    if (c.global) {
      result.warnings.push_back("card " + c.path + ": global: not used by a joint fit (give fit --joint --global " +
                                "for a global stage over all the experiments' parameters)");
    }
  }
  nlohmann::json document = result.to_json();
  if (stage) core::add_global_members(document, *stage, *global);
  const std::string json_text = document.dump(2) + "\n";
  if (!output.empty()) io::write_output(output, json_text);
  if (!quiet) {
    // The report's "data" and "card" lines name every experiment's file (the JSON lists them in
    // provenance.joint.experiments).
    core::FitResult shown = result;
    std::vector<std::string> datasets, card_paths;
    for (const auto& x : problem.experiments) {
      datasets.push_back(x.dataset.card.data_path);
      card_paths.push_back(x.dataset.card.path);
    }
    shown.provenance["dataset"] = join(datasets);
    shown.provenance["card"] = join(card_paths);
    // With -o - the JSON alone is on standard output; the report goes to standard error.
    const bool to_stdout = io::is_standard_output(output);
    (to_stdout ? std::cerr : std::cout) << experiments_report(problem) << shown.report() << (stage ? stage->report() : "");
    if (!output.empty() && !to_stdout) std::cout << "\nwrote " << output << "\n";
  }
  if (!result.converged()) {
    std::cerr << "fitbench: the joint fit " << (result.status == core::FitStatus::kFailed ? "failed" : "did not converge")
              << ": " << result.solver_message << "\n";
    return kExitFitFailed;
  }
  return kExitSuccess;
}

}  // namespace fitbench::cli
