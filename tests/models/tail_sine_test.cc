// tail_sine: the shipped 002 reproductions recover the paper's tail amplitudes and lever arms
// within the reported intervals; the paper's phase convention (γ0 fixed at 0) and its release.
#include "fitbench/models/tail_sine.h"

#include <gtest/gtest.h>

#include "../support/example_data.h"
#include "../support/shipped_fit.h"

namespace fitbench {
namespace {

using testing_support::covers;
using testing_support::derived;
using testing_support::estimate;

struct TailCase {
  const char* stem;
  double k_rad;      // 002 Table 2, from a by eq. 32 (notes §3, checked)
  double a_m;        // 002 Table 2
  double rmse_rad;   // 002 Table 2, the reported fit RMSE (the noise of the reproduction)
};

class ShippedTail : public testing::TestWithParam<TailCase> {};

TEST_P(ShippedTail, RecoversTheAmplitudeAndTheLeverArmWithinTheirIntervals) {
  const TailCase c = GetParam();
  const auto f = testing_support::fit_shipped(c.stem);
  const auto& r = f.result;
  ASSERT_EQ(r.status, core::FitStatus::kConverged) << r.report();
  const auto* k = estimate(r, "k");
  ASSERT_NE(k, nullptr);
  EXPECT_TRUE(covers(*k, c.k_rad)) << r.report();
  const auto* g0 = estimate(r, "gamma0");
  ASSERT_NE(g0, nullptr);
  EXPECT_TRUE(g0->parameter.fixed);
  EXPECT_EQ(g0->parameter.value, 0.0);
  // a = cos ε (d − (√2/2) d) / k with its delta-method error: the published a inside ±1.96 se.
  const auto* a = derived(r, "a");
  ASSERT_NE(a, nullptr);
  ASSERT_TRUE(a->stderr_value.has_value());
  EXPECT_EQ(a->unit, "m");
  EXPECT_LE(std::abs(a->value - c.a_m), 1.96 * *a->stderr_value) << a->value << " ± " << *a->stderr_value;
  // Delta method for a ∝ 1/k: se(a) = a se(k) / k.
  EXPECT_NEAR(*a->stderr_value, a->value * *k->stderr_value / k->parameter.value, 1e-6 * a->value);
  // The fit's RMSE is of the size the paper reports.
  EXPECT_NEAR(r.metrics.rmse / c.rmse_rad, 1.0, 0.35);
}

INSTANTIATE_TEST_SUITE_P(Paper002, ShippedTail,
                         testing::Values(TailCase{"tail_002_small", 0.507, 0.0401, 0.017},
                                         TailCase{"tail_002_large", 0.894, 0.0325, 0.036}),
                         [](const testing::TestParamInfo<TailCase>& info) { return std::string(info.param.stem); });

TEST(TailSine, PhaseIsFixedAtZeroUnlessTheCardFreesIt) {
  const models::Model& m = testing_support::model("tail_sine");
  // Data with a phase of 0.2 rad: fixed at 0 the fit is biased; freed it finds the phase.
  core::Dataset ds = testing_support::example_dataset(m, 0.0, 1, false, {0.6, 0.2});
  ds.card.parameters["gamma0"].fixed = false;
  const core::ParameterTable freed = core::make_parameter_table(m, ds);
  EXPECT_FALSE(freed[1].fixed);
  const core::FitResult r = core::fit(m, ds, freed);
  EXPECT_NEAR(r.parameters[0].parameter.value, 0.6, 1e-9);
  EXPECT_NEAR(r.parameters[1].parameter.value, 0.2, 1e-9);
  core::Dataset ds_fixed = testing_support::example_dataset(m, 0.0, 1, false, {0.6, 0.2});
  const core::ParameterTable fixed = core::make_parameter_table(m, ds_fixed);
  EXPECT_TRUE(fixed[1].fixed);
  EXPECT_EQ(fixed[1].value, 0.0);
  EXPECT_GT(core::fit(m, ds_fixed, fixed).metrics.rmse, 0.05);
}

TEST(TailSine, DerivedLeverArmNeedsBothWireConstants) {
  const models::Model& m = testing_support::model("tail_sine");
  models::Observations d;
  d.constants = {{"epsilon", 0.1309}};
  const auto out = m.derived({0.507, 0.0}, d);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].name, "theta_max_deg");
  EXPECT_NEAR(out[0].value, 29.05, 0.01);
}

}  // namespace
}  // namespace fitbench
