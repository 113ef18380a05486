// The shipped Bode datasets of 000 and 001 (datasets/ipmc_000_*, simulated by `fitbench simulate` from
// 000's Tables II-IV, and datasets/ipmc_001_strip1-2, from 001's Tables 1-2 as far as their OCR allows;
// the answers in datasets/truth/, which no fit reads): `fitbench fit` recovers the generating parameters
// within their 95% intervals, with a reduced chi-square near 1, and for the IPMC
// alone the two combinations the data fix well (alpha0 sqrt(kappa_e), r2 sqrt(kappa_e); ipmc.h) within
// 2.6 standard errors. kappa_e, alpha0 and r2 are nearly collinear in a 0.05-10 Hz displacement Bode
// (|correlations| about 0.9997, ipmc.h): their own intervals are wide, and that is the physics.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../support/shipped_fit.h"
#include "fitbench/sim/scenarios.h"

namespace fitbench {
namespace {

using testing_support::covers;
using testing_support::derived;
using testing_support::estimate;
using testing_support::fit_shipped;

nlohmann::json truth_of(const std::string& stem) {
  std::ifstream in(testing_support::shipped_datasets_dir() + "/truth/" + stem + ".truth.json");
  EXPECT_TRUE(in.good()) << "no truth file for " << stem;
  return nlohmann::json::parse(in);
}

double base_truth(const nlohmann::json& truth, const std::string& name) {
  return truth.at("base_truth").at(name).at("value").get<double>();
}

class IpmcShippedDataset : public testing::TestWithParam<std::string> {};

TEST_P(IpmcShippedDataset, FitRecoversTheGeneratingParametersWithinTheirIntervals) {
  const std::string stem = GetParam();
  const nlohmann::json truth = truth_of(stem);
  const auto fitted = fit_shipped(stem);
  const core::FitResult& r = fitted.result;
  ASSERT_TRUE(r.converged()) << stem << ": " << r.solver_message;
  ASSERT_TRUE(r.covariance_available) << stem << ": " << r.covariance_message;
  EXPECT_EQ(r.model, truth.at("model").get<std::string>());
  EXPECT_TRUE(truth.at("effect").is_null()) << stem << " is a clean dataset";
  int free = 0;
  for (const auto& e : r.parameters) {
    const double t = base_truth(truth, e.parameter.name);
    if (e.parameter.fixed) {  // held by the model and the card at the generating value
      EXPECT_EQ(e.parameter.value, t) << stem << " " << e.parameter.name;
      continue;
    }
    ++free;
    if (e.identified == false) {  // 001's strip 1 leaves r2 unidentified (its 95% half-width is 1.5 times r2)
      std::printf("[ ipmc     ] %s %-10s %.6g ± %.3g (not identified), truth %.6g\n", stem.c_str(),
                  e.parameter.name.c_str(), e.parameter.value, *e.stderr_value, t);
      EXPECT_TRUE(testing_support::unidentified_band_covers(e, t, r.identifiability->quantile)) << stem << " " << e.parameter.name;
      continue;
    }
    ASSERT_TRUE(e.stderr_value && e.ci95_low && e.ci95_high) << stem << " " << e.parameter.name;
    std::printf("[ ipmc     ] %s %-10s %.6g ± %.3g (95%% [%.6g, %.6g]), truth %.6g, (value - truth)/se = %+.2f\n",
                stem.c_str(), e.parameter.name.c_str(), e.parameter.value, *e.stderr_value, *e.ci95_low,
                *e.ci95_high, t, (e.parameter.value - t) / *e.stderr_value);
    EXPECT_TRUE(covers(e, t)) << stem << " " << e.parameter.name << " = " << e.parameter.value << " ± "
                              << *e.stderr_value << ", 95% [" << *e.ci95_low << ", " << *e.ci95_high << "], truth "
                              << t;
  }
  // ipmc: kappa_e, alpha0, r2; ipmc_fin: also Gamma2_re, Gamma2_im; less what the card holds (001's
  // strips hold kappa_e at its assumed reading).
  const sim::Scenario* scenario = sim::find_scenario(stem);
  ASSERT_NE(scenario, nullptr) << stem;
  EXPECT_EQ(free, (r.model == "ipmc_fin" ? 5 : 3) - static_cast<int>(scenario->card_fixed.size())) << stem;
  std::printf("[ ipmc     ] %s reduced chi2 %.3f (dof %zu), rmse %.4g\n", stem.c_str(), r.metrics.reduced_chi2,
              r.metrics.dof, r.metrics.rmse);
  EXPECT_GE(r.metrics.reduced_chi2, 0.5) << stem;
  EXPECT_LE(r.metrics.reduced_chi2, 1.8) << stem;
}

INSTANTIATE_TEST_SUITE_P(Datasets, IpmcShippedDataset,
                         testing::Values("ipmc_000_alone", "ipmc_000_tail1", "ipmc_000_tail2", "ipmc_000_tail3",
                                         "ipmc_000_tail4", "ipmc_001_strip1", "ipmc_001_strip2"));

// What the IPMC-alone Bode fixes well: the low-frequency gain (alpha0 sqrt(kappa_e)) and the electrical
// roll-off (r2 sqrt(kappa_e)), each within 2.6 standard errors of the truth's.
TEST(Ipmc000Alone, DerivedCombinationsAreWithinTwoPointSixStandardErrors) {
  const nlohmann::json truth = truth_of("ipmc_000_alone");
  const auto fitted = fit_shipped("ipmc_000_alone");
  const core::FitResult& r = fitted.result;
  ASSERT_TRUE(r.converged()) << r.solver_message;
  ASSERT_TRUE(r.covariance_available) << r.covariance_message;
  const double root_kappa = std::sqrt(base_truth(truth, "kappa_e"));
  const struct {
    const char* name;
    double truth;
  } expected[] = {{"alpha0_sqrt_kappa_e", base_truth(truth, "alpha0") * root_kappa},
                  {"r2_sqrt_kappa_e", base_truth(truth, "r2") * root_kappa}};
  for (const auto& x : expected) {
    const core::DerivedEstimate* d = derived(r, x.name);
    ASSERT_NE(d, nullptr) << x.name;
    ASSERT_TRUE(d->stderr_value.has_value()) << x.name;
    const double z = (d->value - x.truth) / *d->stderr_value;
    std::printf("[ ipmc 000 ] ipmc_000_alone %s %.6g ± %.3g, truth %.6g, (value - truth)/se = %+.2f\n", x.name,
                d->value, *d->stderr_value, x.truth, z);
    EXPECT_LE(std::fabs(z), 2.6) << x.name << " = " << d->value << " ± " << *d->stderr_value << ", truth " << x.truth;
  }
  // The correlations that make kappa_e, alpha0 and r2 individually loose (reported, not asserted).
  for (std::size_t i = 0; i < r.free_names.size(); ++i) {
    for (std::size_t j = i + 1; j < r.free_names.size(); ++j) {
      std::printf("[ ipmc 000 ] ipmc_000_alone corr(%s, %s) = %.6f\n", r.free_names[i].c_str(),
                  r.free_names[j].c_str(), r.correlation(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)));
    }
  }
  ASSERT_NE(estimate(r, "kappa_e"), nullptr);
}

}  // namespace
}  // namespace fitbench
