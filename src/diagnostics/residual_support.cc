#include "residual_tests.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include <boost/math/special_functions/gamma.hpp>

namespace fitbench::diagnostics::detail {

// ------------------------------------------------------------------------------------- formatting

std::string format(const char* spec, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, spec, value);
  return buffer;
}

std::string p_text(double p) { return p < 1e-300 ? "p < 1e-300" : "p = " + format("%.2g", p); }

std::string hz_text(double f) {
  const int decimals = std::clamp(2 - static_cast<int>(std::floor(std::log10(f))), 0, 9);
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f Hz", decimals, f);
  return buffer;
}

TestResult not_applicable(const std::string& name, const std::string& why) {
  TestResult t;
  t.name = name;
  t.detail = why;
  return t;
}

TestResult computed(const std::string& name, double statistic, double p, const std::string& detail) {
  TestResult t;
  t.name = name;
  t.applicable = true;
  t.statistic = statistic;
  t.p_value = std::clamp(p, 0.0, 1.0);
  t.detail = detail;
  return t;
}

Outcome skip(const std::string& name, const std::string& why) { return {not_applicable(name, why), "", ""}; }

Outcome too_few(const std::string& name, std::size_t minimum, std::size_t n, const std::string& what) {
  return skip(name, "needs at least " + std::to_string(minimum) + " " + what + " (" + std::to_string(n) + ")");
}

// ------------------------------------------------------------------------------------- statistics

double chi_square_sf(double x, double dof) {
  if (!(x > 0.0)) return 1.0;
  if (std::isinf(x)) return 0.0;
  return boost::math::gamma_q(dof / 2.0, x / 2.0);
}

double normal_cdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

bool constant_to_rounding(const std::vector<double>& v) {
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return *hi - *lo <= 64.0 * std::numeric_limits<double>::epsilon() * std::max(std::abs(*lo), std::abs(*hi));
}

std::vector<double> centered(const std::vector<double>& v) {
  const double m = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  std::vector<double> c(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) c[i] = v[i] - m;
  return c;
}

double sum_of_squares(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return s;
}

}  // namespace fitbench::diagnostics::detail
