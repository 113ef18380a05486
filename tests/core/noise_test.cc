// Measurement-noise models (core/noise.h): the AR innovations filter and its Jacobian, segments,
// the least-squares AR estimate, and the prediction-error fit of a ring-down under AR noise:
// recovery within the reported intervals, their coverage over seeds, the card's noise block.
#include "fitbench/core/noise.h"

#include <cmath>
#include <memory>
#include <numeric>

#include <ceres/cost_function.h>
#include <gtest/gtest.h>

#include "fitbench/core/fit.h"
#include "fitbench/core/synth.h"
#include "fitbench/errors.h"

#include "../support/example_data.h"

namespace fitbench {
namespace {

const models::Model& decay() { return testing_support::model("decay"); }

// A stationary AR(p) series of length n with innovation std. dev. `sigma` (burn-in of 2000 samples).
std::vector<double> ar_series(const std::vector<double>& a, double sigma, std::size_t n, std::uint64_t seed) {
  core::NormalSource g(seed);
  const std::size_t burn = 2000;
  std::vector<double> x(n + burn, 0.0);
  for (std::size_t t = 0; t < x.size(); ++t) {
    double v = sigma * g.next();
    for (std::size_t j = 1; j <= a.size() && j <= t; ++j) v += a[j - 1] * x[t - j];
    x[t] = v;
  }
  return std::vector<double>(x.begin() + static_cast<std::ptrdiff_t>(burn), x.end());
}

// The decay example (600 samples at 1 kHz, zeta 0.14, omega 54 rad/s) plus AR noise.
core::Dataset ringdown_with_ar_noise(const std::vector<double>& a, double sigma, std::uint64_t seed) {
  core::Dataset ds = testing_support::example_dataset(decay(), 0.0, 1, false);
  auto& y = ds.data.variables.at("y");
  const std::vector<double> n = ar_series(a, sigma, y.size(), seed);
  for (std::size_t i = 0; i < y.size(); ++i) y[i] += n[i];
  return ds;
}

double value_of(const core::FitResult& f, const std::string& name) {
  for (const auto& e : f.parameters) {
    if (e.parameter.name == name) return e.parameter.value;
  }
  ADD_FAILURE() << "no parameter " << name;
  return 0.0;
}

const core::ParameterEstimate& estimate_of(const core::FitResult& f, const std::string& name) {
  for (const auto& e : f.parameters) {
    if (e.parameter.name == name) return e;
  }
  throw std::runtime_error("no parameter " + name);
}

// An inner cost for the filter tests: r_i = θ0 + θ1 t_i + sin(θ2 t_i) (three parameters, one block).
class TestCost final : public ceres::CostFunction {
 public:
  explicit TestCost(std::vector<double> t) : t_(std::move(t)) {
    set_num_residuals(static_cast<int>(t_.size()));
    mutable_parameter_block_sizes()->push_back(3);
  }
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    for (std::size_t i = 0; i < t_.size(); ++i) {
      r[i] = p[0][0] + p[0][1] * t_[i] + std::sin(p[0][2] * t_[i]);
      if (J && J[0]) {
        J[0][i * 3 + 0] = 1.0;
        J[0][i * 3 + 1] = t_[i];
        J[0][i * 3 + 2] = t_[i] * std::cos(p[0][2] * t_[i]);
      }
    }
    return true;
  }

 private:
  std::vector<double> t_;
};

TEST(NoiseTest, SegmentsRestartWhereTheRecordIsNotOneSampleApart) {
  const std::vector<double> t = {0.0, 0.1, 0.2, 0.3, 0.7, 0.8, 0.9, 0.0, 0.1, 0.2};
  EXPECT_EQ(core::record_segments(t), (std::vector<std::size_t>{0, 4, 7}));
  EXPECT_EQ(core::record_segments({0.0, 0.001, 0.002}), (std::vector<std::size_t>{0}));
  EXPECT_TRUE(core::record_segments({}).empty());
}

TEST(NoiseTest, InnovationsAreTheResidualsFilteredByTheArPolynomialWithinEachSegment) {
  const std::vector<double> t = {0.0, 0.1, 0.2, 0.3, 0.4, 0.9, 1.0, 1.1};
  const std::vector<double> a = {0.5, -0.25};
  std::unique_ptr<ceres::CostFunction> cost(core::make_ar_cost_fixed(new TestCost(t), core::record_segments(t), a));
  const double theta[] = {0.3, -0.7, 2.0};
  const double* blocks[] = {theta};
  std::vector<double> e(t.size()), r(t.size());
  ASSERT_TRUE(cost->Evaluate(blocks, e.data(), nullptr));
  for (std::size_t i = 0; i < t.size(); ++i) r[i] = theta[0] + theta[1] * t[i] + std::sin(theta[2] * t[i]);
  // Segment 1 (rows 0..4): truncated at its start; segment 2 (rows 5..7) starts again.
  EXPECT_DOUBLE_EQ(e[0], r[0]);
  EXPECT_DOUBLE_EQ(e[1], r[1] - 0.5 * r[0]);
  EXPECT_DOUBLE_EQ(e[2], r[2] - 0.5 * r[1] + 0.25 * r[0]);
  EXPECT_DOUBLE_EQ(e[4], r[4] - 0.5 * r[3] + 0.25 * r[2]);
  EXPECT_DOUBLE_EQ(e[5], r[5]);
  EXPECT_DOUBLE_EQ(e[6], r[6] - 0.5 * r[5]);
  EXPECT_DOUBLE_EQ(e[7], r[7] - 0.5 * r[6] + 0.25 * r[5]);
  std::vector<double> filtered = r;
  core::NoiseModel noise;
  noise.kind = core::NoiseKind::kAutoregressive;
  noise.ar = a;
  core::apply_innovations_filter(noise, t, filtered);
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_DOUBLE_EQ(filtered[i], e[i]) << i;
}

TEST(NoiseTest, JacobianOfTheFreeCoefficientCostMatchesCentralDifferences) {
  std::vector<double> t(40);
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = 0.05 * static_cast<double>(i);
  std::unique_ptr<ceres::CostFunction> cost(core::make_ar_cost(new TestCost(t), core::record_segments(t), 3));
  ASSERT_EQ(cost->parameter_block_sizes(), (std::vector<int>{6}));
  std::vector<double> q = {0.3, -0.7, 2.0, 0.4, -0.3, 0.1};
  const std::size_t n = t.size();
  std::vector<double> r(n), J(n * 6);
  const double* blocks[] = {q.data()};
  double* jac[] = {J.data()};
  ASSERT_TRUE(cost->Evaluate(blocks, r.data(), jac));
  for (std::size_t k = 0; k < 6; ++k) {
    std::vector<double> up = q, down = q, ru(n), rd(n);
    const double h = 1e-6;
    up[k] += h;
    down[k] -= h;
    const double* bu[] = {up.data()};
    const double* bd[] = {down.data()};
    ASSERT_TRUE(cost->Evaluate(bu, ru.data(), nullptr));
    ASSERT_TRUE(cost->Evaluate(bd, rd.data(), nullptr));
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_NEAR(J[i * 6 + k], (ru[i] - rd[i]) / (2 * h), 1e-7 * (1.0 + std::abs(J[i * 6 + k]))) << "row " << i << " col " << k;
    }
  }
}

TEST(NoiseTest, LeastSquaresArEstimateRecoversTheOrderAndCoefficients) {
  const std::vector<double> a = {0.5, 0.3};
  const std::vector<double> x = ar_series(a, 1.5, 4000, 11);
  const core::ArEstimate e = core::estimate_ar(x, 8);
  ASSERT_EQ(e.ar.size(), 2u);
  // Standard errors of AR(2) coefficients: √((1 − a2²)/n) ≈ 0.015 for n = 4000.
  EXPECT_NEAR(e.ar[0], 0.5, 0.05);
  EXPECT_NEAR(e.ar[1], 0.3, 0.05);
  EXPECT_NEAR(e.innovation_sigma, 1.5, 1.5 * 0.04);
  EXPECT_TRUE(e.stationary);
  const core::ArEstimate white = core::estimate_ar(ar_series({}, 2.0, 3000, 12), 8);
  EXPECT_TRUE(white.ar.empty());
  EXPECT_NEAR(white.innovation_sigma, 2.0, 0.1);
}

TEST(NoiseTest, RootModulusAndCoefficientBounds) {
  EXPECT_NEAR(core::ar_root_modulus({0.5}), 0.5, 1e-12);
  EXPECT_NEAR(core::ar_root_modulus({0.0, -0.81}), 0.9, 1e-12);  // z² + 0.81: |z| = 0.9
  EXPECT_GT(core::ar_root_modulus({1.2}), 1.0);
  EXPECT_EQ(core::ar_coefficient_bound(3, 1), 3.0);
  EXPECT_EQ(core::ar_coefficient_bound(3, 2), 3.0);
  EXPECT_EQ(core::ar_coefficient_bound(4, 2), 6.0);
  EXPECT_EQ(core::ar_coefficient_bound(4, 4), 1.0);
}

// The prediction-error fit: model and AR coefficients together, the intervals from the joint covariance.
TEST(NoiseTest, RingDownUnderArNoiseRecoversModelAndNoiseWithinTheirIntervals) {
  const std::vector<double> a = {0.5, 0.3};
  const double sigma = 4e-6;  // m, innovation std. dev.
  core::Dataset ds = ringdown_with_ar_noise(a, sigma, 21);
  ds.noise.kind = core::NoiseKind::kAutoregressive;
  ds.noise.ar = {0.0, 0.0};
  const core::ParameterTable table = core::make_parameter_table(decay(), ds);
  const core::FitResult f = core::fit(decay(), ds, table);
  ASSERT_TRUE(f.converged()) << f.solver_message;
  ASSERT_TRUE(f.noise.has_value());
  ASSERT_TRUE(f.covariance_available) << f.covariance_message;
  EXPECT_EQ(f.noise->model.order(), 2u);
  EXPECT_EQ(f.parameters.size(), decay().num_parameters());  // the coefficients are not model parameters
  EXPECT_EQ(f.free_names.size(), static_cast<std::size_t>(f.covariance.rows()));
  for (const char* name : {"zeta", "omega"}) {
    const auto& e = estimate_of(f, name);
    const double truth = std::string(name) == "zeta" ? 0.14 : 54.0;
    EXPECT_LE(*e.ci95_low, truth) << name;
    EXPECT_GE(*e.ci95_high, truth) << name;
  }
  for (std::size_t j = 0; j < 2; ++j) {
    const auto& c = f.noise->coefficients[j];
    ASSERT_TRUE(c.ci95_low && c.ci95_high);
    EXPECT_LE(*c.ci95_low, a[j]) << c.parameter.name;
    EXPECT_GE(*c.ci95_high, a[j]) << c.parameter.name;
  }
  EXPECT_NEAR(f.noise->innovation_sigma, sigma, 0.15 * sigma);
  EXPECT_FALSE(f.noise->innovation_sigma_known);
  EXPECT_LT(f.noise->root_modulus, 1.0);
  // The innovations are white, the residuals are not; rmse is the residuals', larger than the innovations'.
  ASSERT_TRUE(f.diagnostics.has_value());
  EXPECT_GT(f.diagnostics->ljung_box.p_value, 0.001);
  ASSERT_EQ(f.innovations.size(), ds.size());
  EXPECT_GT(f.metrics.rmse, f.noise->innovation_rmse);
  // JSON: the noise block with its coefficients and the innovation sigma with its unit.
  const auto j = f.to_json();
  EXPECT_EQ(j["noise"]["model"], "ar");
  EXPECT_EQ(j["noise"]["order"], 2);
  EXPECT_TRUE(j["noise"]["coefficients"].contains("ar1"));
  EXPECT_EQ(j["noise"]["innovation_sigma"]["unit"], "m");
  EXPECT_NE(f.report().find("Noise model AR(2)"), std::string::npos);
}

TEST(NoiseTest, OrderByBicFindsTheSimulatedOrder) {
  core::Dataset ds = ringdown_with_ar_noise({0.5, 0.3}, 4e-6, 22);
  ds.noise.kind = core::NoiseKind::kAutoregressive;
  ds.noise.choose_order_up_to = 6;
  ds.noise.source = "test";
  const core::ParameterTable table = core::make_parameter_table(decay(), ds);
  const core::FitResult f = core::fit(decay(), ds, table);
  ASSERT_TRUE(f.converged());
  ASSERT_TRUE(f.noise.has_value());
  EXPECT_EQ(f.noise->model.order(), 2u) << f.noise->model.source;
  EXPECT_NE(f.noise->model.source.find("prefers AR(2) over 1..6; joint fits, BIC by order 1: "), std::string::npos)
      << f.noise->model.source;
}

TEST(NoiseTest, ArNoiseOnAModelThatIsNotATimeSeriesIsAnInputError) {
  core::Dataset ds = testing_support::example_dataset(testing_support::model("drag"), 1e-5, 3, true);
  ds.noise.kind = core::NoiseKind::kAutoregressive;
  ds.noise.ar = {0.3};
  const core::ParameterTable table = core::make_parameter_table(testing_support::model("drag"), ds);
  try {
    (void)core::fit(testing_support::model("drag"), ds, table);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("an AR noise model needs a time series (model drag is not one)"), std::string::npos)
        << e.what();
  }
}

// Over 100 seeds: the 95% intervals of zeta and omega under the fitted AR(2) noise cover the truth
// in 90–98% of the runs. The same data fitted as if the noise were white (the intervals from the
// residual variance) cover far less often: this noise has most of its power at low frequencies,
// where the ring-down's parameters are decided (the shortfall is printed; measured when written:
// AR 95/95 and white 67/66 of 100 for zeta/omega).
TEST(NoiseStatisticalTest, IntervalsUnderArNoiseCoverTheTruth) {
  const std::vector<double> a = {0.5, 0.3};
  int ar_zeta = 0, ar_omega = 0, white_zeta = 0, white_omega = 0, runs = 0;
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    core::Dataset ds = ringdown_with_ar_noise(a, 4e-6, 1000 + seed);
    const core::ParameterTable table = core::make_parameter_table(decay(), ds);
    const core::FitResult white = core::fit(decay(), ds, table);
    ds.noise.kind = core::NoiseKind::kAutoregressive;
    ds.noise.ar = {0.0, 0.0};
    const core::FitResult f = core::fit(decay(), ds, table);
    ASSERT_TRUE(f.converged() && f.covariance_available) << "seed " << seed;
    ASSERT_TRUE(white.converged() && white.covariance_available) << "seed " << seed;
    const auto covers = [](const core::FitResult& r, const char* name, double truth) {
      const auto& e = estimate_of(r, name);
      return *e.ci95_low <= truth && truth <= *e.ci95_high;
    };
    ar_zeta += covers(f, "zeta", 0.14);
    ar_omega += covers(f, "omega", 54.0);
    white_zeta += covers(white, "zeta", 0.14);
    white_omega += covers(white, "omega", 54.0);
    ++runs;
  }
  std::printf("[ coverage ] AR(2) fit: zeta %d/%d, omega %d/%d; white fit: zeta %d/%d, omega %d/%d\n", ar_zeta, runs,
              ar_omega, runs, white_zeta, runs, white_omega, runs);
  EXPECT_GE(ar_zeta, 90);
  EXPECT_LE(ar_zeta, 98);
  EXPECT_GE(ar_omega, 90);
  EXPECT_LE(ar_omega, 98);
  EXPECT_LT(white_zeta, 85);  // the shortfall the noise model removes
}

}  // namespace
}  // namespace fitbench
