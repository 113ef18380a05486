#include "fitbench/models/model.h"

#include <cassert>

#include <ceres/cost_function.h>

namespace fitbench::models {

double Model::predict(const Observations& data, std::size_t i, const std::vector<double>& p) const {
  assert(p.size() == num_parameters());
  // residual = prediction − observation.
  std::unique_ptr<ceres::CostFunction> cost(make_cost(data, i));
  const double* blocks[] = {p.data()};
  double residual = 0.0;
  const bool ok = cost->Evaluate(blocks, &residual, nullptr);
  return ok ? residual + data.variable(spec.output.name)[i] : std::numeric_limits<double>::quiet_NaN();
}

int Model::parameter_index(const std::string& name) const {
  for (std::size_t k = 0; k < spec.parameters.size(); ++k) {
    if (spec.parameters[k].name == name) return static_cast<int>(k);
  }
  return -1;
}

}  // namespace fitbench::models
