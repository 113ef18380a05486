#include "fitbench/json_number.h"
#include "fitbench/constants.h"
#include "fitbench/diagnostics/residuals.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstdio>
#include <numeric>

#include <boost/math/special_functions/gamma.hpp>

namespace fitbench::diagnostics {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t kMinRowsCorrelation = 8;  // Ljung–Box, Durbin–Watson, spectral peak
constexpr std::size_t kMinRunsNonzero = 10;
constexpr std::size_t kMinRowsNormality = 20;
constexpr std::size_t kMinRowsBreuschPagan = 10;
constexpr double kUniformTolerance = 1e-6;  // relative spread of the time steps of "uniform" sampling
constexpr std::size_t kOversampling = 4;     // Lomb–Scargle grid steps per Fourier spacing
using Complex = std::complex<double>;

// ------------------------------------------------------------------------------------- formatting

std::string format(const char* spec, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, spec, value);
  return buffer;
}

std::string p_text(double p) { return p < 1e-300 ? "p < 1e-300" : "p = " + format("%.2g", p); }

// A frequency with three significant digits in fixed notation: 7.00, 54.1, 0.0500.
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

// A test with what it means when it rejects: a suffix for its detail, a phrase for the verdict or
// the noise remarks.
struct Outcome {
  TestResult result;
  std::string meaning;  // e.g. "too few, residuals cluster"
  std::string phrase;   // e.g. "systematic misfit against the input (runs p = 3e-05, ...)"
};

Outcome skip(const std::string& name, const std::string& why) { return {not_applicable(name, why), "", ""}; }

Outcome too_few(const std::string& name, std::size_t minimum, std::size_t n, const std::string& what = "rows") {
  return skip(name, "needs at least " + std::to_string(minimum) + " " + what + " (" + std::to_string(n) + ")");
}

// ------------------------------------------------------------------------------------- statistics

double chi_square_sf(double x, double dof) {
  if (!(x > 0.0)) return 1.0;
  if (std::isinf(x)) return 0.0;
  return boost::math::gamma_q(dof / 2.0, x / 2.0);
}

double normal_cdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

// True when v is constant to rounding (its spread is within a few ulps of its size).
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

// ------------------------------------------------------------------------------------------- FFT

constexpr std::size_t kMaxRadix = 31;  // lengths whose prime factors are all ≤ this: mixed radix

Complex multiply(Complex a, Complex b) {  // without the NaN/inf recovery of operator*
  return {a.real() * b.real() - a.imag() * b.imag(), a.real() * b.imag() + a.imag() * b.real()};
}

// e^{−2πia/n} for 0 ≤ a < n, as the product of two table entries (about √n of each, so a long
// transform needs no table of its own length).
class Twiddle {
 public:
  explicit Twiddle(std::size_t n) {
    while ((std::size_t{1} << (2 * shift_)) < n) ++shift_;
    fine_.resize(std::size_t{1} << shift_);
    coarse_.resize((n >> shift_) + 1);
    const double step = -2.0 * kPi / static_cast<double>(n);
    for (std::size_t j = 0; j < fine_.size(); ++j) fine_[j] = std::polar(1.0, step * static_cast<double>(j));
    for (std::size_t i = 0; i < coarse_.size(); ++i) {
      coarse_[i] = std::polar(1.0, step * static_cast<double>(i << shift_));
    }
  }
  Complex operator()(std::size_t a) const { return multiply(coarse_[a >> shift_], fine_[a & (fine_.size() - 1)]); }

 private:
  std::size_t shift_ = 0;
  std::vector<Complex> coarse_, fine_;
};

// Recursive decimation in time: out[k] = Σ_j in[j·stride] e^{−2πijk/n}, n = the product of
// factor[0], factor[1], ...; w is the twiddle of the top-level length N, w_stride = N/n.
void mixed_radix(const Complex* in, std::size_t stride, Complex* out, std::size_t n, const std::size_t* factor,
                 const Twiddle& w, std::size_t w_stride) {
  if (n == 1) {
    out[0] = in[0];
    return;
  }
  const std::size_t p = factor[0], m = n / p;
  for (std::size_t q = 0; q < p; ++q) {
    mixed_radix(in + q * stride, stride * p, out + q * m, m, factor + 1, w, w_stride * p);
  }
  if (p == 2) {
    for (std::size_t k = 0; k < m; ++k) {
      const Complex t = multiply(w(k * w_stride), out[k + m]);
      out[k + m] = out[k] - t;
      out[k] += t;
    }
    return;
  }
  // X[k + r m] = Σ_q (e^{−2πiqk/n} Y_q[k]) e^{−2πiqr/p}, Y_q = the sub-transform at out + q m.
  Complex s[kMaxRadix], root[kMaxRadix];  // root[j] = e^{−2πij/p} = W_N^{j N/p}, N/p = w_stride m
  for (std::size_t j = 0; j < p; ++j) root[j] = w(j * w_stride * m);
  for (std::size_t k = 0; k < m; ++k) {
    s[0] = out[k];
    for (std::size_t q = 1; q < p; ++q) s[q] = multiply(w(q * k * w_stride), out[k + q * m]);
    for (std::size_t r = 0; r < p; ++r) {
      Complex sum = s[0];
      for (std::size_t q = 1, j = 0; q < p; ++q) {
        j += r;  // j = q r mod p
        if (j >= p) j -= p;
        sum += multiply(root[j], s[q]);
      }
      out[k + r * m] = sum;
    }
  }
}

std::vector<std::size_t> prime_factors(std::size_t n) {
  std::vector<std::size_t> factors;
  for (std::size_t p = 2; p * p <= n; ++p) {
    for (; n % p == 0; n /= p) factors.push_back(p);
  }
  if (n > 1) factors.push_back(n);
  return factors;
}

// a := DFT of a, by mixed radix into a fresh buffer (one spare slot reserved, see real_dft).
void mixed_radix_dft(std::vector<Complex>& a, const std::vector<std::size_t>& factors) {
  std::vector<Complex> out;
  out.reserve(a.size() + 1);
  out.resize(a.size());
  mixed_radix(a.data(), 1, out.data(), a.size(), factors.data(), Twiddle(a.size()), 1);
  a.swap(out);
}

// In-place radix-2 transforms of a power-of-2 length that skip the bit-reversal permutation, for
// convolutions: forward_to_bit_reversed (decimation in frequency) leaves X in bit-reversed order,
// which is the order inverse_from_bit_reversed (decimation in time, conjugate twiddles,
// unnormalised) takes; a pointwise product in between does not care about the order.
void forward_to_bit_reversed(std::vector<Complex>& a, const Twiddle& w) {
  const std::size_t n = a.size();
  for (std::size_t length = n; length >= 2; length >>= 1) {
    const std::size_t half = length / 2, stride = n / length;
    for (std::size_t start = 0; start < n; start += length) {
      for (std::size_t k = 0; k < half; ++k) {
        const Complex u = a[start + k], v = a[start + k + half];
        a[start + k] = u + v;
        a[start + k + half] = multiply(u - v, w(k * stride));
      }
    }
  }
}

void inverse_from_bit_reversed(std::vector<Complex>& a, const Twiddle& w) {
  const std::size_t n = a.size();
  for (std::size_t length = 2; length <= n; length <<= 1) {
    const std::size_t half = length / 2, stride = n / length;
    for (std::size_t start = 0; start < n; start += length) {
      for (std::size_t k = 0; k < half; ++k) {
        const Complex u = a[start + k], v = multiply(a[start + k + half], std::conj(w(k * stride)));
        a[start + k] = u + v;
        a[start + k + half] = u - v;
      }
    }
  }
}

// X_k = Σ_j a_j e^{−2πijk/n}, k = 0..n−1, in place, for any n ≥ 1: mixed radix when every prime
// factor of n is at most kMaxRadix, else Bluestein: jk = (j² + k² − (k − j)²)/2 turns the DFT into
// a convolution with the chirp e^{iπm²/n}, done by power-of-2 transforms of length ≥ 2n − 1.
void dft(std::vector<Complex>& a) {
  const std::size_t n = a.size();
  if (n <= 1) return;
  const std::vector<std::size_t> factors = prime_factors(n);
  if (factors.back() <= kMaxRadix) {
    mixed_radix_dft(a, factors);
    return;
  }
  std::size_t size = 1;
  while (size < 2 * n - 1) size <<= 1;
  const Twiddle w(size);
  const auto chirp = [n](std::size_t j) {  // e^{−iπj²/n}, j² reduced mod 2n so the angle stays exact
    const std::uint64_t jj = (static_cast<std::uint64_t>(j) * j) % (2 * static_cast<std::uint64_t>(n));
    return std::polar(1.0, -kPi * static_cast<double>(jj) / static_cast<double>(n));
  };
  std::vector<Complex> b(size, 0.0);
  b[0] = 1.0;
  for (std::size_t j = 1; j < n; ++j) b[j] = b[size - j] = std::conj(chirp(j));
  for (std::size_t j = 0; j < n; ++j) a[j] = multiply(a[j], std::conj(b[j]));
  a.resize(size, 0.0);
  forward_to_bit_reversed(a, w);
  forward_to_bit_reversed(b, w);
  for (std::size_t i = 0; i < size; ++i) a[i] = multiply(a[i], b[i]);
  inverse_from_bit_reversed(a, w);
  const double scale = 1.0 / static_cast<double>(size);
  for (std::size_t k = 0; k < n; ++k) a[k] = multiply(chirp(k), a[k]) * scale;
  a.resize(n);
}

// X_0..X_{⌊(n−1)/2⌋+1} of real x with its mean removed (n ≥ 3). Even n: one complex DFT of half
// the length, of z_j = x_{2j} + i x_{2j+1}, then X_k = E_k + e^{−2πik/n} O_k, E_k = (Z_k + conj Z_{h−k})/2,
// O_k = (Z_k − conj Z_{h−k})/(2i), h = n/2, indices mod h; computed in place for k and h − k together.
std::vector<Complex> real_dft(const std::vector<double>& x, double mean) {
  const std::size_t n = x.size(), count = (n - 1) / 2 + 2;
  if (n % 2 == 1) {
    std::vector<Complex> a(n);
    for (std::size_t j = 0; j < n; ++j) a[j] = x[j] - mean;
    dft(a);
    a.resize(count);
    return a;
  }
  const std::size_t h = n / 2;
  std::vector<Complex> z(h);
  for (std::size_t j = 0; j < h; ++j) z[j] = {x[2 * j] - mean, x[2 * j + 1] - mean};
  dft(z);
  const double step = -2.0 * kPi / static_cast<double>(n);
  const Complex z0 = z[0];
  for (std::size_t k = 1; 2 * k <= h; ++k) {
    const Complex zk = z[k], zc = std::conj(z[h - k]);
    const Complex even = 0.5 * (zk + zc), odd = Complex(0.0, -0.5) * (zk - zc);
    // X_{h−k} from the same pair: E_{h−k} = conj E_k, O_{h−k} = conj O_k,
    // e^{−2πi(h−k)/n} = −conj e^{−2πik/n}.
    const Complex rotation = std::polar(1.0, step * static_cast<double>(k));
    z[k] = even + multiply(rotation, odd);
    z[h - k] = std::conj(even) - std::conj(multiply(rotation, odd));
  }
  z[0] = z0.real() + z0.imag();
  z.push_back(z0.real() - z0.imag());  // X_h, the Nyquist term: the reserved slot, no reallocation
  return z;
}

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

// ------------------------------------------------------------------------------------------ tests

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

// ρ_0..ρ_lags of r about its mean (ss = Σ (r_i − mean)² > 0).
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

// Koenker's studentised Breusch–Pagan test of r² against z; `against` names z ("input", "fitted value").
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

std::vector<std::size_t> input_order(const std::vector<double>& input) {
  std::vector<std::size_t> order(input.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  if (!std::is_sorted(input.begin(), input.end())) {
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return input[a] < input[b]; });
  }
  return order;
}

[[maybe_unused]] bool all_finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}


}  // namespace

ResidualDiagnostics diagnose(const std::vector<double>& residual, const std::vector<double>& input,
                             const std::vector<double>& fitted, bool time_series, const DiagnosticsOptions& options) {
  assert(residual.size() == input.size() && residual.size() == fitted.size());
  assert(all_finite(residual) && all_finite(input) && all_finite(fitted));
  assert(options.alpha > 0.0 && options.alpha < 1.0);
  assert(options.max_points >= kMinRowsCorrelation);
  const std::size_t n = residual.size();
  ResidualDiagnostics d;
  d.n = n;
  d.time_series = time_series;

  // Rows ordered by input; copies only when the input is not sorted already.
  const bool sorted = std::is_sorted(input.begin(), input.end());
  std::vector<double> r_sorted, t_sorted;
  if (!sorted) {
    for (std::size_t i : input_order(input)) {
      r_sorted.push_back(residual[i]);
      t_sorted.push_back(input[i]);
    }
  }
  const std::vector<double>& r = sorted ? residual : r_sorted;
  const std::vector<double>& t = sorted ? input : t_sorted;
  const bool zero = std::all_of(r.begin(), r.end(), [](double v) { return v == 0.0; });
  const bool constant = n == 0 || constant_to_rounding(r);
  const double mean = n > 0 ? std::accumulate(r.begin(), r.end(), 0.0) / static_cast<double>(n) : 0.0;
  double ss = 0.0;
  for (double v : r) ss += (v - mean) * (v - mean);

  std::size_t h = options.max_lag > 0 ? options.max_lag : std::max<std::size_t>(1, std::min<std::size_t>(10, n / 5));
  h = std::min(h, n > 1 ? n - 1 : 1);
  if (n >= 2 && !constant && ss > 0.0) {
    d.autocorrelation = autocorrelations(r, mean, ss, std::min(std::max(h, std::size_t{20}), n - 1));
  }

  Outcome runs = runs_test(r);
  Outcome ljung_box = ljung_box_test(d.autocorrelation, n, h);
  Outcome durbin_watson = durbin_watson_test(r);
  Outcome normality = normality_test(r, mean);
  Outcome het_input = breusch_pagan_test("heteroscedasticity_input", residual, input, "input");
  Outcome het_fitted = breusch_pagan_test("heteroscedasticity_fitted", residual, fitted, "fitted value");
  Outcome spectral = time_series ? spectral_test(t, r, mean, ss, constant, options.max_points, &d.dominant_frequency_hz,
                                                 &d.dominant_power_fraction)
                                 : skip("spectral_peak", "not a time series");

  std::vector<Outcome*> structure{&runs, &ljung_box};
  if (time_series) structure.push_back(&spectral);
  for (const Outcome* o : structure) d.structure_tests += o->result.applicable ? 1 : 0;
  const double structure_level = options.alpha / static_cast<double>(std::max<std::size_t>(1, d.structure_tests));
  auto judge = [](Outcome& o, double level) {
    if (!o.result.applicable) return;
    o.result.level = level;
    o.result.rejects = o.result.p_value < level;
    if (o.result.rejects) o.result.detail += ": " + o.meaning;
  };
  for (Outcome* o : structure) judge(*o, structure_level);
  for (Outcome* o : {&durbin_watson, &normality, &het_input, &het_fitted}) judge(*o, options.alpha);

  std::string found, checked;
  for (const Outcome* o : structure) {
    if (!o->result.applicable) continue;
    if (o->result.rejects) found += (found.empty() ? "" : ", ") + o->phrase;
    const std::string label = o == &runs ? "runs" : (o == &ljung_box ? "Ljung-Box" : "spectral");
    checked += (checked.empty() ? "" : ", ") + label + " " + p_text(o->result.p_value);
  }
  d.white = found.empty();
  if (!d.white) {
    d.verdict = "structured: " + found;
  } else if (n > 0 && zero) {
    d.verdict = "white: the residual is exactly zero (a perfect fit: no test applies)";
  } else if (d.structure_tests == 0) {
    d.verdict = "white: no structure test applies (runs: " + runs.result.detail +
                "; Ljung-Box: " + ljung_box.result.detail + ")";
  } else {
    d.verdict = "white: " + checked + " (each judged at " + format("%.2g", structure_level) + ")";
  }
  std::string remarks;
  for (const Outcome* o : {&het_input, &het_fitted, &normality}) {
    if (o->result.rejects) remarks += (remarks.empty() ? "" : "; ") + o->phrase;
  }
  d.noise_remarks = remarks.empty() ? "none" : remarks;

  d.runs = runs.result;
  d.ljung_box = ljung_box.result;
  d.durbin_watson = durbin_watson.result;
  d.normality = normality.result;
  d.heteroscedasticity_input = het_input.result;
  d.heteroscedasticity_fitted = het_fitted.result;
  d.spectral_peak = spectral.result;
  return d;
}

nlohmann::json ResidualDiagnostics::to_json() const {
  nlohmann::json tests = nlohmann::json::object();
  for (const TestResult* t : {&runs, &ljung_box, &durbin_watson, &normality, &heteroscedasticity_input,
                              &heteroscedasticity_fitted, &spectral_peak}) {
    tests[t->name] = {{"statistic", number_or_null(t->statistic)}, {"p_value", number_or_null(t->p_value)},
                      {"level", number_or_null(t->level)},         {"rejects", t->rejects},
                      {"applicable", t->applicable},               {"detail", t->detail}};
  }
  nlohmann::json acf = nlohmann::json::array();
  for (double v : autocorrelation) acf.push_back(number_or_null(v));
  return {{"n", n},
          {"time_series", time_series},
          {"tests", tests},
          {"structure_tests", structure_tests},
          {"white", white},
          {"verdict", verdict},
          {"noise_remarks", noise_remarks},
          {"dominant_frequency_hz", number_or_null(dominant_frequency_hz)},
          {"dominant_power_fraction", number_or_null(dominant_power_fraction)},
          {"autocorrelation", acf}};
}

ResidualDiagnostics ResidualDiagnostics::from_json(const json_read::Field& diagnostics) {
  diagnostics.object();
  ResidualDiagnostics d;
  d.n = diagnostics["n"].count();
  d.time_series = diagnostics["time_series"].boolean();
  const json_read::Field tests = diagnostics["tests"].object();
  const std::pair<const char*, TestResult*> named[] = {
      {"runs", &d.runs},
      {"ljung_box", &d.ljung_box},
      {"durbin_watson", &d.durbin_watson},
      {"normality", &d.normality},
      {"heteroscedasticity_input", &d.heteroscedasticity_input},
      {"heteroscedasticity_fitted", &d.heteroscedasticity_fitted},
      {"spectral_peak", &d.spectral_peak}};
  for (const auto& [name, t] : named) {
    const json_read::Field test = tests[name].object();
    t->name = name;
    t->statistic = test["statistic"].number_or_nan();
    t->p_value = test["p_value"].number_or_nan();
    t->level = test["level"].number_or_nan();
    t->rejects = test["rejects"].boolean();
    t->applicable = test["applicable"].boolean();
    t->detail = test["detail"].string();
  }
  d.structure_tests = diagnostics["structure_tests"].count();
  d.white = diagnostics["white"].boolean();
  d.verdict = diagnostics["verdict"].string();
  d.noise_remarks = diagnostics["noise_remarks"].string();
  d.dominant_frequency_hz = diagnostics["dominant_frequency_hz"].number_or_nan();
  d.dominant_power_fraction = diagnostics["dominant_power_fraction"].number_or_nan();
  for (const json_read::Field& rho : diagnostics["autocorrelation"].elements()) d.autocorrelation.push_back(rho.number_or_nan());
  return d;
}

std::string ResidualDiagnostics::report() const {
  std::string out =
      "residual diagnostics: " + std::to_string(n) + " rows" + (time_series ? ", time series" : "") + "\n";
  char line[512];
  std::snprintf(line, sizeof line, "  %-26s %11s %10s %8s  %-8s %s\n", "test", "statistic", "p", "level", "result",
                "detail");
  out += line;
  for (const TestResult* t : {&runs, &ljung_box, &durbin_watson, &normality, &heteroscedasticity_input,
                              &heteroscedasticity_fitted, &spectral_peak}) {
    const std::string statistic = t->applicable ? format("%.4g", t->statistic) : "-";
    const std::string p = t->applicable ? format("%.2g", t->p_value) : "-";
    const std::string level = t->applicable ? format("%.2g", t->level) : "-";
    const char* result = !t->applicable ? "n/a" : (t->rejects ? "REJECTS" : "ok");
    std::snprintf(line, sizeof line, "  %-26s %11s %10s %8s  %-8s ", t->name.c_str(), statistic.c_str(), p.c_str(),
                  level.c_str(), result);
    out += line + t->detail + "\n";
  }
  out += "  verdict: " + verdict + "\n";
  out += "  noise:   " + noise_remarks + "\n";
  return out;
}

double difference_noise_sigma(const std::vector<double>& residual, const std::vector<double>& input) {
  assert(residual.size() == input.size());
  assert(all_finite(residual) && all_finite(input));
  const std::size_t n = residual.size();
  if (n < 3) return kNaN;
  const std::vector<std::size_t> order = input_order(input);
  double sum = 0.0;
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double x0 = input[order[i - 1]], x1 = input[order[i]], x2 = input[order[i + 1]];
    const double width = x2 - x0;
    const double a = width > 0.0 ? (x2 - x1) / width : 0.5;
    const double b = width > 0.0 ? (x1 - x0) / width : 0.5;
    const double e = a * residual[order[i - 1]] + b * residual[order[i + 1]] - residual[order[i]];
    sum += e * e / (a * a + b * b + 1.0);
  }
  return std::sqrt(sum / static_cast<double>(n - 2));
}

}  // namespace fitbench::diagnostics
