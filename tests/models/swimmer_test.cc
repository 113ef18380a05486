// The swimmer model's physics (models/swimmer_physics.h) and its steady state (models/swimmer.h,
// models/periodic_orbit.h): conservation without viscous forces, step-size and period-map
// convergence, derivatives through the periodic solution, thread independence, bad constants.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <ceres/cost_function.h>
#include <gtest/gtest.h>

#include "fitbench/core/dataset.h"
#include "fitbench/errors.h"
#include "fitbench/io/card.h"
#include "fitbench/models/registry.h"
#include "fitbench/models/row_threads.h"
#include "fitbench/models/swimmer.h"

namespace fitbench::models {
namespace {

using swimmer::Coefficients;

Observations example_constants() {
  Observations data;
  data.constants = Swimmer::example_constants();
  return data;
}

std::vector<double> truth() { return Swimmer::spec().example.parameters; }

// The world momentum of body and fluid over `periods` periods from the head moving at V0, with the
// given coefficients: the largest change of each component relative to the momentum's size.
double momentum_drift(const Coefficients<double>& c, int steps, int periods) {
  const Observations data = example_constants();
  const auto op = Swimmer::operating_point(data, 0.10, 0.0325, 7.0);
  swimmer::Schedule sched = swimmer::make_schedule(op->body, op->schedule.amplitude_rad, 7.0, steps);
  // π at t = 0 for V0 = (−0.2 m/s, 0.03 m/s, 0.4 rad/s).
  const swimmer::Sample& g0 = sched.samples.front();
  Eigen::Matrix3d I = g0.inertia_body;
  Eigen::Vector3d b = g0.momentum_body;
  for (int g = 0; g < swimmer::kGroups; ++g) {
    I += c.c_m[g] * g0.inertia_added[g];
    b += c.c_m[g] * g0.momentum_added[g];
  }
  const Eigen::Vector3d pi0 = I * Eigen::Vector3d(-0.2, 0.03, 0.4) + b;
  double pi[3] = {pi0(0), pi0(1), pi0(2)}, pose[3] = {0.0, 0.0, 0.0};
  const auto start = swimmer::world_momentum(op->body, g0, c, std::array<double, 6>{pi[0], pi[1], pi[2], 0, 0, 0}.data());
  const double size = std::max({std::abs(start[0]), std::abs(start[1]), std::abs(start[2])});
  double drift = 0.0;
  for (int k = 0; k < periods; ++k) {
    std::vector<std::array<double, 6>> states;
    double piT[3];
    EXPECT_TRUE(swimmer::integrate_period(op->body, sched, c, pi, piT, static_cast<swimmer::Outputs<double>*>(nullptr),
                                          &states, pose));
    for (std::size_t s = 0; s < states.size(); ++s) {
      const auto h = swimmer::world_momentum(op->body, sched.samples[2 * (s % sched.steps)], c, states[s].data());
      for (int a = 0; a < 3; ++a) drift = std::max(drift, std::abs(h[a] - start[a]) / size);
    }
    for (int a = 0; a < 3; ++a) {
      pi[a] = states.back()[a];
      pose[a] = states.back()[3 + a];
    }
  }
  return drift;
}

Coefficients<double> coefficients(double c_m, double c_d, double c_f) {
  Coefficients<double> c;
  for (int g = 0; g < swimmer::kGroups; ++g) {
    c.c_m[g] = c_m * (1.0 - 0.1 * g);
    c.c_d[g] = c_d * (1.0 + 0.2 * g);
    c.c_f[g] = c_f;
  }
  return c;
}

TEST(SwimmerPhysics, WithoutFluidTheWorldMomentumIsConserved) {
  EXPECT_LT(momentum_drift(coefficients(0.0, 0.0, 0.0), 2048, 3), 1e-10);
}

TEST(SwimmerPhysics, WithAddedMassOnlyBodyPlusFluidMomentumIsConserved) {
  EXPECT_LT(momentum_drift(coefficients(1.0, 0.0, 0.0), 2048, 3), 1e-10);
}

TEST(SwimmerPhysics, ViscousForcesChangeTheMomentum) {  // the check above can fail
  EXPECT_GT(momentum_drift(coefficients(1.0, 1.5, 0.0), 256, 1), 1e-2);
  EXPECT_GT(momentum_drift(coefficients(1.0, 0.0, 0.05), 256, 1), 1e-2);
}

TEST(SwimmerPhysics, MomentumErrorShrinksWithTheFourthPowerOfTheStep) {
  const Coefficients<double> c = coefficients(1.0, 0.0, 0.0);
  const double coarse = momentum_drift(c, 64, 1), fine = momentum_drift(c, 128, 1);
  EXPECT_GT(coarse / fine, 10.0) << coarse << " " << fine;
  EXPECT_LT(coarse / fine, 40.0) << coarse << " " << fine;
}

swimmer::SteadyState steady(double d, double a, double w, int steps, const std::vector<double>& p) {
  Observations data = example_constants();
  data.constants["steps_per_period"] = steps;
  const auto op = Swimmer::operating_point(data, d, a, w);
  swimmer::SteadyState s;
  EXPECT_TRUE(swimmer::steady_state(*op, swimmer::coefficients_from(p.data()), s));
  return s;
}

TEST(SwimmerSteadyState, ThePeriodMapIsSolvedTo1e10) {
  for (const double w : {3.6, 8.0, 14.0}) {
    const auto s = steady(0.10, 0.0325, w, 64, truth());
    ASSERT_TRUE(s.orbit.converged);
    double size = 0.01 * 5.0;
    for (int k = 0; k < 3; ++k) size = std::max(size, std::abs(s.orbit.x0(k)));
    EXPECT_LE(s.orbit.residual, 1e-10 * size);
    EXPECT_LE(s.orbit.newton_iterations, 10);
    EXPECT_LT(std::abs(s.outputs.net_rotation), 1e-9);  // the symmetric gait does not turn
  }
}

TEST(SwimmerSteadyState, StepSizeConvergesAtNearlyFourthOrder) {
  // RK4's order is 4 for a smooth right-hand side; the drag |v| v has a jump in its second derivative
  // where v(s) changes sign along a link, and the measured order is about 3.5 (halving the step
  // divides the error by 10 to 12 here; by 16 at order 4, by 8 at order 3).
  const double reference = steady(0.10, 0.0325, 7.0, 4096, truth()).outputs.speed;
  double previous = 0.0;
  for (const int steps : {64, 128, 256}) {
    const double error = std::abs(steady(0.10, 0.0325, 7.0, steps, truth()).outputs.speed - reference);
    if (previous > 0.0) {
      EXPECT_GT(previous / error, 8.0) << steps;
      EXPECT_LT(previous / error, 20.0) << steps;
    }
    previous = error;
  }
  // The shipped cards' 64 steps: 4e-5 of the speed, a thousandth of the data's noise.
  EXPECT_LT(std::abs(steady(0.10, 0.0325, 7.0, 64, truth()).outputs.speed - reference), 1e-4 * reference);
}

TEST(SwimmerSteadyState, QuadraticForcesMakeTheResponseScaleWithFrequency) {
  // Inertia and quadratic forces only: time scaling t → t/λ maps solutions onto solutions, so U/w,
  // yaw and sway do not depend on w (README, "The swimmer model": a frequency sweep at one amplitude
  // measures one number per channel).
  const auto slow = steady(0.07, 0.0401, 4.0, 64, truth()), fast = steady(0.07, 0.0401, 11.0, 64, truth());
  EXPECT_NEAR(slow.outputs.speed / 4.0, fast.outputs.speed / 11.0, 1e-9 * slow.outputs.speed);
  EXPECT_NEAR(slow.outputs.yaw, fast.outputs.yaw, 1e-9 * slow.outputs.yaw);
  EXPECT_NEAR(slow.outputs.sway, fast.outputs.sway, 1e-9 * slow.outputs.sway);
  // and a larger amplitude swims faster per cycle with more yaw
  const auto large = steady(0.10, 0.0325, 4.0, 64, truth());
  EXPECT_GT(large.outputs.speed, 1.5 * slow.outputs.speed);
  EXPECT_GT(large.outputs.yaw, 1.5 * slow.outputs.yaw);
}

// The model's Jet derivatives (one period plus the implicit function theorem) against central
// differences of the whole steady-state solve, for every parameter and channel.
TEST(SwimmerSteadyState, DerivativesThroughThePeriodicSolutionMatchCentralDifferences) {
  const Observations data = example_constants();
  const std::vector<double> p = truth();
  using Jet = ceres::Jet<double, Swimmer::kNumParameters>;
  for (const int quantity : {1, 2, 3}) {
    Swimmer row;
    row.point = Swimmer::operating_point(data, 0.10, 0.0325, 6.0);
    row.quantity = quantity;
    Jet pj[Swimmer::kNumParameters];
    for (int k = 0; k < Swimmer::kNumParameters; ++k) pj[k] = Jet(p[k], k);
    Jet r;
    ASSERT_TRUE(row(pj, &r));
    double value = 0.0;
    ASSERT_TRUE(row(p.data(), &value));
    EXPECT_NEAR(r.a, value, 1e-12 * std::abs(value));
    for (int k = 0; k < Swimmer::kNumParameters; ++k) {
      const double h = 1e-5 * p[k];
      std::vector<double> up = p, down = p;
      up[k] += h;
      down[k] -= h;
      double ru = 0.0, rd = 0.0;
      ASSERT_TRUE(row(up.data(), &ru));
      ASSERT_TRUE(row(down.data(), &rd));
      const double fd = (ru - rd) / (2.0 * h);
      EXPECT_NEAR(r.v[k], fd, 1e-6 * std::abs(fd) + 1e-9 * std::abs(value) / p[k])
          << "quantity " << quantity << ", parameter " << k;
    }
  }
}

TEST(SwimmerModel, RowsGiveTheSameBitsOnOneAndTwoThreads) {
  const Model& m = *Registry::instance().find("swimmer");
  Observations data = example_constants();
  for (const double w : {3.6, 5.0, 8.0, 11.0, 14.0}) {
    for (const int q : {1, 2, 3}) {
      data.variables["d"].push_back(0.07);
      data.variables["a"].push_back(0.0401);
      data.variables["w"].push_back(w);
      data.variables["quantity"].push_back(q);
      data.variables["y"].push_back(0.0);
    }
  }
  // Two blocks, so that the second evaluation does not find the first's orbits kept at its points.
  const std::unique_ptr<ceres::CostFunction> one(m.make_batch_cost(data)), two(m.make_batch_cost(data));
  const std::vector<double> p = truth();
  const double* params[1] = {p.data()};
  const std::size_t n = data.size();
  std::vector<double> r1(n), r2(n), J1(n * 15), J2(n * 15);
  double* j1[1] = {J1.data()};
  double* j2[1] = {J2.data()};
  const int before = row_threads();
  set_row_threads(1);
  ASSERT_TRUE(one->Evaluate(params, r1.data(), j1));
  set_row_threads(2);
  ASSERT_TRUE(two->Evaluate(params, r2.data(), j2));
  set_row_threads(before);
  EXPECT_EQ(r1, r2);
  EXPECT_EQ(J1, J2);
}

// The batch block keeps each point's orbit for the coefficients it last met (swimmer::PointCache):
// whatever came before (values at the same coefficients, other coefficients), an evaluation gives
// the bits of a fresh block's.
TEST(SwimmerModel, KeptOrbitsGiveTheBitsOfAFreshEvaluation) {
  const Model& m = *Registry::instance().find("swimmer");
  Observations data = example_constants();
  for (const double w : {4.0, 9.0}) {
    for (const int q : {1, 2, 3, 4, 5}) {  // every channel at each point: one orbit, one tethered period
      data.variables["d"].push_back(0.10);
      data.variables["a"].push_back(0.0325);
      data.variables["w"].push_back(w);
      data.variables["quantity"].push_back(q);
      data.variables["y"].push_back(0.01 * q);
    }
  }
  const std::size_t n = data.size();
  const std::vector<double> p = truth();
  std::vector<double> other = p;
  for (double& v : other) v *= 1.1;
  const auto evaluate = [&](ceres::CostFunction& cost, const std::vector<double>& at, bool with_jacobian) {
    std::vector<double> r(n), J(n * 15);
    const double* params[1] = {at.data()};
    double* jac[1] = {J.data()};
    EXPECT_TRUE(cost.Evaluate(params, r.data(), with_jacobian ? jac : nullptr));
    r.insert(r.end(), J.begin(), J.end());
    return r;
  };
  const auto fresh = [&](const std::vector<double>& at, bool with_jacobian) {
    const std::unique_ptr<ceres::CostFunction> cost(m.make_batch_cost(data));
    return evaluate(*cost, at, with_jacobian);
  };
  const std::unique_ptr<ceres::CostFunction> kept(m.make_batch_cost(data));
  const auto values_at_p = fresh(p, false), jacobian_at_p = fresh(p, true), jacobian_at_other = fresh(other, true);
  EXPECT_EQ(evaluate(*kept, p, false), values_at_p);
  EXPECT_EQ(evaluate(*kept, p, true), jacobian_at_p);       // the orbits of the values above reused
  EXPECT_EQ(evaluate(*kept, other, true), jacobian_at_other);
  EXPECT_EQ(evaluate(*kept, p, false), values_at_p);        // the cache follows the coefficients
  EXPECT_EQ(evaluate(*kept, p, true), jacobian_at_p);
  EXPECT_NE(jacobian_at_p, jacobian_at_other);              // the comparison can fail
}

// The experiments the model proposes for 002's 22 speeds: every channel at both settings over the
// data's w, and speed and yaw at three new settings; each row predictable, each with its sigma.
TEST(SwimmerModel, ProposesEveryChannelAtTheDatasSettingsAndNewAmplitudes) {
  const Model& m = *Registry::instance().find("swimmer");
  Observations data = example_constants();
  for (const double d : {0.07, 0.10}) {
    for (int k = 0; k < 11; ++k) {
      data.variables["d"].push_back(d);
      data.variables["a"].push_back(d == 0.07 ? 0.0401 : 0.0325);
      data.variables["w"].push_back(3.6 + 1.04 * k);
      data.variables["quantity"].push_back(1.0);
      data.variables["y"].push_back(0.0);
    }
  }
  ASSERT_TRUE(m.candidate_experiments);
  const auto candidates = m.candidate_experiments(data);
  ASSERT_EQ(candidates.size(), 16u);  // 5 channels x 2 settings + 2 channels x 3 new settings
  EXPECT_EQ(candidates.front().name, "U_d0.070");
  EXPECT_EQ(candidates[2].name, "yaw_d0.070");
  for (const auto& c : candidates) {
    ASSERT_EQ(c.rows.size(), 6u) << c.name;
    ASSERT_EQ(c.sigma.size(), 6u) << c.name;
    EXPECT_DOUBLE_EQ(c.rows.variable("w").front(), 3.6) << c.name;
    EXPECT_DOUBLE_EQ(c.rows.variable("w").back(), 14.0) << c.name;
    const std::vector<double> y = m.predict(c.rows, truth(), nullptr);
    for (const double v : y) EXPECT_TRUE(std::isfinite(v) && v > 0.0) << c.name;
  }
}

// The residuals' unit: the one the measured channels share (speed alone: m/s), none when they differ
// (the fit report then gives each channel's rmse in its own unit, core/fit.h FitMetrics::channels).
TEST(SwimmerModel, TheResidualUnitIsTheChannelsWhenTheyShareOne) {
  const std::string dir = std::string(FITBENCH_SOURCE_DIR) + "/datasets/";
  const models::Model& m = *models::Registry::instance().find("swimmer");
  for (const auto& [stem, unit] : {std::pair<std::string, std::string>{"swim_002_speed", "m/s"}, {"swim_002_rich", ""}}) {
    const core::Dataset ds = core::load_dataset(io::read_card(dir + stem + ".json", dir + stem + ".csv"), m);
    EXPECT_EQ(ds.output_unit(m), unit) << stem;
  }
}

TEST(SwimmerModel, BadConstantsAreRefusedWithTheirName) {
  Observations data = example_constants();
  data.constants["friction_reference"] = 3.0;
  try {
    Swimmer::operating_point(data, 0.07, 0.0401, 5.0);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "constants.friction_reference: must be 1 (both flanks) or 2 (frontal area), got 3.000000");
  }
  data = example_constants();
  data.constants["group4_first_link"] = 3.0;
  EXPECT_THROW(Swimmer::operating_point(data, 0.07, 0.0401, 5.0), InputError);
  data = example_constants();
  data.constants["steps_per_period"] = 8.0;
  EXPECT_THROW(Swimmer::operating_point(data, 0.07, 0.0401, 5.0), InputError);
}

}  // namespace
}  // namespace fitbench::models
