// The fit result's report and parameter JSON (src/core/fit_result.cc).
#include "fitbench/core/fit.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fitbench/core/synth.h"
#include "fitbench/models/registry.h"

#include "../support/example_data.h"
#include "../support/shipped_fit.h"
#include "../support/common.h"

namespace fitbench::core {
namespace {

using nlohmann::json;

using testing_support::model;

// The model's example grid with seeded noise (tests/support/example_data.h).
Dataset noisy_example(const models::Model& m, double sigma, std::uint64_t seed, bool tell_sigma) {
  return testing_support::example_dataset(m, sigma, seed, tell_sigma);
}

FitResult drag_fit(bool tell_sigma = false) {
  const auto& m = model("drag");
  Dataset ds = noisy_example(m, 1e-4, 5, tell_sigma);
  ds.card.title = "Drag of the test body";
  return fit(m, ds, make_parameter_table(m, ds));
}

FitResult decay_fit() {
  const auto& m = model("decay");
  Dataset ds = noisy_example(m, 5e-6, 11, true);
  return fit(m, ds, make_parameter_table(m, ds));
}

// Decay with the initial displacement and velocity fixed at zero (no motion): damping and frequency
// have no effect, so the covariance is not available (see fit_test.cc).
FitResult unidentifiable_decay_fit() {
  const auto& m = model("decay");
  Dataset ds = noisy_example(m, 5e-6, 3, true);
  ParameterTable table = make_parameter_table(m, ds);
  for (std::size_t k : {0u, 3u}) {  // x0, v0
    table[k].fixed = true;
    table[k].initial = table[k].value = 0.0;
  }
  return fit(m, ds, table);
}

std::string printf_g(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

using testing_support::contains;

#define EXPECT_NOT_CONTAINS(haystack, needle)                                                 \
  EXPECT_FALSE(contains((haystack), (needle))) << "did not expect\n  [" << (needle)           \
                                               << "]\nin\n  [" << (haystack) << "]"

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// The report line of parameter `name` in the "Parameters (SI)" table.
std::string parameter_line(const std::string& report, const std::string& name) {
  bool in_table = false;
  for (const auto& line : lines(report)) {
    if (line.rfind("Parameters (SI)", 0) == 0) in_table = true;
    else if (line.empty()) in_table = false;
    else if (in_table && line.rfind("  " + name + " ", 0) == 0) return line;
  }
  return "";
}

std::set<std::string> keys(const json& j) {
  std::set<std::string> out;
  for (auto it = j.begin(); it != j.end(); ++it) out.insert(it.key());
  return out;
}

// ---------------------------------------------------------------- report()

TEST(FitResultReport, ShowsEachParameterWithUnitStderrAndInterval) {
  for (const FitResult& r : {drag_fit(), decay_fit()}) {
    SCOPED_TRACE(r.model);
    ASSERT_TRUE(r.converged()) << r.solver_message;
    ASSERT_TRUE(r.covariance_available) << r.covariance_message;
    const std::string text = r.report();
    for (const auto& e : r.parameters) {
      const std::string line = parameter_line(text, e.parameter.name);
      ASSERT_FALSE(line.empty()) << "no line for " << e.parameter.name << " in\n" << text;
      EXPECT_CONTAINS(line, printf_g(e.parameter.value, 9));
      EXPECT_CONTAINS(line, " " + e.parameter.unit + " ");
      ASSERT_TRUE(e.stderr_value.has_value()) << e.parameter.name;
      EXPECT_CONTAINS(line, " " + printf_g(*e.stderr_value, 3) + " ");
      EXPECT_CONTAINS(line, "[" + printf_g(*e.ci95_low, 6) + ", " + printf_g(*e.ci95_high, 6) + "]");
      EXPECT_CONTAINS(line, "start " + printf_g(e.parameter.initial, 4) + " (" + e.parameter.initial_source + ")");
    }
  }
}

TEST(FitResultReport, HeaderStatusAndStatistics) {
  FitResult r = drag_fit();
  r.provenance = {{"dataset", "runs/drag.csv"}, {"rows_in_file", 15}, {"card", "runs/drag.json"}};
  const std::string text = r.report();
  EXPECT_EQ(text.rfind("fitbench fit: model drag  (Drag of the test body)\n", 0), 0u) << text;
  EXPECT_CONTAINS(text, "  data   runs/drag.csv  (12 of 15 rows used)\n");
  EXPECT_CONTAINS(text, "  card   runs/drag.json\n");
  EXPECT_CONTAINS(text, "  status converged after " + std::to_string(r.iterations) + " iterations, " +
                            std::to_string(r.residual_evaluations) + " residual / " +
                            std::to_string(r.jacobian_evaluations) + " Jacobian evaluations\n");
  EXPECT_CONTAINS(text, "         " + r.solver_message + "\n");
  EXPECT_CONTAINS(text, "\nParameters (SI)\n");
  EXPECT_CONTAINS(text, "  n 12, free parameters 1, dof 11, unweighted (covariance scaled by the residual variance)\n");
  EXPECT_CONTAINS(text, "  rmse " + printf_g(r.metrics.rmse, 6) + " N, max |error| " +
                            printf_g(r.metrics.max_abs_error, 6) + " N, R^2 " + printf_g(r.metrics.r2, 8) +
                            ", reduced chi^2 " + printf_g(r.metrics.reduced_chi2, 6) + "\n");
  EXPECT_CONTAINS(text, "  AICc " + printf_g(r.metrics.aicc, 8) + ", BIC " + printf_g(r.metrics.bic, 8) + "\n");
  // One free parameter: no correlation table; drag has no derived quantities; a clean fit: no warnings.
  EXPECT_NOT_CONTAINS(text, "Correlations");
  EXPECT_NOT_CONTAINS(text, "Derived quantities");
  ASSERT_TRUE(r.warnings.empty());
  EXPECT_NOT_CONTAINS(text, "Warnings");
}

TEST(FitResultReport, WeightedFitSaysSo) {
  const FitResult r = drag_fit(true);
  EXPECT_CONTAINS(r.report(), "  n 12, free parameters 1, dof 11, weighted by the card's sigma\n");
}

TEST(FitResultReport, CorrelationsAndDerivedQuantitiesWithPlusMinus) {
  const FitResult r = decay_fit();
  ASSERT_TRUE(r.covariance_available);
  const std::string text = r.report();
  EXPECT_CONTAINS(text, "\nCorrelations\n");
  EXPECT_CONTAINS(text, "\nDerived quantities (delta method)\n");
  ASSERT_FALSE(r.derived.empty());
  for (const auto& d : r.derived) {
    ASSERT_TRUE(d.stderr_value.has_value()) << d.name;
    EXPECT_CONTAINS(text, "  " + d.name);
    EXPECT_CONTAINS(text, printf_g(d.value, 6));
    EXPECT_CONTAINS(text, "± " + printf_g(*d.stderr_value, 3));
    EXPECT_CONTAINS(text, d.description);
  }
  // The diagonal of the correlation table.
  EXPECT_CONTAINS(text, "+1.000");
  EXPECT_CONTAINS(text, "  rmse " + printf_g(r.metrics.rmse, 6) + " m,");
}

// Rows from several channels: each channel's rmse and largest error from its own rows, in its unit,
// in the report and the JSON; with one unit for all (here rad) the overall rmse is printed too, with
// units that differ (the swimmer's) only the channels'.
TEST(FitResultReport, RowsFromSeveralChannelsGetEachChannelsRmseInItsUnit) {
  const testing_support::ShippedFit f = testing_support::fit_shipped("links_004_table2");
  FitResult r = f.result;
  ASSERT_TRUE(r.converged());
  ASSERT_EQ(r.residuals.size(), 300u);  // channel after channel, 100 rows each
  ASSERT_EQ(r.metrics.channels.size(), 3u);
  const json j = r.to_json()["metrics"]["channels"];
  ASSERT_EQ(j.size(), 3u);
  for (std::size_t c = 0; c < 3; ++c) {
    double ss = 0.0, largest = 0.0;
    for (std::size_t i = 100 * c; i < 100 * (c + 1); ++i) {
      ss += r.residuals[i] * r.residuals[i];
      largest = std::max(largest, std::abs(r.residuals[i]));
    }
    const FitMetrics::Channel& k = r.metrics.channels[c];
    EXPECT_EQ(k.name, "p" + std::to_string(c + 1));
    EXPECT_EQ(k.unit, "rad");
    EXPECT_EQ(k.n, 100u);
    EXPECT_NEAR(k.rmse, std::sqrt(ss / 100.0), 1e-14 * k.rmse);
    EXPECT_EQ(k.max_abs_error, largest);
    EXPECT_EQ(j[c], json({{"name", k.name}, {"unit", "rad"}, {"n", 100}, {"rmse", k.rmse}, {"max_abs_error", largest}}));
    EXPECT_CONTAINS(r.report(), "  channel " + k.name + ": 100 rows, rmse " + printf_g(k.rmse, 6) + " rad, max |error| " +
                                    printf_g(largest, 6) + " rad\n");
  }
  EXPECT_EQ(r.output_unit, "rad");
  EXPECT_CONTAINS(r.report(), "  rmse " + printf_g(r.metrics.rmse, 6) + " rad, max |error| ");
  r.output_unit.clear();  // as for channels in different units
  EXPECT_NOT_CONTAINS(r.report(), "  rmse ");
  EXPECT_CONTAINS(r.report(), "  R^2 " + printf_g(r.metrics.r2, 8) + ", reduced chi^2 ");
  EXPECT_CONTAINS(r.report(), "  channel p3: 100 rows, rmse ");
  // A single response has no channel entries.
  EXPECT_TRUE(drag_fit().metrics.channels.empty());
  EXPECT_FALSE(drag_fit().to_json()["metrics"].contains("channels"));
}

TEST(FitResultReport, WarningsSectionListsEveryWarning) {
  // Truth C_D = 0.12 but at most 0.1 allowed: the parameter ends at its bound, with a warning.
  const auto& m = model("drag");
  Dataset ds = noisy_example(m, 1e-5, 9, true);
  ParameterTable table = make_parameter_table(m, ds);
  table[0].upper = 0.1;
  table[0].initial = table[0].value = 0.05;
  const FitResult r = fit(m, ds, table);
  ASSERT_FALSE(r.warnings.empty());
  const std::string text = r.report();
  EXPECT_CONTAINS(text, "\nWarnings\n");
  for (const auto& w : r.warnings) EXPECT_CONTAINS(text, "  - " + w + "\n");
  EXPECT_CONTAINS(parameter_line(text, "C_D"), "AT BOUND");
  // The warnings come last.
  EXPECT_LT(text.find("\nStatistics\n"), text.find("\nWarnings\n"));
}

TEST(FitResultReport, NoUncertaintiesWithoutCovariance) {
  const FitResult r = unidentifiable_decay_fit();
  ASSERT_FALSE(r.covariance_available);
  const std::string text = r.report();
  EXPECT_CONTAINS(text, "\nParameters (SI)  [no uncertainties: see warnings]\n");
  EXPECT_NOT_CONTAINS(text, "Correlations");
  EXPECT_NOT_CONTAINS(text, "±");
  EXPECT_CONTAINS(text, "\nWarnings\n");
  EXPECT_CONTAINS(text, "  - " + r.covariance_message + "\n");
  EXPECT_CONTAINS(parameter_line(text, "x0"), "fixed");
  EXPECT_CONTAINS(parameter_line(text, "v0"), "fixed");
  for (const auto& e : r.parameters) {
    const std::string line = parameter_line(text, e.parameter.name);
    ASSERT_FALSE(line.empty()) << e.parameter.name;
    // No stderr and no interval: both columns show "-".
    std::istringstream cols(line);
    std::string name, value, stderr_col, interval;
    cols >> name >> value >> stderr_col >> interval;
    EXPECT_EQ(stderr_col, "-") << line;
    // A parameter the numerical rule names is not identified: the interval column says so.
    const bool named = std::find(r.not_identifiable.begin(), r.not_identifiable.end(), e.parameter.name) !=
                       r.not_identifiable.end();
    EXPECT_EQ(e.identified == false, named) << line;
    if (named) {
      EXPECT_CONTAINS(line, " not identified ");
    } else {
      EXPECT_EQ(interval, "-") << line;
    }
  }
  EXPECT_FALSE(r.not_identifiable.empty());
}

// ---------------------------------------------------------------- to_json()

TEST(FitResultJson, HasExactlyTheDocumentedKeys) {
  // README.md, "The parameter JSON".
  const json j = decay_fit().to_json();
  EXPECT_EQ(keys(j), (std::set<std::string>{"schema", "schema_version", "fitbench_version", "model", "title", "status",
                                            "solver", "parameters", "covariance", "metrics", "derived", "constants",
                                            "noise", "diagnostics", "warnings", "provenance", "identifiability"}));
  EXPECT_EQ(j.at("schema"), "fit");  // fitbench/schema.h; schema/fit.schema.json
  EXPECT_EQ(j.at("schema_version"), 1);
  EXPECT_EQ(j["noise"], (json{{"model", "white"}, {"name", "white"}}));  // a card without a noise block
  EXPECT_TRUE(j["constants"].is_object());  // the decay fit's card gives no constants
  EXPECT_EQ(keys(j["solver"]),
            (std::set<std::string>{"message", "iterations", "residual_evaluations", "jacobian_evaluations", "settings"}));
  EXPECT_EQ(keys(j["parameters"]), (std::set<std::string>{"x0", "zeta", "omega", "v0", "offset"}));
  for (const auto& [name, p] : j["parameters"].items()) {
    EXPECT_EQ(keys(p), (std::set<std::string>{"value", "stderr", "ci95", "unit", "fixed", "at_bound", "initial",
                                              "initial_source", "min", "max", "description", "identified"}))
        << name;
  }
  EXPECT_EQ(keys(j["identifiability"]),
            (std::set<std::string>{"rule", "sigma_hat", "quantile", "threshold", "weak_threshold", "rank_tolerance",
                                   "numerical_rank", "scaled", "singular_values", "parameters", "combinations",
                                   "identified_combinations", "not_identified", "held", "summary"}));
  EXPECT_EQ(keys(j["covariance"]), (std::set<std::string>{"available", "parameters", "covariance", "correlation",
                                                          "reciprocal_condition", "not_identifiable", "message"}));
  EXPECT_EQ(keys(j["metrics"]),
            (std::set<std::string>{"n", "k", "dof", "ssr", "chi2", "rmse", "max_abs_error", "r2", "reduced_chi2", "aic",
                                   "aicc", "bic", "weighted", "output", "unit"}));
  ASSERT_TRUE(j["derived"].is_object());
  // Underdamped (the example's ζ = 0.14): T_d and the classic amplitude y0 and phase phi.
  EXPECT_EQ(keys(j["derived"]), (std::set<std::string>{"f_n", "Q", "T_d", "y0", "phi"}));
  for (const auto& [name, d] : j["derived"].items()) {
    EXPECT_EQ(keys(d), (std::set<std::string>{"value", "stderr", "unit", "description"})) << name;
  }
  // Residual diagnostics of the fit, each test with its statistic and p-value, and the verdict.
  ASSERT_TRUE(j["diagnostics"].is_object());
  for (const char* test : {"runs", "ljung_box", "durbin_watson", "normality", "heteroscedasticity_input",
                           "heteroscedasticity_fitted", "spectral_peak"}) {
    ASSERT_TRUE(j["diagnostics"]["tests"].contains(test)) << test;
    EXPECT_TRUE(j["diagnostics"]["tests"][test].contains("statistic")) << test;
    EXPECT_TRUE(j["diagnostics"]["tests"][test].contains("p_value")) << test;
  }
  EXPECT_TRUE(j["diagnostics"]["white"].is_boolean());
  EXPECT_TRUE(j["diagnostics"]["verdict"].is_string());
  EXPECT_TRUE(j["warnings"].is_array());
  EXPECT_TRUE(j["provenance"].is_object());
}

TEST(FitResultJson, ValuesEqualTheResultsFields) {
  const FitResult r = decay_fit();
  ASSERT_TRUE(r.covariance_available);
  const json j = r.to_json();
  EXPECT_EQ(j["model"], "decay");
  EXPECT_EQ(j["title"], r.title);
  EXPECT_EQ(j["status"], "converged");
  EXPECT_EQ(j["solver"]["message"], r.solver_message);
  EXPECT_EQ(j["solver"]["iterations"], r.iterations);
  EXPECT_EQ(j["solver"]["residual_evaluations"], r.residual_evaluations);
  EXPECT_EQ(j["solver"]["jacobian_evaluations"], r.jacobian_evaluations);
  EXPECT_EQ(j["solver"]["settings"], r.options.to_json());
  EXPECT_EQ(j["solver"]["settings"]["max_iterations"], 500);

  for (const auto& e : r.parameters) {
    const auto& p = e.parameter;
    SCOPED_TRACE(p.name);
    const json& jp = j["parameters"][p.name];
    EXPECT_EQ(jp["value"].get<double>(), p.value);
    EXPECT_EQ(jp["stderr"].get<double>(), *e.stderr_value);
    ASSERT_TRUE(jp["ci95"].is_array());
    ASSERT_EQ(jp["ci95"].size(), 2u);
    EXPECT_EQ(jp["ci95"][0].get<double>(), *e.ci95_low);
    EXPECT_EQ(jp["ci95"][1].get<double>(), *e.ci95_high);
    EXPECT_EQ(jp["unit"], p.unit);
    EXPECT_EQ(jp["fixed"], p.fixed);
    EXPECT_EQ(jp["at_bound"], e.at_bound);
    EXPECT_EQ(jp["initial"].get<double>(), p.initial);
    EXPECT_EQ(jp["initial_source"], p.initial_source);
    EXPECT_EQ(jp["description"], p.description);
  }
  // Units resolved to the output's SI unit.
  EXPECT_EQ(j["parameters"]["x0"]["unit"], "m");
  EXPECT_EQ(j["parameters"]["v0"]["unit"], "m/s");
  EXPECT_EQ(j["parameters"]["omega"]["unit"], "rad/s");
  // Finite bounds as numbers, infinite bounds as null.
  EXPECT_EQ(j["parameters"]["omega"]["min"], 0.0);
  EXPECT_TRUE(j["parameters"]["omega"]["max"].is_null());
  EXPECT_EQ(j["parameters"]["zeta"]["min"], 0.0);
  EXPECT_EQ(j["parameters"]["zeta"]["max"], 50.0);
  EXPECT_TRUE(j["parameters"]["x0"]["min"].is_null());
  EXPECT_TRUE(j["parameters"]["x0"]["max"].is_null());
  EXPECT_TRUE(j["parameters"]["v0"]["min"].is_null());
  EXPECT_TRUE(j["parameters"]["v0"]["max"].is_null());
  EXPECT_TRUE(j["parameters"]["offset"]["min"].is_null());
  EXPECT_TRUE(j["parameters"]["offset"]["max"].is_null());

  const json& c = j["covariance"];
  EXPECT_EQ(c["available"], true);
  EXPECT_EQ(c["parameters"].get<std::vector<std::string>>(), r.free_names);
  EXPECT_EQ(c["reciprocal_condition"].get<double>(), r.reciprocal_condition);
  EXPECT_TRUE(c["not_identifiable"].is_array());
  EXPECT_TRUE(c["not_identifiable"].empty());
  EXPECT_EQ(c["message"], r.covariance_message);
  const auto F = static_cast<std::size_t>(r.covariance.rows());
  ASSERT_EQ(F, 5u);
  ASSERT_EQ(c["covariance"].size(), F);
  ASSERT_EQ(c["correlation"].size(), F);
  for (std::size_t a = 0; a < F; ++a) {
    ASSERT_EQ(c["covariance"][a].size(), F);
    ASSERT_EQ(c["correlation"][a].size(), F);
    for (std::size_t b = 0; b < F; ++b) {
      const auto ia = static_cast<Eigen::Index>(a), ib = static_cast<Eigen::Index>(b);
      EXPECT_EQ(c["covariance"][a][b].get<double>(), r.covariance(ia, ib));
      EXPECT_EQ(c["correlation"][a][b].get<double>(), r.correlation(ia, ib));
    }
  }

  const json& m = j["metrics"];
  EXPECT_EQ(m["n"], r.metrics.n);
  EXPECT_EQ(m["k"], r.metrics.k);
  EXPECT_EQ(m["dof"], r.metrics.dof);
  EXPECT_EQ(m["ssr"].get<double>(), r.metrics.ssr);
  EXPECT_EQ(m["chi2"].get<double>(), r.metrics.chi2);
  EXPECT_EQ(m["rmse"].get<double>(), r.metrics.rmse);
  EXPECT_EQ(m["max_abs_error"].get<double>(), r.metrics.max_abs_error);
  EXPECT_EQ(m["r2"].get<double>(), r.metrics.r2);
  EXPECT_EQ(m["reduced_chi2"].get<double>(), r.metrics.reduced_chi2);
  EXPECT_EQ(m["aic"].get<double>(), r.metrics.aic);
  EXPECT_EQ(m["aicc"].get<double>(), r.metrics.aicc);
  EXPECT_EQ(m["bic"].get<double>(), r.metrics.bic);
  EXPECT_EQ(m["weighted"], true);
  EXPECT_EQ(m["output"], "y");
  EXPECT_EQ(m["unit"], "m");
  EXPECT_EQ(m["n"], 600);
  EXPECT_EQ(m["k"], 5);
  EXPECT_EQ(m["dof"], 595);

  for (const auto& d : r.derived) {
    SCOPED_TRACE(d.name);
    const json& jd = j["derived"][d.name];
    EXPECT_EQ(jd["value"].get<double>(), d.value);
    EXPECT_EQ(jd["stderr"].get<double>(), *d.stderr_value);
    EXPECT_EQ(jd["unit"], d.unit);
    EXPECT_EQ(jd["description"], d.description);
  }
  EXPECT_EQ(j["warnings"].get<std::vector<std::string>>(), r.warnings);
  EXPECT_EQ(j["provenance"], r.provenance);
}

TEST(FitResultJson, DragBoundsAndVersionFromProvenance) {
  FitResult r = drag_fit();
  r.provenance = {{"fitbench_version", "9.8.7"}, {"dataset", "d.csv"}};
  const json j = r.to_json();
  EXPECT_EQ(j["parameters"]["C_D"]["min"], 0.0);
  EXPECT_TRUE(j["parameters"]["C_D"]["max"].is_null());  // +inf
  EXPECT_EQ(j["parameters"]["C_D"]["unit"], "1");
  EXPECT_EQ(j["parameters"]["C_D"]["initial_source"], "data");
  EXPECT_EQ(j["title"], "Drag of the test body");
  EXPECT_EQ(j["fitbench_version"], "9.8.7");
  EXPECT_EQ(j["provenance"]["dataset"], "d.csv");
  EXPECT_EQ(j["metrics"]["unit"], "N");
  EXPECT_EQ(j["metrics"]["output"], "F");
  EXPECT_EQ(j["metrics"]["weighted"], false);
  EXPECT_EQ(j["covariance"]["parameters"], json::array({"C_D"}));
  EXPECT_EQ(j["covariance"]["correlation"], json::array({json::array({1.0})}));
  EXPECT_TRUE(j["derived"].is_object());
  EXPECT_TRUE(j["derived"].empty());
  // Without a version in the provenance, an empty string rather than a missing key.
  r.provenance = json::object();
  EXPECT_EQ(r.to_json()["fitbench_version"], "");
}

TEST(FitResultJson, NonFiniteNumbersAreWrittenAsNull) {
  FitResult r = drag_fit();
  r.metrics.r2 = std::numeric_limits<double>::quiet_NaN();
  r.metrics.aicc = std::numeric_limits<double>::infinity();
  r.reciprocal_condition = std::numeric_limits<double>::quiet_NaN();
  r.parameters[0].parameter.lower = -std::numeric_limits<double>::infinity();
  const json j = r.to_json();
  EXPECT_TRUE(j["metrics"]["r2"].is_null());
  EXPECT_TRUE(j["metrics"]["aicc"].is_null());
  EXPECT_TRUE(j["covariance"]["reciprocal_condition"].is_null());
  EXPECT_TRUE(j["parameters"]["C_D"]["min"].is_null());
  // dump() must still be valid JSON (NaN is not).
  EXPECT_NO_THROW(json::parse(j.dump()));
}

TEST(FitResultJson, CorrelationHasAUnitDiagonalAndIsSymmetric) {
  const FitResult r = decay_fit();
  ASSERT_TRUE(r.covariance_available);
  const json corr = r.to_json()["covariance"]["correlation"];
  const std::size_t F = corr.size();
  ASSERT_EQ(F, 5u);
  for (std::size_t a = 0; a < F; ++a) {
    EXPECT_EQ(corr[a][a].get<double>(), 1.0) << a;
    for (std::size_t b = 0; b < F; ++b) {
      EXPECT_NEAR(corr[a][b].get<double>(), corr[b][a].get<double>(), 4 * std::numeric_limits<double>::epsilon())
          << a << "," << b;
      EXPECT_LE(std::abs(corr[a][b].get<double>()), 1.0) << a << "," << b;
    }
  }
}

TEST(FitResultJson, CovarianceAndCorrelationAreExactlySymmetric) {
  // A covariance matrix is symmetric by definition; a reader checking C == Cᵀ must not find
  // last-bit differences (Ceres' covariance block is not bit-symmetric, so the fit must symmetrise it).
  const FitResult r = decay_fit();
  ASSERT_TRUE(r.covariance_available);
  const json c = r.to_json()["covariance"];
  const std::size_t F = c["covariance"].size();
  ASSERT_EQ(F, 5u);
  for (std::size_t a = 0; a < F; ++a) {
    for (std::size_t b = a + 1; b < F; ++b) {
      EXPECT_EQ(c["covariance"][a][b].get<double>(), c["covariance"][b][a].get<double>()) << a << "," << b;
      EXPECT_EQ(c["correlation"][a][b].get<double>(), c["correlation"][b][a].get<double>()) << a << "," << b;
    }
  }
}

TEST(FitResultJson, UnavailableCovarianceIsNullWithAReason) {
  const FitResult r = unidentifiable_decay_fit();
  const json j = r.to_json();
  EXPECT_EQ(j["covariance"]["available"], false);
  EXPECT_TRUE(j["covariance"]["covariance"].is_null());
  EXPECT_TRUE(j["covariance"]["correlation"].is_null());
  EXPECT_EQ(j["covariance"]["not_identifiable"], json::array({"zeta", "omega"}));
  EXPECT_EQ(j["covariance"]["parameters"], json::array({"zeta", "omega", "offset"}));
  EXPECT_EQ(j["covariance"]["message"], r.covariance_message);
  EXPECT_FALSE(r.covariance_message.empty());
  for (const auto& [name, p] : j["parameters"].items()) {
    EXPECT_TRUE(p["stderr"].is_null()) << name;
    EXPECT_TRUE(p["ci95"].is_null()) << name;
  }
  EXPECT_EQ(j["parameters"]["x0"]["fixed"], true);
  EXPECT_EQ(j["parameters"]["x0"]["value"], 0.0);
  EXPECT_EQ(j["parameters"]["v0"]["fixed"], true);
  EXPECT_EQ(j["parameters"]["v0"]["value"], 0.0);
  EXPECT_EQ(j["parameters"]["zeta"]["fixed"], false);
  EXPECT_EQ(j["metrics"]["k"], 3);
  for (const auto& [name, d] : j["derived"].items()) EXPECT_TRUE(d["stderr"].is_null()) << name;
  EXPECT_EQ(j["warnings"].get<std::vector<std::string>>(), r.warnings);
}

TEST(FitResultJson, IdenticalFitsDumpIdenticalBytes) {
  EXPECT_EQ(drag_fit().to_json().dump(), drag_fit().to_json().dump());
  EXPECT_EQ(decay_fit().to_json().dump(2), decay_fit().to_json().dump(2));
  EXPECT_EQ(unidentifiable_decay_fit().to_json().dump(), unidentifiable_decay_fit().to_json().dump());
}

}  // namespace
}  // namespace fitbench::core
