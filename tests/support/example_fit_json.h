#pragma once
// Test support: whole fit documents (core::FitResult::to_json, so that core::FitResult::from_json
// reads them) holding chosen values: a model's example (for ipmc and ipmc_fin: 000 Tables II-IV;
// ipmc_fin: tail 1 with Gamma2 = 1 + 0.1i, rho = 1000 kg/m^3), or any named parameters and constants.
// Converged, no covariance, white noise, no diagnostics; every other member at its default.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fitbench/core/fit.h"
#include "fitbench/models/model.h"

namespace fitbench::testing_support {

// A parameter's or a constant's SI value and unit (and, for a parameter, its standard error).
struct NamedValue {
  std::string name;
  double value = 0.0;
  std::string unit;
  std::optional<double> stderr_value;
};

inline core::FitResult example_fit(const std::string& model, const std::vector<NamedValue>& parameters,
                                   const std::vector<NamedValue>& constants = {}) {
  core::FitResult r;
  r.model = model;
  r.status = core::FitStatus::kConverged;
  for (const NamedValue& p : parameters) {
    core::ParameterEstimate e;
    e.parameter.name = p.name;
    e.parameter.unit = p.unit;
    e.parameter.value = e.parameter.initial = p.value;
    e.stderr_value = p.stderr_value;
    r.parameters.push_back(e);
  }
  for (const NamedValue& c : constants) r.constants[c.name] = {c.value, c.unit};
  return r;
}

inline nlohmann::json fit_document(const std::string& model, const std::vector<NamedValue>& parameters,
                                   const std::vector<NamedValue>& constants = {}) {
  return example_fit(model, parameters, constants).to_json();
}

// The fit document of model M at its example parameters and constants.
template <typename M>
nlohmann::json example_fit_json() {
  const models::ModelSpec s = M::spec();
  std::vector<NamedValue> parameters, constants;
  for (std::size_t k = 0; k < s.parameters.size(); ++k) {
    parameters.push_back({s.parameters[k].name, s.example.parameters[k], s.parameters[k].unit, std::nullopt});
  }
  for (const auto& c : s.constants) {
    const auto it = s.example.constants.find(c.name);
    if (it != s.example.constants.end()) constants.push_back({c.name, it->second, c.si_unit, std::nullopt});
  }
  return fit_document(s.name, parameters, constants);
}

}  // namespace fitbench::testing_support
