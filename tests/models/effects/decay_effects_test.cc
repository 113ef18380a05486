// Effects of model `decay`: quadratic damping, Coulomb friction, second mode, amplitude-dependent stiffness. Each is checked against
// a numerical integration (RK4, small step) of its equation of motion; the generic checks
// (nesting, Jacobian, recovery) are in tests/models/conformance_test.cc.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/models/decay.h"
#include "fitbench/models/effects/decay_amplitude_stiffness.h"
#include "fitbench/models/effects/decay_coulomb_friction.h"
#include "fitbench/models/effects/decay_quadratic_damping.h"
#include "fitbench/models/effects/decay_second_mode.h"
#include "fitbench/models/registry.h"
#include "../../support/common.h"

namespace fitbench::models {
namespace {

using testing_support::kPi;

// The extended model's prediction at time t (base: x0, zeta, omega, v0, offset).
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

// The base parameters (x0, ζ, ω, v0, offset) of the damped cosine y0 e^{−ζωt} cos(ω_d t + φ) + offset:
// x0 = y0 cos φ, v0 = −y0 (ζω cos φ + ω_d sin φ) (the conversion from the former (y0, φ) parameters).
std::vector<double> from_phase(double y0, double zeta, double omega, double phi, double offset) {
  const double wd = omega * std::sqrt(1 - zeta * zeta);
  return {y0 * std::cos(phi), zeta, omega, -y0 * (zeta * omega * std::cos(phi) + wd * std::sin(phi)), offset};
}

const std::vector<double> kExample = from_phase(1e-3, 0.14, 54.0, 0.0, 0.0);  // the decay example

// ---------------------------------------------------------------------------------------------
// Quadratic damping: the effect integrates x'' + 2ζω x' + κ|x'|x' + ω² x = 0 (x = y − offset) by RK4
// on its own grid; these tests check it against an RK4 with a tiny step written here.

// x'' + 2ζω x' + κ|x'|x' + ω² x = 0 from (x, v) at t = 0 by RK4 with step h (h < 0: backwards);
// returns x at t = 0, dt, 2dt, ... (n samples; dt has the sign of h).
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

// The base model's position and velocity at t = 0 (the effect's initial state), without offset.
void base_state(const std::vector<double>& base, double* x, double* v) {
  *x = base[0];
  *v = base[3];
}

std::vector<Decay> rows_at(const std::vector<double>& times) {
  std::vector<Decay> rows;
  for (double t : times) rows.push_back(Decay{t, 0.0});
  return rows;
}

std::vector<double> grid(double t0, double dt, std::size_t n) {
  std::vector<double> t;
  for (std::size_t i = 0; i < n; ++i) t.push_back(t0 + static_cast<double>(i) * dt);
  return t;
}

// Predictions of decay + quadratic_damping at `times` (h = 0: the effect's own step).
std::vector<double> qd_predict(const std::vector<double>& times, const std::vector<double>& base, double kappa,
                               double h = 0.0) {
  std::vector<double> r(times.size());
  const auto rows = rows_at(times);
  const bool ok = h > 0 ? DecayQuadraticDamping::residuals_with_step(rows, base.data(), &kappa, r.data(), h)
                        : DecayQuadraticDamping::residuals(rows, base.data(), &kappa, r.data());
  EXPECT_TRUE(ok);
  return r;  // observations are 0: residual = prediction
}

// The decay parameters of a release from rest at x(0) = X, x'(0) = 0: x0 = X, v0 = 0.
std::vector<double> quadratic_release(double X, double zeta, double omega) { return {X, zeta, omega, 0.0, 0.0}; }

constexpr double kQdKappa = 150.0;  // the decay_101 strength

TEST(DecayEffectQuadraticDamping, MatchesATinyStepRk4ForSeveralPhases) {
  const auto times = grid(0.0, 1e-3, 601);
  double worst = 0.0, effect = 0.0;
  for (double phi : {-std::asin(0.14), 0.0, 1.0, 2.5, -2.0}) {
    const std::vector<double> base = from_phase(1e-3, 0.14, 54.0, phi, 2e-4);
    double x = 0, v = 0;
    base_state(base, &x, &v);
    const auto ode = integrate_quadratic(0.14, 54.0, kQdKappa, x, v, 1e-3, times.size(), 1e-6);
    const auto model = qd_predict(times, base, kQdKappa);
    const auto linear = qd_predict(times, base, 0.0);
    double err = 0.0;
    for (std::size_t i = 0; i < times.size(); ++i) {
      err = std::max(err, std::abs(model[i] - base[4] - ode[i]));
      effect = std::max(effect, std::abs(model[i] - linear[i]));
    }
    EXPECT_LT(err, 1e-6 * 1e-3) << "phi " << phi;  // 1e-6 of the amplitude
    worst = std::max(worst, err);
  }
  std::printf("quadratic damping, kappa = %g /m: max |model - ODE (h = 1e-6 s)| = %.2e m = %.2e y0 = %.2e of the "
              "effect (%.2e m)\n",
              kQdKappa, worst, worst / 1e-3, worst / effect, effect);
  EXPECT_LT(worst, 1e-3 * effect);
  EXPECT_GT(effect, 5e-5);
}

TEST(DecayEffectQuadraticDamping, IntegratesBackwardsForNegativeTimes) {
  // Backwards in time the drag feeds the oscillation: 0.1 s back, the amplitude is about 2.5 y0.
  const std::vector<double> base = from_phase(1e-3, 0.14, 54.0, 0.4, 0.0);
  double x = 0, v = 0;
  base_state(base, &x, &v);
  const auto times = grid(0.0, -1e-3, 101);
  const auto ode = integrate_quadratic(0.14, 54.0, kQdKappa, x, v, -1e-3, times.size(), -1e-6);
  const auto model = qd_predict(times, base, kQdKappa);
  const auto linear = qd_predict(times, base, 0.0);
  double err = 0.0, amplitude = 0.0, effect = 0.0;
  for (std::size_t i = 0; i < ode.size(); ++i) {
    err = std::max(err, std::abs(model[i] - ode[i]));
    amplitude = std::max(amplitude, std::abs(ode[i]));
    effect = std::max(effect, std::abs(model[i] - linear[i]));
  }
  std::printf("quadratic damping, 0.1 s backwards: max |model - ODE| = %.2e of the largest |x| (%.2e m), %.2e of the "
              "effect\n",
              err / amplitude, amplitude, err / effect);
  EXPECT_GT(amplitude, 2 * 1e-3);  // twice the amplitude at t = 0
  EXPECT_LT(err, 1e-6 * amplitude);
  EXPECT_LT(err, 1e-4 * effect);
  EXPECT_EQ(model[0], base[0]);  // x0
}

TEST(DecayEffectQuadraticDamping, DifferenceTermAgainstAHundredTimesSmallerStep) {
  const auto times = grid(0.0, 1e-3, 601);
  const auto rows = rows_at(times);
  for (double phi : {-std::asin(0.14), 1.0, 2.5}) {
    const std::vector<double> base = from_phase(1e-3, 0.14, 54.0, phi, 0.0);
    const double h = DecayQuadraticDamping::step(std::hypot(base[0], base[3] / base[2]), base[1], base[2], kQdKappa);
    EXPECT_EQ(h, std::ldexp(1.0, -10));  // ≤ T/64 = 1.82 ms
    const double period_64 = 2 * kPi / 54.0 / 64;
    std::vector<double> lin(times.size());
    for (std::size_t i = 0; i < times.size(); ++i) Decay{times[i], 0.0}(base.data(), &lin[i]);
    double effect = 0.0, err = 0.0, err_64 = 0.0;
    const auto fine = qd_predict(times, base, kQdKappa, h / 100);
    const auto model = qd_predict(times, base, kQdKappa, h);
    const auto coarse = qd_predict(times, base, kQdKappa, period_64);
    for (std::size_t i = 0; i < times.size(); ++i) {
      effect = std::max(effect, std::abs(fine[i] - lin[i]));
      err = std::max(err, std::abs((model[i] - lin[i]) - (fine[i] - lin[i])));
      err_64 = std::max(err_64, std::abs((coarse[i] - lin[i]) - (fine[i] - lin[i])));
    }
    std::printf("quadratic damping, phi %.2f: difference term vs h/100: %.2e m (h = 2^-10 s), %.2e m (h = T/64); "
                "effect %.2e m\n",
                phi, err, err_64, effect);
    EXPECT_LT(err, 1e-6 * 1e-3);  // of the amplitude
    EXPECT_LT(err, 1e-4 * effect);
    EXPECT_LT(err_64, 1e-5 * 1e-3);
    EXPECT_LT(err_64, 1e-3 * effect);
  }
}

TEST(DecayEffectQuadraticDamping, NestsTheBaseModelExactlyAtZeroKappa) {
  // Unsorted times on both sides of 0, several base values: residuals and Jacobians equal the base's.
  const std::vector<double> times = {0.31, 0.0, -0.02, 0.0047, 0.6, 0.17, -0.0031, 0.31, 1e-9, 0.4999};
  std::vector<Decay> rows;
  for (std::size_t i = 0; i < times.size(); ++i) rows.push_back(Decay{times[i], 1e-4 * static_cast<double>(i)});
  using J = ceres::Jet<double, 6>;
  for (const std::vector<double>& base : {kExample, from_phase(2e-3, 0.05, 80.0, -2.2, 3e-4),
                                          from_phase(5e-4, 0.6, 20.0, 1.3, -1e-4),
                                          std::vector<double>{1e-3, 1.0, 54.0, 0.02, 0.0},  // critically damped
                                          std::vector<double>{-1e-3, 2.5, 54.0, 0.01, 1e-4}}) {  // overdamped
    std::vector<double> r(rows.size());
    const double kappa = 0.0;
    ASSERT_TRUE(DecayQuadraticDamping::residuals(rows, base.data(), &kappa, r.data()));
    std::vector<J> b(5), rj(rows.size());
    for (int k = 0; k < 5; ++k) b[k] = J(base[k], k);
    const J kj(0.0, 5);
    ASSERT_TRUE(DecayQuadraticDamping::residuals(rows, b.data(), &kj, rj.data()));
    for (std::size_t i = 0; i < rows.size(); ++i) {
      double rb = 0.0;
      J rbj;
      ASSERT_TRUE(rows[i](base.data(), &rb));
      ASSERT_TRUE(rows[i](b.data(), &rbj));
      EXPECT_EQ(r[i], rb) << "t " << times[i];
      EXPECT_EQ(rj[i].a, rb) << "t " << times[i];
      for (int k = 0; k < 5; ++k) EXPECT_EQ(rj[i].v[k], rbj.v[k]) << "t " << times[i] << ", d/dp" << k;
      // The effect's own direction is there.
      if (std::abs(times[i]) > 1e-3) {
        EXPECT_NE(rj[i].v[5], 0.0) << "t " << times[i];
      }
    }
  }
}

TEST(DecayEffectQuadraticDamping, RowOrderAndRowCountDoNotChangeAnyRow) {
  const std::vector<double> base = from_phase(1.1e-3, 0.12, 57.0, -0.7, 1e-4);
  std::vector<double> times = grid(-0.01, 1e-3, 200);
  times.push_back(0.1234567);
  times.push_back(0.05);  // a duplicate
  std::vector<std::size_t> order(times.size());
  std::iota(order.begin(), order.end(), 0);
  std::reverse(order.begin(), order.end());
  for (std::size_t i = 0; i + 3 < order.size(); i += 7) std::swap(order[i], order[i + 3]);
  std::vector<double> shuffled;
  for (std::size_t i : order) shuffled.push_back(times[i]);
  const auto sorted_values = qd_predict(times, base, kQdKappa);
  const auto shuffled_values = qd_predict(shuffled, base, kQdKappa);
  using J = ceres::Jet<double, 6>;
  std::vector<J> b(5);
  for (int k = 0; k < 5; ++k) b[k] = J(base[k], k);
  const J kj(kQdKappa, 5);
  const auto rows = rows_at(times), shuffled_rows = rows_at(shuffled);
  std::vector<J> jets(rows.size()), shuffled_jets(rows.size());
  ASSERT_TRUE(DecayQuadraticDamping::residuals(rows, b.data(), &kj, jets.data()));
  ASSERT_TRUE(DecayQuadraticDamping::residuals(shuffled_rows, b.data(), &kj, shuffled_jets.data()));
  for (std::size_t j = 0; j < order.size(); ++j) {
    const std::size_t i = order[j];
    EXPECT_EQ(shuffled_values[j], sorted_values[i]) << "t " << times[i];
    EXPECT_EQ(qd_predict({times[i]}, base, kQdKappa)[0], sorted_values[i]) << "t " << times[i];  // one row alone
    EXPECT_EQ(jets[i].a, sorted_values[i]) << "t " << times[i];  // values do not depend on derivatives
    for (int k = 0; k < 6; ++k) EXPECT_EQ(shuffled_jets[j].v[k], jets[i].v[k]) << "t " << times[i];
  }
}

// Noise-free data from the ODE of a release from rest (what decay_101 simulates, without noise):
// the fit recovers κ and the base truth x0 = X, v0 = 0.
TEST(DecayEffectQuadraticDamping, FitToAReleaseFromRestRecoversTheTruth) {
  const Model& base = *Registry::instance().find("decay");
  const Model m = compose(base, {Registry::instance().find_effect("decay", "quadratic_damping")});
  const double X = 1e-3, zeta = 0.14, omega = 54.0, offset = 5e-5;
  const auto x = integrate_quadratic(zeta, omega, kQdKappa, X, 0.0, 1e-3, 600, 1e-5);
  core::Dataset ds;
  ds.card.path = "(test)";
  ds.card.data_path = "(test)";
  ds.data.units = {{"t", "s"}, {"y", "m"}};
  for (std::size_t i = 0; i < x.size(); ++i) {
    ds.data.variables["t"].push_back(static_cast<double>(i) * 1e-3);
    ds.data.variables["y"].push_back(x[i] + offset);
  }
  std::vector<double> truth = quadratic_release(X, zeta, omega);
  truth[4] = offset;
  truth.push_back(kQdKappa);
  // 3 % off in x0 and the velocity of a 0.05 rad phase error.
  const std::vector<double> start = {truth[0] * 1.03, 0.15, 54.5, truth[3] + 0.05 * omega * X, 0.0, 100.0};
  core::ParameterTable table;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    core::Parameter p;
    p.name = m.spec.parameters[k].name;
    p.unit = core::resolve_unit(m.spec.parameters[k].unit, ds.data);
    p.lower = m.spec.parameters[k].lower;
    p.upper = m.spec.parameters[k].upper;
    p.initial = p.value = start[k];
    table.rows().push_back(p);
  }
  const core::FitResult result = core::fit(m, ds, table);
  ASSERT_TRUE(result.converged()) << result.solver_message;
  std::printf("quadratic damping fitted to release-from-rest ODE data: rmse %.2e y0; relative errors", result.metrics.rmse / X);
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const double value = result.parameters[k].parameter.value;
    // The offset relative to the amplitude, v0 (0 at the truth) relative to X ω.
    const double scale = k == 4 ? X : k == 3 ? X * omega : std::abs(truth[k]);
    std::printf(" %s %.1e", m.spec.parameters[k].name.c_str(), (value - truth[k]) / scale);
    EXPECT_NEAR(value, truth[k], 1e-5 * scale) << m.spec.parameters[k].name;
  }
  std::printf("\n");
  EXPECT_LT(result.metrics.rmse, 1e-6 * X);
}

// The value does not depend on whether derivatives are asked for (Jets and doubles agree exactly).
TEST(DecayEffectQuadraticDamping, JetAndDoubleEvaluationsAgree) {
  const std::vector<double> base = from_phase(1e-3, 0.14, 54.0, -0.14, 0.0);
  const auto rows = rows_at(grid(0.0, 1e-3, 600));
  std::vector<DiffJet> b(5), r(rows.size());
  for (int k = 0; k < 5; ++k) b[k] = DiffJet(base[k], k);
  const DiffJet kj(kQdKappa, 5);
  std::vector<double> rd(rows.size());
  ASSERT_TRUE(DecayQuadraticDamping::residuals(rows, b.data(), &kj, r.data()));
  ASSERT_TRUE(DecayQuadraticDamping::residuals(rows, base.data(), &kQdKappa, rd.data()));
  for (std::size_t i = 0; i < rows.size(); ++i) EXPECT_EQ(r[i].a, rd[i]) << "row " << i;
}

TEST(DecayEffectQuadraticDamping, StepDependsOnlyOnTheParameters) {
  EXPECT_EQ(DecayQuadraticDamping::step(1e-3, 0.14, 54.0, 150.0), std::ldexp(1.0, -10));
  EXPECT_EQ(DecayQuadraticDamping::step(1e-3, 0.14, 54.0, 0.0), std::ldexp(1.0, -10));
  EXPECT_EQ(DecayQuadraticDamping::step(1e-3, 0.14, 40.0, 0.0), std::ldexp(1.0, -9));  // T/64 = 2.45 ms
  EXPECT_EQ(DecayQuadraticDamping::step(1e-3, 0.14, 54.0, 4000.0), std::ldexp(1.0, -12));  // κ A = 4
  EXPECT_EQ(DecayQuadraticDamping::step(1e-3, 0.14, 0.0, 0.0), 0.0);
  // Overdamped: the fast real rate ≈ 2ζω is resolved (ζ = 8: h = T/1024 = 2^-14 s at ω = 54 rad/s).
  EXPECT_EQ(DecayQuadraticDamping::step(1e-3, 8.0, 54.0, 0.0), std::ldexp(1.0, -14));
  double r = 0.0;
  const double kappa = 1.0;
  EXPECT_FALSE(DecayQuadraticDamping::residuals(rows_at({0.1}), std::vector<double>{1e-3, 0.1, 0.0, 0.0, 0.0}.data(),
                                                &kappa, &r));
}

// The range (decay_quadratic_damping.h): an evaluation with κ A above 100 fails, one just below it
// succeeds, in doubles and in Jets; A is the initial state's amplitude √(x0² + (v0/ω)²), so the same κ
// passes or fails with the state alone.
TEST(DecayEffectQuadraticDamping, EvaluationsBeyondAHundredTimesTheSpringForceFail) {
  EXPECT_EQ(DecayQuadraticDamping::kMaxDragToSpring, 100.0);
  const auto rows = rows_at(grid(0.0, 1e-3, 50));
  std::vector<double> r(rows.size());
  const std::vector<double> base = quadratic_release(1e-3, 0.14, 54.0);
  for (const double kappa : {0.0, 150.0, 9.9e4}) {
    EXPECT_TRUE(DecayQuadraticDamping::residuals(rows, base.data(), &kappa, r.data())) << kappa;
  }
  const double too_strong = 1.01e5;  // κ A = 101
  EXPECT_FALSE(DecayQuadraticDamping::residuals(rows, base.data(), &too_strong, r.data()));
  // One κ, two states: κ A = 71 from rest at 1 mm, 101 with v0 = ω × 1 mm (A = √(x0² + (v0/ω)²) = √2 mm).
  const double kappa = 1.01e5 / std::sqrt(2.0);
  const std::vector<double> moving = {1e-3, 0.14, 54.0, 54.0 * 1e-3, 0.0};
  EXPECT_TRUE(DecayQuadraticDamping::residuals(rows, base.data(), &kappa, r.data()));
  EXPECT_FALSE(DecayQuadraticDamping::residuals(rows, moving.data(), &kappa, r.data()));
  using J = ceres::Jet<double, 6>;
  std::vector<J> b(5), rj(rows.size());
  for (int k = 0; k < 5; ++k) b[k] = J(base[k], k);
  J kj(too_strong, 5);
  EXPECT_FALSE(DecayQuadraticDamping::residuals(rows, b.data(), &kj, rj.data()));
  kj = J(9.9e4, 5);
  EXPECT_TRUE(DecayQuadraticDamping::residuals(rows, b.data(), &kj, rj.data()));
}

TEST(DecayEffectAmplitudeStiffness, EvaluationsBeyondAHundredTimesTheLinearStiffnessFail) {
  EXPECT_EQ(DecayAmplitudeStiffness::kMaxStiffnessRatio, 100.0);
  const auto rows = rows_at(grid(0.0, 1e-3, 50));
  std::vector<double> r(rows.size());
  const std::vector<double> base = quadratic_release(1e-3, 0.14, 54.0);  // A = 1 mm
  // k_A = 1 + 2|e1| A + 3|e3| A²: 1, 97 (cubic), 99 (|x|x), 63 (both) pass; 103, 101 fail.
  const std::vector<std::array<double, 2>> inside = {{0.0, 0.0}, {0.0, 3.2e7}, {4.9e4, 0.0}, {1e3, 2e7}};
  for (const auto& e : inside) {
    EXPECT_TRUE(DecayAmplitudeStiffness::residuals(rows, base.data(), e.data(), r.data())) << e[0] << " " << e[1];
  }
  for (const std::array<double, 2> e : {std::array<double, 2>{0.0, 3.4e7}, std::array<double, 2>{5e4, 0.0}}) {
    EXPECT_FALSE(DecayAmplitudeStiffness::residuals(rows, base.data(), e.data(), r.data())) << e[0] << " " << e[1];
  }
  // Softening counts by its magnitude: e1 = -5e4 gives k_A = 101 (and no restoring spring).
  const std::array<double, 2> softening = {-5e4, 0.0};
  EXPECT_FALSE(DecayAmplitudeStiffness::residuals(rows, base.data(), softening.data(), r.data()));
  // One e3, two states: k_A = 61 from rest at 1 mm, 121 with v0 = ω × 1 mm (A = √2 mm).
  const std::array<double, 2> cubic = {0.0, 2e7};
  const std::vector<double> moving = {1e-3, 0.14, 54.0, 54.0 * 1e-3, 0.0};
  EXPECT_TRUE(DecayAmplitudeStiffness::residuals(rows, base.data(), cubic.data(), r.data()));
  EXPECT_FALSE(DecayAmplitudeStiffness::residuals(rows, moving.data(), cubic.data(), r.data()));
  using J = ceres::Jet<double, 7>;
  std::vector<J> b(5), rj(rows.size());
  for (int k = 0; k < 5; ++k) b[k] = J(base[k], k);
  std::array<J, 2> ej = {J(0.0, 5), J(3.4e7, 6)};
  EXPECT_FALSE(DecayAmplitudeStiffness::residuals(rows, b.data(), ej.data(), rj.data()));
  ej[1] = J(3.2e7, 6);
  EXPECT_TRUE(DecayAmplitudeStiffness::residuals(rows, b.data(), ej.data(), rj.data()));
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
// sticks for good if |x| ≤ Δ, otherwise it turns back. `times` ascending, all ≥ t_start. With
// v_start ≠ 0 it starts moving at that velocity instead.
CoulombRun integrate_coulomb(double zeta, double omega, double delta, double t_start, double x0,
                             const std::vector<double>& times, double h = 2e-5, double v_start = 0.0) {
  CoulombRun run;
  double t = t_start, x = x0, v = v_start;
  bool stuck = v_start == 0.0 && std::abs(x0) <= delta;
  if (stuck) run.stick_time = t_start;
  double s = v_start != 0.0 ? (v_start > 0 ? 1.0 : -1.0) : (x0 > 0 ? -1.0 : 1.0);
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

// The decay parameters of a ring-down released from rest at x(0) = X0 > Δ: x0 = X0 − Δ, v0 = 0 (the
// friction shifts the equilibrium of the first swing to +Δ).
std::vector<double> released_from_rest(double x0, double zeta, double omega, double delta, double offset) {
  return {x0 - delta, zeta, omega, 0.0, offset};
}

TEST(DecayEffectCoulombFriction, ReleaseFromRestIsX0MinusDeltaAtRest) {
  // Segment 0 is y = offset + c0 + f(t) − offset; with v0 = 0 the first velocity zero after 0 is
  // t_1 = π/ω_d, where the base excursion is negative, so D1 < 0, c0 = +Δ and x(0) = Δ + x0 = X0.
  const double X0 = 1e-3, zeta = 0.14, omega = 54.0, delta = 2e-5, offset = 3e-4;
  const auto p = released_from_rest(X0, zeta, omega, delta, offset);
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
    const std::vector<double> p = from_phase(1e-3, zeta, omega, phi, 0.0);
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
    phi = std::remainder(phi, 2 * kPi);  // into [−π, π]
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
    p = from_phase(y0, zeta, omega, phi, 0.0);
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
  const double phi = 0.3;
  const std::vector<double> p = from_phase(1e-3, 0.14, 54.0, phi, 1e-4);
  const double delta = 2e-5;
  const double sigma = p[1] * p[2], wd = p[2] * std::sqrt(1 - p[1] * p[1]), psi = std::atan2(sigma, wd);
  const double t1 = (kPi - phi - psi) / wd;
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

TEST(DecayEffectCoulombFriction, CriticallyAndOverdampedAgreeWithTheOde) {
  // Released from rest (no velocity zero after 0: the mass creeps towards +Δ for good) and thrown
  // through zero (one velocity zero after the overshoot, then one segment for ever), at ζ = 1 and 1.5.
  const double X0 = 1e-3, omega = 54.0, delta = 2e-5;
  std::vector<double> times;
  for (int i = 0; i <= 600; ++i) times.push_back(i * 1e-3);
  for (double zeta : {1.0, 1.5}) {
    for (double v_start : {0.0, -0.2}) {
      const std::vector<double> p = {X0 - delta, zeta, omega, v_start, 0.0};  // first motion downwards: c0 = +Δ
      const CoulombRun run = integrate_coulomb(zeta, omega, delta, 0.0, X0, times, 2e-6, v_start);
      double worst = 0.0;
      for (std::size_t i = 0; i < times.size(); ++i) {
        worst = std::max(worst, std::abs(predict<DecayCoulombFriction>(times[i], p, {delta}) - run.x[i]));
      }
      std::printf("coulomb, zeta %.1f, v0 %.1f m/s: max |model - ODE| = %.3e X0, %d velocity zeros\n", zeta, v_start,
                  worst / X0, run.velocity_zeros);
      EXPECT_EQ(run.velocity_zeros, v_start == 0.0 ? 0 : 1) << zeta;
      EXPECT_LT(worst, 1e-6 * X0) << "zeta " << zeta << ", v0 " << v_start;
    }
  }
}

TEST(DecayEffectCoulombFriction, JacobianIsFiniteAndRightThroughCriticalDamping) {
  // The thrown case (a velocity zero at t_1 > 0): t_1 is an entire function of λ near ζ = 1.
  const double delta = 2e-5;
  for (double zeta : {0.999, 1.0, 1.001}) {
    const std::vector<double> p = {9.8e-4, zeta, 54.0, -0.2, 1e-4};
    for (double t : {0.005, 0.02, 0.05, 0.2}) {
      const auto g = predict_with_gradient<DecayCoulombFriction>(t, p, {delta});
      for (int k = 0; k < 6; ++k) {
        ASSERT_TRUE(std::isfinite(g[1 + k])) << zeta << " " << t << " " << k;
        std::vector<double> up = p, down = p;
        double du = delta, dd = delta;
        const double h = 1e-6 * (k == 1 ? 1.0 : k == 5 ? delta : std::max(std::abs(k < 5 ? p[k] : delta), 1e-3));
        if (k < 5) {
          up[k] += h;
          down[k] -= h;
        } else {
          du += h;
          dd -= h;
        }
        const double fd =
            (predict<DecayCoulombFriction>(t, up, {du}) - predict<DecayCoulombFriction>(t, down, {dd})) / (2 * h);
        EXPECT_NEAR(g[1 + k], fd, 1e-5 * (std::abs(fd) + 1e-6)) << "zeta " << zeta << ", t " << t << ", d/dp" << k;
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Amplitude-dependent stiffness: x'' + 2ζω x' + ω² (x + e1|x|x + e3 x³) = 0.

std::vector<double> integrate_stiffness(double zeta, double omega, double e1, double e3, double x, double v, double dt,
                                        std::size_t n, double h) {
  const auto accel = [&](double x_, double v_) {
    return -2 * zeta * omega * v_ - omega * omega * (x_ + e1 * std::abs(x_) * x_ + e3 * x_ * x_ * x_);
  };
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

std::vector<double> as_predict(const std::vector<double>& times, const std::vector<double>& base,
                               const std::vector<double>& e, bool* ok = nullptr) {
  std::vector<double> r(times.size());
  const bool good = DecayAmplitudeStiffness::residuals(rows_at(times), base.data(), e.data(), r.data());
  if (ok != nullptr) {
    *ok = good;
  } else {
    EXPECT_TRUE(good);
  }
  return r;
}

const std::vector<double> kStiffExample = {-30.0, 1e5};

TEST(DecayEffectAmplitudeStiffness, MatchesATinyStepRk4) {
  const auto times = grid(0.0, 1e-3, 601);
  for (const auto& e : {kStiffExample, std::vector<double>{-300.0, 0.0}, std::vector<double>{0.0, -2e5}}) {
    for (double phi : {-std::asin(0.14), 1.0, -2.0}) {
      const std::vector<double> base = from_phase(1e-3, 0.14, 54.0, phi, 2e-4);
      const auto ode = integrate_stiffness(0.14, 54.0, e[0], e[1], base[0], base[3], 1e-3, times.size(), 1e-6);
      const auto model = as_predict(times, base, e);
      const auto linear = as_predict(times, base, {0.0, 0.0});
      double err = 0.0, effect = 0.0;
      for (std::size_t i = 0; i < times.size(); ++i) {
        err = std::max(err, std::abs(model[i] - base[4] - ode[i]));
        effect = std::max(effect, std::abs(model[i] - linear[i]));
      }
      std::printf("amplitude stiffness e1 %g, e3 %g, phi %.2f: max |model - ODE| = %.2e m, effect %.2e m\n", e[0], e[1],
                  phi, err, effect);
      EXPECT_GT(effect, 2e-5);
      EXPECT_LT(err, 1e-6 * 1e-3);
      EXPECT_LT(err, 1e-4 * effect);
    }
  }
}

TEST(DecayEffectAmplitudeStiffness, NestsTheBaseModelExactlyAtTheNull) {
  const std::vector<double> times = {0.31, 0.0, -0.02, 0.0047, 0.6, 0.17, -0.0031, 0.31, 1e-9, 0.4999};
  std::vector<Decay> rows;
  for (std::size_t i = 0; i < times.size(); ++i) rows.push_back(Decay{times[i], 1e-4 * static_cast<double>(i)});
  using J = ceres::Jet<double, 7>;
  for (const std::vector<double>& base : {kExample, from_phase(2e-3, 0.05, 80.0, -2.2, 3e-4),
                                          std::vector<double>{1e-3, 1.0, 54.0, 0.02, 0.0},
                                          std::vector<double>{-1e-3, 2.5, 54.0, 0.01, 1e-4}}) {
    std::vector<J> b(5), e = {J(0.0, 5), J(0.0, 6)}, rj(rows.size());
    for (int k = 0; k < 5; ++k) b[k] = J(base[k], k);
    ASSERT_TRUE(DecayAmplitudeStiffness::residuals(rows, b.data(), e.data(), rj.data()));
    for (std::size_t i = 0; i < rows.size(); ++i) {
      J rb;
      ASSERT_TRUE(rows[i](b.data(), &rb));
      EXPECT_EQ(rj[i].a, rb.a) << "t " << times[i];
      for (int k = 0; k < 5; ++k) EXPECT_EQ(rj[i].v[k], rb.v[k]) << "t " << times[i] << ", d/dp" << k;
      if (std::abs(times[i]) > 1e-2) {
        EXPECT_NE(rj[i].v[5], 0.0) << "t " << times[i];
        EXPECT_NE(rj[i].v[6], 0.0) << "t " << times[i];
      }
    }
  }
}

TEST(DecayEffectAmplitudeStiffness, JacobianMatchesFiniteDifferences) {
  const auto times = grid(0.0, 7e-3, 86);
  const auto rows = rows_at(times);
  for (const auto& e : {kStiffExample, std::vector<double>{120.0, -1.5e5}}) {
    const std::vector<double> base = from_phase(1.05e-3, 0.13, 55.0, 0.4, 1e-4);
    std::vector<double> all = base;
    all.insert(all.end(), e.begin(), e.end());
    using J = ceres::Jet<double, 7>;
    std::vector<J> q(7), r(rows.size());
    for (int k = 0; k < 7; ++k) q[k] = J(all[k], k);
    ASSERT_TRUE(DecayAmplitudeStiffness::residuals(rows, q.data(), q.data() + 5, r.data()));
    for (int k = 0; k < 7; ++k) {
      const double h = 1e-6 * std::max(std::abs(all[k]), k == 0 || k == 4 ? 1e-3 : 1.0);
      std::vector<double> up = all, down = all;
      up[k] += h;
      down[k] -= h;
      std::vector<double> ru(rows.size()), rd(rows.size());
      ASSERT_TRUE(DecayAmplitudeStiffness::residuals(rows, up.data(), up.data() + 5, ru.data()));
      ASSERT_TRUE(DecayAmplitudeStiffness::residuals(rows, down.data(), down.data() + 5, rd.data()));
      for (std::size_t i = 0; i < rows.size(); ++i) {
        const double fd = (ru[i] - rd[i]) / (2 * h);
        // The step h of the grid is piecewise constant in the parameters: both sides use the same one here.
        EXPECT_NEAR(r[i].v[k], fd, 1e-6 * std::abs(fd) + 1e-12) << "t " << times[i] << ", d/dp" << k;
      }
    }
  }
}

TEST(DecayEffectAmplitudeStiffness, FitToAReleaseFromRestRecoversTheTruth) {
  const Model& base = *Registry::instance().find("decay");
  const Model m = compose(base, {Registry::instance().find_effect("decay", "amplitude_stiffness")});
  const double X = 1e-3, zeta = 0.05, omega = 54.0, offset = 5e-5;
  const double e1 = -80.0, e3 = 1.5e5;
  const auto x = integrate_stiffness(zeta, omega, e1, e3, X, 0.0, 1e-3, 600, 1e-5);
  core::Dataset ds;
  ds.card.path = "(test)";
  ds.card.data_path = "(test)";
  ds.data.units = {{"t", "s"}, {"y", "m"}};
  for (std::size_t i = 0; i < x.size(); ++i) {
    ds.data.variables["t"].push_back(static_cast<double>(i) * 1e-3);
    ds.data.variables["y"].push_back(x[i] + offset);
  }
  const std::vector<double> truth = {X, zeta, omega, 0.0, offset, e1, e3};
  const std::vector<double> start = {X * 1.03, 0.06, 54.8, 0.02 * omega * X, 0.0, 0.0, 0.0};  // effect at its null
  core::ParameterTable table;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    core::Parameter p;
    p.name = m.spec.parameters[k].name;
    p.unit = core::resolve_unit(m.spec.parameters[k].unit, ds.data);
    p.lower = m.spec.parameters[k].lower;
    p.upper = m.spec.parameters[k].upper;
    p.initial = p.value = start[k];
    table.rows().push_back(p);
  }
  const core::FitResult result = core::fit(m, ds, table);
  ASSERT_TRUE(result.converged()) << result.solver_message;
  std::printf("amplitude stiffness fitted to release-from-rest ODE data: rmse %.2e X; relative errors", result.metrics.rmse / X);
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const double value = result.parameters[k].parameter.value;
    const double scale = k == 4 ? X : k == 3 ? X * omega : std::abs(truth[k]);
    std::printf(" %s %.1e", m.spec.parameters[k].name.c_str(), (value - truth[k]) / scale);
    EXPECT_NEAR(value, truth[k], 1e-4 * scale) << m.spec.parameters[k].name;
  }
  std::printf("\n");
  EXPECT_LT(result.metrics.rmse, 1e-6 * X);
}

// ω_eff from the mean spacing of the zero crossings of the undamped response released from rest at A.
double effective_frequency(double A, const std::vector<double>& e, double omega) {
  const auto times = grid(0.0, 2e-5, 60001);  // 1.2 s, about 10 cycles
  const auto y = as_predict(times, {A, 0.0, omega, 0.0, 0.0}, e);
  std::vector<double> crossings;
  for (std::size_t i = 1; i < y.size(); ++i) {
    if ((y[i - 1] < 0) != (y[i] < 0)) crossings.push_back(times[i - 1] + y[i - 1] / (y[i - 1] - y[i]) * 2e-5);
  }
  EXPECT_GE(crossings.size(), 18u);
  return kPi * static_cast<double>(crossings.size() - 1) / (crossings.back() - crossings.front());
}

TEST(DecayEffectAmplitudeStiffness, FrequencyShiftsOfDuffingAndQuadraticSprings) {
  // First order (harmonic balance): ω_eff = ω (1 + 3/8 e3 A²) and ω (1 + 4/(3π) e1 A).
  const double omega = 54.0;
  for (double A : {1e-3, 0.5e-3}) {
    const double e3 = 2e4, e1 = 20.0;  // e3 A² = 0.02, e1 A = 0.02 at A = 1 mm
    const double duffing = effective_frequency(A, {0.0, e3}, omega) / omega - 1;
    const double quadratic = effective_frequency(A, {e1, 0.0}, omega) / omega - 1;
    const double softening = effective_frequency(A, {-e1, 0.0}, omega) / omega - 1;
    const double duffing_first = 3.0 / 8.0 * e3 * A * A, quadratic_first = 4.0 / (3 * kPi) * e1 * A;
    std::printf("amplitude stiffness, A = %.1e m: Duffing shift %.5e (first order %.5e), |x|x shift %.5e / %.5e "
                "(first order +-%.5e)\n",
                A, duffing, duffing_first, quadratic, softening, quadratic_first);
    EXPECT_NEAR(duffing, duffing_first, 0.02 * duffing_first);
    EXPECT_NEAR(quadratic, quadratic_first, 0.05 * quadratic_first);
    EXPECT_NEAR(softening, -quadratic_first, 0.05 * quadratic_first);
  }
}

TEST(DecayEffectAmplitudeStiffness, TheSpringMustStayPositiveOverTheResponse) {
  // k(x) = 1 + 2 e1 |x| + 3 e3 x² ≥ 0.1 up to the largest |x| reached (1 mm, released from rest).
  const auto times = grid(0.0, 1e-3, 300);
  const std::vector<double> base = {1e-3, 0.14, 54.0, 0.0, 0.0};
  bool ok = false;
  as_predict(times, base, {-400.0, 0.0}, &ok);  // k(A) = 0.2
  EXPECT_TRUE(ok);
  as_predict(times, base, {-460.0, 0.0}, &ok);  // k(A) = 0.08
  EXPECT_FALSE(ok);
  as_predict(times, base, {0.0, -2.5e5}, &ok);  // k(A) = 0.25
  EXPECT_TRUE(ok);
  as_predict(times, base, {0.0, -3.2e5}, &ok);  // k(A) = 0.04
  EXPECT_FALSE(ok);
  as_predict(times, base, {0.0, 3e7}, &ok);  // hardening: no lower limit; k_A = 91, inside the range (100)
  EXPECT_TRUE(ok);
  // The vertex of k at |x| = −e1/(3 e3) = 0.5 mm inside the response: k* = 1 − e1²/(3 e3) = 0.05,
  // although k(A) = 1 at the largest swing.
  const double e3v = 1900.0 / 1.5e-3;
  EXPECT_NEAR(DecayAmplitudeStiffness::min_tangent_stiffness(-1900.0, e3v, 1e-3), 1 - 1900.0 * 1900.0 / (3 * e3v), 1e-12);
  EXPECT_NEAR(DecayAmplitudeStiffness::min_tangent_stiffness(-1900.0, e3v, 1e-3), 0.05, 1e-12);
  as_predict(times, base, {-1900.0, e3v}, &ok);
  EXPECT_FALSE(ok);
  EXPECT_NEAR(DecayAmplitudeStiffness::min_tangent_stiffness(-1900.0, e3v, 0.4e-3), 1 - 3.8 * 0.4 + 3 * e3v * 0.16e-6, 1e-12);
  const auto s = DecayAmplitudeStiffness::spec();
  ASSERT_EQ(s.parameters.size(), 2u);
  EXPECT_EQ(s.parameters[0].name, "e1");
  EXPECT_EQ(s.parameters[0].unit, "1/{y}");
  EXPECT_EQ(s.parameters[1].name, "e3");
  EXPECT_EQ(s.parameters[1].unit, "1/{y}^2");
  EXPECT_EQ(s.parameters[0].default_initial, 0.0);
  EXPECT_EQ(s.parameters[1].default_initial, 0.0);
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
  ASSERT_LT(at("amplitude_stiffness"), n);
  EXPECT_LT(at("second_mode"), at("amplitude_stiffness"));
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

namespace fitbench::models {
namespace {

Observations swing_of(const std::vector<double>& y) {
  Observations d;
  d.variables["t"] = std::vector<double>(y.size(), 0.0);
  d.variables["y"] = y;
  return d;
}

// The physical limits refine's guards apply (refine.h): a dead band as wide as the whole swing, a
// second mode larger than the first or decaying within two of its own periods.
TEST(DecayEffectCoulombFriction, ADeadBandAsWideAsTheSwingIsImplausible) {
  const Observations d = swing_of({0.5e-3, -0.8e-3, 1.0e-3, 0.2e-3});  // largest |y - offset| 1.1 mm about offset -0.1 mm
  const std::vector<double> base = {1e-3, 0.1, 54.0, 0.0, -0.1e-3};
  EXPECT_EQ(DecayCoulombFriction::implausible(base, {1.0e-3}, d), "");
  EXPECT_EQ(DecayCoulombFriction::implausible(base, {1.2e-3}, d),
            "its dead band (Delta = 0.0012) is not smaller than the response amplitude (0.0011, the largest |y - offset|)");
  ASSERT_TRUE(Registry::instance().find_effect("decay", "coulomb_friction")->implausible);
}

TEST(DecayEffectSecondMode, LargerThanTheFirstOrATransientIsImplausible) {
  const Observations d = swing_of({0.0});
  // First mode: x0 = 1 mm, v0 = -zeta omega x0: amplitude 1 mm at t = 0.
  const std::vector<double> base = {1e-3, 0.14, 54.0, -0.14 * 54.0 * 1e-3, 0.0};
  EXPECT_EQ(DecaySecondMode::implausible(base, {1e-4, 0.05, 6.3, 0.0}, d), "");
  EXPECT_EQ(DecaySecondMode::implausible(base, {2e-3, 0.05, 6.3, 0.0}, d),
            "its amplitude (A2 = 0.002) is larger than the first mode's at t = 0 (0.001)");
  EXPECT_EQ(DecaySecondMode::implausible(base, {1e-4, 0.48, 3.9, 0.0}, d),
            "it decays to 1/e within two of its own periods (zeta2 = 0.48 >= 0.079): a transient, not a mode");
  EXPECT_EQ(DecaySecondMode::implausible(base, {1e-4, 0.078, 6.3, 0.0}, d), "");
  EXPECT_TRUE(DecaySecondMode::spec().parameters[3].periodic);
  EXPECT_TRUE(Decay::spec().parameters[4].output_level);
}

}  // namespace
}  // namespace fitbench::models
