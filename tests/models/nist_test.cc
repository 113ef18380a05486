// The NIST StRD models (models/nist.h): the list, residuals at certified values against values
// computed independently (40-digit mpmath from the NIST equations), and the autodiff Jacobian of
// every model against central differences at both NIST starting points (those need the files in
// ../shared/nist, relative to the repository root, and are skipped where it is absent).
#include "fitbench/models/nist.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <set>

#include <ceres/cost_function.h>
#include <gtest/gtest.h>

#include "fitbench/core/nist_run.h"
#include "fitbench/io/nist.h"
#include "fitbench/models/registry.h"

namespace fitbench::models {
namespace {

const std::filesystem::path kNistDir = std::filesystem::path(FITBENCH_SOURCE_DIR) / ".." / "shared" / "nist";

const Model& nist(const std::string& name) {
  const Model* m = find_nist_model(name);
  EXPECT_NE(m, nullptr) << name;
  return *m;
}

// Residual of row 0 of a one-row dataset.
double residual(const Model& m, const std::map<std::string, double>& row, const std::vector<double>& b) {
  Observations data;
  for (const auto& [name, value] : row) data.variables[name] = {value};
  std::unique_ptr<ceres::CostFunction> cost(m.make_cost(data, 0));
  const double* blocks[] = {b.data()};
  double r = 0.0;
  EXPECT_TRUE(cost->Evaluate(blocks, &r, nullptr));
  return r;
}

TEST(NistModels, AllTwentySevenWithTheirNistNamesAndShapes) {
  const auto& all = nist_models();
  ASSERT_EQ(all.size(), 27u);
  std::set<std::string> names;
  for (const Model& m : all) {
    names.insert(m.spec.name);
    SCOPED_TRACE(m.spec.name);
    EXPECT_FALSE(m.spec.equation.empty());
    EXPECT_EQ(m.spec.output.name, "y");
    ASSERT_GE(m.num_parameters(), 2u);
    for (std::size_t k = 0; k < m.num_parameters(); ++k) {
      EXPECT_EQ(m.spec.parameters[k].name, "b" + std::to_string(k + 1));
      EXPECT_EQ(m.spec.parameters[k].unit, "1");
      EXPECT_FALSE(std::isfinite(m.spec.parameters[k].lower));
      EXPECT_FALSE(std::isfinite(m.spec.parameters[k].upper));
    }
    EXPECT_EQ(find_nist_model(m.spec.name), &m);
    // Not physical models: not in the registry.
    EXPECT_EQ(Registry::instance().find(m.spec.name), nullptr);
  }
  EXPECT_EQ(names.size(), 27u);
  for (const char* n : {"Misra1a", "Chwirut2", "Chwirut1", "Lanczos3", "Gauss1", "Gauss2", "DanWood", "Misra1b",
                        "Kirby2", "Hahn1", "Nelson", "MGH17", "Lanczos1", "Lanczos2", "Gauss3", "Misra1c",
                        "Misra1d", "Roszman1", "ENSO", "MGH09", "Thurber", "BoxBOD", "Rat42", "MGH10", "Eckerle4",
                        "Rat43", "Bennett5"}) {
    EXPECT_EQ(names.count(n), 1u) << n;
  }
  EXPECT_EQ(find_nist_model("drag"), nullptr);
  EXPECT_EQ(find_nist_model("misra1a"), nullptr);  // names are exact
  EXPECT_EQ(nist("Nelson").spec.inputs.size(), 2u);
  EXPECT_EQ(nist("Nelson").spec.inputs[0].name, "x1");
  EXPECT_EQ(nist("Nelson").spec.inputs[1].name, "x2");
  EXPECT_EQ(nist("ENSO").num_parameters(), 9u);
  EXPECT_EQ(nist("Bennett5").spec.equation, "y = b1 * (b2+x)**(-1/b3)");
}

// Residual = f(x; b) − y at NIST's certified values, first data row (Eckerle4: the row x = 450,
// near the peak), against 40-digit evaluations of the NIST equations.
TEST(NistModels, ResidualAtCertifiedValuesMatchesIndependentEvaluation) {
  struct Case {
    std::string model;
    std::map<std::string, double> row;
    std::vector<double> b;
    double expected;
  };
  const std::vector<Case> cases = {
      {"Misra1a", {{"x", 77.6}, {"y", 10.07}}, {2.3894212918E+02, 5.5015643181E-04}, -0.083733635526778258},
      // Principal-value arctan: atan2 would make this residual about 1 larger.
      {"Roszman1",
       {{"x", -4868.68}, {"y", 0.252429}},
       {2.0196866396E-01, -6.1953516256E-06, 1.2044556708E+03, -1.8134269537E+02},
       -0.00056287272059504814},
      // Nelson's response is log y.
      {"Nelson", {{"x1", 1}, {"x2", 180}, {"y", 15}}, {2.5906836021E+00, 5.6177717026E-09, -5.7701013174E-02},
       -0.11754866371404618},
      {"ENSO",
       {{"x", 1}, {"y", 12.9}},
       {1.0510749193E+01, 3.0762128085E+00, 5.3280138227E-01, 4.4311088700E+01, -1.6231428586E+00,
        5.2554493756E-01, 2.6887614440E+01, 2.1232288488E-01, 1.4966870418E+00},
       -0.43822460355837253},
      {"MGH09", {{"x", 4}, {"y", 1.957e-01}}, {1.9280693458E-01, 1.9128232873E-01, 1.2305650693E-01, 1.3606233068E-01},
       -0.0013063786376356507},
      {"Bennett5", {{"x", 7.447168}, {"y", -34.834702}}, {-2.5235058043E+03, 4.6736564644E+01, 9.3218483193E-01},
       0.0010665589872170545},
      {"Eckerle4", {{"x", 450}, {"y", 0.3445623}}, {1.5543827178E+00, 4.0888321754E+00, 4.5154121844E+02},
       0.0095219550928412612},
      {"Thurber",
       {{"x", -3.067}, {"y", 80.574}},
       {1.2881396800E+03, 1.4910792535E+03, 5.8323836877E+02, 7.5416644291E+01, 9.6629502864E-01,
        3.9797285797E-01, 4.9727297349E-02},
       -6.7874779909020961},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.model);
    const double r = residual(nist(c.model), c.row, c.b);
    // A few ulps of the terms that cancel (y and f are both of the order of y).
    const double scale = std::max(std::abs(c.row.at("y")), std::abs(c.expected));
    EXPECT_NEAR(r, c.expected, 1e-13 * scale);
  }
  // Simple hand checks: b1*(1-exp[-b2*x]) at b2*x = ln 2 is b1/2.
  EXPECT_DOUBLE_EQ(residual(nist("BoxBOD"), {{"x", 1.0}, {"y", 1.0}}, {4.0, std::log(2.0)}), 1.0);
  // DanWood b1*x**b2: 3*2^3 - 20 = 4.
  EXPECT_DOUBLE_EQ(residual(nist("DanWood"), {{"x", 2.0}, {"y", 20.0}}, {3.0, 3.0}), 4.0);
  // Misra1b: b1*(1-(1+b2*x/2)^-2) at b2*x = 2: b1*(1 - 1/4).
  EXPECT_DOUBLE_EQ(residual(nist("Misra1b"), {{"x", 4.0}, {"y", 0.0}}, {8.0, 0.5}), 6.0);
  // Misra1c: b1*(1-(1+2*b2*x)^-.5) at 2*b2*x = 3: b1/2.
  EXPECT_DOUBLE_EQ(residual(nist("Misra1c"), {{"x", 3.0}, {"y", 1.0}}, {10.0, 0.5}), 4.0);
  // Rat43: b1/(1+exp[b2-b3*x])^(1/b4) at b2 = b3*x, b4 = 1: b1/2.
  EXPECT_DOUBLE_EQ(residual(nist("Rat43"), {{"x", 2.0}, {"y", 0.0}}, {6.0, 4.0, 2.0, 1.0}), 3.0);
}

// Every equation against NIST's own numbers: at the certified values, the residual sum of squares
// over the whole file is the certified one (to the 11 digits NIST gives the values with, less what
// rounding the values to 11 digits costs).
TEST(NistModels, CertifiedValuesReproduceTheCertifiedResidualSumOfSquares) {
  if (!std::filesystem::is_directory(kNistDir)) {
    GTEST_SKIP() << "NIST StRD files not found in " << kNistDir.string() << ": skipping the certified SSR check";
  }
  for (const Model& m : nist_models()) {
    SCOPED_TRACE(m.spec.name);
    const auto problem = io::read_nist((kNistDir / (m.spec.name + ".dat")).string());
    const core::Dataset ds = core::nist_dataset(problem, m);
    const std::vector<double> b = problem.certified_values();
    double ssr = 0.0;
    for (std::size_t i = 0; i < ds.size(); ++i) {
      std::unique_ptr<ceres::CostFunction> cost(m.make_cost(ds.data, i));
      const double* blocks[] = {b.data()};
      double r = 0.0;
      ASSERT_TRUE(cost->Evaluate(blocks, &r, nullptr));
      ssr += r * r;
    }
    if (m.spec.name == "Lanczos1") {
      // Certified SSR 1.4e-25 is rounding level (the data are exact to 13 digits); with the values
      // rounded to 11 digits the fit is still perfect to the 10th digit of y (y ~ 0.1 .. 2.5).
      EXPECT_LT(ssr, 1e-19);
    } else {
      EXPECT_GE(core::log_relative_error(ssr, problem.certified_ssr), 9.5)
          << "SSR " << ssr << " at the certified values, certified " << problem.certified_ssr;
    }
  }
}

// Autodiff against central differences, every row, both NIST starting points.
TEST(NistModels, JacobianMatchesCentralDifferencesAtTheStartingValues) {
  if (!std::filesystem::is_directory(kNistDir)) {
    GTEST_SKIP() << "NIST StRD files not found in " << kNistDir.string() << ": skipping the Jacobian check";
  }
  for (const Model& m : nist_models()) {
    const auto problem = io::read_nist((kNistDir / (m.spec.name + ".dat")).string());
    const core::Dataset ds = core::nist_dataset(problem, m);
    const std::size_t P = m.num_parameters();
    for (int start : {1, 2}) {
      SCOPED_TRACE(m.spec.name + " start " + std::to_string(start));
      const std::vector<double> b = problem.start(start);
      std::vector<double> column_scale(P, 0.0);
      std::vector<std::vector<double>> ad(ds.size(), std::vector<double>(P)), fd = ad, rounding = ad;
      int checked = 0;
      for (std::size_t i = 0; i < ds.size(); ++i) {
        std::unique_ptr<ceres::CostFunction> cost(m.make_cost(ds.data, i));
        const double* blocks[] = {b.data()};
        double r = 0.0;
        double* jac[] = {ad[i].data()};
        ASSERT_TRUE(cost->Evaluate(blocks, &r, jac));
        if (!std::isfinite(r)) continue;  // e.g. an overflowing exponential at a far start
        for (std::size_t k = 0; k < P; ++k) {
          const double h = 1e-6 * std::max(std::abs(b[k]), 1e-12);
          std::vector<double> up = b, down = b;
          up[k] += h;
          down[k] -= h;
          double ru = 0.0, rd = 0.0;
          const double* bu[] = {up.data()};
          const double* bd[] = {down.data()};
          ASSERT_TRUE(cost->Evaluate(bu, &ru, nullptr));
          ASSERT_TRUE(cost->Evaluate(bd, &rd, nullptr));
          fd[i][k] = (ru - rd) / (up[k] - down[k]);
          // Rounding in the difference: a few hundred ulps of the terms that make up r = f − y.
          const double terms = std::abs(ru) + std::abs(rd) + 2 * std::abs(ds.data.variable("y")[i]);
          rounding[i][k] = 256 * std::numeric_limits<double>::epsilon() * terms / (up[k] - down[k]);
          column_scale[k] = std::max(column_scale[k], std::abs(ad[i][k]));
        }
        ++checked;
      }
      EXPECT_GT(checked, 0);
      for (std::size_t i = 0; i < ds.size(); ++i) {
        for (std::size_t k = 0; k < P; ++k) {
          if (!std::isfinite(fd[i][k]) || !std::isfinite(ad[i][k])) continue;
          EXPECT_NEAR(ad[i][k], fd[i][k], 1e-6 * (std::abs(ad[i][k]) + column_scale[k]) + rounding[i][k])
              << "row " << i << ", d/d" << m.spec.parameters[k].name;
        }
      }
    }
  }
}

}  // namespace
}  // namespace fitbench::models
