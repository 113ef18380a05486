// The local fit: interval coverage over seeded trials, identifiability, bounds, status.
#include "fitbench/core/fit.h"

#include <cmath>
#include <memory>

#include <Eigen/LU>  // inverse()
#include <ceres/cost_function.h>
#include <gtest/gtest.h>

#include "fitbench/core/synth.h"
#include "fitbench/models/registry.h"

#include "../support/example_data.h"

namespace fitbench::core {
namespace {

using testing_support::model;

// The model's example grid with seeded noise (tests/support/example_data.h).
Dataset noisy_example(const models::Model& m, double sigma, std::uint64_t seed, bool tell_sigma,
                      const std::vector<double>& truth) {
  return testing_support::example_dataset(m, sigma, seed, tell_sigma, truth);
}

ParameterTable table_from_guess(const models::Model& m, Dataset& ds) {
  ds.card.path = "(memory)";
  ds.card.data_path = "(memory)";
  return make_parameter_table(m, ds);
}

struct CoverageCase {
  std::string model;
  double sigma;
  bool tell_sigma;
};

void PrintTo(const CoverageCase& c, std::ostream* os) {
  *os << c.model << " sigma " << c.sigma << (c.tell_sigma ? " (known)" : " (estimated)");
}

class Coverage : public testing::TestWithParam<CoverageCase> {};

// 95% intervals must cover the truth in 90–98% of 200 seeded trials, for every parameter.
TEST_P(Coverage, NinetyFivePercentIntervalsCoverTheTruth) {
  const auto& c = GetParam();
  const auto& m = model(c.model);
  const auto truth = m.spec.example.parameters;
  constexpr int kTrials = 200;
  std::vector<int> covered(truth.size(), 0);
  for (int trial = 0; trial < kTrials; ++trial) {
    Dataset ds = noisy_example(m, c.sigma, 1000 + static_cast<std::uint64_t>(trial), c.tell_sigma, truth);
    const FitResult r = fit(m, ds, table_from_guess(m, ds));
    ASSERT_TRUE(r.converged()) << "trial " << trial << ": " << r.solver_message;
    ASSERT_TRUE(r.covariance_available) << "trial " << trial << ": " << r.covariance_message;
    for (std::size_t k = 0; k < truth.size(); ++k) {
      const auto& e = r.parameters[k];
      if (*e.ci95_low <= truth[k] && truth[k] <= *e.ci95_high) ++covered[k];
    }
  }
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const double fraction = covered[k] / static_cast<double>(kTrials);
    EXPECT_GE(fraction, 0.90) << m.spec.parameters[k].name;
    EXPECT_LE(fraction, 0.98) << m.spec.parameters[k].name;
  }
}

INSTANTIATE_TEST_SUITE_P(Models, Coverage,
                         testing::Values(CoverageCase{"drag", 1e-4, true}, CoverageCase{"drag", 1e-4, false},
                                         CoverageCase{"decay", 5e-6, true}, CoverageCase{"decay", 5e-6, false}),
                         [](const testing::TestParamInfo<CoverageCase>& info) {
                           return info.param.model + (info.param.tell_sigma ? "_known_sigma" : "_scaled_covariance");
                         });

TEST(Fit, StatisticsFollowTheirDefinitions) {
  const auto& m = model("drag");
  Dataset ds = noisy_example(m, 1e-4, 5, false, m.spec.example.parameters);
  const FitResult r = fit(m, ds, table_from_guess(m, ds));
  ASSERT_TRUE(r.converged());
  double ssr = 0.0;
  for (double e : r.residuals) ssr += e * e;
  const double n = 12, k = 1;
  EXPECT_DOUBLE_EQ(r.metrics.ssr, ssr);
  EXPECT_DOUBLE_EQ(r.metrics.rmse, std::sqrt(ssr / n));
  EXPECT_EQ(r.metrics.dof, 11u);
  EXPECT_DOUBLE_EQ(r.metrics.reduced_chi2, ssr / 11);
  EXPECT_NEAR(r.metrics.aicc, n * std::log(ssr / n) + 2 * k + 2 * k * (k + 1) / (n - k - 1), 1e-9);
  EXPECT_NEAR(r.metrics.bic, n * std::log(ssr / n) + k * std::log(n), 1e-9);
  // With the sigma known, −2 ln L is chi² (up to a constant).
  Dataset known = noisy_example(m, 1e-4, 5, true, m.spec.example.parameters);
  const FitResult rk = fit(m, known, table_from_guess(m, known));
  ASSERT_TRUE(rk.converged());
  EXPECT_NEAR(rk.metrics.aicc, rk.metrics.chi2 + 2 * k + 2 * k * (k + 1) / (n - k - 1), 1e-9);
  EXPECT_NEAR(rk.metrics.bic, rk.metrics.chi2 + k * std::log(n), 1e-9);
  EXPECT_NEAR(rk.metrics.chi2, rk.metrics.ssr / 1e-8, 1e-9 * rk.metrics.chi2);
  // One linear parameter: the covariance has the closed form s² / Σ q².
  const auto& U = ds.data.variable("U");
  double sq = 0.0;
  for (double u : U) sq += std::pow(0.5 * 1000 * 218e-4 * u * u, 2);
  EXPECT_NEAR(*r.parameters[0].stderr_value, std::sqrt(ssr / 11 / sq), 1e-9 * std::sqrt(ssr / 11 / sq));
  EXPECT_EQ(r.output_unit, "N");
}

TEST(Fit, ReportsNonIdentifiableParametersInsteadOfNumbers) {
  // With the initial displacement and velocity fixed at zero (no motion), damping and frequency have
  // no effect on the prediction.
  const auto& m = model("decay");
  Dataset ds = noisy_example(m, 5e-6, 3, true, m.spec.example.parameters);
  ParameterTable table = table_from_guess(m, ds);
  for (std::size_t k : {0u, 3u}) {  // x0, v0
    table[k].fixed = true;
    table[k].initial = table[k].value = 0.0;
  }
  const FitResult r = fit(m, ds, table);
  EXPECT_FALSE(r.covariance_available);
  EXPECT_EQ(r.not_identifiable, (std::vector<std::string>{"zeta", "omega"}));
  for (const auto& e : r.parameters) EXPECT_FALSE(e.stderr_value.has_value()) << e.parameter.name;
  EXPECT_NE(r.covariance_message.find("not identifiable from these data: zeta, omega"), std::string::npos)
      << r.covariance_message;
  const auto j = r.to_json();
  EXPECT_TRUE(j["parameters"]["zeta"]["stderr"].is_null());
  EXPECT_TRUE(j["covariance"]["correlation"].is_null());
}

TEST(Fit, FixedParameterStaysAtItsValue) {
  const auto& m = model("decay");
  Dataset ds = noisy_example(m, 5e-6, 4, true, m.spec.example.parameters);
  ParameterTable table = table_from_guess(m, ds);
  table[4].fixed = true;  // offset
  table[4].initial = table[4].value = 0.0;
  const FitResult r = fit(m, ds, table);
  ASSERT_TRUE(r.converged());
  EXPECT_EQ(r.parameters[4].parameter.value, 0.0);
  EXPECT_FALSE(r.parameters[4].stderr_value.has_value());
  EXPECT_EQ(r.free_names, (std::vector<std::string>{"x0", "zeta", "omega", "v0"}));
  EXPECT_EQ(r.metrics.k, 4u);
}

TEST(Fit, ParameterAtABoundIsFlagged) {
  // Truth C_D = 0.12 but the card allows at most 0.1.
  const auto& m = model("drag");
  Dataset ds = noisy_example(m, 1e-5, 9, true, m.spec.example.parameters);
  ParameterTable table = table_from_guess(m, ds);
  table[0].upper = 0.1;
  table[0].initial = table[0].value = 0.05;
  const FitResult r = fit(m, ds, table);
  EXPECT_TRUE(r.parameters[0].at_bound);
  EXPECT_DOUBLE_EQ(r.parameters[0].parameter.value, 0.1);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.back().find("parameter C_D ended at a bound"), std::string::npos);
}

TEST(Fit, IterationBudgetExhaustedIsNotConverged) {
  const auto& m = model("decay");
  Dataset ds = noisy_example(m, 5e-6, 4, true, m.spec.example.parameters);
  ParameterTable table = table_from_guess(m, ds);
  table[2].initial = table[2].value = 50.0;  // omega off by 8 %
  FitOptions options;
  options.max_iterations = 1;
  const FitResult r = fit(m, ds, table, options);
  EXPECT_EQ(r.status, FitStatus::kNotConverged);
  EXPECT_FALSE(r.converged());
  EXPECT_EQ(r.to_json()["status"], "not_converged");
  EXPECT_FALSE(r.solver_message.empty());
}

TEST(Fit, DerivedUncertaintyFollowsTheDeltaMethod) {
  // T_d = 2π / (ω √(1−ζ²)): compare the propagated stderr with the analytic gradient.
  const auto& m = model("decay");
  Dataset ds = noisy_example(m, 5e-6, 11, true, m.spec.example.parameters);
  const FitResult r = fit(m, ds, table_from_guess(m, ds));
  ASSERT_TRUE(r.covariance_available);
  const double z = r.parameters[1].parameter.value, w = r.parameters[2].parameter.value;
  const double s = std::sqrt(1 - z * z);
  const double dz = 2 * M_PI * z / (w * s * s * s), dw = -2 * M_PI / (w * w * s);
  const auto& C = r.covariance;  // free order x0, zeta, omega, v0, offset
  const double var = dz * dz * C(1, 1) + dw * dw * C(2, 2) + 2 * dz * dw * C(1, 2);
  const DerivedEstimate* T = nullptr;
  for (const auto& d : r.derived) if (d.name == "T_d") T = &d;
  ASSERT_NE(T, nullptr);
  EXPECT_NEAR(T->value, 2 * M_PI / (w * s), 1e-12);
  EXPECT_NEAR(*T->stderr_value, std::sqrt(var), 1e-4 * std::sqrt(var));
}

// The covariance comes from the R of a thin QR accumulated over chunks of rows; here it is held to
// (JᵀWJ)⁻¹ formed directly from the per-row autodiff Jacobian: on a record of several chunks, and on
// one long enough to be given to Ceres in several row blocks and solved by the normal equations
// (linear_solver auto above kQrMaxRows).
TEST(Fit, CovarianceFromTheBlockedQrEqualsTheInverseNormalMatrix) {
  for (std::size_t points : {std::size_t{1500}, 2 * kRowsPerBlock + kQrMaxRows / 3}) {
    const auto& m = model("decay");
    SynthOptions o;
    o.points = points;
    o.noise_sigma = 5e-6;
    o.seed = 3;
    Dataset ds;
    ds.data = synthesize_observations(m, o);
    ds.output_sigma = o.noise_sigma;
    const FitResult r = fit(m, ds, table_from_guess(m, ds));
    ASSERT_TRUE(r.converged()) << r.solver_message;
    EXPECT_EQ(r.options.linear_solver, points <= kQrMaxRows ? "qr" : "cholesky");
    ASSERT_TRUE(r.covariance_available);
    const std::vector<double> p = r.values();
    Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(5, 5);
    for (std::size_t i = 0; i < ds.size(); ++i) {
      std::unique_ptr<ceres::CostFunction> row(m.make_cost(ds.data, i));
      double ri = 0.0, Ji[5];
      const double* blocks[] = {p.data()};
      double* jac[] = {Ji};
      ASSERT_TRUE(row->Evaluate(blocks, &ri, jac));
      const Eigen::Map<const Eigen::Matrix<double, 5, 1>> g(Ji);
      normal += g * g.transpose() / (o.noise_sigma * o.noise_sigma);
    }
    const Eigen::MatrixXd expected = normal.inverse();
    for (int a = 0; a < 5; ++a) {
      for (int b = 0; b < 5; ++b) {
        EXPECT_NEAR(r.covariance(a, b), expected(a, b), 1e-8 * std::sqrt(expected(a, a) * expected(b, b)))
            << m.spec.parameters[a].name << ", " << m.spec.parameters[b].name << ", " << points << " rows";
      }
    }
  }
}

// The normal-equations step reaches the same minimum as the QR step, and the options say which ran.
TEST(Fit, CholeskyStepReachesTheMinimumTheQrStepReaches) {
  const auto& m = model("decay");
  SynthOptions o;
  o.points = 20000;
  o.noise_sigma = 5e-6;
  o.seed = 4;
  Dataset ds;
  ds.data = synthesize_observations(m, o);
  ds.output_sigma = o.noise_sigma;
  const ParameterTable table = table_from_guess(m, ds);
  FitOptions cholesky;
  cholesky.linear_solver = kLinearSolverCholesky;
  const FitResult a = fit(m, ds, table), b = fit(m, ds, table, cholesky);
  ASSERT_TRUE(a.converged() && b.converged()) << a.solver_message << " / " << b.solver_message;
  for (std::size_t k = 0; k < a.parameters.size(); ++k) {
    EXPECT_NEAR(b.parameters[k].parameter.value, a.parameters[k].parameter.value, 1e-6 * *a.parameters[k].stderr_value)
        << a.parameters[k].parameter.name;
  }
  // What the JSON's provenance.solver records (make_provenance).
  EXPECT_EQ(a.options.to_json()["linear_solver"], "qr");
  EXPECT_EQ(b.options.to_json()["linear_solver"], "cholesky");
  EXPECT_NE(b.options.to_json()["method"].get<std::string>().find("normal equations (Cholesky)"), std::string::npos);
}

}  // namespace
}  // namespace fitbench::core

namespace fitbench::core {
namespace {

TEST(Fit, IntervalUsesTheNormalQuantileWhenSigmaIsKnownAndStudentTOtherwise) {
  const auto& m = model("drag");
  for (const bool known : {true, false}) {
    Dataset ds = noisy_example(m, 1e-4, 21, known, m.spec.example.parameters);
    const FitResult r = fit(m, ds, table_from_guess(m, ds));
    const auto& e = r.parameters[0];
    const double half = (*e.ci95_high - *e.ci95_low) / 2 / *e.stderr_value;
    // t(0.975, 11) = 2.200985160082949; z(0.975) = 1.959963984540054.
    EXPECT_NEAR(half, known ? 1.959963984540054 : 2.200985160082949, 1e-9) << (known ? "known sigma" : "estimated");
  }
}

}  // namespace
}  // namespace fitbench::core

namespace fitbench::core {
namespace {

TEST(Fit, BoundIsJudgedBeforeThePhaseIsWrapped) {
  // tail_sine's phase gamma0 (wrapped into (−π, π] by its canonicalize): truth 3.9 rad with gamma0
  // bounded to [−1, 3.5]: the fit stops at 3.5, reported wrapped as 3.5 − 2π, and must still be
  // flagged as at its bound. (decay, which this test used, no longer has a phase.)
  const auto& m = model("tail_sine");
  std::vector<double> truth = m.spec.example.parameters;
  truth[1] = 3.9;
  Dataset ds = noisy_example(m, 0.01, 8, true, truth);
  ParameterTable table = table_from_guess(m, ds);
  table[1].fixed = false;
  table[1].lower = -1.0;
  table[1].upper = 3.5;
  table[1].initial = table[1].value = 3.0;
  const FitResult r = fit(m, ds, table);
  EXPECT_NEAR(r.parameters[1].parameter.value, 3.5 - 2 * M_PI, 1e-9);
  EXPECT_TRUE(r.parameters[1].at_bound);
}

}  // namespace
}  // namespace fitbench::core

namespace fitbench::core {
namespace {

TEST(Fit, SolverMessagesCarryNoMemoryAddress) {
  // Bounds that leave one value, set directly (a card with min = max is refused before this): Ceres
  // refuses the problem naming the parameter block by its address, which would make the JSON's bytes
  // differ from run to run.
  const auto& m = model("drag");
  Dataset ds = noisy_example(m, 0.01, 8, true, m.spec.example.parameters);
  ParameterTable table = table_from_guess(m, ds);
  table[0].lower = table[0].upper = table[0].value = table[0].initial = 0.12;
  const FitResult a = fit(m, ds, table);
  const FitResult b = fit(m, ds, table);
  EXPECT_EQ(a.solver_message.find("0x"), std::string::npos) << a.solver_message;
  EXPECT_NE(a.solver_message.find("<address>"), std::string::npos) << a.solver_message;
  EXPECT_EQ(a.solver_message, b.solver_message);
}

}  // namespace
}  // namespace fitbench::core

namespace fitbench::core {
namespace {

TEST(Fit, WithoutDiagnosticsAndDerivedQuantitiesTheFitIsTheSame) {
  // refine's cross-validation folds use only the fitted values: FitOptions::diagnose_and_derive = false
  // leaves out the residual tests and the derived quantities, and nothing else.
  const auto& m = testing_support::model("decay");
  Dataset ds = testing_support::example_dataset(m, 5e-6, 7, true);
  const ParameterTable table = make_parameter_table(m, ds);
  const FitResult full = fit(m, ds, table);
  FitOptions lean_options;
  lean_options.diagnose_and_derive = false;
  const FitResult lean = fit(m, ds, table, lean_options);
  ASSERT_TRUE(full.converged()) << full.solver_message;
  EXPECT_EQ(lean.status, full.status);
  EXPECT_EQ(lean.values(), full.values());  // bit for bit
  EXPECT_EQ(lean.metrics.chi2, full.metrics.chi2);
  EXPECT_EQ(lean.metrics.bic, full.metrics.bic);
  EXPECT_EQ(lean.residual_evaluations, full.residual_evaluations);
  ASSERT_TRUE(lean.covariance_available);
  EXPECT_EQ(lean.covariance, full.covariance);
  EXPECT_TRUE(full.diagnostics.has_value());
  EXPECT_FALSE(full.derived.empty());
  EXPECT_FALSE(lean.diagnostics.has_value());
  EXPECT_TRUE(lean.derived.empty());
}

}  // namespace
}  // namespace fitbench::core
