#include "fitbench/models/decay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "fitbench/core/synth.h"

namespace fitbench::models {
namespace {

// The prediction y(t; x0, ζ, ω, v0, offset) (observation 0).
double predict(double t, const std::vector<double>& p) {
  const Decay row{t, 0.0};
  double r = 0.0;
  EXPECT_TRUE(row(p.data(), &r));
  return r;
}

// Prediction and its 5 parameter derivatives by autodiff.
std::vector<double> predict_with_gradient(double t, const std::vector<double>& p) {
  using J = ceres::Jet<double, 5>;
  J q[5];
  for (int k = 0; k < 5; ++k) q[k] = J(p[k], k);
  const Decay row{t, 0.0};
  J r;
  EXPECT_TRUE(row(q, &r));
  std::vector<double> out = {r.a};
  for (int k = 0; k < 5; ++k) out.push_back(r.v[k]);
  return out;
}

TEST(Decay, ResidualAgainstHandComputedValue) {
  // The damped cosine y0 = 2, ζ = 0.1, ω = 10, φ = 0.3, offset = 0.5 at t = 0.25, in the model's
  // parameters x0 = y0 cos φ, v0 = −y0 (ζω cos φ + ω_d sin φ):
  // e^{−0.25} cos(10·√0.99·0.25 + 0.3) = 0.7788007831 · cos(2.787468671) = −0.7327427...
  const double y0 = 2.0, zeta = 0.1, omega = 10.0, phi = 0.3, wd = omega * std::sqrt(1 - zeta * zeta);
  const std::vector<double> p = {y0 * std::cos(phi), zeta, omega, -y0 * (zeta * omega * std::cos(phi) + wd * std::sin(phi)),
                                 0.5};
  const Decay row{0.25, 1.0};
  double r = 0.0;
  ASSERT_TRUE(row(p.data(), &r));
  const double expected = 2.0 * std::exp(-0.25) * std::cos(10.0 * std::sqrt(0.99) * 0.25 + 0.3) + 0.5 - 1.0;
  EXPECT_NEAR(r, expected, 1e-15);
  EXPECT_NEAR(r, 2.0 * 0.7788007830714049 * std::cos(2.78746859276655) - 0.5, 1e-12);
}

TEST(Decay, InitialStateIsX0AndV0) {
  // y(0) = offset + x0 and y'(0) = v0 for under-, critically and overdamped parameters.
  for (double zeta : {0.0, 0.14, 0.999, 1.0, 1.001, 3.0, 50.0}) {
    const std::vector<double> p = {1.3e-3, zeta, 54.0, -0.2, 4e-4};
    EXPECT_EQ(predict(0.0, p), 1.3e-3 + 4e-4) << zeta;
    const auto g = predict_with_gradient(0.0, p);
    EXPECT_EQ(g[1], 1.0);  // ∂y(0)/∂x0
    EXPECT_EQ(g[4], 0.0);  // ∂y(0)/∂v0
    const double h = 1e-8;
    EXPECT_NEAR((predict(h, p) - predict(-h, p)) / (2 * h), -0.2, 1e-6) << zeta;
  }
}

TEST(Decay, ClosedFormsAwayFromCriticalDamping) {
  // Underdamped: the classic damped cosine; overdamped: the two real exponentials; critical: (x0 + (v0 + ω x0) t) e^{−ωt}.
  const double x0 = 1e-3, omega = 20.0, v0 = 0.03, offset = -2e-4;
  for (double t : {0.01, 0.05, 0.2, 0.7, 2.0, -0.05}) {
    {
      const double zeta = 0.3, s = zeta * omega, wd = omega * std::sqrt(1 - zeta * zeta);
      const double expected = offset + std::exp(-s * t) * (x0 * std::cos(wd * t) + (v0 + s * x0) * std::sin(wd * t) / wd);
      EXPECT_NEAR(predict(t, {x0, zeta, omega, v0, offset}), expected, 1e-15) << t;
    }
    {
      const double zeta = 3.0, s = zeta * omega, k = omega * std::sqrt(zeta * zeta - 1);
      const double rf = s + k, rs = s - k;
      // x = A e^{−rs t} + B e^{−rf t}, A + B = x0, −rs A − rf B = v0.
      const double B = -(v0 + rs * x0) / (rf - rs), A = x0 - B;
      EXPECT_NEAR(predict(t, {x0, zeta, omega, v0, offset}), offset + A * std::exp(-rs * t) + B * std::exp(-rf * t),
                  1e-15)
          << t;
    }
    {
      const double expected = offset + (x0 + (v0 + omega * x0) * t) * std::exp(-omega * t);
      EXPECT_NEAR(predict(t, {x0, 1.0, omega, v0, offset}), expected, 1e-15) << t;
    }
  }
  // Far past critical and far along the record the exponentials neither overflow nor lose the slow mode.
  const double zeta = 50.0, w = 54.0, t = 0.6, k = w * std::sqrt(zeta * zeta - 1), rs = w * w / (zeta * w + k);
  const double y = predict(t, {1e-3, zeta, w, 0.0, 0.0});
  EXPECT_TRUE(std::isfinite(y));
  EXPECT_NEAR(y / (1e-3 * std::exp(-rs * t) * (zeta * w + k) / (2 * k)), 1.0, 1e-12);
}

TEST(Decay, ValuesAreContinuousAcrossCriticalDamping) {
  // ζ = 1 − ε, 1, 1 + ε: the prediction changes smoothly (O(ε)) and the two sides of the series /
  // closed-form switch agree; compared with the exact critical form at ζ = 1.
  const double x0 = 1e-3, omega = 54.0, v0 = 0.02;
  double worst = 0.0;
  for (double t = 0.0; t <= 0.6; t += 0.00371) {
    const double critical = (x0 + (v0 + omega * x0) * t) * std::exp(-omega * t);
    const double scale = std::max(std::abs(critical), 1e-3 * std::exp(-omega * t));
    for (double eps : {1e-13, 1e-11, 1e-9}) {
      const double below = predict(t, {x0, 1 - eps, omega, v0, 0.0});
      const double above = predict(t, {x0, 1 + eps, omega, v0, 0.0});
      // First order in ε: |∂y/∂ζ| ε, with ∂y/∂ζ of the order of (ωt)² y.
      const double allowed = 1e-12 * scale + 4 * eps * (1 + omega * t) * (1 + omega * t) * scale;
      EXPECT_NEAR(below, critical, allowed) << "t " << t << " eps " << eps;
      EXPECT_NEAR(above, critical, allowed) << "t " << t << " eps " << eps;
      worst = std::max(worst, std::abs(above - below) / scale / eps);
    }
    EXPECT_NEAR(predict(t, {x0, 1.0, omega, v0, 0.0}), critical, 1e-12 * scale) << t;
  }
  std::printf("decay: |y(1 + eps) - y(1 - eps)| / (eps |y|) <= %.3g over the record\n", worst);
  // Across the series / closed-form switch (|λ| t² = 1): at t = 0.25 s that is ζ = √(1 ∓ 16/ω²).
  for (double sign : {1.0, -1.0}) {
    const double zeta = std::sqrt(1.0 - sign * 16.0 / (omega * omega));
    const double t = 0.25;
    // Three times 1e-12 apart, two on the series side (c, a) and one past the switch (b): the step
    // across the switch equals the step before it (y is smooth in t), to rounding.
    const double c = predict(t * (1 - 3e-12), {x0, zeta, omega, v0, 0.0});
    const double a = predict(t * (1 - 1e-12), {x0, zeta, omega, v0, 0.0});
    const double b = predict(t * (1 + 1e-12), {x0, zeta, omega, v0, 0.0});
    EXPECT_NEAR(b - a, a - c, 1e-13 * std::abs(a)) << sign;
    const auto ga = predict_with_gradient(t * (1 - 1e-12), {x0, zeta, omega, v0, 0.0});
    const auto gb = predict_with_gradient(t * (1 + 1e-12), {x0, zeta, omega, v0, 0.0});
    for (int k = 1; k <= 5; ++k) EXPECT_NEAR(ga[k], gb[k], 1e-10 * std::max(1e-3, std::abs(ga[k]))) << sign << " d/dp" << k - 1;
  }
}

TEST(Decay, JacobianMatchesFiniteDifferencesThroughCriticalDamping) {
  // Central differences (step 1e-6 relative, error O(h²)) against the Jets, at ζ = 0.999, 1, 1.001
  // (where √(1 − ζ²) has an infinite derivative), 0.3 and 3.
  for (double zeta : {0.999, 1.0, 1.001, 0.3, 3.0}) {
    const std::vector<double> p = {1.1e-3, zeta, 54.0, -0.03, 2e-4};
    double worst = 0.0;
    for (double t : {0.0, 0.003, 0.02, 0.07, 0.15, 0.3, 0.6}) {
      const auto g = predict_with_gradient(t, p);
      ASSERT_TRUE(std::isfinite(g[0]));
      for (int k = 0; k < 5; ++k) {
        ASSERT_TRUE(std::isfinite(g[1 + k])) << "zeta " << zeta << " t " << t << " d/dp" << k;
        const double h = 1e-6 * std::max(std::abs(p[k]), k == 1 ? 1.0 : 1e-3);
        std::vector<double> up = p, down = p;
        up[k] += h;
        down[k] -= h;
        const double fd = (predict(t, up) - predict(t, down)) / (2 * h);
        const double scale = std::abs(fd) + std::abs(g[1 + k]) + 1e-3 * (k == 0 || k == 4 ? 1.0 : 1e-3);
        worst = std::max(worst, std::abs(g[1 + k] - fd) / scale);
        EXPECT_NEAR(g[1 + k], fd, 1e-6 * scale) << "zeta " << zeta << " t " << t << " d/dp" << k;
      }
    }
    std::printf("decay: zeta %.3f: Jets vs central differences, largest relative difference %.2e\n", zeta, worst);
  }
}

TEST(Decay, ClosedFormJacobianEqualsTheJetsInEveryBranch) {
  // residual_and_jacobian (what the batch block uses) against the Jets of operator(), over every
  // branch of the basis: the series (|λ|t² < 1, t = 0 included), the underdamped and overdamped
  // closed forms, exact critical damping and both sides of it, and far past it (ζ = 50, where the
  // two rates are 1e4 apart). The residual is operator()'s to the bit; each derivative agrees to
  // 1e-12 of its largest magnitude over the record (so that an entry that cancels to about zero is
  // judged by the rounding of the terms it is made of).
  const std::vector<double> times = {0.0, 1e-4, 0.003, 0.0185, 0.0186, 0.02, 0.07, 0.15, 0.3, 0.6, 2.0, -0.01};
  double worst = 0.0;
  for (double zeta : {0.0, 0.14, 0.9, 0.999, 1.0, 1.001, 1.4, 7.0, 50.0}) {
    const std::vector<double> p = {1.1e-3, zeta, 54.0, -0.03, 2e-4};
    std::vector<double> largest(5, 0.0);
    for (double t : times) {
      const auto g = predict_with_gradient(t, p);
      for (int k = 0; k < 5; ++k) largest[k] = std::max(largest[k], std::abs(g[1 + k]));
    }
    for (double t : times) {
      const Decay row{t, 3e-4};
      double r_double = 0.0, r = 0.0, J[5];
      ASSERT_TRUE(row(p.data(), &r_double));
      ASSERT_TRUE(row.residual_and_jacobian(p.data(), &r, J));
      EXPECT_EQ(r, r_double) << "zeta " << zeta << " t " << t;
      const auto g = predict_with_gradient(t, p);
      for (int k = 0; k < 5; ++k) {
        ASSERT_TRUE(std::isfinite(J[k])) << "zeta " << zeta << " t " << t << " d/dp" << k;
        worst = std::max(worst, std::abs(J[k] - g[1 + k]) / largest[k]);
        EXPECT_NEAR(J[k], g[1 + k], 1e-12 * largest[k]) << "zeta " << zeta << " t " << t << " d/dp" << k;
      }
    }
  }
  std::printf("decay: closed-form Jacobian vs Jets, largest difference %.2e of the derivative's size\n", worst);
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
  // Underdamped: f_n, Q, then T_d and the classic amplitude and phase.
  Observations d;
  d.units = {{"t", "s"}, {"y", "m"}};
  const double y0 = 1.2e-3, phi = -0.7, zeta = 0.14, omega = 54.0, wd = omega * std::sqrt(1 - zeta * zeta);
  const double x0 = y0 * std::cos(phi), v0 = -y0 * (zeta * omega * std::cos(phi) + wd * std::sin(phi));
  const auto out = Decay::derived({x0, zeta, omega, v0, 0.0}, d);
  ASSERT_EQ(out.size(), 5u);
  EXPECT_EQ(out[0].name, "f_n");
  EXPECT_EQ(out[1].name, "Q");
  EXPECT_NEAR(out[1].value, 1 / 0.28, 1e-15);
  EXPECT_EQ(out[2].name, "T_d");
  EXPECT_NEAR(out[2].value, 2 * M_PI / wd, 1e-15);
  EXPECT_EQ(out[3].name, "y0");
  EXPECT_NEAR(out[3].value, y0, 1e-18);
  EXPECT_EQ(out[3].unit, "m");
  EXPECT_EQ(out[4].name, "phi");
  EXPECT_NEAR(out[4].value, phi, 1e-14);
  // And y = y0 e^{−ζωt} cos(ω_d t + φ) + offset reproduces the model.
  for (double t : {0.013, 0.2}) {
    double r = 0.0;
    const std::vector<double> p = {x0, zeta, omega, v0, 0.0};
    Decay{t, 0.0}(p.data(), &r);
    EXPECT_NEAR(r, y0 * std::exp(-zeta * omega * t) * std::cos(wd * t + phi), 1e-17);
  }
  // Overdamped and critical: the two real decay rates instead of T_d, y0, phi.
  for (double z : {1.0, 2.5}) {
    const auto o = Decay::derived({1e-3, z, 10.0, 0.0, 0.0}, d);
    ASSERT_EQ(o.size(), 4u);
    EXPECT_EQ(o[2].name, "rate_slow");
    EXPECT_EQ(o[3].name, "rate_fast");
    EXPECT_NEAR(o[2].value, 10.0 * (z - std::sqrt(z * z - 1)), 1e-12);
    EXPECT_NEAR(o[3].value, 10.0 * (z + std::sqrt(z * z - 1)), 1e-12);
    EXPECT_NEAR(o[2].value * o[3].value, 100.0, 1e-10);  // r_s r_f = ω²
  }
}

// The data-driven guess must land near the truth for ring-downs of very different character:
// light and heavy damping, a record starting mid-swing, a large offset, noise; the oscillation of
// unit amplitude and phase phi at t = 0, so x0 = cos phi, v0 = −(ζω cos phi + ω_d sin phi).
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
  const double wd = c.omega * std::sqrt(1 - c.zeta * c.zeta);
  for (std::size_t i = 0; i < c.n; ++i) {
    const double ti = c.t0 + (c.t1 - c.t0) * static_cast<double>(i) / static_cast<double>(c.n - 1);
    t.push_back(ti);
    y.push_back(std::exp(-c.zeta * c.omega * ti) * std::cos(wd * ti + c.phi) + c.offset + c.noise * noise.next());
  }
  const auto p = Decay::initial_guess(d);
  ASSERT_EQ(p.size(), 5u);
  EXPECT_NEAR(p[2], c.omega, 0.02 * c.omega);
  EXPECT_NEAR(p[1], c.zeta, 0.25 * c.zeta + 0.01);
  EXPECT_NEAR(p[4], c.offset, 0.05 + 3 * c.noise);
  // The state where the record starts (t0; x0, v0 are its extrapolation to t = 0): within 0.15 of the
  // amplitude there in position and 0.15 ω of it in velocity.
  if (c.t0 == 0.0) {
    EXPECT_NEAR(p[0], std::cos(c.phi), 0.15);
    EXPECT_NEAR(p[3], -(c.zeta * c.omega * std::cos(c.phi) + wd * std::sin(c.phi)), 0.15 * c.omega);
  }
  const double a0 = std::exp(-c.zeta * c.omega * c.t0), h = 1e-6;
  const auto truth_at = [&](double ti) { return std::exp(-c.zeta * c.omega * ti) * std::cos(wd * ti + c.phi); };
  EXPECT_NEAR(predict(c.t0, p) - p[4], truth_at(c.t0), 0.15 * a0);
  EXPECT_NEAR((predict(c.t0 + h, p) - predict(c.t0 - h, p)) / (2 * h), (truth_at(c.t0 + h) - truth_at(c.t0 - h)) / (2 * h),
              0.15 * c.omega * a0);
}

INSTANTIATE_TEST_SUITE_P(
    RingDowns, DecayGuess,
    testing::Values(GuessCase{0.14, 54.0, 0.0, 0.0, 0.0, 0.6, 0.005, 600},    // IPMC in water
                    GuessCase{0.01, 0.7, 2.0, 0.3, 0.0, 60.0, 0.02, 600},    // light pendulum
                    GuessCase{0.3, 20.0, -1.0, -2.0, 0.0, 1.0, 0.01, 400},   // heavy damping
                    GuessCase{0.05, 6.0, 0.5, 0.0, 3.0, 20.0, 0.05, 500},    // window starting at 3 s
                    GuessCase{0.002, 300.0, 1.0, 5.0, 0.0, 0.5, 0.001, 20000}));  // long, light

// Critically and overdamped releases (no oscillation): the non-oscillatory guess path finds the
// two real rates and the release; the fit then converges from it.
struct OverdampedCase {
  double zeta, omega, x0, v0, offset, t1, noise;
  std::size_t n;
};

void PrintTo(const OverdampedCase& c, std::ostream* os) {
  *os << "zeta " << c.zeta << ", omega " << c.omega << ", x0 " << c.x0 << ", v0 " << c.v0;
}

class DecayOverdampedGuess : public testing::TestWithParam<OverdampedCase> {};

TEST_P(DecayOverdampedGuess, LandsNearTheTruth) {
  const auto c = GetParam();
  Observations d;
  d.units = {{"t", "s"}, {"y", "m"}};
  auto& t = d.variables["t"];
  auto& y = d.variables["y"];
  core::NormalSource noise(7);
  const std::vector<double> truth = {c.x0, c.zeta, c.omega, c.v0, c.offset};
  for (std::size_t i = 0; i < c.n; ++i) {
    const double ti = c.t1 * static_cast<double>(i) / static_cast<double>(c.n - 1);
    double r = 0.0;
    Decay{ti, 0.0}(truth.data(), &r);
    t.push_back(ti);
    y.push_back(r + c.noise * noise.next());
  }
  const auto p = Decay::initial_guess(d);
  ASSERT_EQ(p.size(), 5u);
  EXPECT_GE(p[1], 0.9) << "an overdamped release is not guessed as an oscillation";
  const auto rates = [](double zeta, double omega) {
    const double root = std::sqrt(std::max(0.0, zeta * zeta - 1));
    return std::make_pair(omega * (zeta - root), omega * (zeta + root));
  };
  const auto [rs, rf] = rates(c.zeta, c.omega);
  const auto [gs, gf] = rates(p[1], p[2]);
  std::printf("overdamped guess, zeta %.2f: rates %.4g, %.4g (truth %.4g, %.4g), x0 %.4g (truth %.4g)\n", c.zeta, gs, gf,
              rs, rf, p[0], c.x0);
  EXPECT_NEAR(gs, rs, 0.1 * rs);  // the slow rate dominates the record
  const double scale = std::max(std::abs(c.x0), std::abs(c.v0) / c.omega);
  EXPECT_NEAR(p[0], c.x0, 0.05 * scale + 3 * c.noise);
  EXPECT_NEAR(p[4], c.offset, 0.05 * scale + 3 * c.noise);
}

INSTANTIATE_TEST_SUITE_P(
    Releases, DecayOverdampedGuess,
    testing::Values(OverdampedCase{1.0, 54.0, 1e-3, 0.0, 2e-4, 0.6, 2e-6, 600},    // critical, from rest
                    OverdampedCase{1.37, 1.4, 0.35, 0.0, 0.01, 20.0, 0.005, 200},  // the seismometer of issue 14
                    OverdampedCase{4.0, 54.0, -1e-3, 0.0, 0.0, 0.6, 2e-6, 600},    // far past critical
                    OverdampedCase{2.0, 30.0, 0.0, 0.05, 0.0, 0.6, 2e-6, 600}));   // kicked from rest at 0

TEST(Decay, GuessReportsNothingForDataWithoutOscillation) {
  Observations d;
  d.variables["t"] = {0, 1, 2, 3, 4, 5};
  d.variables["y"] = {1, 1, 1, 1, 1, 1};
  EXPECT_TRUE(Decay::initial_guess(d).empty());
}

}  // namespace
}  // namespace fitbench::models
