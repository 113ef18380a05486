#include "fitbench/models/drag.h"

#include <gtest/gtest.h>

namespace fitbench::models {
namespace {

TEST(Drag, ResidualAgainstHandComputedValue) {
  // 000 Table I: S = 218 cm², ρ = 1000 kg/m³, C_D = 0.12 at U = 0.02 m/s:
  // F = 0.5 · 1000 · 0.12 · 0.0218 · 0.0004 = 5.232e-4 N.
  const Drag row{0.02, 5.0e-4, 1000.0, 218e-4};
  const double p[] = {0.12};
  double r = 0.0;
  ASSERT_TRUE(row(p, &r));
  EXPECT_NEAR(r, 5.232e-4 - 5.0e-4, 1e-15);
}

TEST(Drag, InitialGuessIsTheLinearLeastSquaresSolution) {
  Observations d;
  d.constants = {{"S", 0.0173}, {"rho", 1000.0}};
  d.variables["U"] = {0.01, 0.05, 0.1};
  d.variables["F"] = {0.5 * 1000 * 0.0173 * 0.046 * 1e-4, 0.5 * 1000 * 0.0173 * 0.046 * 25e-4,
                      0.5 * 1000 * 0.0173 * 0.046 * 1e-2};
  const auto p = Drag::initial_guess(d);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NEAR(p[0], 0.046, 1e-15);
}

}  // namespace
}  // namespace fitbench::models
