#include "fitbench/constants.h"
#include "fitbench/fft.h"
#include "fitbench/models/signal_estimates.h"
#include "fitbench/models/sin_cos.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <complex>
#include <cstdint>
#include <limits>
#include <numeric>

#include <Eigen/Dense>

namespace fitbench::models {
namespace {


double mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

bool uniformly_sampled(const std::vector<double>& t, double* dt) {
  std::vector<double> steps(t.size() - 1);
  for (std::size_t i = 1; i < t.size(); ++i) steps[i - 1] = t[i] - t[i - 1];
  std::vector<double> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  *dt = sorted[sorted.size() / 2];
  if (!(*dt > 0.0)) return false;
  for (double s : steps) {
    if (std::abs(s - *dt) > 0.01 * *dt) return false;
  }
  return true;
}

// Mean spacing of crossings of `level`, with hysteresis so that noise near the level does not count:
// a crossing counts only once the signal has gone from below level − band to above level + band
// (or back), and it is timed where the signal last crossed `level` on the way.
double zero_crossing_frequency(const std::vector<double>& t, const std::vector<double>& y, double level) {
  double variance = 0.0;
  for (double v : y) variance += (v - level) * (v - level) / static_cast<double>(y.size());
  const double band = 0.5 * std::sqrt(variance);
  int state = 0;  // −1 below the band, +1 above, 0 not yet known
  double last_level_crossing = t.front();
  std::vector<double> crossings;
  for (std::size_t i = 0; i < y.size(); ++i) {
    if (i > 0) {
      const double a = y[i - 1] - level, b = y[i] - level;
      if ((a < 0.0) != (b < 0.0)) last_level_crossing = t[i - 1] + a / (a - b) * (t[i] - t[i - 1]);
    }
    const int now = y[i] > level + band ? 1 : (y[i] < level - band ? -1 : 0);
    if (now != 0 && now != state) {
      if (state != 0) crossings.push_back(last_level_crossing);
      state = now;
    }
  }
  if (crossings.size() < 2) return 0.0;
  const double span = crossings.back() - crossings.front();
  return span > 0.0 ? kPi * static_cast<double>(crossings.size() - 1) / span : 0.0;
}

// True when y is constant to rounding (its spread is within a few ulps of its size).
bool constant_to_rounding(const std::vector<double>& y) {
  const auto [lo, hi] = std::minmax_element(y.begin(), y.end());
  const double scale = std::max(std::abs(*lo), std::abs(*hi));
  return *hi - *lo <= 64.0 * std::numeric_limits<double>::epsilon() * scale;
}

// The periodogram |Σ_m (y_m − ȳ) e^{−2πi f m/N}|² on the grid of the record zero-padded to
// N = 8M (M the power of two ≥ n: eight points per bin of the unpadded spectrum), searched in two
// steps so that the work is one FFT of length M plus O(n) per fine point: the largest bin k_c of the
// FFT of the record padded to M (every 8th point of the fine grid) above one cycle per record,
// then the fine points 8(k_c − 1) … 8(k_c + 1) by direct sums; the peak is refined by a parabola
// through the log-power of the largest fine point and its two neighbours.
double spectral_peak_frequency(const std::vector<double>& y, double dt) {
  constexpr std::size_t kFine = 8;  // fine points per coarse bin
  const std::size_t n = y.size();
  const double m = mean(y);
  std::size_t coarse_size = 1;
  while (coarse_size < n) coarse_size <<= 1;
  const std::size_t fine_size = kFine * coarse_size;
  // Fine bins below one cycle per record are the trend, not an oscillation; the search stops below Nyquist.
  const double record = dt * static_cast<double>(n);
  const std::size_t k_min = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(static_cast<double>(fine_size) * dt / record)));
  const std::size_t k_max = fine_size / 2;
  if (k_min + 1 >= k_max) return 0.0;

  std::vector<double> centred(coarse_size, 0.0);
  for (std::size_t i = 0; i < n; ++i) centred[i] = y[i] - m;
  const std::vector<std::complex<double>> spectrum = fft::real_dft(centred, 0.0);  // bins 0 .. coarse_size/2
  std::size_t coarse_best = 0;
  double coarse_power = -1.0;
  for (std::size_t k = (k_min + kFine - 1) / kFine; k < spectrum.size() && k * kFine < k_max; ++k) {
    if (std::norm(spectrum[k]) > coarse_power) {
      coarse_power = std::norm(spectrum[k]);
      coarse_best = k;
    }
  }
  if (!(coarse_power > 0.0)) return 0.0;  // a constant signal: no oscillation

  // Fine points 8(k_c − 1) − 1 … 8(k_c + 1) + 1 (the outermost two only as neighbours), within
  // [k_min − 1, k_max]: one pass over the record for all of them, each phase factor advanced by
  // multiplication and re-seeded exactly every kReseed samples (integer phase f·m mod N).
  constexpr std::size_t kReseed = 512;
  const std::size_t first = std::max(k_min - 1, coarse_best * kFine - std::min(coarse_best * kFine, kFine + 1));
  const std::size_t last = std::min(k_max, (coarse_best + 1) * kFine + 1);
  const std::size_t count = last - first + 1;
  // Real and imaginary parts apart: std::complex's product checks for infinities on every call.
  std::vector<double> sum_re(count, 0.0), sum_im(count, 0.0), step_re(count), step_im(count), re(count), im(count);
  const double angle = -2.0 * kPi / static_cast<double>(fine_size);
  for (std::size_t j = 0; j < count; ++j) {
    step_re[j] = std::cos(angle * static_cast<double>(first + j));
    step_im[j] = std::sin(angle * static_cast<double>(first + j));
  }
  for (std::size_t start = 0; start < n; start += kReseed) {
    for (std::size_t j = 0; j < count; ++j) {
      const std::uint64_t turns = (static_cast<std::uint64_t>(first + j) * start) % fine_size;
      re[j] = std::cos(angle * static_cast<double>(turns));
      im[j] = std::sin(angle * static_cast<double>(turns));
    }
    const std::size_t end = std::min(n, start + kReseed);
    for (std::size_t i = start; i < end; ++i) {
      const double v = centred[i];
      for (std::size_t j = 0; j < count; ++j) {
        sum_re[j] += v * re[j];
        sum_im[j] += v * im[j];
        const double next_re = re[j] * step_re[j] - im[j] * step_im[j];
        im[j] = re[j] * step_im[j] + im[j] * step_re[j];
        re[j] = next_re;
      }
    }
  }
  const auto power = [&](std::size_t j) { return sum_re[j] * sum_re[j] + sum_im[j] * sum_im[j]; };
  std::size_t best = 0;  // index into sum; the largest among the fine points proper
  double best_power = -1.0;
  for (std::size_t j = 0; j < count; ++j) {
    const std::size_t f = first + j;
    if (f < k_min || f >= k_max || j == 0 || j + 1 == count) continue;
    if (power(j) > best_power) {
      best_power = power(j);
      best = j;
    }
  }
  if (!(best_power > 0.0)) return 0.0;
  double k_refined = static_cast<double>(first + best);
  if (first + best > k_min && first + best + 1 < k_max) {
    const double a = std::log(power(best - 1) + 1e-300);
    const double b = std::log(power(best) + 1e-300);
    const double c = std::log(power(best + 1) + 1e-300);
    const double denom = a - 2.0 * b + c;
    if (denom < 0.0) k_refined += 0.5 * (a - c) / denom;
  }
  return 2.0 * kPi * k_refined / (static_cast<double>(fine_size) * dt);
}

// e^{−σ τ_i} over the rows, and cos ω τ_i, sin ω τ_i: computed once per σ and once per ω of a search
// grid and shared by all its pairs (the same values as computing them for each pair).
std::vector<double> decay_factors(const std::vector<double>& tau, double sigma) {
  std::vector<double> e(tau.size());
  for (std::size_t i = 0; i < tau.size(); ++i) e[i] = std::exp(-sigma * tau[i]);
  return e;
}

struct Oscillation {
  std::vector<double> cos, sin;
};

Oscillation oscillation(const std::vector<double>& tau, double omega) {
  Oscillation o{std::vector<double>(tau.size()), std::vector<double>(tau.size())};
  for (std::size_t i = 0; i < tau.size(); ++i) sin_cos(omega * tau[i], &o.sin[i], &o.cos[i]);
  return o;
}

// Linear least squares of y on [e^{−στ} cos ω τ, e^{−στ} sin ω τ, 1] (the factors above); returns the SSR.
double project(const std::vector<double>& e, const Oscillation& w, const std::vector<double>& y,
               Eigen::Vector3d* coefficients) {
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  double yy = 0.0;
  for (std::size_t i = 0; i < e.size(); ++i) {
    const Eigen::Vector3d row(e[i] * w.cos[i], e[i] * w.sin[i], 1.0);
    normal.noalias() += row * row.transpose();
    rhs.noalias() += row * y[i];
    yy += y[i] * y[i];
  }
  const Eigen::Vector3d x = normal.ldlt().solve(rhs);
  if (!x.allFinite()) return std::numeric_limits<double>::infinity();
  *coefficients = x;
  // SSR = y'y − 2 x'(A'y) + x'(A'A)x, from the accumulated normal equations.
  return std::max(0.0, yy - 2.0 * x.dot(rhs) + x.dot(normal * x));
}

}  // namespace

double dominant_angular_frequency(const std::vector<double>& t, const std::vector<double>& y) {
  assert(t.size() == y.size() && t.size() >= 4);
  if (constant_to_rounding(y)) return 0.0;
  double dt = 0.0;
  if (uniformly_sampled(t, &dt)) return spectral_peak_frequency(y, dt);
  return zero_crossing_frequency(t, y, mean(y));
}

DampedCosineEstimate estimate_damped_cosine(const std::vector<double>& t, const std::vector<double>& y,
                                            std::size_t max_points) {
  assert(t.size() == y.size());
  assert(max_points >= 1);
  DampedCosineEstimate estimate;
  if (y.empty()) return estimate;
  estimate.offset = mean(y);
  if (t.size() < 4) return estimate;
  const double omega0 = dominant_angular_frequency(t, y);
  if (!(omega0 > 0.0) || !std::isfinite(omega0)) return estimate;

  const std::size_t stride = std::max<std::size_t>(1, (t.size() + max_points - 1) / max_points);
  std::vector<double> tau, ys;
  for (std::size_t i = 0; i < t.size(); i += stride) {
    tau.push_back(t[i] - t.front());
    ys.push_back(y[i]);
  }
  const double record = tau.back() > 0.0 ? tau.back() : 1.0;

  // Decay rates from "no visible decay over the record" to "gone within a fraction of a period".
  std::vector<double> sigmas = {0.0};
  const double sigma_lo = 0.01 / record, sigma_hi = 2.0 * omega0;
  for (int k = 0; k <= 40; ++k) sigmas.push_back(sigma_lo * std::pow(sigma_hi / sigma_lo, k / 40.0));

  double best_ssr = std::numeric_limits<double>::infinity();
  double best_sigma = 0.0, best_omega = omega0;
  Eigen::Vector3d best_x = Eigen::Vector3d::Zero(), x = Eigen::Vector3d::Zero();
  auto consider = [&](double sigma, double omega, const std::vector<double>& e, const Oscillation& w) {
    const double ssr = project(e, w, ys, &x);
    if (ssr < best_ssr) {
      best_ssr = ssr;
      best_sigma = sigma;
      best_omega = omega;
      best_x = x;
    }
  };
  // Each grid's factors once per σ and per ω, the pairs in the same order as a plain double loop.
  std::vector<double> omegas;
  for (int j = -10; j <= 10; ++j) omegas.push_back(omega0 * (1.0 + 0.005 * j));
  std::vector<Oscillation> waves;
  for (double omega : omegas) waves.push_back(oscillation(tau, omega));
  for (double sigma : sigmas) {
    const std::vector<double> e = decay_factors(tau, sigma);
    for (std::size_t j = 0; j < omegas.size(); ++j) consider(sigma, omegas[j], e, waves[j]);
  }
  // Local refinement around the winner.
  for (int pass = 0; pass < 3; ++pass) {
    const double s0 = best_sigma, w0 = best_omega;
    const double ds = std::max(0.2 * s0, sigma_lo) / (pass + 1), dw = 0.0025 * w0 / (pass + 1);
    omegas.clear();
    waves.clear();
    for (int b = -4; b <= 4; ++b) {
      omegas.push_back(w0 + 0.25 * b * dw);
      waves.push_back(oscillation(tau, omegas.back()));
    }
    for (int a = -4; a <= 4; ++a) {
      const double sigma = std::max(0.0, s0 + 0.25 * a * ds);
      const std::vector<double> e = decay_factors(tau, sigma);
      for (std::size_t j = 0; j < omegas.size(); ++j) consider(sigma, omegas[j], e, waves[j]);
    }
  }
  if (!std::isfinite(best_ssr)) return estimate;
  estimate.found = true;
  estimate.omega_d_rad_s = best_omega;
  estimate.sigma_1_s = best_sigma;
  estimate.amplitude = std::hypot(best_x[0], best_x[1]);
  estimate.phase_rad = std::atan2(-best_x[1], best_x[0]);
  estimate.offset = best_x[2];
  estimate.ssr = best_ssr;
  return estimate;
}

OverdampedEstimate estimate_overdamped(const std::vector<double>& t, const std::vector<double>& y,
                                       std::size_t max_points) {
  assert(t.size() == y.size());
  assert(max_points >= 1);
  OverdampedEstimate estimate;
  if (t.size() < 4 || constant_to_rounding(y)) return estimate;
  const std::size_t stride = std::max<std::size_t>(1, (t.size() + max_points - 1) / max_points);
  std::vector<double> tau, ys;
  for (std::size_t i = 0; i < t.size(); i += stride) {
    tau.push_back(t[i] - t.front());
    ys.push_back(y[i]);
  }
  const double record = tau.back() > 0.0 ? tau.back() : 1.0;
  const double spacing = record / static_cast<double>(std::max<std::size_t>(1, t.size() - 1));
  const double r_lo = 0.1 / record, r_hi = 2.0 / spacing;
  if (!(r_hi > r_lo)) return estimate;

  // Linear least squares of y on [e^{−r_s τ}, (e^{−r_s τ} − e^{−r_f τ})/(r_f − r_s), 1]; returns the SSR.
  // es_rows: e^{−r_s τ} (decay_factors, once per r_s of a grid).
  const auto project_rates = [&](double rs, double rf, const std::vector<double>& es_rows, Eigen::Vector3d* coefficients) {
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    double yy = 0.0;
    const double gap = rf - rs;
    for (std::size_t i = 0; i < tau.size(); ++i) {
      const double es = es_rows[i];
      // (e^{−r_s τ} − e^{−r_f τ})/(r_f − r_s) = τ e^{−r_s τ} E(gap τ), E(u) = (1 − e^{−u})/u (→ 1 at u = 0)
      const double u = gap * tau[i];
      const double shape = tau[i] * es * (std::abs(u) < 1e-8 ? 1.0 - 0.5 * u : -std::expm1(-u) / u);
      const Eigen::Vector3d row(es, shape, 1.0);
      normal.noalias() += row * row.transpose();
      rhs.noalias() += row * ys[i];
      yy += ys[i] * ys[i];
    }
    const Eigen::Vector3d x = normal.ldlt().solve(rhs);
    if (!x.allFinite()) return std::numeric_limits<double>::infinity();
    *coefficients = x;
    return std::max(0.0, yy - 2.0 * x.dot(rhs) + x.dot(normal * x));
  };

  double best_ssr = std::numeric_limits<double>::infinity(), best_rs = 0.0, best_ratio = 1.0;
  Eigen::Vector3d best_x = Eigen::Vector3d::Zero(), x = Eigen::Vector3d::Zero();
  const auto consider = [&](double rs, double ratio, const std::vector<double>& es_rows) {
    if (!(rs >= r_lo) || !(ratio >= 1.0)) return;
    const double ssr = project_rates(rs, rs * ratio, es_rows, &x);
    if (ssr < best_ssr) {
      best_ssr = ssr;
      best_rs = rs;
      best_ratio = ratio;
      best_x = x;
    }
  };
  constexpr int kRates = 30, kRatios = 16;
  for (int k = 0; k <= kRates; ++k) {
    const double rs = r_lo * std::pow(r_hi / r_lo, static_cast<double>(k) / kRates);
    const std::vector<double> es_rows = decay_factors(tau, rs);
    for (int j = 0; j <= kRatios; ++j) consider(rs, std::pow(1e4, static_cast<double>(j) / kRatios), es_rows);
  }
  for (int pass = 0; pass < 3; ++pass) {
    const double s0 = best_rs, q0 = best_ratio;
    const double ds = std::pow(r_hi / r_lo, 1.0 / kRates / (pass + 1)), dq = std::pow(1e4, 1.0 / kRatios / (pass + 1));
    for (int a = -4; a <= 4; ++a) {
      const double rs = s0 * std::pow(ds, 0.25 * a);
      if (!(rs >= r_lo)) continue;  // consider() would skip every ratio
      const std::vector<double> es_rows = decay_factors(tau, rs);
      for (int b = -4; b <= 4; ++b) consider(rs, std::max(1.0, q0 * std::pow(dq, 0.25 * b)), es_rows);
    }
  }
  // No decay towards a rest level within the record (the best slow rate is the slowest tried: a ramp,
  // a drift): not a free response this can start from.
  if (!std::isfinite(best_ssr) || best_rs <= r_lo * (1.0 + 1e-9)) return estimate;
  estimate.found = true;
  estimate.rate_slow_1_s = best_rs;
  estimate.rate_fast_1_s = best_rs * best_ratio;
  estimate.x_t0 = best_x[0];
  estimate.v_t0 = best_x[1] - best_rs * best_x[0];
  estimate.offset = best_x[2];
  estimate.ssr = best_ssr;
  return estimate;
}

}  // namespace fitbench::models
