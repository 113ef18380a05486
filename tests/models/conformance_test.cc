// Runs over every registered model and every registered effect (as the model it extends, composed
// with the effect at its example strength): residual zero at the truth, autodiff Jacobian against
// central finite differences, and recovery of the truth from noise-free data starting from the
// model's own initial guess (or, without one, and for effects, from a perturbed start). Effects also
// nest: at their null values the extended residual equals the base model's, row by row.
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>
#include <vector>

#include <Eigen/Core>
#include <ceres/cost_function.h>
#include <gtest/gtest.h>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/core/predict.h"
#include "fitbench/core/synth.h"
#include "fitbench/models/registry.h"

#include "../support/example_data.h"

namespace fitbench {
namespace {

using models::Model;

// Noise-free observations on the model's example grid.
models::Observations example_data(const Model& m) { return testing_support::example_dataset(m, 0.0, 1, false).data; }

// A registered model by name, or "<model>+<effect>": the model composed with that effect.
const Model& model_named(const std::string& name) {
  static std::map<std::string, Model> composites;
  const auto& registry = models::Registry::instance();
  if (const Model* m = registry.find(name)) return *m;
  auto it = composites.find(name);
  if (it == composites.end()) {
    const auto plus = name.find('+');
    const Model* base = registry.find(name.substr(0, plus));
    const models::Effect* effect = base ? registry.find_effect(base->spec.name, name.substr(plus + 1)) : nullptr;
    if (effect == nullptr) throw std::logic_error("no model or effect " + name);
    it = composites.emplace(name, models::compose(*base, {effect})).first;
  }
  return it->second;
}

bool is_effect(const std::string& name) { return name.find('+') != std::string::npos; }

class ModelConformance : public testing::TestWithParam<std::string> {
 protected:
  const Model& model() const { return model_named(GetParam()); }
};

TEST_P(ModelConformance, SpecIsComplete) {
  const auto& s = model().spec;
  EXPECT_FALSE(s.equation.empty());
  EXPECT_FALSE(s.reference.empty());
  ASSERT_EQ(s.example.parameters.size(), s.parameters.size());
  for (std::size_t k = 0; k < s.parameters.size(); ++k) {
    const auto& p = s.parameters[k];
    EXPECT_FALSE(p.unit.empty()) << p.name;
    EXPECT_LE(p.lower, p.upper) << p.name;
    EXPECT_GE(s.example.parameters[k], p.lower) << p.name;
    EXPECT_LE(s.example.parameters[k], p.upper) << p.name;
  }
  for (const auto& c : s.constants) {
    if (c.required) EXPECT_TRUE(s.example.constants.count(c.name)) << "example lacks required constant " << c.name;
  }
}

TEST_P(ModelConformance, ResidualIsZeroAtTheTruth) {
  const Model& m = model();
  const auto d = example_data(m);
  const auto& p = m.spec.example.parameters;
  // A model's residual is exactly zero on its own predictions; an extended model's combination
  // f_b + (f_e − f_b) rounds, so there zero means a few ulps of the output.
  double tolerance = 0.0;
  if (is_effect(GetParam())) {
    for (double y : d.variable(m.spec.output.name)) tolerance = std::max(tolerance, 8 * 2.2e-16 * std::abs(y));
  }
  for (std::size_t i = 0; i < d.size(); ++i) {
    std::unique_ptr<ceres::CostFunction> cost(m.make_cost(d, i));
    double r = 1.0;
    const double* blocks[] = {p.data()};
    ASSERT_TRUE(cost->Evaluate(blocks, &r, nullptr));
    EXPECT_LE(std::abs(r), tolerance) << "row " << i;
  }
}

TEST_P(ModelConformance, AutodiffJacobianMatchesFiniteDifferences) {
  const Model& m = model();
  auto d = example_data(m);
  // Away from the truth, so that no derivative vanishes by symmetry.
  std::vector<double> p = m.spec.example.parameters;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double candidate = p[k] * 1.07 + 0.01;
    p[k] = std::min(std::max(candidate, m.spec.parameters[k].lower), m.spec.parameters[k].upper);
  }
  const std::size_t P = p.size();
  for (std::size_t i = 0; i < d.size(); i += std::max<std::size_t>(1, d.size() / 25)) {
    std::unique_ptr<ceres::CostFunction> cost(m.make_cost(d, i));
    std::vector<double> J(P);
    double r = 0.0;
    const double* blocks[] = {p.data()};
    double* jac[] = {J.data()};
    ASSERT_TRUE(cost->Evaluate(blocks, &r, jac));
    for (std::size_t k = 0; k < P; ++k) {
      const double h = 1e-6 * std::max(1.0, std::abs(p[k]));
      std::vector<double> up = p, down = p;
      up[k] += h;
      down[k] -= h;
      double ru = 0.0, rd = 0.0;
      const double* bu[] = {up.data()};
      const double* bd[] = {down.data()};
      ASSERT_TRUE(cost->Evaluate(bu, &ru, nullptr));
      ASSERT_TRUE(cost->Evaluate(bd, &rd, nullptr));
      const double fd = (ru - rd) / (2 * h);
      EXPECT_NEAR(J[k], fd, 1e-6 * std::max(1.0, std::abs(fd)) + 1e-9 * std::abs(r))
          << "row " << i << ", d r / d " << m.spec.parameters[k].name;
    }
  }
}

TEST_P(ModelConformance, RecoversTheTruthFromNoiseFreeData) {
  const Model& m = model();
  core::Dataset ds;
  ds.data = example_data(m);
  for (std::size_t i = 0; !m.spec.example.channel_sigma.empty() && i < ds.data.size(); ++i) {
    const auto c = static_cast<std::size_t>(ds.data.variable(m.spec.channel_variable)[i]) - 1;
    ds.row_sigma.push_back(m.spec.example.channel_sigma.at(c));
  }
  ds.card.path = "(conformance)";
  ds.card.data_path = "(conformance)";
  core::ParameterTable table;
  const auto& truth = m.spec.example.parameters;
  std::vector<double> start;
  // An effect's extended model starts near the truth: from its null value the directions of an
  // effect's other parameters can vanish (a second mode's frequency at zero amplitude).
  const bool perturbed = is_effect(GetParam()) || !m.initial_guess;
  if (!perturbed) start = m.initial_guess(ds.data);
  ASSERT_TRUE(perturbed || !start.empty()) << "the model's guess found nothing on its own example";
  for (std::size_t k = 0; k < truth.size(); ++k) {
    core::Parameter p;
    p.name = m.spec.parameters[k].name;
    p.unit = core::resolve_unit(m.spec.parameters[k].unit, ds.data);
    p.lower = m.spec.parameters[k].lower;
    p.upper = m.spec.parameters[k].upper;
    p.initial = !start.empty() ? start[k] : is_effect(GetParam()) ? truth[k] * 1.05 : truth[k] * 1.2 + 0.01;
    p.initial = std::min(std::max(p.initial, p.lower), p.upper);
    // As a card that does not free them: parameters the model fixes by default (ParameterSpec::fixed,
    // e.g. ipmc's d, r1, R_p, omega1, zeta1, which a Bode fit cannot separate) are held at the truth.
    p.fixed = m.spec.parameters[k].fixed;
    if (p.fixed) p.initial = truth[k];
    p.value = p.initial;
    table.rows().push_back(p);
  }
  const core::FitResult result = core::fit(m, ds, table);
  ASSERT_TRUE(result.converged()) << result.solver_message;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    EXPECT_NEAR(result.parameters[k].parameter.value, truth[k], 1e-7 * std::max(1.0, std::abs(truth[k])))
        << m.spec.parameters[k].name;
  }
  EXPECT_LT(result.metrics.rmse, 1e-9);
}

TEST_P(ModelConformance, BatchCostEqualsTheRowCostsRowByRow) {
  const Model& m = model();
  const auto d = example_data(m);
  std::vector<double> p = m.spec.example.parameters;
  for (std::size_t k = 0; k < p.size(); ++k) {
    p[k] = std::min(std::max(p[k] * 1.03 + 0.002, m.spec.parameters[k].lower), m.spec.parameters[k].upper);
  }
  const std::size_t P = p.size(), n = d.size();
  std::unique_ptr<ceres::CostFunction> batch(m.make_batch_cost(d));
  ASSERT_EQ(batch->num_residuals(), static_cast<int>(n));
  ASSERT_EQ(batch->parameter_block_sizes(), std::vector<int32_t>{static_cast<int32_t>(P)});
  std::vector<double> r(n), J(n * P), r_only(n);
  const double* blocks[] = {p.data()};
  double* jac[] = {J.data()};
  ASSERT_TRUE(batch->Evaluate(blocks, r.data(), jac));
  ASSERT_TRUE(batch->Evaluate(blocks, r_only.data(), nullptr));
  // A model with a closed-form Jacobian row (model.h: residual_and_jacobian): its derivatives are
  // held to the Jets to 1e-12 of each column's largest magnitude over the rows.
  std::vector<double> largest(P, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < P; ++k) largest[k] = std::max(largest[k], std::abs(J[i * P + k]));
  }
  for (std::size_t i = 0; i < n; ++i) {
    std::unique_ptr<ceres::CostFunction> row(m.make_cost(d, i));
    double ri = 0.0, ri_only = 0.0;
    std::vector<double> Ji(P);
    double* jr[] = {Ji.data()};
    ASSERT_TRUE(row->Evaluate(blocks, &ri, jr));
    ASSERT_TRUE(row->Evaluate(blocks, &ri_only, nullptr));
    EXPECT_EQ(r_only[i], ri_only) << "row " << i;
    if (m.closed_form_jacobian) {
      // Its residual is the functor's with doubles, bit for bit.
      EXPECT_EQ(r[i], ri_only) << "row " << i;
      for (std::size_t k = 0; k < P; ++k) {
        EXPECT_NEAR(J[i * P + k], Ji[k], 1e-12 * largest[k]) << "row " << i << ", parameter " << k;
      }
    } else {
      // Like with like, bit for bit: with the Jacobian both evaluate the functor with Jets, without
      // it with doubles.
      EXPECT_EQ(r[i], ri) << "row " << i;
      for (std::size_t k = 0; k < P; ++k) EXPECT_EQ(J[i * P + k], Ji[k]) << "row " << i << ", parameter " << k;
    }
    // The two paths agree to rounding: Ceres' Jet divides by multiplying with the reciprocal, so a
    // model that divides by a parameter-dependent value may differ in the last bits, amplified by
    // its own cancellations (ipmc_fin's 2×2 solve: up to 2e-14 measured on ln|H| ≈ −7).
    EXPECT_NEAR(ri_only, ri, 1e-12 * std::max(1.0, std::abs(ri))) << "row " << i;
  }
}

// The batch prediction (Model::predict over all rows, what core::predict evaluates) is the row-by-row
// prediction, and core::predict's band is the spread of the model curve: with the parameters drawn
// from N(p, Σ) (Σ diagonal, a standard deviation of 1e-4 of each free parameter's size), the standard
// deviation of each prediction over 4000 draws matches the delta method's σ_i = sqrt(g_iᵀ Σ g_i)
// within 8 % (the draws' own scatter is about 1.1 %) at every point where the model is locally
// linear over the draws, which must be more than half of them.
TEST_P(ModelConformance, PredictionAndItsDeltaMethodBandMatchMonteCarlo) {
  const Model& m = model();
  const auto d = example_data(m);
  const std::vector<double>& p = m.spec.example.parameters;
  const std::size_t P = p.size(), n = d.size();
  std::vector<double> jacobian;
  const std::vector<double> batch = m.predict(d, p, &jacobian);
  ASSERT_EQ(batch.size(), n);
  ASSERT_EQ(jacobian.size(), n * P);
  for (std::size_t i = 0; i < n; ++i) {
    const double row = m.predict(d, i, p);
    EXPECT_NEAR(batch[i], row, 1e-12 * std::max(1.0, std::abs(row))) << "row " << i;
  }
  if (m.spec.inputs.size() != 1) GTEST_SKIP() << "core::predict supports models with one input variable";

  core::FitResult fit;
  fit.model = m.spec.name;
  fit.output_unit = "1";
  for (const auto& [name, value] : d.constants) fit.constants[name] = {value, ""};
  std::vector<double> sd(P, 0.0);
  for (std::size_t k = 0; k < P; ++k) {
    core::ParameterEstimate e;
    e.parameter.name = m.spec.parameters[k].name;
    e.parameter.value = p[k];
    e.parameter.fixed = m.spec.parameters[k].fixed;
    fit.parameters.push_back(e);
    if (e.parameter.fixed) continue;
    fit.free_names.push_back(e.parameter.name);
    sd[k] = 1e-4 * std::max(std::abs(p[k]), 1e-3);
  }
  const auto free = static_cast<Eigen::Index>(fit.free_names.size());
  fit.covariance = Eigen::MatrixXd::Zero(free, free);
  Eigen::Index a = 0;
  for (std::size_t k = 0; k < P; ++k) {
    if (fit.parameters[k].parameter.fixed) continue;
    fit.covariance(a, a) = sd[k] * sd[k];
    ++a;
  }
  fit.covariance_available = true;
  // The example's own input points, once (a multi-output model's rows repeat them per channel).
  const std::vector<double>& all_x = d.variable(m.spec.inputs[0].name);
  const std::size_t channels = std::max<std::size_t>(1, m.spec.channels.size());
  const std::vector<double> x(all_x.begin(), all_x.begin() + static_cast<std::ptrdiff_t>(n / channels));
  const core::Prediction band = core::predict(fit, x);
  ASSERT_TRUE(band.band);
  ASSERT_EQ(band.channels.size(), channels);

  constexpr int kDraws = 4000;
  core::NormalSource normal(20261218);
  std::vector<double> sum(n, 0.0), sum2(n, 0.0), nonlinear2(n, 0.0);
  std::vector<double> draw(P);
  for (int t = 0; t < kDraws; ++t) {
    for (std::size_t k = 0; k < P; ++k) draw[k] = p[k] + sd[k] * normal.next();
    const std::vector<double> y = m.predict(d, draw, nullptr);
    for (std::size_t i = 0; i < n; ++i) {
      sum[i] += y[i];
      sum2[i] += y[i] * y[i];
      // What the first-order (delta-method) expansion misses of this draw's prediction.
      double linear = batch[i];
      for (std::size_t k = 0; k < P; ++k) linear += jacobian[i * P + k] * (draw[k] - p[k]);
      nonlinear2[i] += (y[i] - linear) * (y[i] - linear);
    }
  }
  std::size_t compared = 0;
  for (std::size_t c = 0; c < channels; ++c) {
    for (std::size_t j = 0; j < x.size(); ++j) {
      const std::size_t i = c * x.size() + j;
      EXPECT_NEAR(band.channels[c].value[j], batch[i], 1e-12 * std::max(1.0, std::abs(batch[i])));
      const double mean = sum[i] / kDraws;
      const double mc = std::sqrt(std::max(0.0, sum2[i] / kDraws - mean * mean) * kDraws / (kDraws - 1));
      const double delta = band.channels[c].stderr_value[j];
      // Points where the curve barely moves (a sine's zero crossing at a fixed phase) carry no band to
      // compare, and where the model is not close to linear over the draws' spread (a saturation's
      // kink within a few sigma) the delta method does not claim to hold: the first-order expansion
      // must carry the draws to within a tenth of the band.
      if (delta < 1e-9 * std::max(1.0, std::abs(mean))) continue;
      if (std::sqrt(nonlinear2[i] / kDraws) > 0.1 * delta) continue;
      EXPECT_NEAR(mc / delta, 1.0, 0.08) << "channel " << c << ", x = " << x[j];
      ++compared;
    }
  }
  EXPECT_GT(compared, x.size() / 2);
}

// A model that declares its rows independent (Model::rows_independent: the fitting layer then hands a
// long record to Ceres as several blocks) gives, block by block, the whole block's residuals and
// Jacobian rows to the bit.
TEST_P(ModelConformance, RowBlocksEqualTheWholeBlock) {
  const Model& m = model();
  if (m.spec.name.find('+') != std::string::npos) {  // a model with an effect: rows evaluated together
    EXPECT_FALSE(m.rows_independent);
    return;
  }
  ASSERT_TRUE(m.rows_independent) << "a registered model's rows are independent";
  const auto d = example_data(m);
  const std::size_t P = m.num_parameters(), n = d.size(), split = n / 3;
  std::vector<double> p = m.spec.example.parameters;
  const double* blocks[] = {p.data()};
  std::vector<double> r(n), J(n * P), r_parts(n), J_parts(n * P);
  double* jac[] = {J.data()};
  std::unique_ptr<ceres::CostFunction> whole(m.make_batch_cost(d));
  ASSERT_TRUE(whole->Evaluate(blocks, r.data(), jac));
  for (const auto& [begin, end] : {std::pair<std::size_t, std::size_t>{0, split}, {split, n}}) {
    std::unique_ptr<ceres::CostFunction> part(m.make_batch_cost(d.rows(begin, end)));
    ASSERT_EQ(part->num_residuals(), static_cast<int>(end - begin));
    double* part_jac[] = {J_parts.data() + begin * P};
    ASSERT_TRUE(part->Evaluate(blocks, r_parts.data() + begin, part_jac));
  }
  EXPECT_EQ(r, r_parts);
  EXPECT_EQ(J, J_parts);
}

INSTANTIATE_TEST_SUITE_P(EveryRegisteredModel, ModelConformance, testing::ValuesIn([] {
                           std::vector<std::string> names;
                           for (const auto& m : models::Registry::instance().all()) names.push_back(m.spec.name);
                           return names;
                         }()),
                         [](const testing::TestParamInfo<std::string>& info) { return info.param; });

std::vector<std::string> effect_names() {
  std::vector<std::string> names;
  for (const auto& e : models::Registry::instance().all_effects()) names.push_back(e.spec.model + "+" + e.spec.name);
  return names;
}

std::string test_name(const testing::TestParamInfo<std::string>& info) {
  std::string s = info.param;
  for (char& c : s) {
    if (c == '+') c = '_';
  }
  return s;
}

INSTANTIATE_TEST_SUITE_P(EveryRegisteredEffect, ModelConformance, testing::ValuesIn(effect_names()), test_name);

class EffectConformance : public testing::TestWithParam<std::string> {
 protected:
  const models::Effect& effect() const {
    const auto plus = GetParam().find('+');
    return *models::Registry::instance().find_effect(GetParam().substr(0, plus), GetParam().substr(plus + 1));
  }
  const Model& base() const { return *models::Registry::instance().find(effect().spec.model); }
};

TEST_P(EffectConformance, SpecIsCompleteAndTheNullIsInsideTheBounds) {
  const auto& s = effect().spec;
  EXPECT_FALSE(s.title.empty());
  EXPECT_FALSE(s.equation.empty());
  EXPECT_FALSE(s.physics.empty()) << "say what the effect is physically and why its bounds";
  ASSERT_EQ(s.example.size(), s.parameters.size());
  for (std::size_t k = 0; k < s.parameters.size(); ++k) {
    const auto& p = s.parameters[k];
    EXPECT_FALSE(p.unit.empty()) << p.name;
    EXPECT_GE(p.default_initial, p.lower) << p.name << ": null value outside the bounds";
    EXPECT_LE(p.default_initial, p.upper) << p.name << ": null value outside the bounds";
    EXPECT_NE(s.example[k], p.default_initial) << p.name << ": the example must show the effect";
  }
}

// At the null the extended model is the base model, for the example and for other base values.
TEST_P(EffectConformance, NestsTheBaseModelAtItsNullValues) {
  const Model& b = base();
  const Model extended = models::compose(b, {&effect()});
  // A composite's rows are evaluated together (an effect may integrate along the record): never
  // split into row blocks, and its Jacobian is the Jets'.
  EXPECT_FALSE(extended.rows_independent);
  EXPECT_FALSE(extended.closed_form_jacobian);
  const auto d = example_data(b);
  for (double scale : {1.0, 1.1, 0.8}) {
    std::vector<double> pb = b.spec.example.parameters;
    for (std::size_t k = 0; k < pb.size(); ++k) {
      // A relative move, plus an absolute one for parameters at 0 (a phase, an offset); the absolute
      // part shrinks with small values so that a small positive parameter (ipmc's κe ≈ 2.5e-5 F/m)
      // stays positive, where the base model is defined.
      const double shift = (scale - 1.0) * 0.01 * (pb[k] == 0.0 ? 1.0 : std::min(1.0, std::abs(pb[k])));
      pb[k] = std::min(std::max(pb[k] * scale + shift, b.spec.parameters[k].lower), b.spec.parameters[k].upper);
    }
    std::vector<double> pe = pb;
    for (double v : effect().null_values()) pe.push_back(v);
    std::unique_ptr<ceres::CostFunction> cb(b.make_batch_cost(d)), ce(extended.make_batch_cost(d));
    std::vector<double> rb(d.size()), re(d.size());
    const double* bb[] = {pb.data()};
    const double* be[] = {pe.data()};
    ASSERT_TRUE(cb->Evaluate(bb, rb.data(), nullptr));
    ASSERT_TRUE(ce->Evaluate(be, re.data(), nullptr));
    double scale_r = 0.0;
    for (double v : rb) scale_r = std::max(scale_r, std::abs(v));
    for (std::size_t i = 0; i < d.size(); ++i) {
      EXPECT_NEAR(re[i], rb[i], 1e-13 * std::max(scale_r, 1e-300)) << "row " << i << ", base scale " << scale;
    }
  }
}

// The example strength changes the predictions visibly (by more than 1% of the output's range).
TEST_P(EffectConformance, ExampleStrengthIsVisible) {
  const Model& b = base();
  const Model extended = models::compose(b, {&effect()});
  const auto d = example_data(b);
  std::vector<double> null_p = b.spec.example.parameters;
  for (double v : effect().null_values()) null_p.push_back(v);
  const auto& y = d.variable(b.spec.output.name);
  const auto [lo, hi] = std::minmax_element(y.begin(), y.end());
  double largest = 0.0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    largest = std::max(largest, std::abs(extended.predict(d, i, extended.spec.example.parameters) - extended.predict(d, i, null_p)));
  }
  EXPECT_GT(largest, 0.01 * (*hi - *lo));
}

// An additive effect's change (effect.h) is its extended residual minus the base model's, to
// rounding in values and exactly in the derivatives with respect to its own parameters (the base
// does not depend on them); an effect without one says so and writes nothing.
TEST_P(EffectConformance, ChangeIsTheExtendedResidualMinusTheBaseResidual) {
  const Model& b = base();
  const auto d = example_data(b);
  const auto rows = effect().make_rows(d);
  const std::vector<double>& pb = b.spec.example.parameters;
  const std::vector<double>& pe = effect().spec.example;
  std::vector<double> dr(d.size(), 7.0);
  if (!rows->has_change()) {
    EXPECT_FALSE(rows->change(pb.data(), pe.data(), dr.data()));
    EXPECT_EQ(dr, std::vector<double>(d.size(), 7.0));
    return;
  }
  std::vector<double> rb(d.size()), re(d.size());
  ASSERT_TRUE(b.make_rows(d)->evaluate(pb.data(), rb.data()));
  ASSERT_TRUE(rows->evaluate(pb.data(), pe.data(), re.data()));
  ASSERT_TRUE(rows->change(pb.data(), pe.data(), dr.data()));
  double scale = 0.0;
  for (double v : re) scale = std::max(scale, std::abs(v));
  double largest_change = 0.0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    EXPECT_NEAR(re[i], rb[i] + dr[i], 1e-14 * scale) << "row " << i;
    largest_change = std::max(largest_change, std::abs(dr[i]));
  }
  EXPECT_GT(largest_change, 0.0) << "the example changes nothing";
  using models::ColumnJet;
  for (std::size_t k = 0; k < pe.size(); ++k) {
    std::vector<ColumnJet> jb(pb.begin(), pb.end()), je(pe.begin(), pe.end()), out_e(d.size()), out_c(d.size());
    je[k].v[0] = 1.0;
    ASSERT_TRUE(rows->evaluate(jb.data(), je.data(), out_e.data()));
    ASSERT_TRUE(rows->change(jb.data(), je.data(), out_c.data()));
    for (std::size_t i = 0; i < d.size(); ++i) {
      EXPECT_EQ(out_e[i].v[0], out_c[i].v[0]) << effect().spec.parameters[k].name << ", row " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(EveryRegisteredEffect, EffectConformance, testing::ValuesIn(effect_names()), test_name);

}  // namespace
}  // namespace fitbench
