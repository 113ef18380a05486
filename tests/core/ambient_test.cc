// Ambient forcing (core/ambient.h): the discretisation against brute force, the filter against the
// exact Gaussian likelihood of the whole record, the exact null, the Jacobian against central
// differences, and fits of independently simulated ring-downs (with and without forcing) whose
// intervals and likelihood-ratio statistics behave as the theory says. The 50-seed tests
// (AmbientFitStatistical, about 2.5 s each in Release) run in the optimised build only, as every
// test named "Statistical" (tools/test.sh).
#include "fitbench/core/ambient.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>
#include <ceres/autodiff_cost_function.h>
#include <ceres/ceres.h>

#include "fitbench/models/model.h"
#include "fitbench/models/registry.h"

namespace fitbench {
namespace {

using core::AmbientInnovations;
using core::AmbientSummary;

// A damped-cosine residual defined for every ζ (unlike the decay model's √(1−ζ²)), for Jacobian
// checks at ζ = 1 and 1.5: r_i = A e^{−ζωt} cos(ωt + φ) + c − y_i, parameters (A, ζ, ω, φ, c).
struct ToyRing {
  std::vector<double> t, y;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    using std::cos;
    using std::exp;
    for (std::size_t i = 0; i < t.size(); ++i) {
      r[i] = p[0] * exp(-p[1] * p[2] * t[i]) * cos(p[2] * t[i] + p[3]) + p[4] - y[i];
    }
    return true;
  }
};

ceres::CostFunction* toy_cost(const std::vector<double>& t, const std::vector<double>& y) {
  return new ceres::AutoDiffCostFunction<ToyRing, ceres::DYNAMIC, 5>(new ToyRing{t, y}, static_cast<int>(t.size()));
}

// Irregular times: 1 kHz with a 7-sample gap, a repeated time stamp, then time going backwards
// (a new segment).
std::vector<double> irregular_times() {
  std::vector<double> t;
  for (int i = 0; i < 60; ++i) t.push_back(1e-3 * i);
  for (int i = 0; i < 40; ++i) t.push_back(1e-3 * (66 + i));
  t.push_back(t.back());
  for (int i = 0; i < 50; ++i) t.push_back(0.0105 + 1e-3 * i);
  return t;
}

std::vector<double> evaluate(const ceres::CostFunction& c, const std::vector<double>& p, std::vector<double>* jac) {
  std::vector<double> r(c.num_residuals());
  const double* blocks[1] = {p.data()};
  double* jp = nullptr;
  if (jac != nullptr) {
    jac->assign(static_cast<std::size_t>(c.num_residuals()) * p.size(), 0.0);
    jp = jac->data();
  }
  const bool ok = c.Evaluate(blocks, r.data(), jac != nullptr ? &jp : nullptr);
  EXPECT_TRUE(ok);
  return r;
}

// ---------------------------------------------------------------------------------------------
// Discretisation against brute force.

Eigen::Matrix2d continuous_a(double zeta, double omega) {
  Eigen::Matrix2d a;
  a << 0.0, 1.0, -omega * omega, -2.0 * zeta * omega;
  return a;
}

// exp(A dt) by scaling and squaring of its Taylor series, in long double.
Eigen::Matrix2d brute_expm(const Eigen::Matrix2d& a, double dt) {
  using M = Eigen::Matrix<long double, 2, 2>;
  M b = a.cast<long double>() * static_cast<long double>(dt);
  const long double norm = b.cwiseAbs().rowwise().sum().maxCoeff();
  int s = 0;
  while (norm / std::ldexp(1.0L, s) > 0.125L) ++s;
  b /= std::ldexp(1.0L, s);
  M sum = M::Identity(), term = M::Identity();
  for (int k = 1; k < 40; ++k) {
    term = term * b / static_cast<long double>(k);
    sum += term;
  }
  for (int k = 0; k < s; ++k) sum = sum * sum;
  return sum.cast<double>();
}

// Q_d by RK4 integration of the continuous Lyapunov equation Ṗ = AP + PAᵀ + q G Gᵀ from P(0) = 0.
Eigen::Matrix2d brute_qd(double zeta, double omega, double dt, double q) {
  const Eigen::Matrix2d a = continuous_a(zeta, omega);
  Eigen::Matrix2d gq = Eigen::Matrix2d::Zero();
  gq(1, 1) = q;
  const double rate = 2.0 * omega * std::max(1.0, zeta + std::sqrt(std::max(0.0, zeta * zeta - 1.0)));
  const int steps = std::max(200, static_cast<int>(std::ceil(dt * rate / 0.004)));
  const double h = dt / steps;
  auto f = [&](const Eigen::Matrix2d& p) -> Eigen::Matrix2d { return a * p + p * a.transpose() + gq; };
  Eigen::Matrix2d p = Eigen::Matrix2d::Zero();
  for (int k = 0; k < steps; ++k) {
    const Eigen::Matrix2d k1 = f(p), k2 = f(p + 0.5 * h * k1), k3 = f(p + 0.5 * h * k2), k4 = f(p + h * k3);
    p += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return p;
}

TEST(AmbientDiscretisation, MatchesMatrixExponentialAndLyapunovIntegration) {
  const double omega = 54.0, q = 3.0e-5;
  // ζ = 0.999909 and 1.000091 put u = (1 − ζ²)(ωΔt)² just inside and outside the series branch at Δt = 1 s.
  for (double zeta : {0.0, 0.14, 0.7, 0.999909, 1.0, 1.000091, 1.5, 5.0}) {
    for (double dt : {1e-3, 0.02, 0.3, 1.0}) {
      SCOPED_TRACE(testing::Message() << "zeta " << zeta << " dt " << dt);
      const core::OscillatorStep st = core::discretize_oscillator(zeta, omega, dt, q);
      const Eigen::Matrix2d phi = brute_expm(continuous_a(zeta, omega), dt);
      // Entries of different units: compare each against the scale of its row and column.
      const double sx = 1.0, sv = omega;
      for (int i = 0; i < 2; ++i) {
        for (int j = 0; j < 2; ++j) {
          const double scale = (i == 0 ? sx : sv) / (j == 0 ? sx : sv);
          EXPECT_NEAR(st.phi(i, j) / scale, phi(i, j) / scale, 1e-12) << i << j;
        }
      }
      const Eigen::Matrix2d qd = brute_qd(zeta, omega, dt, q);
      const double s11 = qd(0, 0), s22 = qd(1, 1), s12 = std::sqrt(s11 * s22);
      EXPECT_NEAR(st.q_d(0, 0) / s11, 1.0, 1e-9);
      EXPECT_NEAR(st.q_d(1, 1) / s22, 1.0, 1e-9);
      EXPECT_NEAR(st.q_d(0, 1) / s12, qd(0, 1) / s12, 1e-9);
      EXPECT_EQ(st.q_d(0, 1), st.q_d(1, 0));
    }
  }
}

TEST(AmbientDiscretisation, ContinuousThroughCriticalDamping) {
  const double omega = 54.0, dt = 0.05, q = 1.0;
  const core::OscillatorStep c = core::discretize_oscillator(1.0, omega, dt, q);
  for (double dz : {-1e-8, 1e-8}) {
    const core::OscillatorStep n = core::discretize_oscillator(1.0 + dz, omega, dt, q);
    // A change of 1e-8 in ζ moves every entry by at most ~1e-8 of its scale: no jump at ζ = 1.
    EXPECT_LT((n.phi - c.phi).cwiseAbs().maxCoeff(), 1e-7 * omega);
    EXPECT_LT(((n.q_d - c.q_d).array() / c.q_d.array().abs()).abs().maxCoeff(), 1e-7);
  }
  // Across the switch between series and closed form (|u| = 1 at ζ = √(1 − 1/(ωΔt)²)).
  const double theta = omega * dt, zs = std::sqrt(1.0 - 1.0 / (theta * theta));
  const core::OscillatorStep a = core::discretize_oscillator(zs * (1 - 1e-12), omega, dt, q);
  const core::OscillatorStep b = core::discretize_oscillator(zs * (1 + 1e-12), omega, dt, q);
  EXPECT_LT((a.phi - b.phi).cwiseAbs().maxCoeff(), 1e-10 * omega);
  EXPECT_LT(((a.q_d - b.q_d).array() / a.q_d.array().abs()).abs().maxCoeff(), 1e-10);
}

TEST(AmbientDiscretisation, StationaryVarianceOfTheDiscreteProcessIsQOver4ZetaOmegaCubed) {
  const double omega = 54.0, q = 2.0e-5;
  for (double zeta : {0.02, 0.14, 1.0, 1.5}) {
    for (double dt : {1e-3, 0.1}) {
      SCOPED_TRACE(testing::Message() << "zeta " << zeta << " dt " << dt);
      const core::OscillatorStep st = core::discretize_oscillator(zeta, omega, dt, q);
      // P = Φ P Φᵀ + Q_d solved as a linear system: (I − Φ⊗Φ) vec P = vec Q_d.
      Eigen::Matrix4d k = Eigen::Matrix4d::Identity();
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j)
          for (int a = 0; a < 2; ++a)
            for (int b = 0; b < 2; ++b) k(2 * i + a, 2 * j + b) -= st.phi(i, j) * st.phi(a, b);
      Eigen::Vector4d vq(st.q_d(0, 0), st.q_d(0, 1), st.q_d(1, 0), st.q_d(1, 1));
      const Eigen::Vector4d vp = k.fullPivLu().solve(vq);
      const double px = q / (4 * zeta * omega * omega * omega), pv = q / (4 * zeta * omega);
      EXPECT_NEAR(vp(0) / px, 1.0, 1e-9);
      EXPECT_NEAR(vp(3) / pv, 1.0, 1e-9);
      EXPECT_NEAR(vp(1) / std::sqrt(px * pv), 0.0, 1e-9);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The filter against the exact likelihood of the whole record.

// Unpivoted LDLᵀ of a symmetric positive definite Σ: Σ = L D Lᵀ, L unit lower triangular. The
// innovations of r are L⁻¹ r and their variances D (the prediction errors in time order).
void ldlt_innovations(const Eigen::MatrixXd& sigma, const Eigen::VectorXd& r, Eigen::VectorXd& e, Eigen::VectorXd& d) {
  const int n = static_cast<int>(r.size());
  Eigen::MatrixXd l = Eigen::MatrixXd::Identity(n, n);
  d.resize(n);
  for (int j = 0; j < n; ++j) {
    double s = sigma(j, j);
    for (int k = 0; k < j; ++k) s -= l(j, k) * l(j, k) * d(k);
    d(j) = s;
    for (int i = j + 1; i < n; ++i) {
      double v = sigma(i, j);
      for (int k = 0; k < j; ++k) v -= l(i, k) * l(j, k) * d(k);
      l(i, j) = v / d(j);
    }
  }
  e = l.triangularView<Eigen::UnitLower>().solve(r);
}

TEST(AmbientFilter, InnovationsEqualThoseOfTheFullCovarianceOfTheRecord) {
  const std::vector<double> t = irregular_times();
  const std::size_t n = t.size();
  const double zeta = 0.14, omega = 54.0, lambda = 40.0;
  // Units of σ² = 1: q = λ ω³. Covariance of x at the sample times, from the exact steps; segments
  // (time going backwards) are independent and start at rest.
  const double q = lambda * omega * omega * omega;
  std::vector<Eigen::Matrix2d> p(n);
  std::vector<int> segment(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (i == 0 || t[i] < t[i - 1]) {
      p[i].setZero();
      segment[i] = i == 0 ? 0 : segment[i - 1] + 1;
      continue;
    }
    segment[i] = segment[i - 1];
    const core::OscillatorStep st = core::discretize_oscillator(zeta, omega, t[i] - t[i - 1], q);
    p[i] = st.phi * p[i - 1] * st.phi.transpose() + st.q_d;
  }
  Eigen::MatrixXd sigma = Eigen::MatrixXd::Identity(n, n);
  for (std::size_t i = 0; i < n; ++i) {
    sigma(i, i) += p[i](0, 0);
    Eigen::Matrix2d prop = Eigen::Matrix2d::Identity();  // Φ(t_j, t_i)
    for (std::size_t j = i + 1; j < n && segment[j] == segment[i]; ++j) {
      prop = core::discretize_oscillator(zeta, omega, t[j] - t[j - 1], q).phi * prop;
      const double c = (prop * p[i])(0, 0);
      sigma(i, j) += c;
      sigma(j, i) += c;
    }
  }
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  Eigen::VectorXd r(n);
  for (std::size_t i = 0; i < n; ++i) r(i) = 3.0 * normal(rng);
  Eigen::VectorXd e_ref, d_ref;
  ldlt_innovations(sigma, r, e_ref, d_ref);

  const std::vector<double> rv(r.data(), r.data() + n);
  const AmbientInnovations f = core::ambient_filter(rv, t, zeta, omega, lambda);
  ASSERT_EQ(f.e.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_NEAR(f.e[i], e_ref(i), 1e-9 * (1 + std::abs(e_ref(i)))) << i;
    EXPECT_NEAR(f.s[i] / d_ref(i), 1.0, 1e-9) << i;
  }
  EXPECT_EQ(f.segment_starts, (std::vector<std::size_t>{0, 101}));
  EXPECT_DOUBLE_EQ(f.typical_dt_s, 1e-3);

  // −2 ln L with σ² concentrated out, from the full covariance, against n ln(Σρ²/n) of the cost.
  const double quad = r.dot(sigma.ldlt().solve(r));
  const double logdet = d_ref.array().log().sum();
  const double m2ll = n * std::log(quad / n) + logdet;
  // With A = 0 and c = 0 the inner residual is −y: feed r through y = −r.
  std::vector<double> y(n);
  for (std::size_t i = 0; i < n; ++i) y[i] = -r(i);
  std::unique_ptr<ceres::CostFunction> cost(core::make_ambient_forcing_cost(toy_cost(t, y), t, 1, 2));
  const std::vector<double> rho = evaluate(*cost, {0.0, zeta, omega, 0.0, 0.0, lambda}, nullptr);
  double ss = 0.0;
  for (double x : rho) ss += x * x;
  EXPECT_NEAR(n * std::log(ss / n), m2ll, 1e-8 * std::abs(m2ll));

  const AmbientSummary s = core::summarize_ambient(f);
  EXPECT_NEAR(s.sigma2, quad / n, 1e-9 * s.sigma2);
  EXPECT_NEAR(s.q, lambda * s.sigma2 * omega * omega * omega, 1e-12 * s.q);
  const std::vector<double> w = core::standardized_innovations(f);
  for (std::size_t i = 0; i < n; ++i) EXPECT_DOUBLE_EQ(w[i], f.e[i] / std::sqrt(f.s[i]));
}

TEST(AmbientFilter, SteadyStateVarianceIsTheLimitOfTheTimeVaryingOne) {
  std::vector<double> t(3000);
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = 1e-3 * i;
  const std::vector<double> r(t.size(), 0.0);
  for (double zeta : {0.14, 1.0, 1.5}) {
    const AmbientInnovations f = core::ambient_filter(r, t, zeta, 54.0, 25.0);
    const AmbientSummary s = core::summarize_ambient(f);
    EXPECT_TRUE(s.steady_state_converged);
    EXPECT_NEAR(s.steady_state_s / f.s.back(), 1.0, 1e-9);
    EXPECT_GT(s.steady_state_s, 1.0);
    EXPECT_EQ(f.s.front(), 1.0);  // zero initial covariance: the first sample is measurement noise only
  }
}

// ---------------------------------------------------------------------------------------------
// The cost: exact null, exact Jacobian, failures.

TEST(AmbientCost, AtTheNullTheResidualsAndJacobianAreTheInnerOnesExactly) {
  const std::vector<double> t = irregular_times();
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  std::vector<double> y(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) y[i] = 1e-3 * std::exp(-7.0 * t[i]) * std::cos(54 * t[i]) + 1e-5 * normal(rng);
  std::unique_ptr<ceres::CostFunction> inner(toy_cost(t, y));
  std::unique_ptr<ceres::CostFunction> cost(core::make_ambient_forcing_cost(toy_cost(t, y), t, 1, 2));
  ASSERT_EQ(cost->num_residuals(), static_cast<int>(t.size()));
  ASSERT_EQ(cost->parameter_block_sizes(), std::vector<int32_t>{6});
  const std::vector<double> theta = {1.1e-3, 0.13, 53.0, 0.2, 1e-6};
  std::vector<double> ji, ja;
  const std::vector<double> ri = evaluate(*inner, theta, &ji);
  std::vector<double> p = theta;
  p.push_back(0.0);
  const std::vector<double> ra = evaluate(*cost, p, &ja);
  const std::vector<double> ra_only = evaluate(*cost, p, nullptr);
  double lambda_column = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(ra[i], ri[i]) << i;
    EXPECT_EQ(ra_only[i], ri[i]) << i;
    for (std::size_t j = 0; j < 5; ++j) EXPECT_EQ(ja[i * 6 + j], ji[i * 5 + j]) << i << "," << j;
    lambda_column += std::abs(ja[i * 6 + 5]);
  }
  EXPECT_GT(lambda_column, 0.0);  // the score direction of the forcing exists at the null
}

// The filter as a linear map (AmbientLinearFilter): applied to the inner residuals it gives the
// cost's residuals, and applied to a column of the inner Jacobian of a parameter the filter does
// not depend on (A, phi, c of the toy ring: not zeta, omega) the cost's column, on irregular times
// with a gap, a repeated stamp and a new segment, under strong forcing.
TEST(AmbientLinearFilter, MapsResidualsAndEffectColumnsAsTheCostDoes) {
  const std::vector<double> t = irregular_times();
  std::mt19937_64 rng(17);
  std::normal_distribution<double> normal;
  std::vector<double> y(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) y[i] = 1e-3 * std::exp(-7.0 * t[i]) * std::cos(54 * t[i]) + 1e-5 * normal(rng);
  std::unique_ptr<ceres::CostFunction> inner(toy_cost(t, y));
  std::unique_ptr<ceres::CostFunction> cost(core::make_ambient_forcing_cost(toy_cost(t, y), t, 1, 2));
  const std::vector<double> theta = {1.1e-3, 0.13, 53.0, 0.2, 1e-6};
  std::vector<double> p = theta;
  p.push_back(40.0);
  std::vector<double> ji, ja;
  std::vector<double> r = evaluate(*inner, theta, &ji);
  const std::vector<double> rho = evaluate(*cost, p, &ja);
  const core::AmbientLinearFilter filter(t, theta[1], theta[2], p[5]);
  filter.apply(r);
  const std::size_t n = t.size();
  double scale = 0.0;
  for (double x : rho) scale = std::max(scale, std::abs(x));
  for (std::size_t i = 0; i < n; ++i) EXPECT_NEAR(r[i], rho[i], 1e-12 * scale) << i;
  for (std::size_t j : {0u, 3u, 4u}) {
    std::vector<double> column(n);
    for (std::size_t i = 0; i < n; ++i) column[i] = ji[i * 5 + j];
    filter.apply(column);
    double cs = 0.0;
    for (std::size_t i = 0; i < n; ++i) cs = std::max(cs, std::abs(ja[i * 6 + j]));
    for (std::size_t i = 0; i < n; ++i) EXPECT_NEAR(column[i], ja[i * 6 + j], 1e-12 * cs) << "column " << j << ", row " << i;
  }
  std::vector<double> wrong(n + 1, 0.0);
  EXPECT_THROW(filter.apply(wrong), std::invalid_argument);
  EXPECT_THROW(core::AmbientLinearFilter(t, 0.1, -1.0, 1.0), std::invalid_argument);
}

void expect_jacobian_matches_central_differences(double zeta) {
  SCOPED_TRACE(testing::Message() << "zeta " << zeta);
  const std::vector<double> t = irregular_times();
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  std::vector<double> y(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) y[i] = 1e-3 * std::exp(-zeta * 54 * t[i]) + 2e-5 * normal(rng);
  std::unique_ptr<ceres::CostFunction> cost(core::make_ambient_forcing_cost(toy_cost(t, y), t, 1, 2));
  const std::vector<double> p = {0.9e-3, zeta, 54.0, 0.3, 2e-6, 30.0};
  std::vector<double> jac;
  evaluate(*cost, p, &jac);
  const std::size_t n = t.size(), w = p.size();
  for (std::size_t j = 0; j < w; ++j) {
    const double h = 1e-6 * std::max(std::abs(p[j]), 1.0);
    std::vector<double> pp = p, pm = p;
    pp[j] += h;
    pm[j] -= h;
    const std::vector<double> rp = evaluate(*cost, pp, nullptr), rm = evaluate(*cost, pm, nullptr);
    double col = 0.0, err = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double fd = (rp[i] - rm[i]) / (2 * h);
      col = std::max(col, std::abs(jac[i * w + j]));
      err = std::max(err, std::abs(fd - jac[i * w + j]));
    }
    EXPECT_GT(col, 0.0) << "column " << j;
    EXPECT_LT(err, 1e-6 * col) << "column " << j << " max |J| " << col;
  }
}

TEST(AmbientCost, JacobianMatchesCentralDifferencesUnderdamped) { expect_jacobian_matches_central_differences(0.14); }
TEST(AmbientCost, JacobianMatchesCentralDifferencesCritical) { expect_jacobian_matches_central_differences(1.0); }
TEST(AmbientCost, JacobianMatchesCentralDifferencesOverdamped) { expect_jacobian_matches_central_differences(1.5); }

TEST(AmbientCost, JacobianIsContinuousThroughCriticalDamping) {
  const std::vector<double> t = irregular_times();
  std::vector<double> y(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) y[i] = 1e-4 * std::sin(30 * t[i]);
  std::unique_ptr<ceres::CostFunction> cost(core::make_ambient_forcing_cost(toy_cost(t, y), t, 1, 2));
  std::vector<double> j0, jm, jp;
  evaluate(*cost, {1e-3, 1.0, 54.0, 0.3, 0.0, 30.0}, &j0);
  evaluate(*cost, {1e-3, 1.0 - 1e-9, 54.0, 0.3, 0.0, 30.0}, &jm);
  evaluate(*cost, {1e-3, 1.0 + 1e-9, 54.0, 0.3, 0.0, 30.0}, &jp);
  double scale = 0.0, jump = 0.0;
  for (std::size_t k = 0; k < j0.size(); ++k) {
    scale = std::max(scale, std::abs(j0[k]));
    jump = std::max({jump, std::abs(jm[k] - j0[k]), std::abs(jp[k] - j0[k])});
  }
  EXPECT_LT(jump, 1e-6 * scale);
}

TEST(AmbientCost, RejectsBadInputsAndFailsWithoutThrowing) {
  const std::vector<double> t = {0.0, 1e-3, 2e-3};
  const std::vector<double> y = {0.0, 0.0, 0.0};
  EXPECT_THROW(core::make_ambient_forcing_cost(toy_cost(t, y), {0.0, 1e-3}, 1, 2), std::invalid_argument);
  EXPECT_THROW(core::make_ambient_forcing_cost(toy_cost(t, y), t, 2, 2), std::invalid_argument);
  EXPECT_THROW(core::make_ambient_forcing_cost(toy_cost(t, y), t, 1, 5), std::invalid_argument);
  EXPECT_THROW(core::make_ambient_forcing_cost(toy_cost(t, y), {0.0, NAN, 1.0}, 1, 2), std::invalid_argument);
  EXPECT_THROW(core::make_ambient_forcing_cost(nullptr, t, 1, 2), std::invalid_argument);
  std::unique_ptr<ceres::CostFunction> cost(core::make_ambient_forcing_cost(toy_cost(t, y), t, 1, 2));
  std::vector<double> r(3), jac(18);
  double* jp = jac.data();
  for (const std::vector<double>& p : {std::vector<double>{1, 0.1, -1.0, 0, 0, 1.0},
                                       std::vector<double>{1, 0.1, 54.0, 0, 0, NAN},
                                       std::vector<double>{1, 0.1, 54.0, 0, 0, -1e6}}) {
    const double* blocks[1] = {p.data()};
    EXPECT_FALSE(cost->Evaluate(blocks, r.data(), &jp));
    EXPECT_FALSE(cost->Evaluate(blocks, r.data(), nullptr));
  }
  std::unique_ptr<ceres::CostFunction> plain(toy_cost(t, y));
  EXPECT_THROW(core::ambient_innovations(*plain, t.data()), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Fits of simulated records.

constexpr double kZeta = 0.14, kOmega = 54.0, kY0 = 1e-3, kPhi = 0.3, kSigma = 2e-6;
constexpr int kSamples = 2000;
constexpr double kDt = 1e-3;

struct Record {
  std::vector<double> t, y;
};

// The test's own simulation, independent of the code under test: the ring-down of the decay model
// plus the stochastic equation of motion x'' + 2ζω x' + ω² x = w integrated from rest by
// semi-implicit Euler with 50 substeps per sample (force impulses √(q h) N(0,1)), plus white noise.
Record simulate(std::uint64_t seed, double q) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  Record rec;
  const double wd = kOmega * std::sqrt(1 - kZeta * kZeta);
  constexpr int kSub = 50;
  const double h = kDt / kSub, kick = std::sqrt(q * h);
  double x = 0.0, v = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    const double t = kDt * i;
    rec.t.push_back(t);
    rec.y.push_back(kY0 * std::exp(-kZeta * kOmega * t) * std::cos(wd * t + kPhi) + x + kSigma * normal(rng));
    for (int k = 0; k < kSub; ++k) {
      v += -(2 * kZeta * kOmega * v + kOmega * kOmega * x) * h + kick * normal(rng);
      x += v * h;
    }
  }
  return rec;
}

// The test's own ring-down residual r_i = y0 e^{−ζωt} cos(ω√(1−ζ²) t + φ) + c − y_i, parameters
// (y0, ζ, ω, φ, c): independent of the registry's decay model (whose parameterisation may change);
// the registry model is exercised once, below, through its own spec and initial guess.
struct RingDown {
  std::vector<double> t, y;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    using std::cos;
    using std::exp;
    using std::sqrt;
    const T wd = p[2] * sqrt(1.0 - p[1] * p[1]);
    for (std::size_t i = 0; i < t.size(); ++i) r[i] = p[0] * exp(-p[1] * p[2] * t[i]) * cos(wd * t[i] + p[3]) + p[4] - y[i];
    return true;
  }
};

ceres::CostFunction* decay_cost(const Record& rec) {
  return new ceres::AutoDiffCostFunction<RingDown, ceres::DYNAMIC, 5>(new RingDown{rec.t, rec.y},
                                                                       static_cast<int>(rec.t.size()));
}

struct FitOut {
  std::vector<double> p;
  double ss = 0.0;
  Eigen::MatrixXd cov;
  bool converged = false;
};

constexpr double kInf = std::numeric_limits<double>::infinity();

// Bounded Levenberg–Marquardt; covariance (Σρ²/(n−k)) (JᵀJ)⁻¹ at the optimum, as the fitting layer
// computes it for a fit without a card sigma.
FitOut solve(ceres::CostFunction* cost, std::vector<double> start, const std::vector<double>& lower,
             const std::vector<double>& upper) {
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  FitOut out;
  out.p = std::move(start);
  double* x = out.p.data();
  problem.AddResidualBlock(cost, nullptr, x);
  for (std::size_t k = 0; k < out.p.size(); ++k) {
    if (std::isfinite(lower[k])) problem.SetParameterLowerBound(x, static_cast<int>(k), lower[k]);
    if (std::isfinite(upper[k])) problem.SetParameterUpperBound(x, static_cast<int>(k), upper[k]);
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 200;
  so.function_tolerance = 1e-13;
  so.gradient_tolerance = 1e-13;
  so.parameter_tolerance = 1e-12;
  so.use_inner_iterations = false;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  std::vector<double> jac;
  const std::vector<double> r = evaluate(*cost, out.p, &jac);
  const std::size_t n = r.size(), k = out.p.size();
  for (double v : r) out.ss += v * v;
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> j(jac.data(), n, k);
  const Eigen::MatrixXd jtj = j.transpose() * j;
  out.cov = out.ss / static_cast<double>(n - k) * jtj.inverse();
  return out;
}

struct ForcedFit {
  FitOut white, ambient;
  AmbientSummary summary;
  double q_se = 0.0;
};

// The white-noise fit of the ring-down, then the ambient fit started from it at λ = 0.
ForcedFit fit_record(const Record& rec) {
  ForcedFit f;
  const std::vector<double> lower = {0.0, 0.0, 0.0, -kInf, -kInf, 0.0};
  const std::vector<double> upper = {kInf, 0.999, kInf, kInf, kInf, core::kAmbientLambdaUpper};
  std::unique_ptr<ceres::CostFunction> inner(decay_cost(rec));
  f.white = solve(inner.get(), {kY0 * 1.05, kZeta * 1.05, kOmega * 1.003, kPhi - 0.05, 0.0}, lower, upper);
  std::unique_ptr<ceres::CostFunction> amb(core::make_ambient_forcing_cost(decay_cost(rec), rec.t, 1, 2));
  std::vector<double> start = f.white.p;
  start.push_back(0.0);
  f.ambient = solve(amb.get(), start, lower, upper);
  f.summary = core::summarize_ambient(core::ambient_innovations(*amb, f.ambient.p.data()));
  Eigen::Matrix3d c;
  const int idx[3] = {1, 2, 5};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) c(a, b) = f.ambient.cov(idx[a], idx[b]);
  f.q_se = core::ambient_q_stderr(f.summary, c);
  return f;
}

// λ = 50: the forced response's stationary rms √(q/(4ζω³)) ≈ 19 µm, about 9σ.
constexpr double kLambdaTrue = 50.0;
const double kQTrue = kLambdaTrue * kSigma * kSigma * kOmega * kOmega * kOmega;

TEST(AmbientFit, RecoversTheForcingAndTheOscillatorOnASimulatedRecord) {
  const Record rec = simulate(20261213, kQTrue);
  const ForcedFit f = fit_record(rec);
  ASSERT_TRUE(f.ambient.converged);
  const double zse = std::sqrt(f.ambient.cov(1, 1)), wse = std::sqrt(f.ambient.cov(2, 2));
  std::printf("  forced record: zeta %.5f +- %.5f, omega %.4f +- %.4f, q %.4g +- %.3g (true %.4g), sigma %.3g (true %.3g),"
              " lambda %.3g; white-noise fit: zeta %.5f +- %.5f, omega %.4f +- %.4f\n",
              f.ambient.p[1], zse, f.ambient.p[2], wse, f.summary.q, f.q_se, kQTrue, std::sqrt(f.summary.sigma2), kSigma,
              f.ambient.p[5], f.white.p[1], std::sqrt(f.white.cov(1, 1)), f.white.p[2], std::sqrt(f.white.cov(2, 2)));
  EXPECT_LT(std::abs(f.summary.q - kQTrue), 1.96 * f.q_se);
  EXPECT_LT(std::abs(f.ambient.p[1] - kZeta), 1.96 * zse);
  EXPECT_LT(std::abs(f.ambient.p[2] - kOmega), 1.96 * wse);
  EXPECT_LT(f.q_se, 0.5 * f.summary.q);  // the forcing is determined, not just bounded
  EXPECT_NEAR(std::sqrt(f.summary.sigma2) / kSigma, 1.0, 0.15);
  // The likelihood ratio against the white-noise fit is overwhelming.
  EXPECT_GT(kSamples * std::log(f.white.ss / f.ambient.ss), 100.0);
  // The steady-state innovation variance exceeds the measurement noise (the forcing adds to it).
  EXPECT_GT(f.summary.steady_state_innovation_variance, f.summary.sigma2);
}

// Over 50 seeds the 95% Wald intervals (q from ambient_q_stderr, ζ and ω from the covariance)
// cover the truth at a plausible rate, and the standard error of q matches the spread of q̂.
// Measured with 200 seeds (1000..1199) while writing this test: q covered in 183/200 (91.5%; on the
// log scale 186/200), ζ's |z| rms 1.04. q̂ is biased low in this short record (mean −3.7%, z mean
// −0.45, misses 15 of 17 below): the maximum-likelihood bias of a variance parameter when the mean
// model's regressors (damped cosines at ω) share the forced response's band; a restricted
// (REML-type) likelihood would remove it. The white-noise fit's intervals for ζ cover in only
// about 1 of 5 seeds on the same data: they ignore the forcing.
TEST(AmbientFitStatistical, IntervalsForQCoverTheTruthOverFiftySeeds) {
  int q_cover = 0, z_cover = 0, w_cover = 0, z_cover_white = 0, converged = 0;
  constexpr int kSeeds = 50;
  double sum_q = 0.0, sum_q2 = 0.0, sum_se = 0.0;
  for (int s = 0; s < kSeeds; ++s) {
    const ForcedFit f = fit_record(simulate(1000 + s, kQTrue));
    converged += f.ambient.converged;
    q_cover += std::abs(f.summary.q - kQTrue) < 1.96 * f.q_se;
    z_cover += std::abs(f.ambient.p[1] - kZeta) < 1.96 * std::sqrt(f.ambient.cov(1, 1));
    w_cover += std::abs(f.ambient.p[2] - kOmega) < 1.96 * std::sqrt(f.ambient.cov(2, 2));
    z_cover_white += std::abs(f.white.p[1] - kZeta) < 1.96 * std::sqrt(f.white.cov(1, 1));
    sum_q += f.summary.q;
    sum_q2 += f.summary.q * f.summary.q;
    sum_se += f.q_se;
  }
  const double mean_q = sum_q / kSeeds;
  const double sd_q = std::sqrt((sum_q2 - kSeeds * mean_q * mean_q) / (kSeeds - 1));
  const double mean_se = sum_se / kSeeds;
  std::printf("  %d seeds: converged %d; 95%% intervals cover q %d, zeta %d, omega %d (white-noise fit: zeta %d);"
              " mean q %.4g (true %.4g), sd %.3g, mean stderr %.3g\n",
              kSeeds, converged, q_cover, z_cover, w_cover, z_cover_white, mean_q, kQTrue, sd_q, mean_se);
  EXPECT_EQ(converged, kSeeds);
  EXPECT_GE(q_cover, 43);  // 86%; 85–99% plausible (see above)
  EXPECT_GE(z_cover, 43);
  EXPECT_GE(w_cover, 43);
  EXPECT_LT(z_cover_white, 25);  // the white-noise intervals are far too narrow on forced data
  // The standard error is neither too small nor too large (the sd of 50 estimates is itself ±10%).
  EXPECT_GT(mean_se / sd_q, 0.75);
  EXPECT_LT(mean_se / sd_q, 1.33);
  EXPECT_NEAR(mean_q / kQTrue, 1.0, 0.1);
}

// Without forcing: λ̂ is at the bound (or within rounding of it) in most seeds and the likelihood
// ratio against the null exceeds the 95% point of the ½χ²₀ + ½χ²₁ mixture (2.71) in fewer than 10%.
// Measured with 200 seeds (5000..5199): λ̂ = 0 in 140 (70%, the mixture says 50%), mean LR 0.14
// (mixture 0.5), LR > 2.71 in 1 (0.5%, nominal 5%): in a 2000-sample ring-down the asymptotic
// mixture is conservative, for the same reason as q̂'s bias above (fitting the ring-down removes
// noise power near ω, so the forcing's score is negative more often than not).
TEST(AmbientFitStatistical, WithoutForcingTheParameterStaysAtTheNullAndTheLrTestHoldsItsLevel) {
  constexpr int kSeeds = 50;
  int at_zero = 0, exceed = 0;
  double max_lr = 0.0, max_lambda = 0.0;
  for (int s = 0; s < kSeeds; ++s) {
    const ForcedFit f = fit_record(simulate(5000 + s, 0.0));
    const double lr = kSamples * std::log(f.white.ss / f.ambient.ss);
    EXPECT_GE(lr, -1e-9);  // the ambient fit starts at the null optimum
    max_lr = std::max(max_lr, lr);
    max_lambda = std::max(max_lambda, f.ambient.p[5]);
    exceed += lr > 2.71;
    at_zero += f.ambient.p[5] < 1e-9;
  }
  std::printf("  %d seeds without forcing: lambda at 0 in %d, LR > 2.71 in %d, max LR %.3g, max lambda %.3g\n", kSeeds,
              at_zero, exceed, max_lr, max_lambda);
  EXPECT_LE(exceed, 5);
  EXPECT_GE(at_zero, 15);
  EXPECT_LT(max_lambda, 0.2 * kLambdaTrue);  // "near 0": far below the forced records' λ
}

// The registry's decay model wrapped as the fitting layer will do it: ζ and ω found by name, the
// start from the model's own data-driven guess. Same record as above; same optimum as the test's
// own ring-down parameterisation (both are the damped free response plus an offset).
TEST(AmbientFit, WrapsTheRegistryDecayModel) {
  const models::Model* m = models::Registry::instance().find("decay");
  ASSERT_NE(m, nullptr);
  const auto& ps = m->spec.parameters;
  int zi = -1, oi = -1;
  for (std::size_t k = 0; k < ps.size(); ++k) {
    if (ps[k].name == "zeta") zi = static_cast<int>(k);
    if (ps[k].name == "omega") oi = static_cast<int>(k);
  }
  ASSERT_GE(zi, 0);
  ASSERT_GE(oi, 0);
  const Record rec = simulate(20261213, kQTrue);
  models::Observations obs;
  obs.variables["t"] = rec.t;
  obs.variables["y"] = rec.y;
  obs.units["t"] = "s";
  obs.units["y"] = "m";
  std::vector<double> start;
  if (m->initial_guess) start = m->initial_guess(obs);
  ASSERT_EQ(start.size(), ps.size()) << "the decay model found no start on a clear ring-down";
  std::vector<double> lower, upper;
  for (const auto& p : ps) {
    lower.push_back(p.lower);
    upper.push_back(p.upper);
  }
  std::unique_ptr<ceres::CostFunction> inner(m->make_batch_cost(obs));
  const FitOut white = solve(inner.get(), start, lower, upper);
  lower.push_back(0.0);
  upper.push_back(core::kAmbientLambdaUpper);
  std::unique_ptr<ceres::CostFunction> amb(core::make_ambient_forcing_cost(m->make_batch_cost(obs), rec.t, zi, oi));
  std::vector<double> p0 = white.p;
  p0.push_back(0.0);
  const FitOut fit = solve(amb.get(), p0, lower, upper);
  ASSERT_TRUE(fit.converged);
  const AmbientSummary s = core::summarize_ambient(core::ambient_innovations(*amb, fit.p.data()));
  Eigen::Matrix3d c;
  const int idx[3] = {zi, oi, static_cast<int>(ps.size())};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) c(a, b) = fit.cov(idx[a], idx[b]);
  const double q_se = core::ambient_q_stderr(s, c);
  EXPECT_LT(std::abs(s.q - kQTrue), 1.96 * q_se);
  EXPECT_LT(std::abs(fit.p[zi] - kZeta), 1.96 * std::sqrt(c(0, 0)));
  EXPECT_LT(std::abs(fit.p[oi] - kOmega), 1.96 * std::sqrt(c(1, 1)));
  const ForcedFit own = fit_record(rec);
  EXPECT_NEAR(fit.ss / own.ambient.ss, 1.0, 1e-6);
  EXPECT_NEAR(s.q / own.summary.q, 1.0, 1e-3);
  EXPECT_NEAR(fit.p[zi] / own.ambient.p[1], 1.0, 1e-4);
  EXPECT_NEAR(std::sqrt(c(0, 0)) / std::sqrt(own.ambient.cov(1, 1)), 1.0, 1e-2);
}

}  // namespace
}  // namespace fitbench
