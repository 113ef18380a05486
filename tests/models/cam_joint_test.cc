// cam_joint: the exact cam law, its small-λ limit (the harmonic chain with the phasor relation),
// and recovery of 004 Table 3 from noisy link angles.
#include "fitbench/models/cam_joint.h"

#include <cmath>

#include <gtest/gtest.h>

#include "../support/example_data.h"
#include "fitbench/core/fit.h"
#include "fitbench/models/kinematics.h"

namespace fitbench {
namespace {

namespace kinematics = models::kinematics;

TEST(CamJoint, SmallRatiosGiveTheHarmonicChain) {
  const models::Model& cam = testing_support::model("cam_joint");
  const models::Model& harm = testing_support::model("link_harmonics");
  // λ = 1e-4 scale: atan differs from its argument by λ³/3 ~ 3e-13.
  const std::vector<double> pc = {0.8, 1e-4, 0.3, 2e-4, -0.6, 1.5e-4, -2.3};
  std::vector<kinematics::Harmonic> cams = {{1e-4, 0.3}, {2e-4, -0.6}, {1.5e-4, -2.3}};
  // Links from cams: A_j e^{iΔ_j} = Σ_{i≤j} λ_i e^{iδ_i}.
  std::vector<double> ph = {0.8};
  double re = 0, im = 0;
  for (const auto& c : cams) {
    re += c.amplitude * std::cos(c.phase_rad);
    im += c.amplitude * std::sin(c.phase_rad);
    ph.push_back(std::hypot(re, im));
    ph.push_back(std::atan2(im, re));
  }
  core::Dataset ds = testing_support::example_dataset(cam, 0.0, 1, false, pc);
  for (std::size_t i = 0; i < ds.size(); ++i) {
    EXPECT_NEAR(cam.predict(ds.data, i, pc), harm.predict(ds.data, i, ph), 1e-11) << i;
  }
}

TEST(CamJoint, ExactLawAtOneRow) {
  const models::Model& cam = testing_support::model("cam_joint");
  models::Observations d;
  d.variables = {{"t", {0.1, 0.1}}, {"link", {2, 3}}, {"p", {0, 0}}};
  const std::vector<double> p = {1.0, 0.2, 0.1, 0.5, -0.5, 0.45, -2.35};
  const double x = 2 * kinematics::kPi * 0.1;
  const double t1 = std::atan(0.2 * std::sin(x + 0.1)), t2 = std::atan(0.5 * std::sin(x - 0.5)),
               t3 = std::atan(0.45 * std::sin(x - 2.35));
  EXPECT_NEAR(cam.predict(d, 0, p), t1 + t2, 1e-15);
  EXPECT_NEAR(cam.predict(d, 1, p), t1 + t2 + t3, 1e-15);
}

TEST(CamJoint, RecoversTable3FromNoisyLinkAngles) {
  const models::Model& cam = testing_support::model("cam_joint");
  const std::vector<double> truth = cam.spec.example.parameters;  // 004 Table 3 at 1 Hz
  core::Dataset ds = testing_support::example_dataset(cam, 0.002, 7, true);
  const core::FitResult r = core::fit(cam, ds, core::make_parameter_table(cam, ds));
  ASSERT_EQ(r.status, core::FitStatus::kConverged) << r.report();
  // Each of the 7 parameters within 3 of its standard errors (all 7 at once: about 98% of seeds).
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const auto& e = r.parameters[k];
    ASSERT_TRUE(e.stderr_value.has_value()) << e.parameter.name;
    EXPECT_LE(std::abs(e.parameter.value - truth[k]), 3.0 * *e.stderr_value) << e.parameter.name;
  }
  EXPECT_NEAR(r.parameters[3].parameter.value, 11.8 / 26.0, 0.01);
}

}  // namespace
}  // namespace fitbench
