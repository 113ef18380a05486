#include "residual_tests.h"

#include <algorithm>
#include <cmath>
#include <complex>

#include "fitbench/constants.h"
#include "fitbench/fft.h"

namespace fitbench::diagnostics::detail {

namespace {

using fft::Complex;
using fft::real_dft;

// Fisher's exact P(g > x) for m periodogram ordinates (see the header).
double fisher_g_p_value(double g, std::size_t m) {
  const long double md = static_cast<long double>(m);
  if (m < 2 || !(g > 1.0 / static_cast<double>(m))) return 1.0;
  if (g >= 1.0) return 0.0;
  const std::size_t terms = std::min<std::size_t>(m, static_cast<std::size_t>(std::floor(1.0 / g)));
  long double sum = 0.0L, log_binomial = 0.0L, previous = std::numeric_limits<long double>::infinity();
  for (std::size_t j = 1; j <= terms; ++j) {
    const long double jd = static_cast<long double>(j);
    log_binomial += std::log((md - jd + 1.0L) / jd);
    const long double base = 1.0L - jd * static_cast<long double>(g);
    if (!(base > 0.0L)) break;
    const long double term = std::exp(log_binomial + (md - 1.0L) * std::log(base));
    if (term > 1e9L) {  // an unremarkable peak (p ≈ 1): cancellation would eat the digits
      const double mg = static_cast<double>(m) * g;
      return -std::expm1(static_cast<double>(m) * std::log1p(-std::exp(-mg)));
    }
    sum += (j % 2 == 1) ? term : -term;
    if (term < previous && term < 1e-20L * std::abs(sum)) break;
    previous = term;
  }
  return std::clamp(static_cast<double>(sum), 0.0, 1.0);
}

struct Peak {
  bool lowest = false;     // at the lowest frequency of the grid: one cycle per record
  std::size_t m = 0;       // frequencies tried
  double statistic = 0.0;  // Fisher's g or the normalised Lomb–Scargle power
  double p = 1.0;
  double frequency_hz = 0.0;  // refined
  double fraction = 0.0;      // share of Σ x² explained at the grid peak
};

// Uniform sampling with step dt: Fisher's g on the periodogram of r about its mean (ss = Σ (r − mean)²).
Peak fisher_peak(const std::vector<double>& r, double mean, double ss, double dt) {
  const std::size_t n = r.size();
  const std::vector<Complex> spectrum = real_dft(r, mean);
  Peak peak;
  peak.m = (n - 1) / 2;
  double total = 0.0, best = -1.0;
  std::size_t k = 1;
  for (std::size_t j = 1; j <= peak.m; ++j) {
    const double power = std::norm(spectrum[j]) / static_cast<double>(n);
    total += power;
    if (power > best) {
      best = power;
      k = j;
    }
  }
  peak.lowest = k == 1;
  peak.statistic = best / total;
  peak.p = fisher_g_p_value(peak.statistic, peak.m);
  peak.fraction = 2.0 * best / ss;
  double k_refined = static_cast<double>(k);
  if (k > 1) {  // Jacobsen's estimator (X_0 = 0 after centring, so not at k = 1), Candan's correction
    const Complex below = spectrum[k - 1], at = spectrum[k], above = spectrum[k + 1];
    const Complex denominator = 2.0 * at - below - above;
    if (std::norm(denominator) > 0.0) {
      const double correction = std::tan(kPi / static_cast<double>(n)) / (kPi / static_cast<double>(n));
      k_refined += std::clamp(((below - above) / denominator).real() * correction, -0.5, 0.5);
    }
  }
  peak.frequency_hz = k_refined / (static_cast<double>(n) * dt);
  return peak;
}

// Normalised Lomb–Scargle power of the centred x at angular frequency omega (t relative to t_0).
double lomb_scargle_power(double c, double s, double c2, double s2, double n, double variance) {
  const double r = std::hypot(c2, s2);
  const double half = 0.5 * std::atan2(s2, c2);
  const double cos_tau = std::cos(half), sin_tau = std::sin(half);
  const double xc = c * cos_tau + s * sin_tau, xs = s * cos_tau - c * sin_tau;
  const double cc = 0.5 * (n + r), ss = 0.5 * (n - r);
  double power = xc * xc / cc;
  if (ss > 1e-12 * n) power += xs * xs / ss;
  return power / (2.0 * variance);
}

double lomb_scargle_at(const std::vector<double>& t, const std::vector<double>& x, double omega, double variance) {
  double c = 0.0, s = 0.0, c2 = 0.0, s2 = 0.0;
  for (std::size_t j = 0; j < t.size(); ++j) {
    const double phase = omega * t[j];
    c += x[j] * std::cos(phase);
    s += x[j] * std::sin(phase);
    c2 += std::cos(2.0 * phase);
    s2 += std::sin(2.0 * phase);
  }
  return lomb_scargle_power(c, s, c2, s2, static_cast<double>(t.size()), variance);
}

// Non-uniform sampling: Lomb–Scargle on the rows `t`, `x` (t relative to its first value, x centred),
// at f_j = j/(kOversampling T), j = kOversampling..kOversampling m (see the header).
Peak lomb_scargle_peak(const std::vector<double>& t, const std::vector<double>& x) {
  const std::size_t n = t.size(), first = kOversampling, last = kOversampling * ((n - 1) / 2);
  const double nd = static_cast<double>(n);
  const double variance = sum_of_squares(x) / (nd - 1.0);
  const double record = t.back() * nd / (nd - 1.0);  // n times the mean spacing
  const double omega_step = 2.0 * kPi / (record * static_cast<double>(kOversampling));
  Peak peak;
  peak.m = last - first + 1;
  // e^{i j ω t} by repeated multiplication: O(n M) without a sine per term.
  std::vector<double> step_re(n), step_im(n), w_re(n), w_im(n);
  for (std::size_t i = 0; i < n; ++i) {
    step_re[i] = std::cos(omega_step * t[i]);
    step_im[i] = std::sin(omega_step * t[i]);
    w_re[i] = std::cos(omega_step * static_cast<double>(first - 1) * t[i]);
    w_im[i] = std::sin(omega_step * static_cast<double>(first - 1) * t[i]);
  }
  double best = -1.0;
  std::size_t best_j = first;
  for (std::size_t j = first; j <= last; ++j) {
    double c = 0.0, s = 0.0, c2 = 0.0, s2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double re = w_re[i] * step_re[i] - w_im[i] * step_im[i];
      const double im = w_re[i] * step_im[i] + w_im[i] * step_re[i];
      w_re[i] = re;
      w_im[i] = im;
      c += x[i] * re;
      s += x[i] * im;
      c2 += re * re - im * im;
      s2 += 2.0 * re * im;
    }
    const double power = lomb_scargle_power(c, s, c2, s2, nd, variance);
    if (power > best) {
      best = power;
      best_j = j;
    }
  }
  peak.lowest = best_j == first;
  peak.statistic = best;
  peak.p = -std::expm1(static_cast<double>(peak.m) * std::log1p(-std::exp(-best)));
  peak.fraction = 2.0 * best / (nd - 1.0);
  // Refine: 41 evaluations within ±1 grid step, then a parabola through the best and its neighbours.
  constexpr int kHalf = 20;
  std::vector<double> powers(2 * kHalf + 1);
  for (int i = -kHalf; i <= kHalf; ++i) {
    const double omega = omega_step * (static_cast<double>(best_j) + static_cast<double>(i) / kHalf);
    powers[static_cast<std::size_t>(i + kHalf)] = lomb_scargle_at(t, x, omega, variance);
  }
  const std::size_t top =
      static_cast<std::size_t>(std::max_element(powers.begin(), powers.end()) - powers.begin());
  double offset = static_cast<double>(static_cast<int>(top) - kHalf);
  if (top > 0 && top + 1 < powers.size()) {
    const double a = powers[top - 1], b = powers[top], c = powers[top + 1];
    const double curvature = a - 2.0 * b + c;
    if (curvature < 0.0) offset += 0.5 * (a - c) / curvature;
  }
  peak.frequency_hz = (static_cast<double>(best_j) + offset / kHalf) * omega_step / (2.0 * kPi);
  return peak;
}

}  // namespace

Outcome spectral_test(const std::vector<double>& t, const std::vector<double>& r, double mean, double ss,
                      bool constant_residual, std::size_t max_points, double* frequency_hz, double* fraction) {
  const std::string name = "spectral_peak";
  const std::size_t n = r.size();
  if (n < kMinRowsCorrelation) return too_few(name, kMinRowsCorrelation, n);
  const double span = t.back() - t.front();
  if (!(span > 0.0)) return skip(name, "all rows at the same time");
  if (constant_residual) return skip(name, "residual is constant");
  const double dt = span / static_cast<double>(n - 1);
  bool uniform = true;
  for (std::size_t i = 1; i < n && uniform; ++i) uniform = std::abs(t[i] - t[i - 1] - dt) <= kUniformTolerance * dt;
  Peak peak;
  std::string how;
  if (uniform) {
    peak = fisher_peak(r, mean, ss, dt);
    how = "Fisher's g = " + format("%.4g", peak.statistic) + ", " + std::to_string(peak.m) +
          " frequencies, uniform sampling";
  } else {
    const std::size_t used = std::min(n, max_points);
    std::vector<double> ts(used), xs(used);
    for (std::size_t i = 0; i < used; ++i) {
      const std::size_t row = used == n ? i : (i * (n - 1) + (used - 1) / 2) / (used - 1);
      ts[i] = t[row] - t.front();
      xs[i] = r[row];
    }
    xs = centered(xs);
    if (constant_to_rounding(xs)) return skip(name, "residual is constant on the rows used");
    peak = lomb_scargle_peak(ts, xs);
    how = "Lomb-Scargle z = " + format("%.4g", peak.statistic) + ", " + std::to_string(peak.m) + " frequencies, " +
          std::to_string(used) + " of " + std::to_string(n) + " rows, non-uniform sampling";
  }
  *frequency_hz = peak.frequency_hz;
  *fraction = peak.fraction;
  const std::string where = hz_text(peak.frequency_hz);
  const std::string detail = "peak at " + where + " holds " + format("%.3g", 100.0 * peak.fraction) +
                             "% of the residual variance (" + how + ")";
  if (peak.lowest) {
    return {computed(name, peak.statistic, peak.p, detail), "slow drift (one cycle per record)",
            "slow drift (spectral peak at the lowest frequency, " + where + "; " + p_text(peak.p) + ")"};
  }
  return {computed(name, peak.statistic, peak.p, detail), "periodic",
          "periodic at " + where + " (" + p_text(peak.p) + ", " + format("%.2g", 100.0 * peak.fraction) +
              "% of the variance)"};
}

}  // namespace fitbench::diagnostics::detail
