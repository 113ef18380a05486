// Measurement-noise models (core/noise.h): the AR innovations filter and its Jacobian, segments,
// the least-squares AR estimate, and the prediction-error fit of a ring-down under AR noise:
// recovery within the reported intervals, their coverage over seeds, the card's noise block.
#include "fitbench/core/noise.h"

#include <cmath>
#include <memory>
#include <numeric>
#include <sstream>

#include <ceres/cost_function.h>
#include <gtest/gtest.h>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/io/card.h"
#include "fitbench/sim/scenarios.h"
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

// The card's noise block: a rest window before the release gives a held AR model with a known
// innovation sigma, estimated from samples outside the fit's range; bad blocks name their field.
class NoiseCardTest : public testing_support::ScratchFolderTest {
 protected:
  // 300 samples at 1 kHz of AR(2) noise (mm), the ring-down released at t = 0.1 s.
  void write_record() {
    const std::vector<double> n = ar_series({0.5, 0.3}, 0.004, 900, 31);
    std::ostringstream csv;
    csv << "t_s,y_mm\n";
    for (std::size_t i = 0; i < 900; ++i) {
      const double t = 0.001 * static_cast<double>(i);
      const double tr = t - 0.1;
      const double y = tr < 0 ? 0.0 : std::exp(-0.14 * 54 * tr) * std::cos(54 * std::sqrt(1 - 0.0196) * tr);
      csv << t << "," << y + n[i] << "\n";
    }
    testing_support::write_bytes(dir_ / "ring.csv", csv.str());
  }
  io::Card card(const std::string& noise) {
    testing_support::write_bytes(dir_ / "ring.json", R"({"model": "decay", "columns": {"t": {"column": "t_s", "unit": "s"},
      "y": {"column": "y_mm", "unit": "mm", "sigma": 0.006}}, "range": {"t": [0.1, null]}, "noise": )" + noise + "}");
    return io::read_card((dir_ / "ring.json").string(), (dir_ / "ring.csv").string());
  }
  std::string error_of(const std::string& noise) {
    try {
      (void)core::load_dataset(card(noise), decay());
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  }
};

TEST_F(NoiseCardTest, RestWindowGivesAHeldArModelWithItsInnovationSigma) {
  write_record();
  const core::Dataset ds = core::load_dataset(card(R"({"model": "ar", "rest": [0, 0.099]})"), decay());
  EXPECT_EQ(ds.size(), 800u);  // the window: the rest samples are not fitted
  ASSERT_EQ(ds.noise.kind, core::NoiseKind::kAutoregressive);
  EXPECT_TRUE(ds.noise.fixed);
  ASSERT_TRUE(ds.noise.innovation_sigma.has_value());
  // 100 rest samples: the innovation sigma within ~3 standard errors (7% each) of 4 um.
  EXPECT_NEAR(*ds.noise.innovation_sigma, 4e-6, 0.25 * 4e-6);
  ASSERT_TRUE(ds.output_sigma.has_value());
  EXPECT_EQ(*ds.output_sigma, *ds.noise.innovation_sigma);  // the innovations' sigma weights the fit
  ASSERT_TRUE(ds.card_sigma.has_value());
  EXPECT_NEAR(*ds.card_sigma, 6e-6, 1e-18);
  EXPECT_NE(ds.noise.source.find("rest window [0, 0.099] s (100 samples)"), std::string::npos) << ds.noise.source;
  bool warned = false;
  for (const auto& w : ds.warnings) warned = warned || w.find("does not weight the fit") != std::string::npos;
  EXPECT_TRUE(warned);
  core::Dataset d = ds;
  const core::FitResult f = core::fit(decay(), d, core::make_parameter_table(decay(), d));
  ASSERT_TRUE(f.converged());
  ASSERT_TRUE(f.noise.has_value());
  EXPECT_TRUE(f.noise->innovation_sigma_known);
  EXPECT_TRUE(f.metrics.weighted);
  EXPECT_NEAR(value_of(f, "omega"), 54.0, 0.5);
}

TEST_F(NoiseCardTest, BadNoiseBlocksNameTheirField) {
  write_record();
  EXPECT_NE(error_of(R"({"model": "pink"})").find("noise.model: must be \"white\", \"ar\" or \"ambient_forcing\" (got \"pink\")"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"model": "white", "order": 2})").find("noise: the white noise model takes no other field"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"model": "ar", "order": 40})").find("noise.order: must be an integer from 0 to 32 (got 40)"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"model": "ar", "rest": [1, 0]})").find("noise.rest: must be [t0, t1] with t0 < t1"), std::string::npos);
  EXPECT_NE(error_of(R"({"model": "ar", "rest": [0, 0.005]})").find("noise.rest: only 6 samples of"), std::string::npos)
      << error_of(R"({"model": "ar", "rest": [0, 0.005]})");
  EXPECT_NE(error_of(R"({"model": "ar", "coefficients": [1.5]})").find("noise.coefficients: not a stationary AR model"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"model": "ar", "coefficients": [0.5], "order": 1})").find("noise.coefficients: a fixed AR model takes no"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"model": "ar", "sigma": 0.1})").find("noise.sigma: only a fixed AR model"), std::string::npos);
  EXPECT_NE(error_of(R"({"model": "ar", "colour": "pink"})").find("noise.colour: unknown field"), std::string::npos);
}

// Over 100 seeds of the shipped coloured-noise ring-downs (sim/scenarios.h: decay_105, AR(2) noise with
// lag-1 autocorrelation −0.5; decay_106, narrow-band AR(3)), fitted with AR noise of the simulated
// order: the 95% intervals of zeta and omega cover the truth in 90–98% of the runs (measured when
// written: decay_105 94 and 93 of 100, decay_106 93 and 94). The same records fitted as if the noise
// were white are printed beside them: 100 of 100 for both, because this noise (lag-1 −0.5) has little
// power at the ring-down's frequency and the white intervals are about 1.5 times too WIDE (decay_105:
// stderr of zeta 9.4e-5 white against 6.3e-5 under AR(2)). Noise with its power at low frequencies
// makes them too narrow instead: with AR(2) a = (0.5, 0.3) on the decay example (600 samples) the
// white intervals covered zeta in 56 and omega in 39 of 100 seeds, the AR(2) fit's in 89 and 91 (a
// shortfall of the conditional likelihood on that short, strongly coloured record: its first samples,
// where the ring-down is largest, enter with the truncated filter; not asserted here).
class NoiseStatisticalTest : public testing::TestWithParam<std::string> {};

TEST_P(NoiseStatisticalTest, IntervalsUnderArNoiseCoverTheTruth) {
  const sim::Scenario& scenario = *sim::find_scenario(GetParam());
  const std::size_t order = GetParam() == "decay_105" ? 2 : 3;
  int ar_zeta = 0, ar_omega = 0, white_zeta = 0, white_omega = 0, runs = 0;
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    core::Dataset ds = sim::in_memory_dataset(sim::simulate(scenario, 5000 + seed));
    ds.output_sigma.reset();  // the card's sigma is the marginal noise level, not a weight
    const core::ParameterTable table = core::make_parameter_table(decay(), ds);
    const core::FitResult white = core::fit(decay(), ds, table);
    ds.noise.kind = core::NoiseKind::kAutoregressive;
    ds.noise.ar.assign(order, 0.0);
    const core::FitResult f = core::fit(decay(), ds, table);
    ASSERT_TRUE(f.converged() && f.covariance_available) << "seed " << seed;
    ASSERT_TRUE(white.converged() && white.covariance_available) << "seed " << seed;
    const auto covers = [](const core::FitResult& r, const char* name, double truth) {
      const auto& e = estimate_of(r, name);
      return *e.ci95_low <= truth && truth <= *e.ci95_high;
    };
    ar_zeta += covers(f, "zeta", scenario.ring.zeta);
    ar_omega += covers(f, "omega", scenario.ring.omega);
    white_zeta += covers(white, "zeta", scenario.ring.zeta);
    white_omega += covers(white, "omega", scenario.ring.omega);
    ++runs;
  }
  std::printf("[ coverage ] %s: AR(%zu) fit: zeta %d/%d, omega %d/%d; white fit: zeta %d/%d, omega %d/%d\n",
              GetParam().c_str(), order, ar_zeta, runs, ar_omega, runs, white_zeta, runs, white_omega, runs);
  EXPECT_GE(ar_zeta, 90);
  EXPECT_LE(ar_zeta, 98);
  EXPECT_GE(ar_omega, 90);
  EXPECT_LE(ar_omega, 98);
}

INSTANTIATE_TEST_SUITE_P(ShippedNoise, NoiseStatisticalTest, testing::Values("decay_105", "decay_106"),
                         [](const testing::TestParamInfo<std::string>& info) { return info.param; });

}  // namespace
}  // namespace fitbench
