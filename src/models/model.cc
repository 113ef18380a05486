#include "fitbench/models/model.h"

#include <cassert>
#include <cmath>
#include <limits>
#include <memory>

#include <ceres/cost_function.h>

namespace fitbench::models {

double Model::predict(const Observations& data, std::size_t i, const std::vector<double>& p) const {
  assert(p.size() == num_parameters());
  // residual = prediction − observation, or ln(prediction/observation) on a logarithmic channel.
  std::unique_ptr<ceres::CostFunction> cost(make_cost(data, i));
  const double* blocks[] = {p.data()};
  double residual = 0.0;
  const bool ok = cost->Evaluate(blocks, &residual, nullptr);
  if (!ok) return std::numeric_limits<double>::quiet_NaN();
  const double observed = data.variable(spec.output.name)[i];
  return logarithmic_row(data, i) ? observed * std::exp(residual) : residual + observed;
}

std::vector<double> Model::predict(Observations data, const std::vector<double>& p, std::vector<double>* jacobian) const {
  assert(p.size() == num_parameters());
  const std::size_t n = data.variables.empty() ? 0 : data.variables.begin()->second.size();
  std::vector<double>& observed = data.variables[spec.output.name];
  observed.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (logarithmic_row(data, i)) observed[i] = 1.0;  // residual ln(prediction / 1)
  }
  std::unique_ptr<ceres::CostFunction> cost(make_batch_cost(data));
  const double* blocks[] = {p.data()};
  std::vector<double> residual(n, 0.0), d_residual(jacobian ? n * p.size() : 0, 0.0);
  double* jacobians[] = {d_residual.data()};
  if (!cost->Evaluate(blocks, residual.data(), jacobian ? jacobians : nullptr)) {
    if (jacobian) jacobian->assign(n * p.size(), std::numeric_limits<double>::quiet_NaN());
    return std::vector<double>(n, std::numeric_limits<double>::quiet_NaN());
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!logarithmic_row(data, i)) continue;
    residual[i] = std::exp(residual[i]);  // the prediction; d prediction = prediction · d residual
    for (std::size_t k = 0; jacobian && k < p.size(); ++k) d_residual[i * p.size() + k] *= residual[i];
  }
  if (jacobian) *jacobian = std::move(d_residual);
  return residual;
}

bool Model::logarithmic_row(const Observations& data, std::size_t i) const {
  if (spec.channels.empty()) return false;
  const auto c = static_cast<std::size_t>(data.variable(spec.channel_variable)[i]) - 1;
  return c < spec.channels.size() && spec.channels[c].logarithmic;
}

int Model::parameter_index(const std::string& name) const {
  for (std::size_t k = 0; k < spec.parameters.size(); ++k) {
    if (spec.parameters[k].name == name) return static_cast<int>(k);
  }
  return -1;
}

}  // namespace fitbench::models
