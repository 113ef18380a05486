#pragma once
// Test support: fit a shipped dataset (datasets/<stem>.csv with its card) as `fitbench fit` does.
#include <cmath>
#include <string>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/io/card.h"
#include "fitbench/models/registry.h"

namespace fitbench::testing_support {

inline std::string shipped_datasets_dir() { return std::string(FITBENCH_SOURCE_DIR) + "/datasets"; }

struct ShippedFit {
  core::Dataset dataset;
  core::FitResult result;
};

inline ShippedFit fit_shipped(const std::string& stem) {
  const std::string dir = shipped_datasets_dir();
  const io::Card card = io::read_card(dir + "/" + stem + ".json", dir + "/" + stem + ".csv");
  const models::Model& m = *models::Registry::instance().find(card.model);
  ShippedFit out;
  out.dataset = core::load_dataset(card, m);
  const core::ParameterTable table = core::make_parameter_table(m, out.dataset);
  out.result = core::fit(m, out.dataset, table);
  return out;
}

// The estimate of parameter `name`, or nullptr.
inline const core::ParameterEstimate* estimate(const core::FitResult& r, const std::string& name) {
  for (const auto& p : r.parameters) {
    if (p.parameter.name == name) return &p;
  }
  return nullptr;
}

// The derived estimate `name`, or nullptr.
inline const core::DerivedEstimate* derived(const core::FitResult& r, const std::string& name) {
  for (const auto& d : r.derived) {
    if (d.name == name) return &d;
  }
  return nullptr;
}

inline bool covers(const core::ParameterEstimate& e, double truth) {
  return e.ci95_low && e.ci95_high && *e.ci95_low <= truth && truth <= *e.ci95_high;
}

// For a parameter the fit does not identify (core/identifiability.h), which has a stderr but no 95%
// interval: the rule's own condition holds (its half-width q·stderr exceeds its size |value|, as for
// every positive parameter these tests meet) and the truth lies within value ± q·stderr, the band
// the interval would have been. `q` is the fit's identifiability.quantile.
inline bool unidentified_band_covers(const core::ParameterEstimate& e, double truth, double q) {
  return e.identified == false && !e.ci95_low && e.stderr_value && q * *e.stderr_value > std::abs(e.parameter.value) &&
         std::abs(e.parameter.value - truth) <= q * *e.stderr_value;
}

}  // namespace fitbench::testing_support
