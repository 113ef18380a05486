// The tail kinematics effects (tail_*.h, link_*.h) against independent evaluations of their
// physics: the exact cam law against the cam_joint model, clipping, offsets and harmonics by hand.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../../support/example_data.h"
#include "fitbench/models/effect.h"
#include "fitbench/models/kinematics.h"
#include "fitbench/models/registry.h"

namespace fitbench {
namespace {

namespace kinematics = models::kinematics;

models::Model extended(const std::string& model, const std::string& effect) {
  const models::Registry& r = models::Registry::instance();
  const models::Effect* e = r.find_effect(model, effect);
  EXPECT_NE(e, nullptr) << model << "+" << effect;
  return models::compose(*r.find(model), {e});
}

models::Observations tail_rows(const std::vector<double>& gamma) {
  models::Observations d;
  d.variables["gamma"] = gamma;
  d.variables["theta"].assign(gamma.size(), 0.0);
  return d;
}

TEST(TailEffects, EachEffectIsItsEquation) {
  const std::vector<double> gamma = {0.0, 0.4, 1.2, kinematics::kPi / 2, 2.9, 4.0, 4.712};
  const models::Observations d = tail_rows(gamma);
  const double k = 0.8, g0 = 0.1;
  for (std::size_t i = 0; i < gamma.size(); ++i) {
    const double x = gamma[i] + g0, f = k * std::sin(x);
    EXPECT_NEAR(extended("tail_sine", "bias").predict(d, i, {k, g0, 0.05}), f + 0.05, 1e-15);
    EXPECT_NEAR(extended("tail_sine", "harmonic2").predict(d, i, {k, g0, 0.03, -0.02}),
                f + 0.03 * std::sin(2 * x) - 0.02 * std::cos(2 * x), 1e-15);
    EXPECT_NEAR(extended("tail_sine", "harmonic3").predict(d, i, {k, g0, 0.03, -0.02}),
                f + 0.03 * std::sin(3 * x) - 0.02 * std::cos(3 * x), 1e-15);
    // c_cam = 1: the exact tangent law tan θ = k sin x.
    EXPECT_NEAR(extended("tail_sine", "cam_law").predict(d, i, {k, g0, 1.0}), std::atan(k * std::sin(x)), 1e-15);
    // s = 0.2: the tail stops at 0.8 k.
    EXPECT_NEAR(extended("tail_sine", "saturation").predict(d, i, {k, g0, 0.2}), std::clamp(f, -0.8 * k, 0.8 * k), 1e-15);
  }
}

TEST(TailEffects, SaturationOnlyTouchesTheTopsOfTheSwing) {
  const models::Model m = extended("tail_sine", "saturation");
  const models::Observations d = tail_rows({0.1, 1.4, kinematics::kPi / 2, 4.0});
  const double k = 0.5;
  EXPECT_DOUBLE_EQ(m.predict(d, 0, {k, 0.0, 0.1}), k * std::sin(0.1));  // below the limit: untouched
  EXPECT_DOUBLE_EQ(m.predict(d, 2, {k, 0.0, 0.1}), 0.9 * k);            // the top: held at the limit
  EXPECT_DOUBLE_EQ(m.predict(d, 2, {k, 0.0, 0.0}), k);                  // the null: no limit
}

// The link_harmonics cam_law effect at c_cam = 1 is the cam_joint model with the cam parameters the
// phasor relation gives: two independent implementations of the exact cam chain.
TEST(LinkEffects, CamLawAtOneIsTheExactCamChain) {
  const models::Model ext = extended("link_harmonics", "cam_law");
  const models::Model& cam = testing_support::model("cam_joint");
  const std::vector<double> h = {0.9, 0.074, 0.0, 0.519, -0.49, 0.585, -1.33};
  const auto cams = kinematics::cam_from_link_harmonics({{h[1], h[2]}, {h[3], h[4]}, {h[5], h[6]}});
  const std::vector<double> pc = {h[0], cams[0].amplitude, cams[0].phase_rad, cams[1].amplitude, cams[1].phase_rad,
                                  cams[2].amplitude, cams[2].phase_rad};
  std::vector<double> pe = h, p0 = h;
  pe.push_back(1.0);
  p0.push_back(0.0);
  const models::Observations d = testing_support::example_dataset(ext, 0.0, 1, false, pe).data;
  double largest = 0.0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    EXPECT_NEAR(ext.predict(d, i, pe), cam.predict(d, i, pc), 1e-14) << i;
    largest = std::max(largest, std::abs(ext.predict(d, i, pe) - ext.predict(d, i, p0)));
  }
  EXPECT_GT(largest, 0.005);  // the exact law differs visibly from the sines (about 0.4°)
}

TEST(LinkEffects, BiasHarmonicsAndSaturationPerLink) {
  models::Observations d;
  d.variables = {{"t", {0.13, 0.13, 0.13}}, {"link", {1, 2, 3}}, {"p", {0, 0, 0}}};
  const std::vector<double> h = {1.1, 0.1, 0.2, 0.5, -0.4, 0.6, -1.3};
  const double w = 2 * kinematics::kPi * 1.1 * 0.13;
  for (int j = 1; j <= 3; ++j) {
    const std::size_t i = static_cast<std::size_t>(j - 1);
    const double x = w + h[2 * j], f = h[2 * j - 1] * std::sin(x);
    std::vector<double> p = h;
    p.insert(p.end(), {0.01, -0.02, 0.03});
    EXPECT_NEAR(extended("link_harmonics", "bias").predict(d, i, p), f + p[7 + i], 1e-15);
    p = h;
    p.insert(p.end(), {0.01, 0.02, -0.03, 0.04, 0.05, -0.06});
    EXPECT_NEAR(extended("link_harmonics", "harmonic3").predict(d, i, p),
                f + p[7 + 2 * i] * std::sin(3 * x) + p[8 + 2 * i] * std::cos(3 * x), 1e-15);
    p = h;
    p.push_back(0.3);
    EXPECT_NEAR(extended("link_harmonics", "saturation").predict(d, i, p),
                std::clamp(f, -0.7 * h[2 * j - 1], 0.7 * h[2 * j - 1]), 1e-15);
  }
}

}  // namespace
}  // namespace fitbench
