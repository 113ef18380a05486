#include "global_bench_command.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/core/global.h"
#include "fitbench/core/nist_run.h"
#include "fitbench/errors.h"
#include "fitbench/io/card.h"
#include "fitbench/io/nist.h"
#include "fitbench/models/effect.h"
#include "fitbench/models/nist.h"
#include "fitbench/models/registry.h"

namespace fitbench::cli {
namespace {

namespace fs = std::filesystem;

struct Options {
  std::string datasets = "datasets";
  std::string nist = "../shared/nist";
  int seeds = 50;
  std::vector<std::string> methods = {"multistart", "crs2"};
  std::vector<std::string> nist_problems = {"Eckerle4", "Hahn1", "MGH10"};
};
Options options;

struct Problem {
  std::string name, description, kind, nist_file;
  std::unique_ptr<models::Model> owned;  // a composed model
  const models::Model* model = nullptr;
  core::Dataset dataset;
  core::ParameterTable table;
  std::vector<double> truth;  // generating or certified values, for the reference fit
};

// decay's bounds in the benchmark: x0 within ±10 mm (a 1 mm tap ten times over), v0 within ±ω_max · 10 mm.
const double kDecayBounds[5][2] = {{-0.01, 0.01}, {0.0, 0.9}, {1.0, 500.0}, {-5.0, 5.0}, {-1e-4, 1e-4}};

void clamp_start(core::ParameterTable& t) {
  for (auto& p : t.rows()) {
    if (p.fixed) continue;
    p.initial = p.value = std::clamp(p.initial, p.lower, p.upper);
  }
}

bool decay_problem(Problem& p, const std::string& stem, const std::vector<const models::Effect*>& effects) {
  const fs::path csv = fs::path(options.datasets) / (stem + ".csv");
  if (!fs::exists(csv)) {
    std::cerr << "bench-global: " << csv.string() << " is absent: problem " << p.name << " left out\n";
    return false;
  }
  const auto card = io::read_card(io::default_card_path(csv.string()), csv.string());
  const auto& base = *models::Registry::instance().find("decay");
  if (!effects.empty()) {
    p.owned = std::make_unique<models::Model>(models::compose(base, effects));
    p.model = p.owned.get();
  } else {
    p.model = &base;
  }
  p.dataset = core::load_dataset(card, *p.model);
  p.dataset.output_sigma.reset();  // ½ Σ r², as the peers compute it
  p.table = core::make_parameter_table(*p.model, p.dataset);
  for (std::size_t k = 0; k < 5; ++k) {
    p.table[k].lower = kDecayBounds[k][0];
    p.table[k].upper = kDecayBounds[k][1];
  }
  return true;
}

std::vector<Problem> problems() {
  std::vector<Problem> out;
  {
    Problem p;
    p.name = "decay_000_ipmc_water";
    p.kind = "decay";
    p.description = "decay, start omega = 420 rad/s, zeta = 0.7";
    if (decay_problem(p, "decay_000_ipmc_water", {})) {
      p.table[1].initial = p.table[1].value = 0.7;
      p.table[2].initial = p.table[2].value = 420.0;
      clamp_start(p.table);
      p.truth = {0.001, 0.14, 54.0, -0.00756, 0.0};
      out.push_back(std::move(p));
    }
  }
  {
    Problem p;
    p.name = "decay_103+second_mode";
    p.kind = "decay+second_mode";
    p.description = "decay with its second_mode effect; the decay from the data-driven start, the effect from A2 = 0.1 mm, "
                    "zeta2 = 0.3, ratio = 10 (truth 0.15 mm, 0.022, 6.3)";
    const auto* effect = models::Registry::instance().find_effect("decay", "second_mode");
    if (decay_problem(p, "decay_103", {effect})) {
      p.table[5].upper = 0.01;  // A2 [m]
      // The effect's start: a second mode of 0.1 mm at ratio 10, zeta2 0.3 (its truth: 0.15 mm, 6.3, 0.022).
      const double effect_start[4] = {1e-4, 0.3, 10.0, 0.0};
      for (std::size_t k = 0; k < 4; ++k) p.table[5 + k].initial = p.table[5 + k].value = effect_start[k];
      clamp_start(p.table);
      p.truth = {0.001, 0.14, 54.0, 0.0, 0.0, 1.5e-4, 0.022, 6.3, 0.0};
      out.push_back(std::move(p));
    }
  }
  for (const std::string& name : options.nist_problems) {
    const fs::path file = fs::path(options.nist) / (name + ".dat");
    if (!fs::exists(file)) {
      std::cerr << "bench-global: " << file.string() << " is absent: problem NIST " << name << " left out\n";
      continue;
    }
    const auto problem = io::read_nist(file.string());
    const models::Model* model = models::find_nist_model(problem.name);
    if (!model) continue;
    Problem p;
    p.name = "NIST " + name;
    p.kind = "nist";
    p.nist_file = fs::absolute(file).string();
    p.description = name + " from NIST start 1, bounds one decade around the certified values";
    p.model = model;
    p.dataset = core::nist_dataset(problem, *model);
    p.table = core::nist_parameter_table(problem, *model, 1);
    p.truth = problem.certified_values();
    for (std::size_t k = 0; k < p.table.size(); ++k) {
      const double c = p.truth[k];
      const double a = c / std::sqrt(10.0), b = c * std::sqrt(10.0);
      p.table[k].lower = std::min(a, b);
      p.table[k].upper = std::max(a, b);
    }
    clamp_start(p.table);
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace

CLI::App* add_global_bench_command(CLI::App& app) {
  auto* c = app.add_subcommand("bench-global",
                               "global stage on multimodal problems from far starts, JSON for tools/global_benchmark.py");
  c->add_option("--datasets", options.datasets, "folder of the shipped datasets")->capture_default_str();
  c->add_option("--nist", options.nist, "folder of NIST .dat files")->capture_default_str();
  c->add_option("--seeds", options.seeds, "seeds 0..N-1 per method")->capture_default_str()->check(CLI::Range(1, 100000));
  c->add_option("--methods", options.methods, "global methods to run")->capture_default_str();
  c->add_option("--nist-problems", options.nist_problems, "NIST problems to include")->capture_default_str();
  return c;
}

int run_global_bench_command() {
  for (const auto& m : options.methods) {
    if (m != "multistart" && m != "crs2" && m != "isres" && m != "mlsl") {
      throw InputError("bench-global --methods", "unknown global method '" + m + "' (use multistart, crs2, isres or mlsl)");
    }
  }
  nlohmann::json out = {{"seeds", options.seeds}, {"problems", nlohmann::json::array()}};
  for (auto& p : problems()) {
    const auto& model = *p.model;
    nlohmann::json j = {{"name", p.name}, {"description", p.description}, {"kind", p.kind}};
    if (!p.nist_file.empty()) j["nist_file"] = p.nist_file;
    for (const auto& row : p.table.rows()) {
      j["parameters"].push_back(row.name);
      j["lower"].push_back(row.lower);
      j["upper"].push_back(row.upper);
      j["start"].push_back(row.initial);
    }
    if (p.kind != "nist") {
      j["t"] = p.dataset.data.variable("t");
      j["y"] = p.dataset.data.variable("y");
    }
    const core::FitResult local = core::fit(model, p.dataset, p.table);
    j["local"] = {{"cost", 0.5 * local.metrics.ssr},
                  {"values", nlohmann::json(local.values())},
                  {"status", core::to_string(local.status)}};
    core::ParameterTable from_truth = p.table;
    for (std::size_t k = 0; k < from_truth.size(); ++k) from_truth[k].initial = from_truth[k].value = p.truth[k];
    clamp_start(from_truth);
    const core::FitResult reference = core::fit(model, p.dataset, from_truth);
    double best = 0.5 * reference.metrics.ssr;
    std::vector<double> best_values = reference.values();
    if (0.5 * local.metrics.ssr < best) {
      best = 0.5 * local.metrics.ssr;
      best_values = local.values();
    }
    for (const auto& method : options.methods) {
      nlohmann::json runs = nlohmann::json::array();
      for (int seed = 0; seed < options.seeds; ++seed) {
        core::GlobalOptions go;
        go.method = method;
        go.seed = static_cast<std::uint64_t>(seed);
        go.progress = false;
        const auto t0 = std::chrono::steady_clock::now();
        const core::GlobalResult g = core::fit_global(model, p.dataset, p.table, go);
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double cost = 0.5 * g.best.metrics.ssr;
        if (cost < best) {
          best = cost;
          best_values = g.best.values();
        }
        nlohmann::json next = nullptr;  // the cost of the next basin above the best, when one was found
        for (const auto& b : g.basins) {
          if (std::isfinite(b.cost) && b.cost > g.basins.front().cost * (1 + 1e-6)) {
            next = b.cost;
            break;
          }
        }
        runs.push_back({{"seed", seed},
                        {"evaluations", g.evaluations},
                        {"next_basin_cost", next},
                        {"cost", cost},
                        {"values", nlohmann::json(g.best.values())},
                        {"converged", g.converged},
                        {"seconds", seconds}});
      }
      j["methods"].push_back({{"method", method}, {"runs", runs}});
      std::cerr << "bench-global: " << p.name << ": " << method << " done\n";
    }
    j["reference"] = {{"cost", best}, {"values", nlohmann::json(best_values)}};
    out["problems"].push_back(j);
  }
  std::cout << out.dump(1) << "\n";
  return 0;
}

}  // namespace fitbench::cli
