#include "nist_command.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/core/nist_run.h"
#include "fitbench/errors.h"
#include "fitbench/io/card.h"
#include "fitbench/io/files.h"
#include "fitbench/io/nist.h"
#include "fitbench/schema.h"
#include "fitbench/version.h"
#include "command_support.h"
#include "option_checks.h"

namespace fs = std::filesystem;

namespace fitbench::cli {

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

namespace {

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
  fitbench::stamp_schema(out, fitbench::kNistSchema);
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

struct NistOptions {
  std::string dir, output;
};

NistOptions& nist_options() {
  static NistOptions o;
  return o;
}

struct BenchOptions {
  std::string nist, datasets = "datasets";
  int repeat = 20;
};

BenchOptions& bench_options() {
  static BenchOptions o;
  return o;
}

}  // namespace

CLI::App* add_nist_command(CLI::App& app) {
  NistOptions& o = nist_options();
  auto* nist = app.add_subcommand("nist", "fit the NIST StRD nonlinear regression problems from both starts; LRE table");
  nist->add_option("DIR", o.dir, "folder of NIST .dat files (e.g. ../shared/nist)")->required();
  nist->add_option("-o,--output", o.output, "write the results as JSON here");
  add_solver_options(nist);
  return nist;
}

CLI::App* add_bench_command(CLI::App& app) {
  BenchOptions& o = bench_options();
  auto* bench = app.add_subcommand("bench", "in-process timings for tools/peer_benchmark.py (JSON on stdout)");
  bench->add_option("--nist", o.nist, "folder of NIST .dat files");
  bench->add_option("--datasets", o.datasets, "folder of shipped datasets")->capture_default_str();
  bench->add_option("--repeat", o.repeat, "fits per problem (median time)")
      ->capture_default_str()
      ->check(whole_number(1, 100000));
  return bench;
}

int run_nist_command() { return cmd_nist(nist_options().dir, nist_options().output, solver_options()); }

int run_bench_command() {
  const BenchOptions& o = bench_options();
  return cmd_bench(o.nist, o.datasets, o.repeat, solver_options());
}

}  // namespace fitbench::cli
