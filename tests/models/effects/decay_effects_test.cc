// Effects of model `decay`: quadratic damping, Coulomb friction, second mode. Each closed form is
// checked against a numerical integration (RK4) of its equation of motion; the generic checks
// (nesting, Jacobian, recovery) are in tests/models/conformance_test.cc.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/models/decay.h"
#include "fitbench/models/effects/decay_coulomb_friction.h"
#include "fitbench/models/effects/decay_quadratic_damping.h"
#include "fitbench/models/effects/decay_second_mode.h"
#include "fitbench/models/registry.h"

namespace fitbench::models {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The extended model's prediction at time t (base: y0, zeta, omega, phi, offset).
template <typename E>
double predict(double t, const std::vector<double>& base, const std::vector<double>& effect) {
  const Decay row{t, 0.0};
  double r = 0.0;
  EXPECT_TRUE(E::residual(row, base.data(), effect.data(), &r));
  return r;
}

// Prediction and its derivatives with respect to the 5 base and the effect's parameters.
template <typename E>
std::vector<double> predict_with_gradient(double t, const std::vector<double>& base, const std::vector<double>& effect) {
  constexpr int N = 5 + E::kNumParameters;
  using J = ceres::Jet<double, N>;
  std::vector<J> b(5), e(E::kNumParameters);
  for (int k = 0; k < 5; ++k) b[k] = J(base[k], k);
  for (int k = 0; k < E::kNumParameters; ++k) e[k] = J(effect[k], 5 + k);
  const Decay row{t, 0.0};
  J r;
  EXPECT_TRUE(E::residual(row, b.data(), e.data(), &r));
  std::vector<double> out = {r.a};
  for (int k = 0; k < N; ++k) out.push_back(r.v[k]);
  return out;
}

const std::vector<double> kExample = {1e-3, 0.14, 54.0, 0.0, 0.0};  // the decay example

// ---------------------------------------------------------------------------------------------
// Quadratic damping

// x'' + 2ζω x' + κ|x'|x' + ω² x = 0 by RK4 with step h; returns x at t = 0, dt, 2dt, ... (n samples).
std::vector<double> integrate_quadratic(double zeta, double omega, double kappa, double x, double v, double dt,
                                        std::size_t n, double h) {
  const auto accel = [&](double x_, double v_) { return -2 * zeta * omega * v_ - kappa * std::abs(v_) * v_ - omega * omega * x_; };
  const int steps = static_cast<int>(std::lround(dt / h));
  std::vector<double> out;
  for (std::size_t i = 0; i < n; ++i) {
    out.push_back(x);
    for (int s = 0; s < steps; ++s) {
      const double k1x = v, k1v = accel(x, v);
      const double k2x = v + 0.5 * h * k1v, k2v = accel(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
      const double k3x = v + 0.5 * h * k2v, k3v = accel(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
      const double k4x = v + h * k3v, k4v = accel(x + h * k3x, v + h * k3v);
      x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
      v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
  }
  return out;
}

// Largest |closed form − ODE| over 600 samples in 0.6 s, the ODE started at the closed form's own
// position and velocity at t = 0.
double quadratic_error(const std::vector<double>& base, double kappa) {
  const double y0 = base[0], zeta = base[1], omega = base[2], phi = base[3];
  const double a = zeta * omega, b = 4 * kappa * omega / (3 * kPi), wd = omega * std::sqrt(1 - zeta * zeta);
  const double x0 = y0 * std::cos(phi);
  const double v0 = (-a * y0 - b * y0 * y0) * std::cos(phi) - y0 * wd * std::sin(phi);  // A'(0) cos φ − A(0) ω_d sin φ
  const auto ode = integrate_quadratic(zeta, omega, kappa, x0, v0, 1e-3, 601, 1e-6);
  double worst = 0.0;
  for (std::size_t i = 0; i < ode.size(); ++i) {
    worst = std::max(worst, std::abs(predict<DecayQuadraticDamping>(i * 1e-3, base, {kappa}) - base[4] - ode[i]));
  }
  return worst;
}

TEST(DecayEffectQuadraticDamping, ClosedFormAgreesWithTheOdeOnTheExample) {
  const double kappa = DecayQuadraticDamping::spec().example[0];
  const double err = quadratic_error(kExample, kappa);
  std::printf("quadratic damping, kappa = %g /m: max |closed form - ODE| = %.3e m = %.3f %% of y0\n", kappa, err,
              100 * err / kExample[0]);
  EXPECT_LT(err, 0.005 * kExample[0]);
  EXPECT_LT(err, 0.004 * kExample[0]);  // the header states 0.33 %
  EXPECT_GT(err, 0.002 * kExample[0]);
  // The effect is much larger than the approximation's error.
  double effect = 0.0;
  for (int i = 0; i <= 600; ++i) {
    effect = std::max(effect, std::abs(predict<DecayQuadraticDamping>(i * 1e-3, kExample, {kappa}) -
                                       predict<DecayQuadraticDamping>(i * 1e-3, kExample, {0.0})));
  }
  EXPECT_GT(effect, 10 * err);
}

TEST(DecayEffectQuadraticDamping, ErrorScalesWithKappaAndDependsOnThePhase) {
  // Started from the closed form's own state, the ODE departs most for phases where the neglected
  // third harmonic matters most at t = 0: the worst phase gives 0.92 % of y0 at κ = 100 /m.
  double worst = 0.0;
  for (double phi = -3.1; phi < 3.2; phi += 0.2) {
    worst = std::max(worst, quadratic_error({1e-3, 0.14, 54.0, phi, 2e-4}, 100.0));
  }
  std::printf("quadratic damping, kappa = 100 /m, worst phase: %.3f %% of y0\n", 100 * worst / 1e-3);
  EXPECT_LT(worst, 0.01 * 1e-3);
  EXPECT_LT(quadratic_error(kExample, 20.0), 0.001 * 1e-3);
  EXPECT_LT(quadratic_error(kExample, 200.0), 0.007 * 1e-3);
  // Light linear damping, where the quadratic term dominates the decay.
  EXPECT_LT(quadratic_error({1e-3, 0.01, 54.0, 0.0, 0.0}, 100.0), 0.01 * 1e-3);
}

// Fitted to noise-free ODE data, how well does the closed form represent the ODE, and how far is its
// kappa from the ODE's? (what matters when refine compares candidates, notes §7)
TEST(DecayEffectQuadraticDamping, FitToOdeDataLeavesLittleResidual) {
  const Model& base = *Registry::instance().find("decay");
  const Model m = compose(base, {Registry::instance().find_effect("decay", "quadratic_damping")});
  for (double phi : {0.0, -1.1}) {
    const double y0 = 1e-3, zeta = 0.14, omega = 54.0, kappa = 100.0;
    const double a = zeta * omega, b = 4 * kappa * omega / (3 * kPi), wd = omega * std::sqrt(1 - zeta * zeta);
    const double v0 = (-a * y0 - b * y0 * y0) * std::cos(phi) - y0 * wd * std::sin(phi);
    const auto x = integrate_quadratic(zeta, omega, kappa, y0 * std::cos(phi), v0, 1e-3, 600, 1e-6);
    core::Dataset ds;
    ds.card.path = "(test)";
    ds.card.data_path = "(test)";
    ds.data.units = {{"t", "s"}, {"y", "m"}};
    for (std::size_t i = 0; i < x.size(); ++i) {
      ds.data.variables["t"].push_back(i * 1e-3);
      ds.data.variables["y"].push_back(x[i]);
    }
    const std::vector<double> truth = {y0, zeta, omega, phi, 0.0, kappa};
    core::ParameterTable table;
    for (std::size_t k = 0; k < truth.size(); ++k) {
      core::Parameter p;
      p.name = m.spec.parameters[k].name;
      p.unit = core::resolve_unit(m.spec.parameters[k].unit, ds.data);
      p.lower = m.spec.parameters[k].lower;
      p.upper = m.spec.parameters[k].upper;
      p.initial = p.value = truth[k];
      table.rows().push_back(p);
    }
    const core::FitResult result = core::fit(m, ds, table);
    ASSERT_TRUE(result.converged()) << result.solver_message;
    const double kappa_fit = result.parameters[5].parameter.value;
    std::printf("quadratic damping fitted to ODE data, phi %.1f: rmse %.3f %% of y0, kappa %.2f (ODE %.0f); "
                "scaled reciprocal condition %.1e, covariance %s\n",
                phi, 100 * result.metrics.rmse / y0, kappa_fit, kappa, result.reciprocal_condition,
                result.covariance_available ? "available" : result.covariance_message.c_str());
    EXPECT_LT(result.metrics.rmse, 1e-3 * y0);
    EXPECT_NEAR(kappa_fit, kappa, 0.1 * kappa);
  }
}

TEST(DecayEffectQuadraticDamping, PureQuadraticLimitAtZeroLinearDamping) {
  // ζ = 0: A = y0 / (1 + b y0 t), with finite derivatives (no 0/0 in the Jets).
  const double kappa = 100.0, omega = 54.0, y0 = 1e-3, b = 4 * kappa * omega / (3 * kPi);
  for (double t : {0.0, 0.013, 0.3}) {
    const double expected = y0 / (1 + b * y0 * t) * std::cos(omega * t);
    EXPECT_NEAR(predict<DecayQuadraticDamping>(t, {y0, 0.0, omega, 0.0, 0.0}, {kappa}), expected, 1e-15);
    const auto g = predict_with_gradient<DecayQuadraticDamping>(t, {y0, 0.0, omega, 0.0, 0.0}, {kappa});
    for (double d : g) EXPECT_TRUE(std::isfinite(d));
    // d/dζ at ζ = 0 against a one-sided difference.
    const double h = 1e-7;
    const double fd = (predict<DecayQuadraticDamping>(t, {y0, h, omega, 0.0, 0.0}, {kappa}) - g[0]) / h;
    EXPECT_NEAR(g[2], fd, 1e-6 * std::max(1.0, std::abs(fd)) * std::max(t, 1e-3) + 1e-12) << "t = " << t;
  }
}

TEST(DecayEffectQuadraticDamping, SeriesAndExpm1BranchesJoinSmoothly) {
  // E(u) = (1 − e^{−u})/u switches from its series to expm1 at |u| = 1e-3.
  using J = ceres::Jet<double, 1>;
  for (double u : {1e-3, -1e-3}) {
    const J below = DecayQuadraticDamping::one_minus_exp_over(J(u * (1 - 1e-12), 0));
    const J above = DecayQuadraticDamping::one_minus_exp_over(J(u * (1 + 1e-12), 0));
    EXPECT_NEAR(below.a, above.a, 1e-14);
    EXPECT_NEAR(below.v[0], above.v[0], 1e-11);
    EXPECT_NEAR(below.a, -std::expm1(-u) / u, 1e-15);
    EXPECT_NEAR(below.v[0], (std::exp(-u) * u + std::expm1(-u)) / (u * u), 1e-9);
  }
  EXPECT_EQ(DecayQuadraticDamping::one_minus_exp_over(0.0), 1.0);
}

TEST(DecayEffectQuadraticDamping, SpecBoundsAndNull) {
  const auto s = DecayQuadraticDamping::spec();
  ASSERT_EQ(s.parameters.size(), 1u);
  EXPECT_EQ(s.parameters[0].name, "kappa");
  EXPECT_EQ(s.parameters[0].unit, "1/{y}");
  EXPECT_EQ(s.parameters[0].default_initial, 0.0);
  EXPECT_EQ(s.parameters[0].lower, 0.0);
  EXPECT_EQ(s.parameters[0].upper, kInf);
  EXPECT_FALSE(s.multimodal);
}

// ---------------------------------------------------------------------------------------------
// Coulomb friction

struct CoulombRun {
  std::vector<double> x;        // at the requested times
  double stick_time = -1.0;     // < 0: still moving at the end
  int velocity_zeros = 0;
};

// x'' + 2ζω x' + ω² x = −ω² Δ s, s = sign(x') held fixed between velocity zeros; starting at rest at
// x(t_start) = X0. Velocity zeros are located by bisection on the RK4 sub-step; at each one the mass
// sticks for good if |x| ≤ Δ, otherwise it turns back. `times` ascending, all ≥ t_start.
CoulombRun integrate_coulomb(double zeta, double omega, double delta, double t_start, double x0,
                             const std::vector<double>& times, double h = 2e-5) {
  CoulombRun run;
  double t = t_start, x = x0, v = 0.0;
  bool stuck = std::abs(x0) <= delta;
  if (stuck) run.stick_time = t_start;
  double s = x0 > 0 ? -1.0 : 1.0;
  const auto accel = [&](double x_, double v_) { return -2 * zeta * omega * v_ - omega * omega * (x_ + s * delta); };
  const auto step = [&](double x_, double v_, double dt, double& xo, double& vo) {
    const double k1x = v_, k1v = accel(x_, v_);
    const double k2x = v_ + 0.5 * dt * k1v, k2v = accel(x_ + 0.5 * dt * k1x, v_ + 0.5 * dt * k1v);
    const double k3x = v_ + 0.5 * dt * k2v, k3v = accel(x_ + 0.5 * dt * k2x, v_ + 0.5 * dt * k2v);
    const double k4x = v_ + dt * k3v, k4v = accel(x_ + dt * k3x, v_ + dt * k3v);
    xo = x_ + dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    vo = v_ + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  };
  for (double target : times) {
    while (!stuck && t < target) {
      const double dt = std::min(h, target - t);
      double xn, vn;
      step(x, v, dt, xn, vn);
      if (s * vn > 0.0) {
        t = (target - t <= h) ? target : t + dt;
        x = xn;
        v = vn;
        continue;
      }
      // A velocity zero inside (t, t + dt]: bisect the sub-step.
      double lo = 0.0, hi = dt;
      for (int it = 0; it < 200 && hi - lo > 1e-17; ++it) {
        const double mid = 0.5 * (lo + hi);
        double xm, vm;
        step(x, v, mid, xm, vm);
        (s * vm > 0.0 ? lo : hi) = mid;
      }
      double xe, ve;
      step(x, v, hi, xe, ve);
      t += hi;
      x = xe;
      v = 0.0;
      ++run.velocity_zeros;
      if (std::abs(x) <= delta) {
        stuck = true;
        run.stick_time = t;
      } else {
        s = x > 0 ? -1.0 : 1.0;
      }
    }
    run.x.push_back(x);
  }
  return run;
}

// The decay parameters of a ring-down released from rest at x(0) = X0: φ = −ψ, y0 = (X0 − Δ)/cos ψ.
std::vector<double> released_from_rest(double x0, double zeta, double omega, double delta, double offset) {
  const double sigma = zeta * omega, wd = omega * std::sqrt(1 - zeta * zeta), psi = std::atan2(sigma, wd);
  return {(x0 - delta) / std::cos(psi), zeta, omega, -psi, offset};
}

TEST(DecayEffectCoulombFriction, ReleaseFromRestGivesPhiMinusPsi) {
  // Segment 0 is y = offset + c0 + y0 e^{−σt} cos(ω_d t + φ). Its velocity
  // −y0 ω e^{−σt} sin(ω_d t + φ + ψ) vanishes at t = 0 iff φ = −ψ (mod π); the first velocity zero
  // after 0 is then t_1 = π/ω_d, where cos(π − ψ) < 0, so D1 < 0 and c0 = +Δ; x(0) = Δ + y0 cos ψ = X0.
  const double X0 = 1e-3, zeta = 0.14, omega = 54.0, delta = 2e-5, offset = 3e-4;
  const auto p = released_from_rest(X0, zeta, omega, delta, offset);
  const double psi = -p[3];
  EXPECT_NEAR(psi, std::asin(zeta), 1e-15);  // sin ψ = σ/ω = ζ
  EXPECT_NEAR(predict<DecayCoulombFriction>(0.0, p, {delta}) - offset, X0, 1e-17);
  const double h = 1e-6;
  const double velocity =
      (predict<DecayCoulombFriction>(h, p, {delta}) - predict<DecayCoulombFriction>(-h, p, {delta})) / (2 * h);
  EXPECT_LT(std::abs(velocity), 1e-6 * X0 * omega);
  // Moving down (towards −X0) right after the release.
  EXPECT_LT(predict<DecayCoulombFriction>(1e-3, p, {delta}), X0 + offset);
}

double coulomb_max_error(double zeta, double omega, double delta, double X0, int* zeros, double* stick) {
  const auto p = released_from_rest(X0, zeta, omega, delta, 0.0);
  std::vector<double> times;
  for (int i = 0; i <= 600; ++i) times.push_back(i * 1e-3);
  const CoulombRun run = integrate_coulomb(zeta, omega, delta, 0.0, X0, times);
  double worst = 0.0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    worst = std::max(worst, std::abs(predict<DecayCoulombFriction>(times[i], p, {delta}) - run.x[i]));
  }
  *zeros = run.velocity_zeros;
  *stick = run.stick_time;
  return worst;
}

TEST(DecayEffectCoulombFriction, ExactSolutionAgreesWithTheOdeWhenItSticks) {
  // The example strength on the example: the beam sticks within the record.
  int zeros = 0;
  double stick = 0.0;
  const double X0 = 1e-3;
  const double err = coulomb_max_error(0.14, 54.0, 2e-5, X0, &zeros, &stick);
  std::printf("coulomb, zeta 0.14, Delta 2e-5: max |model - ODE| = %.3e X0, %d velocity zeros, stuck at %.4f s\n",
              err / X0, zeros, stick);
  EXPECT_GT(stick, 0.0);
  EXPECT_LT(stick, 0.6);
  EXPECT_LT(err, 1e-6 * X0);
  // Stronger friction: sticks after the second half cycle.
  const double err2 = coulomb_max_error(0.14, 54.0, 1.2e-4, X0, &zeros, &stick);
  EXPECT_GT(stick, 0.0);
  EXPECT_LE(zeros, 4);
  EXPECT_LT(err2, 1e-6 * X0);
}

TEST(DecayEffectCoulombFriction, ExactSolutionAgreesWithTheOdeWhileMoving) {
  int zeros = 0;
  double stick = 0.0;
  const double X0 = 1e-3;
  // Light damping, many half cycles, still moving at 0.6 s.
  const double err = coulomb_max_error(0.02, 54.0, 5e-6, X0, &zeros, &stick);
  std::printf("coulomb, zeta 0.02, Delta 5e-6: max |model - ODE| = %.3e X0, %d velocity zeros\n", err / X0, zeros);
  EXPECT_LT(stick, 0.0);
  EXPECT_GE(zeros, 9);
  EXPECT_LT(err, 1e-6 * X0);
  // No viscous damping at all (r = 1): the excursion falls linearly by 2Δ per half cycle, and sticks.
  const double err0 = coulomb_max_error(0.0, 54.0, 8e-5, X0, &zeros, &stick);
  std::printf("coulomb, zeta 0, Delta 8e-5: max |model - ODE| = %.3e X0, stuck at %.4f s\n", err0 / X0, stick);
  EXPECT_GT(stick, 0.0);
  EXPECT_LT(stick, 0.6);
  EXPECT_LT(err0, 1e-6 * X0);
}

TEST(DecayEffectCoulombFriction, FirstVelocityZeroIsTheFirstAfterTimeZero) {
  // t_1 ∈ (0, π/ω_d] for any phase; every row with t ≤ t_1 (also t < 0) is segment 0, the base model
  // shifted by c0 = −Δ sign(D1); after t_1 the motion leaves the base model.
  const double zeta = 0.14, omega = 54.0, delta = 2e-5;
  const double sigma = zeta * omega, wd = omega * std::sqrt(1 - zeta * zeta), psi = std::atan2(sigma, wd);
  for (double phi : {0.0, -psi, -psi + 1e-9, -psi - 1e-9, 2.0, -2.9, 3.1, -135.0 - psi, 17.3}) {
    const std::vector<double> p = {1e-3, zeta, omega, phi, 0.0};
    const double m0 = std::floor((phi + psi) / kPi) + 1;
    const double t1 = (m0 * kPi - phi - psi) / wd;
    ASSERT_GT(t1, 0.0) << phi;
    ASSERT_LE(t1, kPi / wd * (1 + 1e-12)) << phi;
    const double d1 = 1e-3 * std::exp(-sigma * t1) * std::cos(wd * t1 + phi);
    const double c0 = d1 > 0 ? -delta : delta;
    for (double t : {-0.3, -0.01, 0.0, 0.5 * t1, t1 * (1 - 1e-9)}) {
      const double base = 1e-3 * std::exp(-sigma * t) * std::cos(wd * t + phi);
      EXPECT_NEAR(predict<DecayCoulombFriction>(t, p, {delta}), base + c0, 1e-16) << "phi " << phi << ", t " << t;
    }
    // Just after t_1 the excursion is |D1| − 2Δ about the opposite equilibrium: the model departs
    // from the shifted base model by 2Δ (1 − g(τ)), g the unit rest-start oscillation: > Δ mid-way.
    const double tm = t1 + 0.5 * kPi / wd;
    const double base_mid = 1e-3 * std::exp(-sigma * tm) * std::cos(wd * tm + phi) + c0;
    EXPECT_GT(std::abs(predict<DecayCoulombFriction>(tm, p, {delta}) - base_mid), delta) << phi;
  }
}

TEST(DecayEffectCoulombFriction, RecordStartingAt2p5sFromRest) {
  // The time axis of the record starts at 2.5 s, where the beam is released from rest at X0. The
  // segments are counted from t_1, the first velocity zero after t = 0, not from the first sample:
  // choose φ so that 2.5 s is a velocity zero t_m (φ = mπ − ψ − 2.5 ω_d), then y0 so that the
  // segment J starting there has x(T_J) = sign(B_J)(Δ + |B_J|) = X0, inverting
  // |B_J| = (|B_1| + K) r^{J−1} − K, K = 2Δ/(1 − r), |D1| = |B_1| + 2Δ, |D1| = y0 e^{−σ t_1} cos ψ.
  const double zeta = 0.02, omega = 54.0, delta = 4e-6, X0 = 1e-3, t_start = 2.5;
  const double sigma = zeta * omega, wd = omega * std::sqrt(1 - zeta * zeta), psi = std::atan2(sigma, wd);
  const double half = kPi / wd, r = std::exp(-sigma * half), K = 2 * delta / (1 - r);
  std::vector<double> p;
  int segment = 0;
  for (double m : {0.0, 1.0}) {  // the parity of m sets sign(B_J); take the one giving sign +1
    double phi = m * kPi - psi - t_start * wd;
    std::vector<double> q = {1.0, zeta, omega, phi, 0.0};
    Decay::canonicalize(q);
    phi = q[3];
    const double m0 = std::floor((phi + psi) / kPi) + 1;
    const double t1 = (m0 * kPi - phi - psi) / wd;
    const double J = 1 + std::round((t_start - t1) / half);
    ASSERT_NEAR(t1 + (J - 1) * half, t_start, 1e-9);
    const double s1 = std::fmod(m0, 2.0) == 0.0 ? 1.0 : -1.0;  // sign(cos(m0 π − ψ)) for y0 > 0
    const double sJ = std::fmod(J - 1, 2.0) == 0.0 ? s1 : -s1;
    if (sJ < 0) continue;
    const double betaJ = X0 - delta;
    const double beta1 = (betaJ + K) * std::pow(r, -(J - 1)) - K;
    const double y0 = (beta1 + 2 * delta) * std::exp(sigma * t1) / std::cos(psi);
    p = {y0, zeta, omega, phi, 0.0};
    segment = static_cast<int>(J);
  }
  ASSERT_EQ(p.size(), 5u);
  EXPECT_GT(segment, 40);  // about 43 half cycles before the record starts
  std::vector<double> times;
  for (int i = 0; i <= 600; ++i) times.push_back(t_start + i * 1e-3);
  const CoulombRun run = integrate_coulomb(zeta, omega, delta, t_start, X0, times);
  EXPECT_LT(run.stick_time, 0.0);
  double worst = 0.0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    worst = std::max(worst, std::abs(predict<DecayCoulombFriction>(times[i], p, {delta}) - run.x[i]));
  }
  std::printf("coulomb, record from 2.5 s (segment %d): max |model - ODE| = %.3e X0\n", segment, worst / X0);
  EXPECT_LT(worst, 1e-6 * X0);
}

TEST(DecayEffectCoulombFriction, OneSidedDerivativeInDeltaAtZero) {
  // ∂y/∂Δ at Δ = 0+: −sign(D1) on segment 0, sign(B_j)(1 − 2 (1 − r^j)/(1 − r) g(τ)) on segment j.
  const auto& p = kExample;
  const double sigma = p[1] * p[2], wd = p[2] * std::sqrt(1 - p[1] * p[1]);
  const double r = std::exp(-sigma * kPi / wd);
  const double psi = std::atan2(sigma, wd), t1 = (kPi - psi) / wd;  // φ = 0: m0 = 1, D1 < 0
  for (double t : {0.02, 0.07, 0.13, 0.31, 0.55}) {
    const auto g = predict_with_gradient<DecayCoulombFriction>(t, p, {0.0});
    const double h = 1e-9;
    const double fd = (predict<DecayCoulombFriction>(t, p, {h}) - g[0]) / h;
    EXPECT_NEAR(g[6], fd, 1e-6) << "t = " << t;
    double expected = 1.0;  // segment 0: −sign(D1) = +1
    if (t > t1) {
      const double j = 1 + std::floor((t - t1) * wd / kPi);
      const double tau = t - t1 - (j - 1) * kPi / wd;
      const double shape = std::exp(-sigma * tau) * (std::cos(wd * tau) + sigma / wd * std::sin(wd * tau));
      const double sj = std::fmod(j - 1, 2.0) == 0.0 ? -1.0 : 1.0;
      expected = sj * (1 - 2 * (1 - std::pow(r, j)) / (1 - r) * shape);
    }
    EXPECT_NEAR(g[6], expected, 1e-9) << "t = " << t;
  }
}

TEST(DecayEffectCoulombFriction, ValueAndJacobianAreContinuousAcrossSegmentBoundaries) {
  // Both sides of T_j have x' = 0, so y and its parameter derivatives match there.
  const std::vector<double> p = {1e-3, 0.14, 54.0, 0.3, 1e-4};
  const double delta = 2e-5;
  const double sigma = p[1] * p[2], wd = p[2] * std::sqrt(1 - p[1] * p[1]), psi = std::atan2(sigma, wd);
  const double t1 = (kPi - p[3] - psi) / wd;
  for (int j = 1; j <= 4; ++j) {
    const double T = t1 + (j - 1) * kPi / wd;
    const auto before = predict_with_gradient<DecayCoulombFriction>(T - 1e-10, p, {delta});
    const auto after = predict_with_gradient<DecayCoulombFriction>(T + 1e-10, p, {delta});
    EXPECT_NEAR(before[0], after[0], 1e-14) << "boundary " << j;
    for (std::size_t k = 1; k < before.size(); ++k) {
      EXPECT_NEAR(before[k], after[k], 1e-8 * std::max(1.0, std::abs(before[k]))) << "boundary " << j << ", d/dp" << k - 1;
    }
  }
}

TEST(DecayEffectCoulombFriction, StuckMassStaysPut) {
  const double delta = 2e-5;
  const auto p = released_from_rest(1e-3, 0.14, 54.0, delta, 0.0);
  const double y_end = predict<DecayCoulombFriction>(0.6, p, {delta});
  EXPECT_LE(std::abs(y_end), delta);
  EXPECT_EQ(predict<DecayCoulombFriction>(2.0, p, {delta}), y_end);
  EXPECT_EQ(predict<DecayCoulombFriction>(1e6, p, {delta}), y_end);
  const auto g = predict_with_gradient<DecayCoulombFriction>(5.0, p, {delta});
  for (double d : g) EXPECT_TRUE(std::isfinite(d));
  EXPECT_EQ(g[5], 1.0);  // ∂y/∂offset
}

// ---------------------------------------------------------------------------------------------
// Second mode

TEST(DecayEffectSecondMode, AddsADampedModeAtRatioTimesOmega) {
  const std::vector<double> e = {2e-4, 0.03, 6.27, -1.1};
  for (double t : {0.0, 0.01, 0.2}) {
    const double w2 = 6.27 * 54.0;
    const double expected = 1e-3 * std::exp(-0.14 * 54 * t) * std::cos(54 * std::sqrt(1 - 0.0196) * t) +
                            2e-4 * std::exp(-0.03 * w2 * t) * std::cos(w2 * std::sqrt(1 - 0.0009) * t - 1.1);
    EXPECT_NEAR(predict<DecaySecondMode>(t, kExample, e), expected, 1e-17);
  }
}

TEST(DecayEffectSecondMode, DirectionsOfTheModeVanishAtZeroAmplitude) {
  const auto g = predict_with_gradient<DecaySecondMode>(0.05, kExample, {0.0, 0.05, 6.27, 0.0});
  EXPECT_NE(g[6], 0.0);   // ∂/∂A2
  EXPECT_EQ(g[7], 0.0);   // ∂/∂zeta2
  EXPECT_EQ(g[8], 0.0);   // ∂/∂ratio
  EXPECT_EQ(g[9], 0.0);   // ∂/∂phi2
}

TEST(DecayEffectSecondMode, CanonicalPhaseStaysInsideTheBounds) {
  const auto s = DecaySecondMode::spec();
  for (double phi : {0.3, 7.0, -7.0, kPi, -kPi, 3 * kPi, -3 * kPi, 1e3}) {
    std::vector<double> e = {1e-4, 0.05, 6.27, phi};
    DecaySecondMode::canonicalize(e);
    EXPECT_GT(e[3], -kPi) << phi;
    EXPECT_LE(e[3], kPi) << phi;
    EXPECT_GE(e[3], s.parameters[3].lower);
    EXPECT_LE(e[3], s.parameters[3].upper);
    for (double t : {0.0, 0.037}) {
      EXPECT_NEAR(predict<DecaySecondMode>(t, kExample, e), predict<DecaySecondMode>(t, kExample, {1e-4, 0.05, 6.27, phi}),
                  1e-16);
    }
  }
  std::vector<double> e = {1e-4, 0.05, 6.27, -kPi};
  DecaySecondMode::canonicalize(e);
  EXPECT_EQ(e[3], kPi);
}

TEST(DecayEffectSecondMode, SpecEncodesTheBeamPhysics) {
  const auto s = DecaySecondMode::spec();
  EXPECT_TRUE(s.multimodal);
  ASSERT_EQ(s.parameters.size(), 4u);
  EXPECT_EQ(s.parameters[0].name, "A2");
  EXPECT_EQ(s.parameters[0].lower, 0.0);
  EXPECT_EQ(s.parameters[1].name, "zeta2");
  EXPECT_EQ(s.parameters[1].lower, 0.001);
  EXPECT_EQ(s.parameters[1].upper, 0.5);
  EXPECT_EQ(s.parameters[2].name, "ratio");
  EXPECT_NEAR(s.parameters[2].default_initial, std::pow(4.6941 / 1.8751, 2), 0.005);
  EXPECT_EQ(s.parameters[2].lower, 2.5);
  EXPECT_EQ(s.parameters[2].upper, 12.0);
  EXPECT_EQ(s.parameters[3].name, "phi2");
  EXPECT_EQ(s.parameters[3].lower, -kPi);
  EXPECT_EQ(s.parameters[3].upper, kPi);
}

TEST(DecayEffectRegistry, AllThreeAreRegisteredAfterDrift) {
  std::vector<std::string> names;
  for (const Effect* e : Registry::instance().effects_for("decay")) names.push_back(e->spec.name);
  const auto at = [&](const std::string& n) { return std::find(names.begin(), names.end(), n) - names.begin(); };
  const auto n = static_cast<std::ptrdiff_t>(names.size());
  ASSERT_LT(at("drift"), n);
  ASSERT_LT(at("quadratic_damping"), n);
  ASSERT_LT(at("coulomb_friction"), n);
  ASSERT_LT(at("second_mode"), n);
  EXPECT_LT(at("drift"), at("quadratic_damping"));
  EXPECT_LT(at("quadratic_damping"), at("coulomb_friction"));
  EXPECT_LT(at("coulomb_friction"), at("second_mode"));
  const Effect* mode = Registry::instance().find_effect("decay", "second_mode");
  ASSERT_NE(mode, nullptr);
  EXPECT_TRUE(static_cast<bool>(mode->canonicalize));
  EXPECT_TRUE(mode->spec.multimodal);
}

}  // namespace
}  // namespace fitbench::models
