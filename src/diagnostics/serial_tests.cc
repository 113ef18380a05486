#include "residual_tests.h"

#include <algorithm>
#include <cmath>

namespace fitbench::diagnostics::detail {

Outcome runs_test(const std::vector<double>& r) {
  std::size_t positive = 0, negative = 0, runs = 0;
  int last = 0;
  for (double v : r) {
    if (v == 0.0) continue;
    const int sign = v > 0.0 ? 1 : -1;
    ++(sign > 0 ? positive : negative);
    if (sign != last) ++runs;
    last = sign;
  }
  const std::size_t nonzero = positive + negative;
  if (nonzero < kMinRunsNonzero) return too_few("runs", kMinRunsNonzero, nonzero, "nonzero residuals");
  if (positive == 0 || negative == 0) {
    const std::string sign = positive > 0 ? "positive" : "negative";
    const double p = std::ldexp(1.0, 1 - static_cast<int>(std::min<std::size_t>(nonzero, 4000)));
    const std::string detail = "all " + std::to_string(nonzero) + " nonzero residuals " + sign + " (sign test)";
    return {computed("runs", 1.0, p, detail), "the model is offset",
            "all residuals " + sign + ": an offset (sign test " + p_text(p) + ")"};
  }
  const double n1 = static_cast<double>(positive), n2 = static_cast<double>(negative);
  const double n = n1 + n2;
  const double expected = 1.0 + 2.0 * n1 * n2 / n;
  const double variance = 2.0 * n1 * n2 * (2.0 * n1 * n2 - n) / (n * n * (n - 1.0));
  const double z = (static_cast<double>(runs) - expected) / std::sqrt(variance);
  const double p = std::erfc(std::abs(z) / std::sqrt(2.0));
  const std::string counts = std::to_string(runs) + " runs, " + format("%.1f", expected) + " expected (" +
                             std::to_string(positive) + " +, " + std::to_string(negative) + " -)";
  if (z < 0.0) {
    return {computed("runs", z, p, counts), "too few, residuals cluster (systematic misfit)",
            "systematic misfit against the input (runs " + p_text(p) + ": " + std::to_string(runs) + " runs, " +
                format("%.1f", expected) + " expected)"};
  }
  return {computed("runs", z, p, counts), "too many, signs alternate",
          "alternating signs (runs " + p_text(p) + ": " + std::to_string(runs) + " runs, " +
              format("%.1f", expected) + " expected)"};
}

std::vector<double> autocorrelations(const std::vector<double>& r, double mean, double ss, std::size_t lags) {
  std::vector<double> rho(lags + 1);
  for (std::size_t k = 0; k <= lags; ++k) {
    double s = 0.0;
    for (std::size_t i = k; i < r.size(); ++i) s += (r[i] - mean) * (r[i - k] - mean);
    rho[k] = s / ss;
  }
  return rho;
}

Outcome ljung_box_test(const std::vector<double>& rho, std::size_t n, std::size_t h) {
  if (n < kMinRowsCorrelation) return too_few("ljung_box", kMinRowsCorrelation, n);
  if (rho.empty()) return skip("ljung_box", "residual is constant: no autocorrelation to estimate");
  const double nd = static_cast<double>(n);
  double q = 0.0;
  for (std::size_t k = 1; k <= h; ++k) q += rho[k] * rho[k] / (nd - static_cast<double>(k));
  q *= nd * (nd + 2.0);
  const double p = chi_square_sf(q, static_cast<double>(h));
  const std::string lag1 = format("%.2f", rho[1]);
  return {computed("ljung_box", q, p, std::to_string(h) + " lags, lag-1 autocorrelation " + lag1),
          "correlated residual",
          "autocorrelated (Ljung-Box " + p_text(p) + ", lag-1 autocorrelation " + lag1 + ")"};
}

Outcome durbin_watson_test(const std::vector<double>& r) {
  const std::size_t n = r.size();
  if (n < kMinRowsCorrelation) return too_few("durbin_watson", kMinRowsCorrelation, n);
  const double ss = sum_of_squares(r);
  if (!(ss > 0.0)) return skip("durbin_watson", "residual is exactly zero");
  double num = 0.0;
  for (std::size_t i = 1; i < n; ++i) num += (r[i] - r[i - 1]) * (r[i] - r[i - 1]);
  const double d = num / ss, nd = static_cast<double>(n);
  const double mean = 2.0 * (nd - 1.0) / nd;
  const double variance = 4.0 * (nd * nd - 2.0) / (nd * nd * (nd + 2.0));
  const double p = normal_cdf((d - mean) / std::sqrt(variance));
  return {computed("durbin_watson", d, p,
                   "d = " + format("%.3f", d) + " (lag-1 autocorrelation about " + format("%.2f", 1.0 - d / 2.0) +
                       "), normal approximation"),
          "positive lag-1 autocorrelation", ""};
}

}  // namespace fitbench::diagnostics::detail
