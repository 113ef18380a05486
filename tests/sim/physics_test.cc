// The simulators against textbook solutions: the linear ring-down is the analytic damped cosine,
// Coulomb friction without viscous damping loses 4Δ of amplitude per cycle and sticks inside ±Δ.
#include "fitbench/sim/physics.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "fitbench/errors.h"

namespace fitbench::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<double> sample_times(std::size_t n, double dt) {
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = static_cast<double>(i) * dt;
  return t;
}

// A damped mode released from rest at X: X e^{−ζωt} (cos ω_d t + ζ/√(1−ζ²) sin ω_d t).
double released_mode(double X, double zeta, double omega, double t) {
  const double root = std::sqrt(1.0 - zeta * zeta), wd = omega * root;
  return X * std::exp(-zeta * omega * t) * (std::cos(wd * t) + zeta / root * std::sin(wd * t));
}

TEST(SimPhysics, LinearRingDownIsTheAnalyticDampedCosine) {
  RingDownPhysics p;  // ω = 54 rad/s, ζ = 0.14, X1 = 1 mm
  const auto t = sample_times(600, 1e-3);
  const RingDownTrajectory r = integrate_ring_down(p, t);
  EXPECT_NEAR(r.max_substep, 1e-4, 1e-15);  // a tenth of the sample spacing (< T/200 = 0.58 ms)
  EXPECT_TRUE(r.turning_t.empty());         // no event location needed
  double worst = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    worst = std::max(worst, std::fabs(r.x1[i] - released_mode(p.X1, p.zeta, p.omega, t[i])));
  }
  EXPECT_LT(worst / p.X1, 1e-9) << "max error " << worst << " m";
}

TEST(SimPhysics, SecondModeIsItsAnalyticDampedCosineToo) {
  RingDownPhysics p;
  p.X2 = 0.05e-3;
  p.omega2 = 6.3 * p.omega;
  p.zeta2 = 0.05;
  const auto t = sample_times(600, 1e-3);
  const RingDownTrajectory r = integrate_ring_down(p, t);
  // Substep T2/200 = 91 us: 11 substeps per millisecond.
  EXPECT_NEAR(r.max_substep, 1e-3 / 11.0, 1e-15);
  double worst1 = 0.0, worst2 = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    worst1 = std::max(worst1, std::fabs(r.x1[i] - released_mode(p.X1, p.zeta, p.omega, t[i])));
    worst2 = std::max(worst2, std::fabs(r.x2[i] - released_mode(p.X2, p.zeta2, p.omega2, t[i])));
  }
  EXPECT_LT(worst1 / p.X1, 1e-9);
  EXPECT_LT(worst2 / p.X2, 1e-6);  // (ω2 h)^4 / 120 per radian of the second mode's phase
}

TEST(SimPhysics, CoulombFrictionLosesFourDeltaPerCycleAndSticksInsideTheBand) {
  RingDownPhysics p;
  p.zeta = 0.0;
  p.Delta = 3e-6;
  p.X1 = 1e-3;
  // Each half-cycle is a harmonic swing about +Δ or −Δ: the k-th turning point is at t = kπ/ω with
  // x1 = (−1)^k (X1 − 2kΔ), until |x1| <= Δ: k = 166 leaves 4 um, k = 167 stops at +2 um.
  const auto t = sample_times(11001, 1e-3);  // 11 s
  const RingDownTrajectory r = integrate_ring_down(p, t);
  ASSERT_EQ(r.turning_t.size(), 167u);
  double worst_decrement = 0.0, worst_time = 0.0;
  for (std::size_t k = 0; k < r.turning_t.size(); ++k) {
    const double n = static_cast<double>(k + 1);
    worst_time = std::max(worst_time, std::fabs(r.turning_t[k] - n * kPi / p.omega));
    if (k >= 2 && k + 1 < r.turning_t.size()) {  // the last swing, from 4 um about +Δ to 2 um, is shorter
      const double decrement = std::fabs(r.turning_x1[k - 2]) - std::fabs(r.turning_x1[k]);
      worst_decrement = std::max(worst_decrement, std::fabs(decrement / (4.0 * p.Delta) - 1.0));
    }
  }
  EXPECT_LT(worst_decrement, 1e-6);
  EXPECT_LT(worst_time * p.omega, 1e-8);
  const double expected_rest = -(p.X1 - 2.0 * 167.0 * p.Delta);  // 167 odd: (−1)^167
  EXPECT_NEAR(r.turning_x1.back(), expected_rest, 1e-6 * p.Delta);
  EXPECT_NEAR(r.stick_time, 167.0 * kPi / p.omega, 1e-8);
  EXPECT_EQ(r.x1.back(), r.turning_x1.back());  // stays where it stuck
  EXPECT_EQ(r.v1.back(), 0.0);
}

TEST(SimPhysics, AReleaseInsideTheFrictionBandNeverMoves) {
  RingDownPhysics p;
  p.Delta = 3e-6;
  p.X1 = 2e-6;
  const RingDownTrajectory r = integrate_ring_down(p, sample_times(100, 1e-3));
  EXPECT_EQ(r.stick_time, 0.0);
  for (double x : r.x1) EXPECT_EQ(x, p.X1);
}

TEST(SimPhysics, QuadraticDampingMatchesItsFirstOrderEnvelopeForZeroLinearDamping) {
  // Averaging (Krylov–Bogoliubov) for x'' + ω²x = −κ|x'|x': dA/dt = −(4/(3π)) κ ω A², so
  // 1/A = 1/X + (4/(3π)) κ ω t, exact as κA → 0.
  RingDownPhysics p;
  p.zeta = 0.0;
  p.kappa = 10.0;  // κ X = 0.01: averaging error O(κX)
  const auto t = sample_times(3001, 1e-3);
  const RingDownTrajectory r = integrate_ring_down(p, t);
  ASSERT_GT(r.turning_t.size(), 40u);
  for (std::size_t k = 0; k < r.turning_t.size(); ++k) {
    const double predicted = 1.0 / (1.0 / p.X1 + 4.0 / (3.0 * kPi) * p.kappa * p.omega * r.turning_t[k]);
    EXPECT_NEAR(std::fabs(r.turning_x1[k]) / predicted, 1.0, 0.02) << k;
  }
}

TEST(SimPhysics, HardeningSpringRaisesTheFrequencyWithAmplitude) {
  // Lindstedt: ω(A) = ω (1 + 3/8 β A²) for small β A².
  RingDownPhysics p;
  p.zeta = 0.0;
  p.beta = 1e4;  // β X² = 0.01
  p.Delta = 1e-12;  // only to record the turning points
  const RingDownTrajectory r = integrate_ring_down(p, sample_times(1001, 1e-3));
  ASSERT_GT(r.turning_t.size(), 10u);
  const double half_period = (r.turning_t[10] - r.turning_t[0]) / 10.0;
  const double predicted = kPi / (p.omega * (1.0 + 3.0 / 8.0 * p.beta * p.X1 * p.X1));
  EXPECT_NEAR(half_period / predicted, 1.0, 3e-5);  // next Lindstedt term: −21/256 (βX²)² = −8e−6
}

TEST(SimPhysics, SensorAddsOffsetDriftAndSeededNoise) {
  RingDownPhysics p;
  p.offset = 1e-5;
  p.drift = 2e-5;
  const auto t = sample_times(50, 1e-3);
  core::NormalSource a(7), b(7);
  const auto y = ring_down_signal(p, t, 2e-6, a);
  const auto r = integrate_ring_down(p, t);
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_DOUBLE_EQ(y[i], r.x1[i] + p.offset + p.drift * t[i] + 2e-6 * b.next());
  }
}

TEST(SimPhysics, DragForceHasEveryTerm) {
  DragPhysics p;
  p.b = 1e-3;
  p.c = 2e-3;
  p.F0 = 1e-4;
  const double U = 0.04;
  EXPECT_DOUBLE_EQ(drag_force(p, U), 0.5 * 1000 * 0.12 * 218e-4 * U * U + 1e-3 * U + 2e-3 * U * std::sqrt(U) + 1e-4);
  core::NormalSource a(3), b(3);
  const auto F = drag_signal(p, {0.01, 0.02}, 1e-5, a);
  EXPECT_DOUBLE_EQ(F[0], drag_force(p, 0.01) + 1e-5 * b.next());
  EXPECT_DOUBLE_EQ(F[1], drag_force(p, 0.02) + 1e-5 * b.next());
}

TEST(SimPhysics, RejectsPhysicsOutOfRange) {
  RingDownPhysics p;
  p.omega = 0.0;
  EXPECT_THROW(integrate_ring_down(p, {0.0}), InputError);
  p = {};
  p.X2 = 1e-5;  // no omega2
  EXPECT_THROW(integrate_ring_down(p, {0.0}), InputError);
  p = {};
  EXPECT_THROW(integrate_ring_down(p, {0.1, 0.05}), InputError);
}

}  // namespace
}  // namespace fitbench::sim
