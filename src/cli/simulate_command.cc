#include "simulate_command.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include "fitbench/errors.h"
#include "fitbench/io/card.h"
#include "fitbench/io/files.h"
#include "fitbench/sim/scenarios.h"
#include "fitbench/sim/speed_datasets.h"
#include "fitbench/sim/swim_datasets.h"
#include "option_checks.h"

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
  std::size_t width = 4;
  for (const auto& s : sim::scenarios()) width = std::max(width, s.stem.size());
  for (const auto& d : sim::speed_datasets()) width = std::max(width, d.stem.size());
  for (const auto& d : sim::swim_datasets()) width = std::max(width, d.stem.size());
  const int w = static_cast<int>(width);
  std::printf("%-*s %-14s %-10s %s\n", w, "stem", "model", "seed", "effect (also in the truth file; never on the card)");
  for (const auto& s : sim::scenarios()) {
    std::printf("%-*s %-14s %-10llu %s\n", w, s.stem.c_str(), s.model.c_str(), static_cast<unsigned long long>(s.seed),
                s.effect.empty() ? "none (clean control)" : s.effect.c_str());
  }
  for (const auto& d : sim::speed_datasets()) {
    std::printf("%-*s %-14s %-10llu %s\n", w, d.stem.c_str(), "(speed data)", static_cast<unsigned long long>(d.seed),
                ("speed of the tail of " + d.bode_stem + " (square wave; no card: checks fitbench predict)").c_str());
  }
  for (const auto& d : sim::swim_datasets()) {
    std::printf("%-*s %-14s %-10llu %s\n", w, d.stem.c_str(), "swimmer", static_cast<unsigned long long>(d.seed),
                d.title.c_str());
  }
  return kExitSuccess;
}

// A swimming experiment of the swimmer model: CSV, card and truth file (sim/swim_datasets.h).
int write_swim_dataset(const SimulateOptions& o, const sim::SwimDataset& dataset) {
  const std::uint64_t seed = o.seed_option && o.seed_option->count() ? o.seed : dataset.seed;
  const std::string card_path = io::default_card_path(o.output);
  const std::string truth_path =
      !o.truth.empty() ? o.truth : (fs::path(o.output).parent_path() / "truth" / (o.stem + ".truth.json")).string();
  io::check_outputs({}, {{"-o", o.output}, {"the card", card_path}, {"--truth", truth_path}});
  const std::string truth_from_card =
      fs::path(truth_path).lexically_relative(fs::path(card_path).parent_path().empty() ? "." : fs::path(card_path).parent_path()).string();
  const sim::SimulatedSwim out =
      sim::simulate_swim(dataset, seed, fs::path(o.output).filename().string(), truth_from_card);
  io::OutputSet written;
  written.add(o.output, out.csv);
  written.add(card_path, out.card);
  written.add(truth_path, out.truth.dump(2) + "\n");
  written.commit_all();
  std::cout << "wrote " << o.output << ", " << card_path << " and " << truth_path << " (seed " << seed << ")\n";
  return kExitSuccess;
}

// A speed dataset: the CSV and its truth file, no card (sim/speed_datasets.h).
int write_speed_dataset(const SimulateOptions& o, const sim::SpeedDataset& dataset) {
  const std::uint64_t seed = o.seed_option && o.seed_option->count() ? o.seed : dataset.seed;
  const std::string truth_path =
      !o.truth.empty() ? o.truth : (fs::path(o.output).parent_path() / "truth" / (o.stem + ".truth.json")).string();
  io::check_outputs({}, {{"-o", o.output}, {"--truth", truth_path}});
  const sim::SimulatedSpeed out = sim::simulate_speed(dataset, seed);
  io::OutputSet written;
  written.add(o.output, out.csv);
  written.add(truth_path, out.truth.dump(2) + "\n");
  written.commit_all();
  std::cout << "wrote " << o.output << " and " << truth_path << " (seed " << seed << ")\n";
  return kExitSuccess;
}

}  // namespace

CLI::App* add_simulate_command(CLI::App& app) {
  SimulateOptions& o = options();
  auto* sub = app.add_subcommand("simulate", "write a simulated lab experiment (CSV + card + truth file) from the scenario table");
  sub->add_option("STEM", o.stem, "scenario (see --list)");
  o.seed_option = sub->add_option("--seed", o.seed, "random seed (default: the scenario's, as shipped)")
                      ->check(whole_number(0, UINT64_MAX));
  sub->add_option("-o,--output", o.output, "CSV file to write; the card goes next to it as .json");
  sub->add_option("--truth", o.truth, "truth file (default: <folder of OUT>/truth/<stem>.truth.json)");
  sub->add_flag("--list", o.list, "list the scenarios, their models, default seeds and effects");
  return sub;
}

int run_simulate_command() {
  const SimulateOptions& o = options();
  if (o.list) return list_scenarios();
  const std::string known =
      sim::scenario_stems() + ", " + sim::speed_dataset_stems() + ", " + sim::swim_dataset_stems();
  if (o.stem.empty()) throw InputError("simulate STEM", "missing: name a scenario (known: " + known + ")");
  const sim::Scenario* scenario = sim::find_scenario(o.stem);
  const sim::SpeedDataset* speed = sim::find_speed_dataset(o.stem);
  const sim::SwimDataset* swim = sim::find_swim_dataset(o.stem);
  if (!scenario && !speed && !swim) throw InputError("simulate STEM", "unknown scenario '" + o.stem + "' (known: " + known + ")");
  if (o.output.empty()) {
    throw InputError("simulate -o", "missing: give the CSV file to write, e.g. -o datasets/" + o.stem + ".csv");
  }
  if (io::is_standard_output(o.output)) {
    throw InputError("simulate -o " + o.output, "must name a file: the card and the truth file are written next to it");
  }
  if (fs::path(o.output).extension() == ".json") {
    throw InputError("simulate -o " + o.output, "the data file must not end in .json: its card goes next to it as .json");
  }
  if (speed) return write_speed_dataset(o, *speed);
  if (swim) return write_swim_dataset(o, *swim);
  const std::uint64_t seed = o.seed_option && o.seed_option->count() ? o.seed : scenario->seed;
  const std::string card_path = io::default_card_path(o.output);
  const std::string truth_path =
      !o.truth.empty() ? o.truth : (fs::path(o.output).parent_path() / "truth" / (o.stem + ".truth.json")).string();
  io::check_outputs({}, {{"-o", o.output}, {"the card", card_path}, {"--truth", truth_path}});
  const sim::Simulated out = sim::simulate(*scenario, seed);
  io::OutputSet written;
  written.add(o.output, out.csv);
  written.add(card_path, sim::card_text(out));
  written.add(truth_path, sim::truth_text(out));
  written.commit_all();
  std::cout << "wrote " << o.output << ", " << card_path << " and " << truth_path << " (seed " << seed << ")\n";
  return kExitSuccess;
}

}  // namespace fitbench::cli
