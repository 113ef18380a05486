#include "global_bench_command.h"

#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fitbench/core/fit.h"
#include "fitbench/core/global.h"
#include "fitbench/core/global_benchmark.h"
#include "fitbench/errors.h"

namespace fitbench::cli {
namespace {

struct Options {
  std::string datasets = "datasets";
  std::string nist = "../shared/nist";
  int seeds = 50;
  std::vector<std::string> methods = {"multistart", "crs2"};
  std::vector<std::string> nist_problems = {"Eckerle4", "Hahn1", "MGH10"};
};
Options options;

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
  for (auto& p : core::global_benchmark_problems(options.datasets, options.nist, options.nist_problems)) {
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
      // The record the peer fits: the model's input and output (a decay's t [s] and y [m]).
      j["t"] = p.dataset.data.variable(model.spec.inputs.at(0).name);
      j["y"] = p.dataset.data.variable(model.spec.output.name);
    }
    const core::FitResult local = core::fit(model, p.dataset, p.table);
    j["local"] = {{"cost", 0.5 * local.metrics.ssr},
                  {"values", nlohmann::json(local.values())},
                  {"status", core::to_string(local.status)}};
    core::ParameterTable from_truth = p.table;
    for (std::size_t k = 0; k < from_truth.size(); ++k) from_truth[k].initial = from_truth[k].value = p.truth[k];
    core::clamp_start(from_truth);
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
