#include "fitbench/core/predict.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Core>

#include "fitbench/errors.h"
#include "fitbench/json_number.h"
#include "fitbench/models/registry.h"

namespace fitbench::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// "base" or "base+effect+effect" (refine's final model) as a Model.
models::Model resolve(const std::string& name) {
  const auto& registry = models::Registry::instance();
  std::vector<std::string> parts;
  std::stringstream in(name);
  for (std::string part; std::getline(in, part, '+');) parts.push_back(part);
  const models::Model& base = registry.require(parts.empty() ? name : parts.front(), "predict: model");
  if (parts.size() <= 1) return base;
  std::vector<const models::Effect*> effects;
  for (std::size_t k = 1; k < parts.size(); ++k) {
    const models::Effect* e = registry.find_effect(base.spec.name, parts[k]);
    if (!e) throw InputError("predict: model", "'" + name + "': " + base.spec.name + " has no effect '" + parts[k] + "'");
    effects.push_back(e);
  }
  return models::compose(base, effects);
}

}  // namespace

Prediction predict(const FitResult& fit, const std::vector<double>& x) {
  const models::Model model = resolve(fit.model);
  const auto& spec = model.spec;
  if (spec.inputs.size() != 1) {
    throw InputError("predict: model", spec.name + " has " + std::to_string(spec.inputs.size()) +
                                           " input variables: predict supports models with one");
  }
  if (x.empty()) throw InputError("predict: x", "no points: give at least one value of " + spec.inputs[0].name);
  for (double v : x) {
    if (!std::isfinite(v)) throw InputError("predict: x", "a value of " + spec.inputs[0].name + " is not finite");
  }
  if (fit.parameters.size() != model.num_parameters()) {
    throw InputError("predict: parameters", "the fit has " + std::to_string(fit.parameters.size()) + " parameters, model " +
                                                spec.name + " " + std::to_string(model.num_parameters()));
  }
  Prediction out;
  out.model = fit.model;
  out.input = spec.inputs[0].name;
  out.input_unit = spec.inputs[0].si_unit;
  out.x = x;

  // The points, once per channel for a multi-output model (rows stacked by channel, as the fit's).
  const std::size_t channels = std::max<std::size_t>(1, spec.channels.size());
  models::Observations at;
  for (const auto& [name, c] : fit.constants) at.constants[name] = c.value;
  std::vector<double>& input = at.variables[out.input];
  for (std::size_t c = 0; c < channels; ++c) input.insert(input.end(), x.begin(), x.end());
  if (!spec.channels.empty()) {
    std::vector<double>& channel = at.variables[spec.channel_variable];
    for (std::size_t c = 0; c < channels; ++c) channel.insert(channel.end(), x.size(), static_cast<double>(c + 1));
  }
  // The parameters in the model's order (a fit read back from JSON holds them sorted by name).
  std::vector<double> p;
  for (const auto& ps : spec.parameters) {
    const auto e = std::find_if(fit.parameters.begin(), fit.parameters.end(),
                                [&](const ParameterEstimate& pe) { return pe.parameter.name == ps.name; });
    if (e == fit.parameters.end()) {
      throw InputError("predict: parameters", "the fit has no parameter " + ps.name + " of model " + spec.name);
    }
    p.push_back(e->parameter.value);
  }
  std::vector<double> jacobian;
  const std::vector<double> value = model.predict(at, p, &jacobian);

  // The delta method over the free parameters, in the covariance's order (fit.free_names).
  out.band = fit.covariance_available;
  out.band_message = fit.covariance_available ? "" : "the fit has no covariance: " + fit.covariance_message;
  std::vector<int> free_index;
  for (const auto& name : fit.free_names) free_index.push_back(model.parameter_index(name));
  const std::size_t n = value.size(), k = p.size();
  for (std::size_t c = 0; c < channels; ++c) {
    PredictedChannel ch;
    ch.name = spec.channels.empty() ? spec.output.name : spec.channels[c].name;
    ch.unit = spec.channels.empty() ? fit.output_unit : spec.channels[c].si_unit;
    for (std::size_t j = 0; j < x.size(); ++j) {
      const std::size_t i = c * x.size() + j;
      ch.value.push_back(value[i]);
      double variance = kNaN;
      if (out.band && i < n) {
        Eigen::VectorXd g(static_cast<Eigen::Index>(free_index.size()));
        for (std::size_t a = 0; a < free_index.size(); ++a) {
          // A covariance row that is not a model parameter (a noise coefficient) does not move the prediction.
          g(static_cast<Eigen::Index>(a)) = free_index[a] < 0 ? 0.0 : jacobian[i * k + static_cast<std::size_t>(free_index[a])];
        }
        variance = g.dot(fit.covariance * g);
      }
      ch.stderr_value.push_back(std::isfinite(variance) ? std::sqrt(std::max(0.0, variance)) : kNaN);
    }
    out.channels.push_back(std::move(ch));
  }
  return out;
}

nlohmann::json Prediction::to_json() const {
  nlohmann::json xs = nlohmann::json::array(), outputs = nlohmann::json::array();
  for (double v : x) xs.push_back(number_or_null(v));
  for (const auto& ch : channels) {
    nlohmann::json values = nlohmann::json::array(), errors = nlohmann::json::array();
    for (double v : ch.value) values.push_back(number_or_null(v));
    for (double v : ch.stderr_value) errors.push_back(number_or_null(v));
    outputs.push_back({{"name", ch.name}, {"unit", ch.unit}, {"values", values}, {"stderr", errors}});
  }
  return {{"model", model},
          {"input", {{"name", input}, {"unit", input_unit}, {"values", xs}}},
          {"outputs", outputs},
          {"band", band},
          {"band_message", band_message},
          {"method", "delta method through the fit's covariance of the free parameters (the model curve's band)"}};
}

}  // namespace fitbench::core
