// The global stage: finding the global minimum from a poor start, reproducibility, the basin
// catalogue, bound errors and the three NLopt methods.
#include "fitbench/core/global.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <gtest/gtest.h>

#include "fitbench/errors.h"
#include "fitbench/models/effect.h"
#include "fitbench/models/make_model.h"
#include "fitbench/models/registry.h"

#include "../support/common.h"
#include "../support/example_data.h"

namespace fitbench::core {
namespace {

using testing_support::model;

// A lightly damped ring-down (ζ = 0.02: about five visible cycles in the example's 0.6 s), so the cost
// has local minima at other frequencies; 5 µm noise, sigma known. Noise seed 12: a realisation whose
// least-squares estimates all lie within 1σ of the truth (checked with the local fit from the
// data-driven guess), so "the 95% intervals cover the truth" tests the search, not the luck of the draw.
// x0, zeta, omega, v0, offset: the damped cosine of amplitude 1 mm and phase 0 (v0 = −ζω x0).
const std::vector<double> kTruth = {1.0e-3, 0.02, 54.0, -0.02 * 54.0 * 1.0e-3, 0.0};

Dataset ring_down(double sigma = 5e-6, std::uint64_t seed = 12) {
  return testing_support::example_dataset(model("decay"), sigma, seed, true, kTruth);
}

// The data-driven table with the card's bounds for the global stage and a poor start: omega = 5 rad/s
// instead of the guess (≈ 54). (In the decay model's (x0, zeta, omega, v0, offset) form, where x0, v0
// and the offset enter linearly, the local fit from omega = 20 rad/s, this test's start before that
// form, reaches the truth; from 5 rad/s it ends at 1.55 rad/s.)
ParameterTable poor_start(Dataset& ds, double omega_min = 1.0) {
  ParameterTable t = make_parameter_table(model("decay"), ds);
  // x0 within ±10 mm, v0 within ±0.5 m/s (10 mm at 50 rad/s).
  const double bounds[5][2] = {{-0.01, 0.01}, {0.0, 0.9}, {omega_min, 200.0}, {-0.5, 0.5}, {-1e-3, 1e-3}};
  for (std::size_t k = 0; k < 5; ++k) {
    t[k].lower = bounds[k][0];
    t[k].upper = bounds[k][1];
    t[k].initial = t[k].value = std::clamp(t[k].initial, t[k].lower, t[k].upper);
  }
  t[2].initial = t[2].value = std::max(5.0, omega_min);
  t[2].initial_source = "card";
  return t;
}

GlobalOptions quiet(const std::string& method = "multistart", int evaluations = 0) {
  GlobalOptions o;
  o.method = method;
  o.max_evaluations = evaluations;
  o.progress = false;
  return o;
}

// An NLopt search that runs to its budget (no convergence window), as before the window existed.
GlobalOptions to_budget(const std::string& method, int evaluations) {
  GlobalOptions o = quiet(method, evaluations);
  o.convergence_window = -1;
  return o;
}

void expect_covers_truth(const FitResult& r, const std::string& label) {
  ASSERT_TRUE(r.converged()) << label << ": " << r.solver_message;
  ASSERT_TRUE(r.covariance_available) << label << ": " << r.covariance_message;
  for (std::size_t k = 0; k < kTruth.size(); ++k) {
    const auto& e = r.parameters[k];
    EXPECT_LE(*e.ci95_low, kTruth[k]) << label << ": " << e.parameter.name << " = " << e.parameter.value;
    EXPECT_GE(*e.ci95_high, kTruth[k]) << label << ": " << e.parameter.name << " = " << e.parameter.value;
  }
}

TEST(Global, FindsTheTruthWhereTheLocalFitFromAPoorStartDoesNot) {
  const auto& m = model("decay");
  Dataset ds = ring_down();
  const ParameterTable table = poor_start(ds);

  const FitResult local = fit(m, ds, table);
  const double local_omega = local.parameters[2].parameter.value;
  EXPECT_TRUE(!local.converged() || std::abs(local_omega - kTruth[2]) > 1.0)
      << "the local fit from omega = 5 should miss the truth; it found omega = " << local_omega;

  const GlobalResult g = fit_global(m, ds, table, quiet());
  expect_covers_truth(g.best, "crs2");
  // The same minimum as the local fit from the data-driven guess.
  Dataset guessed = ring_down();
  const FitResult reference = fit(m, guessed, make_parameter_table(m, guessed));
  expect_covers_truth(reference, "local fit from the data-driven guess");
  for (std::size_t k = 0; k < kTruth.size(); ++k) {
    EXPECT_NEAR(g.best.parameters[k].parameter.value, reference.parameters[k].parameter.value,
                1e-3 * *reference.parameters[k].stderr_value)
        << reference.parameters[k].parameter.name;
  }
  EXPECT_LT(0.5 * g.best.metrics.chi2, 0.5 * local.metrics.chi2 * 1e-2);
  // Stopped by its rule, well inside the default budget 2000 · (5 + 1).
  EXPECT_TRUE(g.converged) << g.message;
  EXPECT_EQ(g.max_evaluations, 12000);
  EXPECT_LT(g.evaluations, g.max_evaluations);
  EXPECT_EQ(g.search_evaluations, 0);
  EXPECT_EQ(g.evaluations, g.polish_evaluations);
  EXPECT_EQ(g.basins[0].hits, 3u) << g.message;  // the rule: the lowest basin reached by 3 polished starts
  EXPECT_GE(g.starts, 3u);
  EXPECT_EQ(g.method, "multistart");
  EXPECT_EQ(g.seed, GlobalOptions{}.seed);
  ASSERT_FALSE(g.basins.empty());
  EXPECT_DOUBLE_EQ(g.basins[0].cost, 0.5 * g.best.metrics.chi2);
  EXPECT_EQ(g.basins[0].parameters, g.best.values());
  EXPECT_EQ(g.basins[0].status, FitStatus::kConverged);
  // The polished start is recorded as coming from the global stage; the rest is a plain core::fit.
  for (const auto& e : g.best.parameters) EXPECT_EQ(e.parameter.initial_source, "global") << e.parameter.name;
  EXPECT_TRUE(g.best.provenance.empty());
  EXPECT_EQ(g.best.parameters[2].parameter.lower, 1.0);
  EXPECT_NE(g.message.find("multistart (Ceres polishes from scrambled Sobol starts): " + std::to_string(g.evaluations) +
                           " evaluations (budget 12000), converged: the lowest basin was reached by 3 polished starts; " +
                           std::to_string(g.starts) + " starts screened, "),
            std::string::npos)
      << g.message;
}

TEST(Global, EvaluationsCountEveryPolishWithAJacobianAsOnePlusFreeParameters) {
  const auto& m = model("decay");
  Dataset ds = ring_down();
  const ParameterTable table = poor_start(ds);
  // One start, one polish: the count is the polish's own, rebuilt from the fit the global stage made.
  GlobalOptions one = quiet();
  one.basin_hits = 1;
  one.batch = 1;
  const GlobalResult g = fit_global(m, ds, table, one);
  ASSERT_TRUE(g.converged) << g.message;
  EXPECT_EQ(g.starts, 1u);
  FitOptions screen;
  screen.max_iterations = one.screen_iterations;
  screen.max_restarts = 0;
  // The first start is the table's, through the unit box: x = lower + width · (x − lower) / width.
  ParameterTable first = table;
  for (std::size_t k = 0; k < first.size(); ++k) {
    const double w = first[k].upper - first[k].lower;
    first[k].initial = first[k].value = first[k].lower + w * ((first[k].initial - first[k].lower) / w);
  }
  const FitResult screened = fit(m, ds, first, screen);
  ParameterTable from = table;
  for (std::size_t k = 0; k < from.size(); ++k) from[k].initial = from[k].value = screened.values()[k];
  const FitResult continued = fit(m, ds, from);
  EXPECT_EQ(continued.values(), g.best.values());
  const auto count = [](const FitResult& r) { return r.total_residual_evaluations + 6 * r.total_jacobian_evaluations; };
  EXPECT_EQ(g.evaluations, count(screened) + count(continued));
  EXPECT_EQ(g.to_json()["evaluations"], g.evaluations);
}

TEST(Global, MultistartBudgetStopsTheSearchButNotTheFirstPolish) {
  const auto& m = model("decay");
  Dataset ds = ring_down();
  const ParameterTable table = poor_start(ds);
  const GlobalResult g = fit_global(m, ds, table, quiet("multistart", 10));
  EXPECT_FALSE(g.converged);
  EXPECT_EQ(g.stop, "evaluation budget spent");
  EXPECT_EQ(g.basins.size(), 1u);
  EXPECT_EQ(g.basins[0].hits, 1u);
  EXPECT_GT(g.evaluations, 10);  // the one screen and the one polish are always made
  EXPECT_EQ(g.starts, 1u);
  EXPECT_EQ(g.to_json()["converged"], false);
}

TEST(Global, NloptSearchRunsToItsBudgetWithoutAWindow) {
  const auto& m = model("decay");
  Dataset ds = ring_down();
  const ParameterTable table = poor_start(ds);
  const GlobalResult g = fit_global(m, ds, table, to_budget("crs2", 3000));
  expect_covers_truth(g.best, "crs2 to its budget");
  EXPECT_GE(g.search_evaluations, 3000);
  EXPECT_LE(g.search_evaluations, 3100);  // NLopt may finish the step it is in
  EXPECT_GT(g.polish_evaluations, 0);
  EXPECT_EQ(g.evaluations, g.search_evaluations + g.polish_evaluations);
  EXPECT_FALSE(g.converged);
  EXPECT_EQ(g.stop, "MAXEVAL_REACHED");
  EXPECT_NE(g.message.find("crs2 (NLopt GN_CRS2_LM)"), std::string::npos) << g.message;
}

TEST(Global, NloptSearchStopsWhenTheBestCostStalls) {
  const auto& m = model("decay");
  Dataset ds = ring_down();
  const ParameterTable table = poor_start(ds);
  const GlobalResult g = fit_global(m, ds, table, quiet("crs2", 100000));
  expect_covers_truth(g.best, "crs2 with its convergence window");
  EXPECT_TRUE(g.converged) << g.message;
  EXPECT_EQ(g.stop, "converged: the best cost improved by less than 1e-06 (relative) over the last 1200 evaluations");
  EXPECT_GE(g.search_evaluations, 1200);   // at least one window
  EXPECT_LT(g.search_evaluations, 100000);
  // Run to the evaluation where it stopped, the same seed reaches the same best point: the rule stopped a
  // search that a bigger budget would not have improved beyond the tolerance by then.
  const GlobalResult same = fit_global(m, ds, table, to_budget("crs2", g.search_evaluations));
  EXPECT_EQ(same.basins[0].cost, g.basins[0].cost);
}

TEST(Global, SameSeedSameRun) {
  const auto& m = model("decay");
  Dataset ds = ring_down();
  const ParameterTable table = poor_start(ds);
  const GlobalResult a = fit_global(m, ds, table, quiet());
  const GlobalResult b = fit_global(m, ds, table, quiet());
  EXPECT_EQ(a.best.values(), b.best.values());  // bit for bit
  EXPECT_EQ(a.evaluations, b.evaluations);
  ASSERT_EQ(a.basins.size(), b.basins.size());
  for (std::size_t i = 0; i < a.basins.size(); ++i) {
    EXPECT_EQ(a.basins[i].cost, b.basins[i].cost);
    EXPECT_EQ(a.basins[i].parameters, b.basins[i].parameters);
    EXPECT_EQ(a.basins[i].hits, b.basins[i].hits);
    EXPECT_EQ(a.basins[i].status, b.basins[i].status);
  }
  EXPECT_EQ(a.to_json().dump(), b.to_json().dump());
  EXPECT_EQ(a.best.to_json().dump(), b.best.to_json().dump());

  const auto settings = quiet().to_json();
  EXPECT_EQ(settings["method"], "multistart");
  EXPECT_EQ(settings["seed"], GlobalOptions{}.seed);
  EXPECT_EQ(settings["max_evaluations"], 0);  // as given: the default budget
  EXPECT_EQ(settings["basin_hits"], 3);
  EXPECT_EQ(settings["screen_iterations"], 5);
  EXPECT_FALSE(settings.contains("local_method"));
  EXPECT_FALSE(settings.contains("convergence_window"));
  const auto crs2 = quiet("crs2", 3000).to_json();
  EXPECT_EQ(crs2["max_evaluations"], 3000);
  EXPECT_EQ(crs2["convergence_window"], 0);
  EXPECT_EQ(crs2["convergence_tolerance"], 1e-6);
  EXPECT_FALSE(crs2.contains("basin_hits"));
  EXPECT_EQ(quiet("mlsl").to_json()["local_method"], "lbfgs");

  // Another seed is another search (its evaluations and candidates may differ), but the same minimum.
  GlobalOptions other = quiet();
  other.seed = 42;
  const GlobalResult c = fit_global(m, ds, table, other);
  EXPECT_EQ(c.seed, 42u);
  EXPECT_EQ(c.to_json()["seed"], 42u);
  ASSERT_FALSE(c.basins.empty());
  EXPECT_NEAR(c.basins[0].cost, a.basins[0].cost, 1e-8 * a.basins[0].cost);
  EXPECT_NEAR(c.best.parameters[2].parameter.value, a.best.parameters[2].parameter.value,
              1e-4 * (200.0 - 1.0));
}

// A record holding two modes (the ring-down and a weaker second mode at 2.5 ω, 0.6 of its amplitude):
// the single-mode decay model has a minimum at each frequency, and MLSL's local searches end in both.
// (Noise alone no longer makes several minima: in the (x0, zeta, omega, v0, offset) form x0, v0 and
// the offset enter linearly, and the noisy single ring-down this test used has one basin.)
Dataset two_mode_record() {
  const models::Model two_modes =
      models::compose(model("decay"), {models::Registry::instance().find_effect("decay", "second_mode")});
  std::vector<double> truth = kTruth;
  for (double v : {0.6e-3, 0.02, 2.5, 0.0}) truth.push_back(v);  // A2, zeta2, ratio, phi2
  return testing_support::example_dataset(two_modes, 5e-6, 12, true, truth);
}

TEST(Global, BasinCatalogueOfAMultimodalFit) {
  const auto& m = model("decay");
  Dataset ds = two_mode_record();
  const ParameterTable table = poor_start(ds, 5.0);
  const GlobalOptions options = to_budget("mlsl", 3000);
  const GlobalResult g = fit_global(m, ds, table, options);

  ASSERT_GT(g.basins.size(), 1u) << g.message;
  std::size_t hits = 0;
  for (const auto& b : g.basins) {
    EXPECT_GE(b.hits, 1u);
    EXPECT_EQ(b.parameters.size(), 5u);
    hits += b.hits;
  }
  // Every polished point is in exactly one basin.
  EXPECT_NE(g.message.find(std::to_string(hits) + " points polished into " + std::to_string(g.basins.size()) + " basins"),
            std::string::npos)
      << g.message;
  EXPECT_LE(hits, options.polish);
  EXPECT_TRUE(std::is_sorted(g.basins.begin(), g.basins.end(),
                             [](const Basin& a, const Basin& b) { return a.cost < b.cost; }));
  for (std::size_t i = 1; i < g.basins.size(); ++i) EXPECT_GT(g.basins[i].cost, g.basins[0].cost);
  // The lowest basin is the truth, and it is `best`.
  EXPECT_NEAR(g.basins[0].parameters[2], kTruth[2], 0.5);
  EXPECT_EQ(g.basins[0].parameters, g.best.values());
  // At least one other basin is a genuine oscillation at another frequency (not the zero-amplitude valley).
  bool other_frequency = false;
  for (std::size_t i = 1; i < g.basins.size(); ++i) {
    const auto& p = g.basins[i].parameters;
    if (std::hypot(p[0], p[3] / p[2]) > 1e-4 && std::abs(p[2] - kTruth[2]) > 3.0) other_frequency = true;
  }
  EXPECT_TRUE(other_frequency);

  const auto j = g.to_json();
  EXPECT_EQ(j["method"], "mlsl");
  EXPECT_EQ(j["seed"], options.seed);
  EXPECT_EQ(j["evaluations"], g.evaluations);
  EXPECT_EQ(j["max_evaluations"], options.max_evaluations);
  EXPECT_EQ(j["search_evaluations"], g.search_evaluations);
  EXPECT_EQ(j["polish_evaluations"], g.polish_evaluations);
  EXPECT_EQ(j["starts"], hits);
  EXPECT_EQ(j["converged"], false);
  EXPECT_EQ(j["stop"], "MAXEVAL_REACHED");
  EXPECT_EQ(j["message"], g.message);
  ASSERT_EQ(j["basins"].size(), g.basins.size());
  for (std::size_t i = 0; i < g.basins.size(); ++i) {
    const auto& jb = j["basins"][i];
    EXPECT_EQ(jb["cost"].get<double>(), g.basins[i].cost);
    EXPECT_EQ(jb["hits"], g.basins[i].hits);
    EXPECT_EQ(jb["status"], to_string(g.basins[i].status));
    EXPECT_EQ(jb["parameters"]["omega"].get<double>(), g.basins[i].parameters[2]);
    EXPECT_EQ(jb["parameters"].size(), 5u);
  }
  EXPECT_EQ(j.size(), 13u);  // with equivalence_level and equivalent_basins
}

TEST(Global, EveryFreeParameterNeedsFiniteBounds) {
  const auto& m = model("decay");
  Dataset ds = ring_down();
  const auto message = [&](const ParameterTable& t) {
    try {
      fit_global(m, ds, t, quiet());
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // The model's own bounds: x0 in (−∞, ∞) is the first free parameter without finite bounds.
  ParameterTable t = make_parameter_table(m, ds);
  EXPECT_EQ(message(t),
            "parameters.x0: the global stage needs finite bounds: give parameters.x0.min and .max in the card "
            "(now [-inf, inf])");
  t = poor_start(ds);
  t[3].lower = -models::kInf;
  t[3].upper = models::kInf;
  EXPECT_EQ(message(t),
            "parameters.v0: the global stage needs finite bounds: give parameters.v0.min and .max in the card "
            "(now [-inf, inf])");
  t[3].fixed = true;  // a fixed parameter needs no bounds
  t[4].lower = -models::kInf;
  EXPECT_EQ(message(t),
            "parameters.offset: the global stage needs finite bounds: give parameters.offset.min and .max in the "
            "card (now [-inf, 0.001])");
  try {
    fit_global(m, ds, t, quiet());
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "parameters.offset");
  }
}

TEST(Global, EachMethodFindsTheGlobalMinimum) {
  const auto& m = model("decay");
  Dataset ds = ring_down();
  const ParameterTable table = poor_start(ds);
  double reference = 0.0;
  for (const std::string method : {"multistart", "crs2", "isres", "mlsl"}) {
    const GlobalResult g = fit_global(m, ds, table, quiet(method));
    EXPECT_EQ(g.method, method);
    expect_covers_truth(g.best, method);
    ASSERT_FALSE(g.basins.empty());
    if (reference == 0.0) reference = g.basins[0].cost;
    EXPECT_NEAR(g.basins[0].cost, reference, 1e-8 * reference) << method;
    EXPECT_GE(g.evaluations, 1) << method;
  }
  // MLSL with the derivative-free local optimiser.
  GlobalOptions bobyqa = quiet("mlsl");
  bobyqa.local_method = "bobyqa";
  const GlobalResult g = fit_global(m, ds, table, bobyqa);
  expect_covers_truth(g.best, "mlsl + bobyqa");
  EXPECT_NE(g.message.find("LN_BOBYQA"), std::string::npos) << g.message;
}

TEST(Global, UnknownMethodIsAnInputError) {
  const auto& m = model("decay");
  Dataset ds = ring_down();
  const ParameterTable table = poor_start(ds);
  try {
    fit_global(m, ds, table, quiet("simplex"));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "global.method");
    EXPECT_EQ(std::string(e.what()), "global.method: unknown global method 'simplex' (use multistart, crs2, isres or mlsl)");
  }
  GlobalOptions o = quiet("mlsl");
  o.local_method = "newton";
  try {
    fit_global(m, ds, table, o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "global.local_method");
    EXPECT_NE(std::string(e.what()).find("'newton'"), std::string::npos) << e.what();
  }
  o = quiet();
  o.max_evaluations = -1;
  EXPECT_THROW(fit_global(m, ds, table, o), InputError);
  o = quiet();
  o.polish = 0;
  EXPECT_THROW(fit_global(m, ds, table, o), InputError);
  o = quiet();
  o.basin_hits = 0;
  try {
    fit_global(m, ds, table, o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "global.basin_hits: must be at least 1 (got 0)");
  }
  o = quiet();
  o.screen_iterations = 0;
  EXPECT_THROW(fit_global(m, ds, table, o), InputError);
}

TEST(Global, ProgressEveryThousandEvaluationsAndAtTheEnd) {
  const auto& m = model("decay");
  Dataset ds = ring_down();
  const ParameterTable table = poor_start(ds);
  std::ostringstream out;
  GlobalOptions o = to_budget("isres", 2500);
  o.progress = true;
  o.progress_stream = &out;
  const GlobalResult g = fit_global(m, ds, table, o);
  std::istringstream lines(out.str());
  std::vector<std::string> got;
  for (std::string line; std::getline(lines, line);) got.push_back(line);
  ASSERT_EQ(got.size(), 3u) << out.str();
  EXPECT_EQ(got[0].rfind("global: 1000 evaluations, best cost ", 0), 0u) << got[0];
  EXPECT_EQ(got[1].rfind("global: 2000 evaluations, best cost ", 0), 0u) << got[1];
  EXPECT_EQ(got[2].rfind("global: " + std::to_string(g.search_evaluations) + " evaluations, best cost ", 0), 0u) << got[2];
  // The costs reported never increase.
  const auto cost = [](const std::string& s) { return std::stod(s.substr(s.rfind(' ') + 1)); };
  EXPECT_LE(cost(got[1]), cost(got[0]));
  EXPECT_LE(cost(got[2]), cost(got[1]));
  // The search minimises the cost Ceres minimises: polishing the best point can only lower it.
  EXPECT_GE(cost(got[2]), g.basins[0].cost * (1 - 1e-9));

  o.progress = false;
  std::ostringstream silent;
  o.progress_stream = &silent;
  fit_global(m, ds, table, o);
  EXPECT_TRUE(silent.str().empty());
}

TEST(Global, OneParameterModelAndFixedParameters) {
  // drag: a single free parameter (C_D) in [0, 1].
  const auto& drag = model("drag");
  Dataset ds = testing_support::example_dataset(drag, 1e-4, 3, true);
  ParameterTable t = make_parameter_table(drag, ds);
  t[0].lower = 0.0;
  t[0].upper = 1.0;
  for (const std::string method : {"multistart", "crs2", "isres", "mlsl"}) {
    const GlobalResult g = fit_global(drag, ds, t, quiet(method, 500));
    ASSERT_TRUE(g.best.converged()) << method;
    EXPECT_NEAR(g.best.parameters[0].parameter.value, drag.spec.example.parameters[0], 3 * *g.best.parameters[0].stderr_value)
        << method;
    EXPECT_EQ(g.basins.size(), 1u) << method << ": " << g.message;
  }
  // Without a sigma the cost is ½ Σ r².
  Dataset unweighted = testing_support::example_dataset(drag, 1e-4, 3, false);
  const GlobalResult u = fit_global(drag, unweighted, t, quiet("crs2", 300));
  EXPECT_DOUBLE_EQ(u.basins[0].cost, 0.5 * u.best.metrics.ssr);
  // decay with offset and v0 fixed (at their truth): only the free parameters are searched and polished.
  const auto& decay = model("decay");
  Dataset rd = ring_down();
  ParameterTable p = poor_start(rd);
  p[3].fixed = p[4].fixed = true;
  p[3].initial = p[3].value = kTruth[3];
  p[4].initial = p[4].value = 0.0;
  p[3].lower = -models::kInf;  // fixed: its bounds do not matter
  const GlobalResult g = fit_global(decay, rd, p, quiet());
  ASSERT_TRUE(g.best.converged());
  EXPECT_EQ(g.best.parameters[3].parameter.value, kTruth[3]);
  EXPECT_EQ(g.best.parameters[4].parameter.value, 0.0);
  EXPECT_EQ(g.best.parameters[3].parameter.initial_source, p[3].initial_source);
  EXPECT_NEAR(g.best.parameters[2].parameter.value, kTruth[2], 0.1);
}

// ----------------------------------------------------------------------------------------------
// The equivalence set.

// y = a² x: a and −a predict alike, so the search over [−2, 2] finds two basins of one cost.
struct SquareSlope {
  static constexpr int kNumParameters = 1;
  double x, y;
  template <typename T>
  bool operator()(const T* p, T* residual) const {
    residual[0] = p[0] * p[0] * x - y;
    return true;
  }
  static models::ModelSpec spec() {
    return testing_support::xy_spec("square_slope", {{"a", "1", 0.5, -2.0, 2.0, "square root of the slope, either sign"}});
  }
  static SquareSlope observation(const models::Observations& d, std::size_t i) {
    return {d.variable("x")[i], d.variable("y")[i]};
  }
};

TEST(GlobalEquivalence, TwoMinimaOfOneCostFormTheEquivalenceSet) {
  const models::Model m = models::make_model<SquareSlope>();
  std::vector<double> x, y;
  for (int i = 1; i <= 20; ++i) {
    x.push_back(i);
    y.push_back(1.44 * i + (i % 2 ? 0.05 : -0.05));
  }
  const GlobalResult g = fit_global(m, testing_support::xy_dataset(x, y, 0.05), testing_support::default_table(m), quiet());
  ASSERT_GE(g.basins.size(), 2u);
  ASSERT_EQ(g.equivalent_basins, 2u);
  EXPECT_TRUE(g.basins[0].equivalent);
  EXPECT_TRUE(g.basins[1].equivalent);
  EXPECT_NEAR(g.basins[0].parameters[0], -g.basins[1].parameters[0], 1e-9);
  EXPECT_NEAR(std::abs(g.basins[0].parameters[0]), 1.2, 1e-3);
  // The level is q² with the normal quantile (the sigma is known): χ²₀.₉₅(1).
  EXPECT_NEAR(g.equivalence_level, 1.959963984540054 * 1.959963984540054, 1e-12);
  const nlohmann::json j = g.to_json();
  EXPECT_EQ(j["equivalent_basins"], 2);
  EXPECT_EQ(j["basins"][1]["equivalent"], true);
  EXPECT_CONTAINS(g.report(), "2 basins fit equally well within the noise");
  bool warned = false;
  for (const auto& w : g.best.warnings) warned = warned || testing_support::contains(w, "2 basins of the global stage fit equally well");
  EXPECT_TRUE(warned);
}

TEST(GlobalEquivalence, AWorseBasinIsNotEquivalent) {
  // Minima at other frequencies, all worse than the truth.
  Dataset ds = two_mode_record();
  const GlobalResult g = fit_global(model("decay"), ds, poor_start(ds, 5.0), to_budget("mlsl", 3000));
  ASSERT_GE(g.basins.size(), 2u) << g.message;
  EXPECT_EQ(g.equivalent_basins, 1u);
  EXPECT_TRUE(g.basins[0].equivalent);
  const double sigma2 = 1.0;  // the ring-down tells its sigma
  for (std::size_t b = 1; b < g.basins.size(); ++b) {
    EXPECT_FALSE(g.basins[b].equivalent) << b;
    EXPECT_GT(2.0 * (g.basins[b].cost - g.basins[0].cost) / sigma2, g.equivalence_level) << b;
  }
  EXPECT_FALSE(testing_support::contains(g.report(), "fit equally well"));
  for (const auto& w : g.best.warnings) EXPECT_FALSE(testing_support::contains(w, "fit equally well")) << w;
}

}  // namespace
}  // namespace fitbench::core
