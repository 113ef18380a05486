// core/truth_check.h: the truth of simulated data against the intervals of what a fit identifies.
// A model with a curved valley of equal fits shows why identified combinations are judged at the
// truth's predictions; the swimmer over seeds measures the coverage of its combinations.
#include "fitbench/core/truth_check.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fitbench/core/fit.h"
#include "fitbench/core/fit_card.h"
#include "fitbench/io/card.h"
#include "fitbench/models/make_model.h"
#include "fitbench/models/registry.h"
#include "fitbench/sim/swim_datasets.h"

#include "../support/common.h"
#include "../support/example_data.h"

namespace fitbench::core {
namespace {

// y = (a + b) x + c x², a, b > 0: the data identify a + b and c, never a and b apart. In the scaled
// coordinates (ln a, ln b) the valley a + b = const is curved.
struct SumSlope {
  static constexpr int kNumParameters = 3;
  double x, y;
  template <typename T>
  bool operator()(const T* p, T* residual) const {
    residual[0] = (p[0] + p[1]) * x + p[2] * x * x - y;
    return true;
  }
  static models::ModelSpec spec() {
    return testing_support::xy_spec("sum_slope", {{"a", "1", 1.0, 0.0, models::kInf, "first part of the slope"},
                                                  {"b", "1", 5.0, 0.0, models::kInf, "second part of the slope"},
                                                  {"c", "1", 0.0, -models::kInf, models::kInf, "curvature"}});
  }
  static SumSlope observation(const models::Observations& d, std::size_t i) {
    return {d.variable("x")[i], d.variable("y")[i]};
  }
};

const models::Model& sum_slope() {
  static const models::Model m = models::make_model<SumSlope>();
  return m;
}

// Data of a + b = 6, c = 0.5 with a fixed alternating disturbance of sigma.
Dataset sum_slope_data(double sigma) {
  std::vector<double> x, y;
  for (int i = 0; i < 20; ++i) {
    x.push_back(0.1 * i);
    y.push_back(6.0 * x.back() + 0.5 * x.back() * x.back() + (i % 2 ? sigma : -sigma));
  }
  return testing_support::xy_dataset(x, y, sigma);
}

// From a = 1, b = 5 the fit stays near there: the identified combination is the slope's direction at
// that point, (ln a + 5 ln b)/√26. The truth a = b = 3 predicts the same data, so it is covered,
// though that combination's linear value at the truth itself lies far outside its interval.
TEST(TruthCheck, IdentifiedCombinationsAreJudgedThroughTheTruthsPredictions) {
  const Dataset ds = sum_slope_data(0.01);
  const ParameterTable table = testing_support::default_table(sum_slope());
  const FitResult fitted = fit(sum_slope(), ds, table);
  ASSERT_TRUE(fitted.converged()) << fitted.solver_message;
  ASSERT_TRUE(fitted.identifiability.has_value());
  const Identifiability& a = *fitted.identifiability;
  ASSERT_EQ(a.scaled, (std::vector<std::string>{"a", "b"}));  // c has no natural size: eliminated
  ASSERT_EQ(a.identified_combinations(), 1u);
  ASSERT_EQ(a.combinations.size(), 2u);
  const std::map<std::string, double> truth = {{"a", 3.0}, {"b", 3.0}, {"c", 0.5}};
  // The linear value at the truth, Σ_k v_k ln θ_k (both scale "relative"): far outside.
  const auto& v = a.combinations[0].coefficients;
  const double at_truth = v[0] * std::log(truth.at("a")) + v[1] * std::log(truth.at("b"));
  EXPECT_GT(std::abs(at_truth - a.combinations[0].value), 10.0 * *a.combinations[0].half_width);
  const TruthCheck check = check_truth(sum_slope(), ds, fitted, truth);
  EXPECT_EQ(check.combinations_checked, 1u);
  // The Jacobian is rank-deficient: the fit withholds the covariance, so no parameter has an interval.
  EXPECT_EQ(check.parameters_checked, 0u);
  EXPECT_TRUE(check.covered()) << check.verdict();
  EXPECT_EQ(check.verdict(), "covered");
}

// A truth the data contradict, the slope 7 instead of 6, misses the combination.
TEST(TruthCheck, ATruthTheDataContradictIsNamed) {
  const Dataset ds = sum_slope_data(0.01);
  const ParameterTable table = testing_support::default_table(sum_slope());
  const FitResult fitted = fit(sum_slope(), ds, table);
  ASSERT_TRUE(fitted.converged());
  const TruthCheck check = check_truth(sum_slope(), ds, fitted, {{"a", 3.0}, {"b", 4.0}, {"c", 0.5}});
  // Its distance: the slope difference along the combination (see the next test), in half-widths;
  // at this interior optimum none of it is the gradient's.
  const double a = fitted.values()[0], b = fitted.values()[1];
  const double h = *fitted.identifiability->combinations[0].half_width;
  ASSERT_EQ(check.shifts.size(), 1u);
  EXPECT_NEAR(check.shifts[0].half_widths, (7.0 - a - b) / std::hypot(a, b) / h, 1e-6 * check.shifts[0].half_widths);
  EXPECT_LT(std::abs(check.shifts[0].from_gradient), 1e-6);
  std::ostringstream expected;
  expected.precision(3);
  expected << "MISSED combination 1 (" << std::abs(check.shifts[0].half_widths) << " h)";
  EXPECT_EQ(check.verdict(), expected.str());
  // A truth without one of the scaled parameters: the combinations are not checked.
  const TruthCheck partial = check_truth(sum_slope(), ds, fitted, {{"a", 3.0}, {"c", 0.5}});
  EXPECT_EQ(partial.combinations_checked, 0u);
  EXPECT_EQ(partial.verdict(), "covered");
}

// With a and b held below the data's slope by their bounds (a ≤ 2, b ≤ 1: slope 3 for 6), the fit
// stops where its gradient is not zero, and a truth the data agree with (a = b = 3) is missed: all of
// the miss is the gradient's, which the verdict says.
TEST(TruthCheck, AMissCausedByParametersAtBoundsIsTheGradients) {
  const Dataset ds = sum_slope_data(0.01);
  ParameterTable table = testing_support::default_table(sum_slope());
  table[0].upper = 2.0;
  table[1].upper = 1.0;
  table[0].initial = table[0].value = 1.0;
  table[1].initial = table[1].value = 0.5;
  const FitResult fitted = fit(sum_slope(), ds, table);
  ASSERT_TRUE(fitted.identifiability.has_value()) << fitted.report();
  const TruthCheck check = check_truth(sum_slope(), ds, fitted, {{"a", 3.0}, {"b", 3.0}, {"c", 0.5}});
  ASSERT_FALSE(check.shifts.empty()) << fitted.report();
  const TruthCheck::Shift& s = check.shifts[0];
  EXPECT_GT(std::abs(s.half_widths), 1.0);
  EXPECT_NEAR(s.from_gradient, s.half_widths, 0.05 * std::abs(s.half_widths));  // the rest is the noise's: small
  EXPECT_CONTAINS(check.verdict(), " h of it the gradient's)");
}

// The shift is exact for this model: a truth whose slope differs from the fit's by δ moves the
// combination (a, b)/√(a² + b²) (in ln a, ln b) by δ/√(â² + b̂²). At 0.9 half-widths it is covered, at
// 1.1 it is missed, wherever along the valley the truth's a and b lie.
TEST(TruthCheck, TheShiftIsTheSlopeDifferenceAlongTheCombination) {
  const Dataset ds = sum_slope_data(0.01);
  const FitResult fitted = fit(sum_slope(), ds, testing_support::default_table(sum_slope()));
  ASSERT_TRUE(fitted.converged());
  const double a = fitted.values()[0], b = fitted.values()[1], c = fitted.values()[2];
  const double h = *fitted.identifiability->combinations[0].half_width;
  for (const double share : {0.1, 0.5, 0.9}) {
    for (const auto& [fraction, covered] : {std::pair{0.9, true}, std::pair{1.1, false}}) {
      const double slope = a + b + fraction * h * std::hypot(a, b);
      const TruthCheck check =
          check_truth(sum_slope(), ds, fitted, {{"a", share * slope}, {"b", (1.0 - share) * slope}, {"c", c}});
      EXPECT_EQ(check.covered(), covered) << "share " << share << ", " << fraction << " half-widths";
    }
  }
}

// ----------------------------------------------------------------------------------------------
// The swimmer over seeds: swim_002_speed_yaw regenerated with other noise, fitted from the truth
// with the model's defaults (three friction coefficients held), its identified combinations checked
// through the truth's predictions. Seeds: FITBENCH_COVERAGE_SEEDS, default 12 (about 6 s each; README,
// "The swimmer model", gives a run of 100). With three identified combinations per seed, 12 seeds
// give 36 checks; a 95 % coverage leaves fewer than 85 % of them inside (6 misses or more) with
// probability 0.8 %; a coverage of 85 % fails it in 46 % of runs, one of 80 % in 75 %.
class TruthCheckSwimmer : public testing_support::ScratchFolderTest {};

TEST_F(TruthCheckSwimmer, IdentifiedCombinationsCoverTheTruthOverSeeds) {
  const char* env = std::getenv("FITBENCH_COVERAGE_SEEDS");
  const int seeds = env ? std::atoi(env) : 12;
  ASSERT_GT(seeds, 0);
  const models::Model& model = *models::Registry::instance().find("swimmer");
  const sim::SwimDataset& spec = *sim::find_swim_dataset("swim_002_speed_yaw");
  const std::vector<double> p = sim::swimmer_truth();
  std::map<std::string, double> truth;
  for (std::size_t k = 0; k < p.size(); ++k) truth[model.spec.parameters[k].name] = p[k];
  std::size_t checked = 0, covered = 0;
  int not_converged = 0;
  double gradient_part = 0.0;  // the largest part of a shift the fit's own gradient made, in h
  for (int s = 1; s <= seeds; ++s) {
    const sim::SimulatedSwim sim = sim::simulate_swim(spec, 1000 + s, "swim.csv", "truth.json");
    std::ofstream((dir_ / "swim.csv").string()) << sim.csv;
    nlohmann::json card = nlohmann::json::parse(sim.card);
    card.erase("parameters");  // the model's defaults: c_f_g2..4 held
    card.erase("global");
    std::ofstream((dir_ / "swim.json").string()) << card.dump(2);
    const io::Card c = io::read_card((dir_ / "swim.json").string(), (dir_ / "swim.csv").string());
    Dataset ds = load_dataset(c, model);
    ParameterTable table = make_parameter_table(model, ds);
    for (std::size_t k = 0; k < table.size(); ++k) table[k].initial = table[k].value = p[k];
    const FitResult fitted = fit(model, ds, table);
    if (!fitted.converged()) {  // no optimum, no intervals to judge: counted, not checked
      ++not_converged;
      std::cout << "seed " << 1000 + s << ": not converged: " << fitted.solver_message << "\n";
      continue;
    }
    const TruthCheck check = check_truth(model, ds, fitted, truth);
    checked += check.combinations_checked + check.parameters_checked;
    covered += check.combinations_checked + check.parameters_checked - check.combinations_missed.size() -
               check.parameters_missed.size();
    std::cout << "seed " << 1000 + s << ": " << check.combinations_checked << " combinations, "
              << check.parameters_checked << " parameters checked: " << check.verdict() << "\n";
    for (const TruthCheck::Shift& x : check.shifts) gradient_part = std::max(gradient_part, std::abs(x.from_gradient));
  }
  const double coverage = static_cast<double>(covered) / static_cast<double>(checked);
  std::cout << "coverage " << covered << " of " << checked << " = " << coverage << " (" << not_converged
            << " of " << seeds << " fits did not converge); largest part of a shift from the fit's gradient "
            << gradient_part << " h\n";
  // A flat valley can keep the polish creeping until its budget (9 of seeds 1001-1100, none of
  // 1001-1012); more than a tenth of the seeds would be a defect of the fit, not of the data.
  EXPECT_LE(not_converged, seeds / 10);
  EXPECT_GE(checked, static_cast<std::size_t>(2 * (seeds - not_converged)));
  EXPECT_GE(coverage, 0.85);
}

}  // namespace
}  // namespace fitbench::core
