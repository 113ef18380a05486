// The profile likelihood (include/fitbench/core/profile.h, src/core/profile.cc): for a model linear in
// its parameters the profile is the exact parabola and its interval the Wald interval, with the
// sigma known (threshold 3.84) and estimated (t²); a parameter without influence has a flat profile;
// bad requests are InputErrors naming what is wrong.
#include "fitbench/core/profile.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fitbench/errors.h"
#include "fitbench/models/make_model.h"

#include "../support/common.h"
#include "../support/example_data.h"

namespace fitbench::core {
namespace {

// y = a + b x + c·0: c has no influence on anything.
struct LineWithIdle {
  static constexpr int kNumParameters = 3;
  double x, y;
  template <typename T>
  bool operator()(const T* p, T* residual) const {
    residual[0] = p[0] + p[1] * x + 0.0 * p[2] - y;
    return true;
  }
  static models::ModelSpec spec() {
    return testing_support::xy_spec("line_with_idle", {{"a", "1", 0.0, -models::kInf, models::kInf, "intercept"},
                                                       {"b", "1", 1.0, -models::kInf, models::kInf, "slope"},
                                                       {"c", "1", 0.2, -1.0, 1.0, "no influence"}});
  }
  static LineWithIdle observation(const models::Observations& d, std::size_t i) {
    return {d.variable("x")[i], d.variable("y")[i]};
  }
};

const models::Model& line_model() {
  static const models::Model m = models::make_model<LineWithIdle>();
  return m;
}

// 15 rows of y = 0.3 + 2 x plus a fixed, uneven disturbance; sigma told or not.
Dataset line_data(bool tell_sigma) {
  std::vector<double> x, y;
  const double disturbance[] = {0.03, -0.05, 0.02, 0.04, -0.01, -0.06, 0.05, 0.0, -0.02, 0.03, -0.04, 0.01, 0.06, -0.03, 0.02};
  for (int i = 0; i < 15; ++i) {
    x.push_back(0.1 * i);
    y.push_back(0.3 + 2.0 * x.back() + disturbance[i]);
  }
  return testing_support::xy_dataset(x, y, tell_sigma ? std::optional<double>(0.04) : std::nullopt);
}

ParameterTable line_table(bool idle_free) {
  ParameterTable t = testing_support::default_table(line_model());
  t[2].fixed = !idle_free;
  return t;
}

void expect_exact_parabola(bool tell_sigma) {
  const Dataset ds = line_data(tell_sigma);
  const ParameterTable t = line_table(false);
  const FitResult f = fit(line_model(), ds, t);
  ASSERT_TRUE(f.converged()) << f.solver_message;
  const ParameterEstimate& b = f.parameters[1];
  ASSERT_TRUE(b.ci95_low && b.ci95_high);
  const ProfileResult p = profile_likelihood(line_model(), ds, t, f, "b");
  EXPECT_EQ(p.spacing, "linear");
  EXPECT_EQ(p.range_source, "stderr");
  ASSERT_EQ(p.points.size(), kDefaultProfilePoints);  // the estimate is the middle point
  const double se = *b.stderr_value;
  for (const auto& point : p.points) {
    ASSERT_EQ(point.status, FitStatus::kConverged);
    const double z = (point.value - b.parameter.value) / se;
    EXPECT_NEAR(point.delta, z * z, 1e-7 * std::max(1.0, z * z)) << point.value;
  }
  EXPECT_NEAR(p.points.front().value, b.parameter.value - kProfileStderrs * se, 1e-12);
  // The threshold is q² of the fit's own intervals, so the interval is the fit's ci95.
  const double q = (*b.ci95_high - b.parameter.value) / se;
  EXPECT_NEAR(p.threshold, q * q, 1e-12);
  EXPECT_EQ(p.shape, "closed");
  ASSERT_TRUE(p.low && p.high);
  EXPECT_NEAR(*p.low, *b.ci95_low, 1e-6 * se);
  EXPECT_NEAR(*p.high, *b.ci95_high, 1e-6 * se);
  EXPECT_FALSE(p.lower_minimum.has_value());
  EXPECT_CONTAINS(p.message, "95% profile interval of b");
}

TEST(Profile, ALinearModelHasTheExactParabolaAndTheWaldIntervalWithSigma) { expect_exact_parabola(true); }
TEST(Profile, ALinearModelHasTheExactParabolaAndTheWaldIntervalWithoutSigma) {
  // Here σ̂² is the reduced χ² and the threshold t²(13) > 3.84.
  expect_exact_parabola(false);
}

TEST(Profile, AParameterWithoutInfluenceIsFlatOverItsBounds) {
  const Dataset ds = line_data(true);
  const ParameterTable t = line_table(true);
  const FitResult f = fit(line_model(), ds, t);
  ASSERT_NE(f.status, FitStatus::kFailed);
  ASSERT_EQ(f.parameters[2].identified, std::optional<bool>(false));  // the numerical rule names it
  const ProfileResult p = profile_likelihood(line_model(), ds, t, f, "c");
  EXPECT_EQ(p.range_source, "bounds");
  EXPECT_EQ(p.range_low, -1.0);
  EXPECT_EQ(p.range_high, 1.0);
  for (const auto& point : p.points) EXPECT_NEAR(point.delta, 0.0, 1e-9) << point.value;
  EXPECT_EQ(p.shape, "flat");
  EXPECT_FALSE(p.low.has_value());
  EXPECT_FALSE(p.high.has_value());
  EXPECT_CONTAINS(p.message, "c is not identified: the profile stays within 3.84 of its minimum over [-1, 1]");
  const nlohmann::json j = p.to_json();
  EXPECT_EQ(j["schema"], "profile");
  EXPECT_EQ(j["interval"]["shape"], "flat");
  EXPECT_TRUE(j["interval"]["low"].is_null());
}

TEST(Profile, BadRequestsAreInputErrorsNamingWhatIsWrong) {
  const Dataset ds = line_data(true);
  const ParameterTable t = line_table(false);
  const FitResult f = fit(line_model(), ds, t);
  const auto error_of = [&](const std::string& name, const ProfileOptions& o) -> std::string {
    try {
      (void)profile_likelihood(line_model(), ds, t, f, name, o);
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  };
  EXPECT_EQ(error_of("nope", {}),
            "profile.parameter: 'nope' is not a parameter of model line_with_idle (its parameters: a, b, c)");
  EXPECT_CONTAINS(error_of("c", {}), "profile.parameter: c is held fixed in the fit");
  ProfileOptions few;
  few.points = 2;
  EXPECT_CONTAINS(error_of("b", few), "profile.points: must be from 3 to 10000, got 2");
  ProfileOptions backwards;
  backwards.low = 3.0;
  backwards.high = 1.0;
  EXPECT_CONTAINS(error_of("b", backwards), "profile.range: must be two finite numbers LO < HI");
  // "a" is sign-free and unbounded: with a --range it is profiled there.
  ProfileOptions range;
  range.low = 0.0;
  range.high = 0.6;
  range.points = 7;
  const ProfileResult p = profile_likelihood(line_model(), ds, t, f, "a", range);
  EXPECT_EQ(p.range_source, "range");
  EXPECT_EQ(p.points.front().value, 0.0);
  EXPECT_EQ(p.points.back().value, 0.6);
}

}  // namespace
}  // namespace fitbench::core
