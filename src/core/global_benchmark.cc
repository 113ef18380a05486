#include "fitbench/core/global_benchmark.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "fitbench/core/nist_run.h"
#include "fitbench/io/card.h"
#include "fitbench/io/nist.h"
#include "fitbench/models/effect.h"
#include "fitbench/models/nist.h"
#include "fitbench/models/registry.h"

namespace fitbench::core {

namespace fs = std::filesystem;

void clamp_start(ParameterTable& t) {
  for (auto& p : t.rows()) {
    if (p.fixed) continue;
    p.initial = p.value = std::clamp(p.initial, p.lower, p.upper);
  }
}

namespace {

// decay's bounds in the benchmark: x0 within ±10 mm (a 1 mm tap ten times over), v0 within ±ω_max · 10 mm.
const double kDecayBounds[5][2] = {{-0.01, 0.01}, {0.0, 0.9}, {1.0, 500.0}, {-5.0, 5.0}, {-1e-4, 1e-4}};

bool decay_problem(GlobalBenchmarkProblem& p, const std::string& datasets, const std::string& stem,
                   const std::vector<const models::Effect*>& effects) {
  const fs::path csv = fs::path(datasets) / (stem + ".csv");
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
  p.dataset = load_dataset(card, *p.model);
  p.dataset.output_sigma.reset();  // ½ Σ r², as the peers compute it
  p.table = make_parameter_table(*p.model, p.dataset);
  for (std::size_t k = 0; k < 5; ++k) {
    p.table[k].lower = kDecayBounds[k][0];
    p.table[k].upper = kDecayBounds[k][1];
  }
  return true;
}

}  // namespace

std::vector<GlobalBenchmarkProblem> global_benchmark_problems(const std::string& datasets, const std::string& nist,
                                                              const std::vector<std::string>& nist_problems) {
  std::vector<GlobalBenchmarkProblem> out;
  {
    GlobalBenchmarkProblem p;
    p.name = "decay_000_ipmc_water";
    p.kind = "decay";
    p.description = "decay, start omega = 420 rad/s, zeta = 0.7";
    if (decay_problem(p, datasets, "decay_000_ipmc_water", {})) {
      p.table[1].initial = p.table[1].value = 0.7;
      p.table[2].initial = p.table[2].value = 420.0;
      clamp_start(p.table);
      p.truth = {0.001, 0.14, 54.0, -0.00756, 0.0};
      out.push_back(std::move(p));
    }
  }
  {
    GlobalBenchmarkProblem p;
    p.name = "decay_103+second_mode";
    p.kind = "decay+second_mode";
    p.description = "decay with its second_mode effect; the decay from the data-driven start, the effect from A2 = 0.1 mm, "
                    "zeta2 = 0.3, ratio = 10 (truth 0.15 mm, 0.022, 6.3)";
    const auto* effect = models::Registry::instance().find_effect("decay", "second_mode");
    if (decay_problem(p, datasets, "decay_103", {effect})) {
      p.table[5].upper = 0.01;  // A2 [m]
      // The effect's start: a second mode of 0.1 mm at ratio 10, zeta2 0.3 (its truth: 0.15 mm, 6.3, 0.022).
      const double effect_start[4] = {1e-4, 0.3, 10.0, 0.0};
      for (std::size_t k = 0; k < 4; ++k) p.table[5 + k].initial = p.table[5 + k].value = effect_start[k];
      clamp_start(p.table);
      p.truth = {0.001, 0.14, 54.0, 0.0, 0.0, 1.5e-4, 0.022, 6.3, 0.0};
      out.push_back(std::move(p));
    }
  }
  for (const std::string& name : nist_problems) {
    const fs::path file = fs::path(nist) / (name + ".dat");
    if (!fs::exists(file)) {
      std::cerr << "bench-global: " << file.string() << " is absent: problem NIST " << name << " left out\n";
      continue;
    }
    const auto problem = io::read_nist(file.string());
    const models::Model* model = models::find_nist_model(problem.name);
    if (!model) continue;
    GlobalBenchmarkProblem p;
    p.name = "NIST " + name;
    p.kind = "nist";
    p.nist_file = fs::absolute(file).string();
    p.description = name + " from NIST start 1, bounds one decade around the certified values";
    p.model = model;
    p.dataset = nist_dataset(problem, *model);
    p.table = nist_parameter_table(problem, *model, 1);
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


}  // namespace fitbench::core
