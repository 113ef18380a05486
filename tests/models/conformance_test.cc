// Runs over every registered model: residual zero at the truth, autodiff Jacobian against central
// finite differences, and recovery of the truth from noise-free data starting from the model's own
// initial guess (or, without one, from a perturbed start).
#include <cmath>
#include <memory>

#include <ceres/cost_function.h>
#include <gtest/gtest.h>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/models/registry.h"

#include "../support/example_data.h"

namespace fitbench {
namespace {

using models::Model;

// Noise-free observations on the model's example grid.
models::Observations example_data(const Model& m) { return testing_support::example_dataset(m, 0.0, 1, false).data; }

class ModelConformance : public testing::TestWithParam<std::string> {
 protected:
  const Model& model() const { return *models::Registry::instance().find(GetParam()); }
};

TEST_P(ModelConformance, SpecIsComplete) {
  const auto& s = model().spec;
  EXPECT_FALSE(s.equation.empty());
  EXPECT_FALSE(s.reference.empty());
  ASSERT_EQ(s.example.parameters.size(), s.parameters.size());
  for (std::size_t k = 0; k < s.parameters.size(); ++k) {
    const auto& p = s.parameters[k];
    EXPECT_FALSE(p.unit.empty()) << p.name;
    EXPECT_LE(p.lower, p.upper) << p.name;
    EXPECT_GE(s.example.parameters[k], p.lower) << p.name;
    EXPECT_LE(s.example.parameters[k], p.upper) << p.name;
  }
  for (const auto& c : s.constants) {
    if (c.required) EXPECT_TRUE(s.example.constants.count(c.name)) << "example lacks required constant " << c.name;
  }
}

TEST_P(ModelConformance, ResidualIsZeroAtTheTruth) {
  const Model& m = model();
  const auto d = example_data(m);
  const auto& p = m.spec.example.parameters;
  for (std::size_t i = 0; i < d.size(); ++i) {
    std::unique_ptr<ceres::CostFunction> cost(m.make_cost(d, i));
    double r = 1.0;
    const double* blocks[] = {p.data()};
    ASSERT_TRUE(cost->Evaluate(blocks, &r, nullptr));
    EXPECT_EQ(r, 0.0) << "row " << i;
  }
}

TEST_P(ModelConformance, AutodiffJacobianMatchesFiniteDifferences) {
  const Model& m = model();
  auto d = example_data(m);
  // Away from the truth, so that no derivative vanishes by symmetry.
  std::vector<double> p = m.spec.example.parameters;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double candidate = p[k] * 1.07 + 0.01;
    p[k] = std::min(std::max(candidate, m.spec.parameters[k].lower), m.spec.parameters[k].upper);
  }
  const std::size_t P = p.size();
  for (std::size_t i = 0; i < d.size(); i += std::max<std::size_t>(1, d.size() / 25)) {
    std::unique_ptr<ceres::CostFunction> cost(m.make_cost(d, i));
    std::vector<double> J(P);
    double r = 0.0;
    const double* blocks[] = {p.data()};
    double* jac[] = {J.data()};
    ASSERT_TRUE(cost->Evaluate(blocks, &r, jac));
    for (std::size_t k = 0; k < P; ++k) {
      const double h = 1e-6 * std::max(1.0, std::abs(p[k]));
      std::vector<double> up = p, down = p;
      up[k] += h;
      down[k] -= h;
      double ru = 0.0, rd = 0.0;
      const double* bu[] = {up.data()};
      const double* bd[] = {down.data()};
      ASSERT_TRUE(cost->Evaluate(bu, &ru, nullptr));
      ASSERT_TRUE(cost->Evaluate(bd, &rd, nullptr));
      const double fd = (ru - rd) / (2 * h);
      EXPECT_NEAR(J[k], fd, 1e-6 * std::max(1.0, std::abs(fd)) + 1e-9 * std::abs(r))
          << "row " << i << ", d r / d " << m.spec.parameters[k].name;
    }
  }
}

TEST_P(ModelConformance, RecoversTheTruthFromNoiseFreeData) {
  const Model& m = model();
  core::Dataset ds;
  ds.data = example_data(m);
  ds.card.path = "(conformance)";
  ds.card.data_path = "(conformance)";
  core::ParameterTable table;
  const auto& truth = m.spec.example.parameters;
  std::vector<double> start;
  if (m.initial_guess) start = m.initial_guess(ds.data);
  ASSERT_TRUE(!m.initial_guess || !start.empty()) << "the model's guess found nothing on its own example";
  for (std::size_t k = 0; k < truth.size(); ++k) {
    core::Parameter p;
    p.name = m.spec.parameters[k].name;
    p.unit = core::resolve_unit(m.spec.parameters[k].unit, ds.data);
    p.lower = m.spec.parameters[k].lower;
    p.upper = m.spec.parameters[k].upper;
    p.initial = start.empty() ? truth[k] * 1.2 + 0.01 : start[k];
    p.initial = std::min(std::max(p.initial, p.lower), p.upper);
    p.value = p.initial;
    table.rows().push_back(p);
  }
  const core::FitResult result = core::fit(m, ds, table);
  ASSERT_TRUE(result.converged()) << result.solver_message;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    EXPECT_NEAR(result.parameters[k].parameter.value, truth[k], 1e-7 * std::max(1.0, std::abs(truth[k])))
        << m.spec.parameters[k].name;
  }
  EXPECT_LT(result.metrics.rmse, 1e-9);
}

TEST_P(ModelConformance, BatchCostEqualsTheRowCostsRowByRow) {
  const Model& m = model();
  const auto d = example_data(m);
  std::vector<double> p = m.spec.example.parameters;
  for (std::size_t k = 0; k < p.size(); ++k) {
    p[k] = std::min(std::max(p[k] * 1.03 + 0.002, m.spec.parameters[k].lower), m.spec.parameters[k].upper);
  }
  const std::size_t P = p.size(), n = d.size();
  std::unique_ptr<ceres::CostFunction> batch(m.make_batch_cost(d));
  ASSERT_EQ(batch->num_residuals(), static_cast<int>(n));
  ASSERT_EQ(batch->parameter_block_sizes(), std::vector<int32_t>{static_cast<int32_t>(P)});
  std::vector<double> r(n), J(n * P), r_only(n);
  const double* blocks[] = {p.data()};
  double* jac[] = {J.data()};
  ASSERT_TRUE(batch->Evaluate(blocks, r.data(), jac));
  ASSERT_TRUE(batch->Evaluate(blocks, r_only.data(), nullptr));
  for (std::size_t i = 0; i < n; ++i) {
    std::unique_ptr<ceres::CostFunction> row(m.make_cost(d, i));
    double ri = 0.0;
    std::vector<double> Ji(P);
    double* jr[] = {Ji.data()};
    ASSERT_TRUE(row->Evaluate(blocks, &ri, jr));
    EXPECT_EQ(r[i], ri) << "row " << i;
    EXPECT_EQ(r_only[i], ri) << "row " << i;
    for (std::size_t k = 0; k < P; ++k) EXPECT_EQ(J[i * P + k], Ji[k]) << "row " << i << ", parameter " << k;
  }
}

INSTANTIATE_TEST_SUITE_P(EveryRegisteredModel, ModelConformance, testing::ValuesIn([] {
                           std::vector<std::string> names;
                           for (const auto& m : models::Registry::instance().all()) names.push_back(m.spec.name);
                           return names;
                         }()),
                         [](const testing::TestParamInfo<std::string>& info) { return info.param; });

}  // namespace
}  // namespace fitbench
