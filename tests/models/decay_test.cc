#include "fitbench/models/decay.h"

#include <cmath>

#include <gtest/gtest.h>

#include "fitbench/core/synth.h"

namespace fitbench::models {
namespace {

TEST(Decay, ResidualAgainstHandComputedValue) {
  // y0 = 2, ζ = 0.1, ω = 10, φ = 0.3, offset = 0.5 at t = 0.25:
  // e^{−0.25} cos(10·√0.99·0.25 + 0.3) = 0.7788007831 · cos(2.787468671) = −0.7327427...
  const Decay row{0.25, 1.0};
  const double p[] = {2.0, 0.1, 10.0, 0.3, 0.5};
  double r = 0.0;
  ASSERT_TRUE(row(p, &r));
  const double expected = 2.0 * std::exp(-0.25) * std::cos(10.0 * std::sqrt(0.99) * 0.25 + 0.3) + 0.5 - 1.0;
  EXPECT_NEAR(r, expected, 1e-15);
  EXPECT_NEAR(r, 2.0 * 0.7788007830714049 * std::cos(2.78746859276655) - 0.5, 1e-12);
}

TEST(Decay, CanonicalPhaseIsInMinusPiToPi) {
  std::vector<double> p = {1, 0.1, 1, 7.0, 0};
  Decay::canonicalize(p);
  EXPECT_NEAR(p[3], 7.0 - 2 * M_PI, 1e-15);
  p[3] = -M_PI;
  Decay::canonicalize(p);
  EXPECT_NEAR(p[3], M_PI, 1e-15);
}

TEST(Decay, DerivedQuantitiesOfThe000Paper) {
  // 000 Table II: W = 15 mm, L = 23 mm, h = 115 µm (half thickness), μ_v = 0.2 kg/m; ω1 = 54 rad/s,
  // ξ1 = 0.14. Checked in ../shared/notes/models.md §2: eq. 18 needs Y ≈ 8.7e8 Pa for ω1 = 54 rad/s.
  Observations d;
  d.constants = {{"L", 0.023}, {"W", 0.015}, {"h", 115e-6}, {"mu_v", 0.2}};
  const auto out = Decay::derived({1e-3, 0.14, 54.0, 0.0, 0.0}, d);
  std::map<std::string, double> v;
  for (const auto& q : out) v[q.name] = q.value;
  EXPECT_NEAR(v.at("f_n"), 54.0 / (2 * M_PI), 1e-12);
  EXPECT_NEAR(v.at("f_n"), 8.6, 0.01);  // the paper's cutoff frequency
  EXPECT_NEAR(v.at("C_v"), 2 * 0.2 * 54 * 0.14, 1e-12);
  const double I = 0.015 * std::pow(230e-6, 3) / 12;
  EXPECT_NEAR(v.at("Y"), 0.2 * 54 * 54 * std::pow(0.023, 4) / (std::pow(1.8751, 4) * I), 1.0);
  EXPECT_NEAR(v.at("Y") / 1e8, 8.68, 0.01);
  EXPECT_EQ(v.count("mu_v"), 0u);  // given, not derived

  // From the beam mass and Γ1 instead: μ_v = μ_m + ρπW²/4 · Re Γ1.
  Observations g;
  g.constants = {{"L", 0.023}, {"W", 0.015}, {"h", 115e-6}, {"rho", 1000.0}, {"Gamma1_re", 1.07}, {"mu_m", 0.0109}};
  std::map<std::string, double> w;
  for (const auto& q : Decay::derived({1e-3, 0.14, 54.0, 0.0, 0.0}, g)) w[q.name] = q.value;
  EXPECT_NEAR(w.at("m_d"), 1000 * M_PI * 0.015 * 0.015 / 4, 1e-15);
  EXPECT_NEAR(w.at("mu_v"), 0.0109 + 1000 * M_PI * 0.015 * 0.015 / 4 * 1.07, 1e-15);
  EXPECT_NEAR(w.at("mu_v"), 0.200, 0.0005);
}

TEST(Decay, NoGeometryMeansOnlyTheGenericDerivedQuantities) {
  Observations d;
  const auto out = Decay::derived({1e-3, 0.14, 54.0, 0.0, 0.0}, d);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].name, "f_n");
  EXPECT_EQ(out[1].name, "T_d");
  EXPECT_NEAR(out[1].value, 2 * M_PI / (54.0 * std::sqrt(1 - 0.14 * 0.14)), 1e-15);
  EXPECT_EQ(out[2].name, "Q");
  EXPECT_NEAR(out[2].value, 1 / 0.28, 1e-15);
}

// The data-driven guess must land near the truth for ring-downs of very different character:
// light and heavy damping, a record starting mid-swing, a large offset, noise.
struct GuessCase {
  double zeta, omega, phi, offset, t0, t1, noise;
  std::size_t n;
};

void PrintTo(const GuessCase& c, std::ostream* os) {
  *os << "zeta " << c.zeta << ", omega " << c.omega << ", t in [" << c.t0 << ", " << c.t1 << "], " << c.n << " points";
}

class DecayGuess : public testing::TestWithParam<GuessCase> {};

TEST_P(DecayGuess, LandsNearTheTruth) {
  const auto c = GetParam();
  Observations d;
  auto& t = d.variables["t"];
  auto& y = d.variables["y"];
  core::NormalSource noise(42);
  for (std::size_t i = 0; i < c.n; ++i) {
    const double ti = c.t0 + (c.t1 - c.t0) * static_cast<double>(i) / static_cast<double>(c.n - 1);
    t.push_back(ti);
    y.push_back(std::exp(-c.zeta * c.omega * ti) * std::cos(c.omega * std::sqrt(1 - c.zeta * c.zeta) * ti + c.phi) +
                c.offset + c.noise * noise.next());
  }
  const auto p = Decay::initial_guess(d);
  ASSERT_EQ(p.size(), 5u);
  EXPECT_NEAR(p[2], c.omega, 0.02 * c.omega);
  EXPECT_NEAR(p[1], c.zeta, 0.25 * c.zeta + 0.01);
  EXPECT_NEAR(p[4], c.offset, 0.05 + 3 * c.noise);
}

INSTANTIATE_TEST_SUITE_P(
    RingDowns, DecayGuess,
    testing::Values(GuessCase{0.14, 54.0, 0.0, 0.0, 0.0, 0.6, 0.005, 600},    // IPMC in water
                    GuessCase{0.01, 0.7, 2.0, 0.3, 0.0, 60.0, 0.02, 600},    // light pendulum
                    GuessCase{0.3, 20.0, -1.0, -2.0, 0.0, 1.0, 0.01, 400},   // heavy damping
                    GuessCase{0.05, 6.0, 0.5, 0.0, 3.0, 20.0, 0.05, 500},    // window starting at 3 s
                    GuessCase{0.002, 300.0, 1.0, 5.0, 0.0, 0.5, 0.001, 20000}));  // long, light

TEST(Decay, GuessReportsNothingForDataWithoutOscillation) {
  Observations d;
  d.variables["t"] = {0, 1, 2, 3, 4, 5};
  d.variables["y"] = {1, 1, 1, 1, 1, 1};
  EXPECT_TRUE(Decay::initial_guess(d).empty());
}

}  // namespace
}  // namespace fitbench::models
