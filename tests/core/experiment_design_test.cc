// Experiment ranking (include/fitbench/core/experiment_design.h): y = A x^n measured at one x only
// identifies the combination ln A + n ln x, not A and n; measurements at another x identify both.
// The gain is checked against the D-criterion computed here from the model's own derivatives.
#include "fitbench/core/experiment_design.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "fitbench/core/global.h"
#include "fitbench/models/make_model.h"

#include "../support/common.h"
#include "../support/example_data.h"

namespace fitbench::core {
namespace {

constexpr double kX0 = 2.0, kSigma = 0.01;

// y = A x^n, A > 0, n > 0.
struct PowerLaw {
  static constexpr int kNumParameters = 2;
  double x, y;
  template <typename T>
  bool operator()(const T* p, T* residual) const {
    using std::pow;
    residual[0] = p[0] * pow(T(x), p[1]) - y;
    return true;
  }
  static models::ModelSpec spec() {
    return testing_support::xy_spec("power_law", {{"A", "1", 1.0, 0.0, models::kInf, "amplitude"},
                                                  {"n", "1", 1.5, 0.0, models::kInf, "exponent"}});
  }
  static PowerLaw observation(const models::Observations& d, std::size_t i) { return {d.variable("x")[i], d.variable("y")[i]}; }
};

// The same model proposing its own experiments: the same point again, and x = 3 with a sigma of its own.
struct PowerLawWithCandidates : PowerLaw {
  static PowerLawWithCandidates observation(const models::Observations& d, std::size_t i) {
    PowerLawWithCandidates row;
    row.x = d.variable("x")[i];
    row.y = d.variable("y")[i];
    return row;
  }
  static std::vector<models::CandidateExperiment> candidate_experiments(const models::Observations& data) {
    std::vector<models::CandidateExperiment> out;
    for (double x : {kX0, 3.0}) {
      models::CandidateExperiment c;
      c.name = x == kX0 ? "again" : "at_three";
      c.description = "measure y 4 times at x = " + std::to_string(x);
      c.rows.constants = data.constants;
      c.rows.units = data.units;
      c.rows.variables["x"] = std::vector<double>(4, x);
      c.sigma = std::vector<double>(4, 0.05);
      out.push_back(c);
    }
    return out;
  }
};

Dataset one_point(std::size_t rows, double x0 = kX0) {
  std::vector<double> x, y;
  for (std::size_t i = 0; i < rows; ++i) {
    x.push_back(i % 2 && x0 != kX0 ? x0 * (1.0 + static_cast<double>(i)) : x0);
    y.push_back(1.3 * std::pow(x.back(), 1.7) + (i % 2 ? kSigma : -kSigma));
  }
  return testing_support::xy_dataset(x, y, kSigma);
}

// Σ over rows of the scaled information J_sᵀJ_s / σ² (J_s: the derivatives of y by ln A and by n/n̂),
// from the model's own predictions and derivatives.
Eigen::Matrix2d scaled_information(const models::Model& m, const std::vector<double>& p, const std::vector<double>& x,
                                   double sigma) {
  models::Observations o;
  o.variables["x"] = x;
  o.units = {{"x", "1"}, {"y", "1"}};
  std::vector<double> jacobian;
  (void)m.predict(o, p, &jacobian);
  Eigen::Matrix2d F = Eigen::Matrix2d::Zero();
  for (std::size_t i = 0; i < x.size(); ++i) {
    const Eigen::Vector2d row(jacobian[2 * i] * p[0] / sigma, jacobian[2 * i + 1] * p[1] / sigma);
    F += row * row.transpose();
  }
  return F;
}

double log_det(const Eigen::Matrix2d& F, double lambda) { return std::log((F + lambda * Eigen::Matrix2d::Identity()).determinant()); }

TEST(ExperimentDesign, AnotherInputValueIdentifiesWhatOneValueLeavesACombination) {
  const models::Model m = models::make_model<PowerLaw>();
  const Dataset ds = one_point(12);
  const FitResult f = fit(m, ds, testing_support::default_table(m));
  ASSERT_TRUE(f.converged()) << f.solver_message;
  ASSERT_TRUE(f.identifiability.has_value());
  const Identifiability& a = *f.identifiability;
  EXPECT_EQ(a.numerical_rank, 1u);
  EXPECT_EQ(a.identified_combinations(), 1u);  // ln A + n̂ ln 2 · (n/n̂)
  EXPECT_EQ(a.not_identified, (std::vector<std::string>{"A", "n"}));
  ASSERT_TRUE(a.experiments_ranked);
  ASSERT_FALSE(a.experiments.empty());
  EXPECT_LE(a.experiments.size(), kReportedExperiments);

  // The widened grid is [1, 4] (x0/2 to 2 x0); the far end, where y is largest, adds the most.
  const RankedExperiment& best = a.experiments.front();
  EXPECT_EQ(best.name, "y_at_x=4");
  EXPECT_EQ(best.identifies, (std::vector<std::string>{"A", "n"}));
  EXPECT_EQ(best.identified_combinations_before, 1u);
  EXPECT_EQ(best.identified_combinations_after, 2u);
  EXPECT_EQ(best.identified_parameters_before, 0u);
  EXPECT_EQ(best.identified_parameters_after, 2u);
  EXPECT_FALSE(best.worst_half_width_before.has_value());
  ASSERT_TRUE(best.worst_half_width_after.has_value());
  EXPECT_LE(*best.worst_half_width_after, 1.0);
  EXPECT_EQ(best.rows, 12u);
  // The gain, from the derivatives: log det(F̃' + q²I) − log det(F̃ + q²I).
  const std::vector<double> p = f.values();
  const double lambda = a.quantile * a.quantile;
  const Eigen::Matrix2d before = scaled_information(m, p, ds.data.variable("x"), kSigma);
  const Eigen::Matrix2d added = scaled_information(m, p, std::vector<double>(12, 4.0), kSigma);
  EXPECT_NEAR(best.log_det_gain, log_det(before + added, lambda) - log_det(before, lambda), 1e-6);
  for (std::size_t i = 1; i < a.experiments.size(); ++i) EXPECT_LE(a.experiments[i].log_det_gain, best.log_det_gain);

  // Repeating the same point narrows the known combination only.
  const std::vector<RankedExperiment> all = rank_experiments(m, ds, f, 100);
  EXPECT_EQ(all.size(), 1u + kGridCandidates);
  const auto repeat = std::find_if(all.begin(), all.end(), [](const RankedExperiment& r) { return r.name == "repeat_y"; });
  ASSERT_NE(repeat, all.end());
  EXPECT_TRUE(repeat->identifies.empty());
  EXPECT_EQ(repeat->identified_combinations_after, 1u);
  EXPECT_GT(repeat->log_det_gain, 0.0);
  EXPECT_LT(repeat->log_det_gain, best.log_det_gain);

  // What the fit writes and says.
  const nlohmann::json j = f.to_json();
  ASSERT_TRUE(j["identifiability"].contains("experiments"));
  EXPECT_EQ(j["identifiability"]["experiments"][0]["name"], "y_at_x=4");
  EXPECT_EQ(j["identifiability"]["experiments"][0]["identifies"], nlohmann::json::array({"A", "n"}));
  EXPECT_CONTAINS(f.report(), "1. measure y at x = 4 (12 times) to identify A, n");
  EXPECT_EQ(FitResult::from_json(j, "f.json").to_json().dump(2), j.dump(2));
}

TEST(ExperimentDesign, AModelsOwnCandidatesReplaceTheGenericOnesWithTheirSigma) {
  const models::Model m = models::make_model<PowerLawWithCandidates>();
  const Dataset ds = one_point(12);
  const FitResult f = fit(m, ds, testing_support::default_table(m));
  ASSERT_TRUE(f.identifiability && f.identifiability->experiments_ranked);
  const std::vector<RankedExperiment>& x = f.identifiability->experiments;
  ASSERT_EQ(x.size(), 2u);
  EXPECT_EQ(x[0].name, "at_three");
  EXPECT_EQ(x[0].identifies, (std::vector<std::string>{"A", "n"}));
  EXPECT_EQ(x[1].name, "again");
  EXPECT_TRUE(x[1].identifies.empty());
  const std::vector<double> p = f.values();
  const double lambda = f.identifiability->quantile * f.identifiability->quantile;
  const Eigen::Matrix2d before = scaled_information(m, p, ds.data.variable("x"), kSigma);
  const Eigen::Matrix2d added = scaled_information(m, p, std::vector<double>(4, 3.0), 0.05);
  EXPECT_NEAR(x[0].log_det_gain, log_det(before + added, lambda) - log_det(before, lambda), 1e-6);
}

// Trial fits skip the ranking (FitOptions::rank_experiments); attach_experiments ranks afterwards, and
// the global stage ranks for the best fit it reports.
TEST(ExperimentDesign, TrialFitsSkipTheRankingAndTheReportedFitHasIt) {
  const models::Model m = models::make_model<PowerLaw>();
  const Dataset ds = one_point(12);
  FitOptions trial;
  trial.rank_experiments = false;
  FitResult f = fit(m, ds, testing_support::default_table(m), trial);
  ASSERT_TRUE(f.identifiability.has_value());
  EXPECT_FALSE(f.identifiability->experiments_ranked);
  attach_experiments(m, ds, f);
  ASSERT_TRUE(f.identifiability->experiments_ranked);
  EXPECT_EQ(f.identifiability->experiments.front().name, "y_at_x=4");

  ParameterTable bounded = testing_support::default_table(m);
  bounded[0].upper = 10.0;
  bounded[1].upper = 5.0;
  GlobalOptions quiet;
  quiet.progress = false;
  const GlobalResult g = fit_global(m, ds, bounded, quiet);
  ASSERT_TRUE(g.best.identifiability.has_value());
  EXPECT_TRUE(g.best.identifiability->experiments_ranked);
  ASSERT_FALSE(g.best.identifiability->experiments.empty());
  EXPECT_EQ(g.best.identifiability->experiments.front().identifies, (std::vector<std::string>{"A", "n"}));
}

TEST(ExperimentDesign, AFitThatIdentifiesEverythingWellRanksNothing) {
  const models::Model m = models::make_model<PowerLaw>();
  const Dataset ds = one_point(12, 1.5);  // x from 1.5 to 24: both well determined
  const FitResult f = fit(m, ds, testing_support::default_table(m));
  ASSERT_TRUE(f.converged()) << f.solver_message;
  ASSERT_TRUE(f.identifiability.has_value());
  EXPECT_FALSE(f.identifiability->has_free_or_weak_directions()) << f.report();
  EXPECT_FALSE(f.identifiability->experiments_ranked);
  EXPECT_FALSE(f.to_json()["identifiability"].contains("experiments"));
  EXPECT_FALSE(testing_support::contains(f.report(), "experiments that would"));
}

}  // namespace
}  // namespace fitbench::core
