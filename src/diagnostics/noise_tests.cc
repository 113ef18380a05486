#include "residual_tests.h"

#include <algorithm>
#include <cmath>

namespace fitbench::diagnostics::detail {

Outcome normality_test(const std::vector<double>& r, double mean) {
  const std::size_t n = r.size();
  if (n < kMinRowsNormality) return too_few("normality", kMinRowsNormality, n, "rows for the kurtosis test");
  const double nd = static_cast<double>(n);
  double m2 = 0.0, m3 = 0.0, m4 = 0.0;
  for (double value : r) {
    const double v = value - mean, v2 = v * v;
    m2 += v2;
    m3 += v2 * v;
    m4 += v2 * v2;
  }
  m2 /= nd;
  m3 /= nd;
  m4 /= nd;
  if (!(m2 > 0.0)) return skip("normality", "residual is constant");
  // Skewness: D'Agostino (1970).
  const double skew = m3 / std::pow(m2, 1.5);
  const double y = skew * std::sqrt((nd + 1.0) * (nd + 3.0) / (6.0 * (nd - 2.0)));
  const double beta2 = 3.0 * (nd * nd + 27.0 * nd - 70.0) * (nd + 1.0) * (nd + 3.0) /
                       ((nd - 2.0) * (nd + 5.0) * (nd + 7.0) * (nd + 9.0));
  const double w2 = -1.0 + std::sqrt(2.0 * (beta2 - 1.0));
  const double delta = 1.0 / std::sqrt(0.5 * std::log(w2));
  const double a = std::sqrt(2.0 / (w2 - 1.0));
  const double z_skew = delta * std::asinh(y / a);
  // Kurtosis: Anscombe and Glynn (1983).
  const double b2 = m4 / (m2 * m2);
  const double e = 3.0 * (nd - 1.0) / (nd + 1.0);
  const double var_b2 = 24.0 * nd * (nd - 2.0) * (nd - 3.0) / ((nd + 1.0) * (nd + 1.0) * (nd + 3.0) * (nd + 5.0));
  const double xk = (b2 - e) / std::sqrt(var_b2);
  const double sqrt_beta1 = 6.0 * (nd * nd - 5.0 * nd + 2.0) / ((nd + 7.0) * (nd + 9.0)) *
                            std::sqrt(6.0 * (nd + 3.0) * (nd + 5.0) / (nd * (nd - 2.0) * (nd - 3.0)));
  const double big_a = 6.0 + 8.0 / sqrt_beta1 * (2.0 / sqrt_beta1 + std::sqrt(1.0 + 4.0 / (sqrt_beta1 * sqrt_beta1)));
  const double term1 = 1.0 - 2.0 / (9.0 * big_a);
  const double denominator = 1.0 + xk * std::sqrt(2.0 / (big_a - 4.0));
  const double term2 = std::cbrt((1.0 - 2.0 / big_a) / denominator);
  const double z_kurt = (term1 - term2) / std::sqrt(2.0 / (9.0 * big_a));
  const double k2 = z_skew * z_skew + z_kurt * z_kurt;
  const double p = std::isfinite(k2) ? std::exp(-k2 / 2.0) : 0.0;
  std::string kind;
  if (std::abs(z_skew) >= 1.96) kind = skew > 0.0 ? "skewed right" : "skewed left";
  if (std::abs(z_kurt) >= 1.96 || kind.empty()) {
    kind += std::string(kind.empty() ? "" : ", ") + (b2 > 3.0 ? "heavy-tailed" : "light-tailed");
  }
  return {computed("normality", k2, p,
                   "skewness " + format("%.2f", skew) + " (z = " + format("%.2f", z_skew) + "), excess kurtosis " +
                       format("%.2f", b2 - 3.0) + " (z = " + format("%.2f", z_kurt) + ")"),
          "non-normal (" + kind + ")",
          "non-normal: " + kind + " (D'Agostino-Pearson " + p_text(p) + ", skewness " + format("%.2f", skew) +
              ", excess kurtosis " + format("%.2f", b2 - 3.0) + ")"};
}

Outcome breusch_pagan_test(const std::string& name, const std::vector<double>& r, const std::vector<double>& z,
                           const std::string& against) {
  const std::size_t n = r.size();
  if (n < kMinRowsBreuschPagan) return too_few(name, kMinRowsBreuschPagan, n);
  if (constant_to_rounding(z)) return skip(name, "constant " + against + ": nothing to regress on");
  double mean_z = 0.0, mean_u = 0.0, min_u = r[0] * r[0], max_u = min_u;
  for (std::size_t i = 0; i < n; ++i) {
    const double u = r[i] * r[i];
    mean_z += z[i];
    mean_u += u;
    min_u = std::min(min_u, u);
    max_u = std::max(max_u, u);
  }
  if (max_u - min_u <= 64.0 * std::numeric_limits<double>::epsilon() * max_u) {
    return skip(name, "squared residual is constant");
  }
  mean_z /= static_cast<double>(n);
  mean_u /= static_cast<double>(n);
  double szz = 0.0, szu = 0.0, suu = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dz = z[i] - mean_z, du = r[i] * r[i] - mean_u;
    szz += dz * dz;
    szu += dz * du;
    suu += du * du;
  }
  const double r2 = szu * szu / (szz * suu);
  const double lm = static_cast<double>(n) * r2;
  const double p = chi_square_sf(lm, 1.0);
  const std::string direction = szu > 0.0 ? "grows" : "shrinks";
  return {computed(name, lm, p,
                   "slope of r^2 on the " + against + " " + format("%.3g", szu / szz) + " (R^2 = " +
                       format("%.3f", r2) + ")"),
          "variance " + direction + " with the " + against,
          "variance " + direction + " with the " + against + " (Breusch-Pagan " + p_text(p) + ")"};
}

}  // namespace fitbench::diagnostics::detail
