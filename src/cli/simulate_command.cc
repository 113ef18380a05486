#include "simulate_command.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include "fitbench/errors.h"
#include "fitbench/io/card.h"
#include "fitbench/io/files.h"
#include "fitbench/sim/scenarios.h"

namespace fitbench::cli {
namespace {

namespace fs = std::filesystem;

struct SimulateOptions {
  std::string stem, output, truth;
  std::uint64_t seed = 0;
  bool list = false;
  CLI::Option* seed_option = nullptr;
};

SimulateOptions& options() {
  static SimulateOptions o;
  return o;
}

int list_scenarios() {
  std::printf("%-10s %-14s %-10s %s\n", "stem", "model", "seed", "effect (also in the truth file; never on the card)");
  for (const auto& s : sim::scenarios()) {
    std::printf("%-10s %-14s %-10llu %s\n", s.stem.c_str(), s.model.c_str(), static_cast<unsigned long long>(s.seed),
                s.effect.empty() ? "none (clean control)" : s.effect.c_str());
  }
  return kExitSuccess;
}

}  // namespace

CLI::App* add_simulate_command(CLI::App& app) {
  SimulateOptions& o = options();
  auto* sub = app.add_subcommand("simulate", "write a simulated lab experiment (CSV + card + truth file) from the scenario table");
  sub->add_option("STEM", o.stem, "scenario (see --list)");
  o.seed_option = sub->add_option("--seed", o.seed, "random seed (default: the scenario's, as shipped)");
  sub->add_option("-o,--output", o.output, "CSV file to write; the card goes next to it as .json");
  sub->add_option("--truth", o.truth, "truth file (default: <folder of OUT>/truth/<stem>.truth.json)");
  sub->add_flag("--list", o.list, "list the scenarios, their models, default seeds and effects");
  return sub;
}

int run_simulate_command() {
  const SimulateOptions& o = options();
  if (o.list) return list_scenarios();
  if (o.stem.empty()) throw InputError("simulate STEM", "missing: name a scenario (known: " + sim::scenario_stems() + ")");
  const sim::Scenario* scenario = sim::find_scenario(o.stem);
  if (!scenario) {
    throw InputError("simulate STEM", "unknown scenario '" + o.stem + "' (known: " + sim::scenario_stems() + ")");
  }
  if (o.output.empty()) {
    throw InputError("simulate -o", "missing: give the CSV file to write, e.g. -o datasets/" + o.stem + ".csv");
  }
  if (fs::path(o.output).extension() == ".json") {
    throw InputError("simulate -o " + o.output, "the data file must not end in .json: its card goes next to it as .json");
  }
  const std::uint64_t seed = o.seed_option && o.seed_option->count() ? o.seed : scenario->seed;
  const std::string card_path = io::default_card_path(o.output);
  const std::string truth_path =
      !o.truth.empty() ? o.truth : (fs::path(o.output).parent_path() / "truth" / (o.stem + ".truth.json")).string();
  if (truth_path == o.output || truth_path == card_path) {
    throw InputError("simulate --truth " + truth_path, "must differ from the data file and its card");
  }
  const sim::Simulated out = sim::simulate(*scenario, seed);
  io::write_file_atomically(o.output, out.csv);
  io::write_file_atomically(card_path, sim::card_text(out));
  io::write_file_atomically(truth_path, sim::truth_text(out));
  std::cout << "wrote " << o.output << ", " << card_path << " and " << truth_path << " (seed " << seed << ")\n";
  return kExitSuccess;
}

}  // namespace fitbench::cli
