// The type-erased Model (src/models/model.cc): predict() and parameter_index().
#include "fitbench/models/model.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <ceres/sized_cost_function.h>
#include <gtest/gtest.h>

#include "fitbench/models/decay.h"
#include "fitbench/models/drag.h"
#include "fitbench/models/make_model.h"

namespace fitbench::models {
namespace {

TEST(Model, DragPredictionIsTheEquation) {
  // F = ½ ρ C_D S U².
  const Model m = make_model<Drag>();
  Observations d;
  d.constants = {{"S", 218e-4}, {"rho", 1000.0}};
  d.variables["U"] = {0.02, 3.0, 0.0, 0.02};
  // The observed F must not matter. predict() is residual + observation, so a large observation
  // costs a few of its ulps (hence the tolerance of the last row).
  d.variables["F"] = {0.0, -1.0, 123.0, 7.0};
  // ½ · 1000 · 0.12 · 0.0218 · 0.02² = 5.232e-4 N.
  EXPECT_NEAR(m.predict(d, 0, {0.12}), 5.232e-4, 1e-18);
  // ½ · 1000 · 0.12 · 0.0218 · 3² = 11.772 N.
  EXPECT_NEAR(m.predict(d, 1, {0.12}), 11.772, 1e-12);
  EXPECT_EQ(m.predict(d, 2, {0.12}), 0.0);  // at rest, no drag
  EXPECT_NEAR(m.predict(d, 3, {0.12}), 5.232e-4, 4 * 7.0 * std::numeric_limits<double>::epsilon());

  Observations air;
  air.constants = {{"S", 2.0}, {"rho", 1.225}};
  air.variables["U"] = {3.0};
  air.variables["F"] = {0.0};
  // ½ · 1.225 · 0.9 · 2 · 9 = 9.9225 N.
  EXPECT_NEAR(m.predict(air, 0, {0.9}), 9.9225, 1e-12);
  EXPECT_NEAR(m.predict(air, 0, {1.8}), 2 * 9.9225, 1e-12);  // linear in C_D
}

TEST(Model, DecayPredictionIsTheEquation) {
  // y = offset + e^{−ζωt} [x0 cos(ω_d t) + (v0 + ζω x0) sin(ω_d t)/ω_d], here the damped cosine
  // y0 e^{−ζωt} cos(ω_d t + φ) + offset with y0 = 2, φ = 0.3: x0 = y0 cos φ, v0 = −y0 (ζω cos φ + ω_d sin φ).
  const Model m = make_model<Decay>();
  Observations d;
  d.variables["t"] = {0.0, 0.25, 0.1};
  d.variables["y"] = {99.0, -4.0, 0.0};  // observed values must not matter (up to a few of their ulps)
  const double wd = 10.0 * std::sqrt(0.99);
  const std::vector<double> p = {2.0 * std::cos(0.3), 0.1, 10.0, -2.0 * (1.0 * std::cos(0.3) + wd * std::sin(0.3)), 0.5};
  // t = 0: x0 + offset = 2 cos 0.3 + 0.5.
  EXPECT_NEAR(m.predict(d, 0, p), 2.410672978251212, 1e-13);
  // t = 0.25: 2 · e^{−0.25} · cos(10·√0.99·0.25 + 0.3) + 0.5 = 2 · 0.77880078 · cos(2.78746859) + 0.5.
  EXPECT_NEAR(m.predict(d, 1, p), -0.9609533189842756, 1e-14);
  d.variables["y"][1] = 0.0;
  EXPECT_NEAR(m.predict(d, 1, p), -0.9609533189842756, 1e-15);
  // The 000 example: y0 = 1 mm, ζ = 0.14, ω = 54 rad/s, φ = 0 (x0 = 1 mm, v0 = −ζω x0), no offset, at t = 0.1 s.
  EXPECT_NEAR(m.predict(d, 2, {1e-3, 0.14, 54.0, -0.14 * 54.0 * 1e-3, 0.0}), 2.783052288853645e-4, 1e-17);
}

TEST(Model, PredictionIsNaNWhenTheResidualCannotBeEvaluated) {
  // A cost function that refuses to evaluate (e.g. outside its domain).
  struct Refuses : ceres::SizedCostFunction<1, 1> {
    bool Evaluate(double const* const*, double*, double**) const override { return false; }
  };
  Model m;
  m.spec.output = {"y", "", ""};
  m.spec.parameters = {{"a", "1", 0.0, -kInf, kInf, "a parameter"}};
  m.make_cost = [](const Observations&, std::size_t) -> ceres::CostFunction* { return new Refuses; };
  Observations d;
  d.variables["y"] = {1.0};
  EXPECT_TRUE(std::isnan(m.predict(d, 0, {0.0})));
}

TEST(Model, ParameterIndexByName) {
  const Model drag = make_model<Drag>();
  EXPECT_EQ(drag.parameter_index("C_D"), 0);
  EXPECT_EQ(drag.parameter_index("c_d"), -1);  // names are case-sensitive
  EXPECT_EQ(drag.parameter_index("rho"), -1);  // a constant, not a parameter
  EXPECT_EQ(drag.parameter_index("U"), -1);    // a variable, not a parameter
  EXPECT_EQ(drag.parameter_index(""), -1);

  const Model decay = make_model<Decay>();
  EXPECT_EQ(decay.parameter_index("x0"), 0);
  EXPECT_EQ(decay.parameter_index("zeta"), 1);
  EXPECT_EQ(decay.parameter_index("omega"), 2);
  EXPECT_EQ(decay.parameter_index("v0"), 3);
  EXPECT_EQ(decay.parameter_index("y0"), -1);   // derived (zeta < 1), not a parameter
  EXPECT_EQ(decay.parameter_index("phi"), -1);
  EXPECT_EQ(decay.parameter_index("offset"), 4);
  EXPECT_EQ(decay.parameter_index("omega_d"), -1);
  EXPECT_EQ(decay.parameter_index("C_D"), -1);
  EXPECT_EQ(decay.num_parameters(), 5u);
}

}  // namespace
}  // namespace fitbench::models
