// The simulators against textbook solutions: the linear ring-down is the analytic damped cosine,
// Coulomb friction without viscous damping loses 4Δ of amplitude per cycle and sticks inside ±Δ;
// the tail is its clamped, clipped sine; the cam chain is the sum of the joints' arctans and, for
// small cams, the harmonic chain with the phasor relation of models/kinematics.h.
#include "fitbench/sim/physics.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "fitbench/errors.h"
#include "fitbench/models/kinematics.h"
#include "../support/common.h"

namespace fitbench::sim {
namespace {

using testing_support::kPi;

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

// The overdamped and critically damped releases against the textbook solutions (the RK4 integrator
// takes ζ ≥ 1 as it is: its substep is set by the fast decay rate ω(ζ + √(ζ²−1))).
TEST(SimPhysics, OverdampedAndCriticalReleasesAreTheTextbookSolutions) {
  const auto t = sample_times(601, 1e-3);
  for (const double zeta : {1.0, 1.4}) {
    RingDownPhysics p;
    p.zeta = zeta;
    const RingDownTrajectory r = integrate_ring_down(p, t);
    for (std::size_t i = 0; i < t.size(); ++i) {
      double x;
      if (zeta == 1.0) {
        x = p.X1 * (1.0 + p.omega * t[i]) * std::exp(-p.omega * t[i]);
      } else {  // roots −a, −b: x = X (b e^{−at} − a e^{−bt})/(b − a)
        const double h = p.omega * std::sqrt(zeta * zeta - 1.0);
        const double a = zeta * p.omega - h, b = zeta * p.omega + h;
        x = p.X1 * (b * std::exp(-a * t[i]) - a * std::exp(-b * t[i])) / (b - a);
      }
      ASSERT_NEAR(r.x1[i], x, 1e-12) << "zeta " << zeta << " t " << t[i];
    }
  }
}

// A force a sin(ω_f t) on the linear oscillator from rest at 0: the exact solution is the steady
// response plus the free motion that cancels it at t = 0 (x(0) = 0, x'(0) = 0); after t_f the motion is
// free from the state at t_f.
TEST(SimPhysics, ForcedOscillatorIsTheExactSolutionAndStopsAtTheForceEnd) {
  RingDownPhysics p;
  p.X1 = 0.0;
  p.force_amplitude = 0.05;
  p.force_omega = 2.0 * kPi / 0.12;
  p.force_end = 0.24;
  const auto t = sample_times(601, 1e-3);
  const RingDownTrajectory r = integrate_ring_down(p, t);
  const double w = p.omega, wf = p.force_omega, z = p.zeta;
  const double re = w * w - wf * wf, im = 2.0 * z * w * wf;
  const double A = p.force_amplitude / std::hypot(re, im), th = std::atan2(im, re);
  const double sg = z * w, wd = w * std::sqrt(1.0 - z * z);
  // x = A sin(ω_f t − θ) + e^{−σt}(c1 cos ω_d t + c2 sin ω_d t), x(0) = 0, x'(0) = 0.
  const double c1 = A * std::sin(th), c2 = (sg * c1 - A * wf * std::cos(th)) / wd;
  const auto exact = [&](double s) {
    return A * std::sin(wf * s - th) + std::exp(-sg * s) * (c1 * std::cos(wd * s) + c2 * std::sin(wd * s));
  };
  const auto exact_v = [&](double s) {
    return A * wf * std::cos(wf * s - th) +
           std::exp(-sg * s) * ((c2 * wd - sg * c1) * std::cos(wd * s) - (c1 * wd + sg * c2) * std::sin(wd * s));
  };
  double peak = 0.0;
  for (std::size_t i = 0; i <= 240; ++i) {
    ASSERT_NEAR(r.x1[i], exact(t[i]), 1e-12) << t[i];
    peak = std::max(peak, std::fabs(r.x1[i]));
  }
  EXPECT_GT(peak, 4e-5);
  const double x_f = exact(0.24), v_f = exact_v(0.24);
  for (std::size_t i = 241; i < t.size(); ++i) {
    const double s = t[i] - 0.24;
    const double free = std::exp(-sg * s) * (x_f * std::cos(wd * s) + (v_f + sg * x_f) / wd * std::sin(wd * s));
    ASSERT_NEAR(r.x1[i], free, 1e-12) << t[i];
  }
}

// The amplitude-dependent spring: e1 = 0 is the cubic spring of before bit for bit; a softening e1 < 0
// lengthens the half-period at small amplitude by the first-order harmonic-balance factor
// 1 + 4 e1 X/(3π) of the frequency (the |x| x term's fundamental is 8 X/(3π) of X²), and a spring that
// would stop restoring within the swing is refused.
TEST(SimPhysics, AmplitudeDependentSpringSoftensAndIsCheckedOverTheSwing) {
  RingDownPhysics p;
  p.zeta = 0.0;
  p.Delta = 1e-15;  // only to record the turning points
  p.X1 = 1e-4;
  p.e1 = -100.0;  // e1 X = −0.01
  const RingDownTrajectory r = integrate_ring_down(p, sample_times(1001, 1e-3));
  ASSERT_GE(r.turning_t.size(), 11u);
  const double half_period = (r.turning_t[10] - r.turning_t[0]) / 10.0;
  const double predicted = kPi / (p.omega * (1.0 + 4.0 / (3.0 * kPi) * p.e1 * p.X1));
  EXPECT_NEAR(half_period / predicted, 1.0, 3e-4);  // the next order is O((e1 X)^2) = 1e-4
  RingDownPhysics bad;
  bad.e1 = -600.0;  // 1 + 2 e1 r < 0 before r = 1 mm
  EXPECT_THROW(integrate_ring_down(bad, {0.0}), InputError);
  bad = {};
  bad.beta = -1e6;  // 1 + 3 beta r^2 < 0 at r = 1 mm
  EXPECT_THROW(integrate_ring_down(bad, {0.0}), InputError);
}

// The AR measurement noise: the Yule–Walker autocovariance of AR(1) is the textbook σ_e²/(1 − φ²) φ^k,
// AR(2)'s lag 1 is φ1/(1 − φ2); a non-stationary polynomial is refused; the draws are the recursion
// after the burn-in, seeded.
TEST(SimPhysics, ArNoiseIsTheRecursionAfterItsBurnInWithTheYuleWalkerCovariance) {
  const std::vector<double> g1 = ar_autocovariance({{0.6}, 2.0, 0}, 3);
  for (std::size_t k = 0; k <= 3; ++k) EXPECT_NEAR(g1[k], 4.0 / (1.0 - 0.36) * std::pow(0.6, k), 1e-12);
  const std::vector<double> g2 = ar_autocovariance({{-0.4, 0.2}, 1.0, 0}, 2);
  EXPECT_NEAR(g2[1] / g2[0], -0.5, 1e-14);
  EXPECT_NEAR(g2[0], 1.0 / 0.72, 1e-12);
  EXPECT_NEAR(ar_innovation_sigma({-0.4, 0.2}, 2e-6), 2e-6 * std::sqrt(0.72), 1e-18);
  EXPECT_THROW(ar_autocovariance({{1.0}, 1.0, 0}, 1), InputError);
  EXPECT_THROW(ar_autocovariance({{0.5, 0.6}, 1.0, 0}, 1), InputError);  // a root inside: 1 − 0.5z − 0.6z² at z = 0.94
  const ArNoise n{{-0.4, 0.2}, 1.5, 5};
  core::NormalSource a(11), b(11);
  const std::vector<double> x = ar_noise(n, 20, a);
  double h1 = 0.0, h2 = 0.0;
  for (std::size_t i = 0; i < 25; ++i) {
    const double v = -0.4 * h1 + 0.2 * h2 + 1.5 * b.next();
    h2 = h1;
    h1 = v;
    if (i >= 5) {
      ASSERT_NEAR(x[i - 5], v, 1e-14 * std::fabs(v)) << i;  // the same recursion, summed in another order
    }
  }
}

// The exact discretisation of the stochastic oscillator: Φ is the free motion over Δt, and Q is the
// integral ∫_0^Δt q (g, g')ᵀ(g, g') ds of the impulse response g (Simpson's rule, 4000 intervals).
TEST(SimPhysics, OscillatorStepIsTheExactTransitionAndProcessNoiseCovariance) {
  const double w = 54.0, z = 0.14, q = 3.2e-6;
  const double sg = z * w, wd = w * std::sqrt(1.0 - z * z);
  const auto g = [&](double s) { return std::exp(-sg * s) * std::sin(wd * s) / wd; };
  const auto gd = [&](double s) { return std::exp(-sg * s) * (std::cos(wd * s) - sg / wd * std::sin(wd * s)); };
  for (const double dt : {1e-3, 0.05}) {
    const OscillatorStep st = oscillator_step(w, z, q, dt);
    EXPECT_NEAR(st.Phi[1], g(dt), 1e-15);
    EXPECT_NEAR(st.Phi[3], gd(dt), 1e-14);
    EXPECT_NEAR(st.Phi[0], gd(dt) + 2.0 * sg * g(dt), 1e-14);
    EXPECT_NEAR(st.Phi[2], -w * w * g(dt), 1e-12);
    const int n = 4000;
    double i11 = 0.0, i12 = 0.0, i22 = 0.0;
    for (int k = 0; k <= n; ++k) {
      const double s = dt * k / n, c = (k == 0 || k == n) ? 1.0 : (k % 2 ? 4.0 : 2.0);
      i11 += c * g(s) * g(s);
      i12 += c * g(s) * gd(s);
      i22 += c * gd(s) * gd(s);
    }
    const double h = dt / n / 3.0;
    EXPECT_NEAR(st.Q[0] / (q * h * i11), 1.0, 1e-8) << dt;
    EXPECT_NEAR(st.Q[1] / (q * h * i12), 1.0, 1e-8) << dt;
    EXPECT_NEAR(st.Q[2], st.Q[1], 0.0);
    EXPECT_NEAR(st.Q[3] / (q * h * i22), 1.0, 1e-8) << dt;
  }
}

// A long ambient-forced record (200 s at 1 kHz, the first 2 s of the release dropped): its variance is
// the stationary q/(4ζω³) within 4 standard errors of a sample variance of a Gaussian process,
// se = γ0 √(2 Σ_k ρ_k² / N) with ρ_k the oscillator's autocorrelation e^{−σ|τ|}(cos ω_d τ + σ/ω_d sin ω_d |τ|).
TEST(SimPhysics, AmbientForcedRecordHasTheStationaryVarianceOfTheTheory) {
  RingDownPhysics p;
  p.q = 3.2e-6;
  const std::size_t n = 200000, skip = 2000;
  const auto t = sample_times(n + skip, 1e-3);
  core::NormalSource source(20261399);
  const std::vector<double> x = ambient_ring_down(p, t, source);
  double mean = 0.0;
  for (std::size_t i = skip; i < x.size(); ++i) mean += x[i] / n;
  double var = 0.0;
  for (std::size_t i = skip; i < x.size(); ++i) var += (x[i] - mean) * (x[i] - mean) / n;
  const double theory = p.q / (4.0 * p.zeta * p.omega * p.omega * p.omega);
  const double sg = p.zeta * p.omega, wd = p.omega * std::sqrt(1.0 - p.zeta * p.zeta);
  double sum_rho2 = 1.0;
  for (int k = 1; k < 20000; ++k) {
    const double tau = k * 1e-3;
    const double rho = std::exp(-sg * tau) * (std::cos(wd * tau) + sg / wd * std::sin(wd * tau));
    sum_rho2 += 2.0 * rho * rho;
  }
  const double se = theory * std::sqrt(2.0 * sum_rho2 / n);
  std::printf("[ ambient ] variance %.4g m^2, theory %.4g m^2, se %.2g (%.2f se off)\n", var, theory, se,
              (var - theory) / se);
  EXPECT_NEAR(var, theory, 4.0 * se);
  EXPECT_LT(se / theory, 0.05);  // the test can see a 20 % error
  // Started from rest at X1 with q = 0 it is the free linear ring-down (the release part).
  RingDownPhysics quiet;
  quiet.q = 0.0;
  core::NormalSource unused(1);
  const auto t600 = sample_times(600, 1e-3);
  const std::vector<double> free = ambient_ring_down(quiet, t600, unused);
  for (std::size_t i = 0; i < t600.size(); ++i) {
    ASSERT_NEAR(free[i], released_mode(quiet.X1, quiet.zeta, quiet.omega, t600[i]), 1e-15) << i;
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

TEST(SimPhysics, TailAngleIsTheWireSinePlusTheClampOffsetExactly) {
  TailPhysics p;
  p.k = 0.894;
  p.b = 0.03;
  for (int deg = 0; deg < 360; deg += 5) {
    const double g = deg * kPi / 180.0;
    EXPECT_EQ(tail_angle(p, g), 0.03 + 0.894 * std::sin(g)) << deg;
  }
  p.b = 0.0;
  EXPECT_EQ(tail_angle(p, kPi / 2), 0.894);  // no stop by default
  EXPECT_EQ(tail_angle(p, 0.0), 0.0);
}

TEST(SimPhysics, TailRestsOnItsStopThroughTheTopOfEachSwing) {
  TailPhysics p;
  p.k = 0.894;
  p.theta_limit = 0.9 * 0.894;  // sin γ > 0.9 between 64.2° and 115.8°
  int clipped = 0;
  for (int deg = 0; deg < 360; deg += 5) {
    const double g = deg * kPi / 180.0, free = p.k * std::sin(g);
    const double theta = tail_angle(p, g);
    if (std::fabs(free) > p.theta_limit) {
      EXPECT_EQ(theta, std::copysign(p.theta_limit, free)) << deg;
      ++clipped;
    } else {
      EXPECT_EQ(theta, free) << deg;
    }
  }
  EXPECT_EQ(clipped, 2 * 11);  // 65°..115° and 245°..295°: eleven angles each
  // The stop is on the mount, about the tail's own zero: a clamp offset shifts the clipped tops too.
  p.b = 0.03;
  EXPECT_EQ(tail_angle(p, kPi / 2), 0.03 + p.theta_limit);
  EXPECT_EQ(tail_angle(p, -kPi / 2), 0.03 - p.theta_limit);
}

TEST(SimPhysics, TailSignalAddsSeededNoiseInDiscAngleOrder) {
  TailPhysics p;
  p.b = 0.01;
  p.theta_limit = 0.8;
  const std::vector<double> g = {0.0, 0.5, 1.5, 3.0, 4.7};
  core::NormalSource a(11), b(11);
  const auto theta = tail_signal(p, g, 0.01, a);
  ASSERT_EQ(theta.size(), g.size());
  for (std::size_t i = 0; i < g.size(); ++i) EXPECT_EQ(theta[i], tail_angle(p, g[i]) + 0.01 * b.next());
}

// 004 Table 3: the cams of the cam-driven tail at 1 Hz.
CamChainPhysics table3_cams() { return CamChainPhysics{}; }

TEST(SimPhysics, CamJointFollowsTheExactCamLaw) {
  const CamChainPhysics c = table3_cams();
  for (int k = 0; k < 200; ++k) {
    const double t = k * 0.02;
    const double x = 2.0 * kPi * c.f * t;
    for (std::size_t j = 0; j < kLinks; ++j) {
      const double theta = cam_joint_angle(c.lambda[j], c.delta[j], c.f, t);
      // Independently: the joint angle whose tangent is the cam's rise over its run, λ sin(x + δ) : 1,
      // and the paper's form λ cos(φ + δ) with φ = x − π/2.
      EXPECT_NEAR(theta, std::atan2(c.lambda[j] * std::sin(x + c.delta[j]), 1.0), 1e-15);
      EXPECT_NEAR(std::tan(theta), c.lambda[j] * std::cos(x - kPi / 2 + c.delta[j]), 1e-14);
      EXPECT_LT(std::fabs(theta), std::atan(c.lambda[j]) + 1e-15);
    }
  }
}

TEST(SimPhysics, CamChainAddsTheJointAnglesAlongTheTail) {
  const CamChainPhysics c = table3_cams();
  for (int k = 0; k < 200; ++k) {
    const double t = k * 0.02;
    const LinkAngles p = cam_chain_angles(c, t);
    // An independent evaluation: each joint from its complex rise (Im of λ e^{i(x+δ)}), summed.
    double sum = 0.0;
    for (std::size_t j = 0; j < kLinks; ++j) {
      const std::complex<double> rise = std::polar(c.lambda[j], 2.0 * kPi * c.f * t + c.delta[j]);
      sum += std::atan(rise.imag());
      EXPECT_NEAR(p[j], sum, 1e-15) << "link " << j + 1 << ", t = " << t;
    }
  }
  LinkTailPhysics rig;
  rig.drive = LinkTailPhysics::Drive::cam;
  rig.cam = c;
  EXPECT_EQ(link_angles(rig, 0.37), cam_chain_angles(c, 0.37));
}

TEST(SimPhysics, ServoLinksFollowTheirHarmonics) {
  LinkTailPhysics rig;  // servo drive, 004 Table 2
  for (const double t : {0.0, 0.13, 0.5, 1.77}) {
    const LinkAngles p = link_angles(rig, t);
    for (std::size_t j = 0; j < kLinks; ++j) {
      EXPECT_EQ(p[j], rig.servo.A[j] * std::sin(2.0 * kPi * rig.servo.f * t + rig.servo.Delta[j]));
    }
  }
}

// The phasors of the small-angle chain, A_j e^{iΔ_j} = Σ_{i≤j} λ_i e^{iδ_i}, are what
// models::kinematics::cam_from_link_harmonics inverts; for small cams the exact chain is that
// harmonic chain, up to the cubic term of the arctan (|atan x − x| ≤ |x|³/3 per joint).
TEST(SimPhysics, SmallCamsAreTheHarmonicChainWithThePhasorRelation) {
  const CamChainPhysics c = table3_cams();
  const HarmonicLinksPhysics h = small_angle_links(c);
  EXPECT_EQ(h.f, c.f);
  std::vector<models::kinematics::Harmonic> links;
  for (std::size_t j = 0; j < kLinks; ++j) {
    links.push_back({h.A[j], h.Delta[j]});
    EXPECT_GT(h.Delta[j], -kPi);
    EXPECT_LE(h.Delta[j], kPi);
  }
  const auto cams = models::kinematics::cam_from_link_harmonics(links);
  for (std::size_t j = 0; j < kLinks; ++j) {
    EXPECT_NEAR(cams[j].amplitude, c.lambda[j], 1e-15) << j;
    EXPECT_NEAR(cams[j].phase_rad, c.delta[j], 1e-14) << j;
  }
  EXPECT_NEAR(h.A[0], 4.0 / 54.0, 1e-17);
  EXPECT_EQ(h.Delta[0], 0.0);

  for (const double scale : {1e-2, 1e-3}) {
    CamChainPhysics small = c;
    double bound = 0.0;
    for (std::size_t j = 0; j < kLinks; ++j) {
      small.lambda[j] *= scale;
      bound += std::pow(small.lambda[j], 3) / 3.0;
    }
    const HarmonicLinksPhysics hs = small_angle_links(small);
    double worst = 0.0;
    for (int k = 0; k < 200; ++k) {
      const double t = k * 0.02;
      const LinkAngles exact = cam_chain_angles(small, t), harmonic = harmonic_link_angles(hs, t);
      for (std::size_t j = 0; j < kLinks; ++j) worst = std::max(worst, std::fabs(exact[j] - harmonic[j]));
    }
    EXPECT_LE(worst, bound * (1.0 + 1e-6) + 1e-17) << "scale " << scale;
    EXPECT_GT(worst, 0.1 * bound) << "scale " << scale;  // and the cubic term is really there
  }
}

TEST(SimPhysics, LinkSignalDrawsItsNoiseChannelAfterChannel) {
  LinkTailPhysics rig;
  rig.drive = LinkTailPhysics::Drive::cam;
  const std::vector<double> t = {0.0, 0.02, 0.04, 0.06};
  core::NormalSource a(5), b(5);
  const auto p = link_signal(rig, t, 0.002, a);
  for (std::size_t j = 0; j < kLinks; ++j) {
    ASSERT_EQ(p[j].size(), t.size());
    for (std::size_t i = 0; i < t.size(); ++i) {
      EXPECT_EQ(p[j][i], cam_chain_angles(rig.cam, t[i])[j] + 0.002 * b.next());
    }
  }
}

TEST(SimPhysics, RejectsKinematicsOutOfRange) {
  core::NormalSource noise(1);
  TailPhysics tail;
  tail.k = 0.0;
  EXPECT_THROW(tail_angle(tail, 0.1), InputError);
  tail.k = 1.6;  // beyond π/2
  EXPECT_THROW(tail_signal(tail, {0.1}, 0.01, noise), InputError);
  tail = {};
  tail.theta_limit = 0.0;
  EXPECT_THROW(tail_angle(tail, 0.1), InputError);
  tail = {};
  EXPECT_THROW(tail_signal(tail, {std::nan("")}, 0.01, noise), InputError);
  EXPECT_THROW(tail_signal(tail, {0.1}, -1.0, noise), InputError);

  LinkTailPhysics rig;
  rig.servo.f = 0.0;
  EXPECT_THROW(link_signal(rig, {0.0}, 0.002, noise), InputError);
  rig = {};
  rig.drive = LinkTailPhysics::Drive::cam;
  rig.cam.lambda[1] = -0.1;
  EXPECT_THROW(link_signal(rig, {0.0}, 0.002, noise), InputError);
  rig = {};
  rig.servo.Delta[2] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(link_signal(rig, {0.0}, 0.002, noise), InputError);
  rig = {};
  EXPECT_THROW(link_signal(rig, {0.0, std::nan("")}, 0.002, noise), InputError);
}

}  // namespace
}  // namespace fitbench::sim
