#include "fitbench/core/take_from.h"

#include <cmath>
#include <sstream>

#include "fitbench/errors.h"
#include "fitbench/json_number.h"

namespace fitbench::core {

nlohmann::json take_from_fit(const models::Model& model, ParameterTable& table, const nlohmann::json& fit,
                             const std::string& path, const std::string& sha256) {
  return take_from_fit(model, table, FitResult::from_json(fit, path), path, sha256);
}

nlohmann::json take_from_fit(const models::Model& model, ParameterTable& table, const FitResult& fit,
                             const std::string& path, const std::string& sha256) {
  std::string offers;
  for (const auto& ps : model.spec.parameters) {
    if (!ps.from_fit.empty()) offers += (offers.empty() ? "" : ", ") + ps.name + " <- " + ps.from_fit;
  }
  const std::string& source_model = fit.model;
  bool any = false;
  for (const auto& ps : model.spec.parameters) any = any || ps.from_fit.rfind(source_model + ".", 0) == 0;
  if (source_model.empty() || !any) {
    throw InputError(path + ": model", "is '" + printable(source_model) + "': " + model.spec.name + " takes " +
                                           (offers.empty() ? "no parameters from other fits"
                                                           : "parameters from other fits only as " + offers));
  }
  if (!fit.converged()) {
    throw InputError(path + ": status", std::string("is '") + to_string(fit.status) +
                                            "': only a converged fit can supply parameters");
  }
  nlohmann::json copied = nlohmann::json::object();
  for (std::size_t k = 0; k < model.spec.parameters.size(); ++k) {
    const auto& ps = model.spec.parameters[k];
    if (ps.from_fit.rfind(source_model + ".", 0) != 0) continue;
    const std::string name = ps.from_fit.substr(source_model.size() + 1);
    const std::string field = "parameters." + name + ".value";
    const ParameterEstimate* entry = nullptr;
    for (const auto& e : fit.parameters) {
      if (e.parameter.name == name) entry = &e;
    }
    if (!entry) throw InputError(path + ": " + field, "missing: a " + source_model + " fit names " + name);
    const double v = entry->parameter.value;
    Parameter& row = table[k];
    if (!std::isfinite(v)) {
      throw InputError(path + ": " + field, "is null (not a finite number): the " + source_model + " fit gives no " + name);
    }
    if (v < row.lower || v > row.upper) {
      std::ostringstream b;
      b << v << " is outside the bounds of " << row.name << " [" << row.lower << ", " << row.upper << "]";
      throw InputError(path + ": " + field, b.str());
    }
    row.value = row.initial = v;
    row.fixed = true;
    row.initial_source = "from " + path;
    copied[row.name] = {{"source", ps.from_fit}, {"value", v}, {"stderr", optional_number(entry->stderr_value)},
                        {"unit", row.unit}};
  }
  return {{"file", path}, {"sha256", sha256}, {"model", source_model}, {"parameters", copied}};
}

}  // namespace fitbench::core
