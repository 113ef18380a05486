#pragma once
// The discrete Fourier transform of any length, header-only (fitbench::base: used by the residual
// diagnostics' spectral test and by the models' frequency estimates, two layers that share no other
// library):
//   dft(a)           X_k = Σ_j a_j e^{−2πijk/n}, k = 0..n−1, in place, for any n ≥ 1 (unnormalised);
//   real_dft(x, m)   X_0..X_{⌊(n−1)/2⌋+1} of the real x_j − m (n ≥ 2), by a complex transform of half
//                    the length for even n.
// Cost O(n log n) for every n: mixed radix (decimation in time) when every prime factor of n is at
// most kMaxRadix = 31, else Bluestein's chirp transform through power-of-2 transforms of length
// ≥ 2n − 1 (n = 1e6 in about 0.3 s on 2 cores, residuals.h). Twiddle factors are products of two
// tables of about √n entries each (no table of the transform's own length), and complex products
// skip std::complex's NaN/infinity recovery: for finite input the results are exact to rounding, and
// the same bytes for the same input on every call.
#include <complex>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fitbench/constants.h"

namespace fitbench::fft {
namespace detail {

using Complex = std::complex<double>;

constexpr std::size_t kMaxRadix = 31;  // lengths whose prime factors are all ≤ this: mixed radix

inline Complex multiply(Complex a, Complex b) {  // without the NaN/inf recovery of operator*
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
inline void mixed_radix(const Complex* in, std::size_t stride, Complex* out, std::size_t n, const std::size_t* factor,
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

inline std::vector<std::size_t> prime_factors(std::size_t n) {
  std::vector<std::size_t> factors;
  for (std::size_t p = 2; p * p <= n; ++p) {
    for (; n % p == 0; n /= p) factors.push_back(p);
  }
  if (n > 1) factors.push_back(n);
  return factors;
}

// a := DFT of a, by mixed radix into a fresh buffer (one spare slot reserved, see real_dft).
inline void mixed_radix_dft(std::vector<Complex>& a, const std::vector<std::size_t>& factors) {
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
inline void forward_to_bit_reversed(std::vector<Complex>& a, const Twiddle& w) {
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

inline void inverse_from_bit_reversed(std::vector<Complex>& a, const Twiddle& w) {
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

}  // namespace detail

using Complex = std::complex<double>;

// X_k = Σ_j a_j e^{−2πijk/n}, k = 0..n−1, in place, for any n ≥ 1: mixed radix when every prime
// factor of n is at most kMaxRadix, else Bluestein: jk = (j² + k² − (k − j)²)/2 turns the DFT into
// a convolution with the chirp e^{iπm²/n}, done by power-of-2 transforms of length ≥ 2n − 1.
inline void dft(std::vector<Complex>& a) {
  const std::size_t n = a.size();
  if (n <= 1) return;
  const std::vector<std::size_t> factors = detail::prime_factors(n);
  if (factors.back() <= detail::kMaxRadix) {
    detail::mixed_radix_dft(a, factors);
    return;
  }
  std::size_t size = 1;
  while (size < 2 * n - 1) size <<= 1;
  const detail::Twiddle w(size);
  const auto chirp = [n](std::size_t j) {  // e^{−iπj²/n}, j² reduced mod 2n so the angle stays exact
    const std::uint64_t jj = (static_cast<std::uint64_t>(j) * j) % (2 * static_cast<std::uint64_t>(n));
    return std::polar(1.0, -kPi * static_cast<double>(jj) / static_cast<double>(n));
  };
  std::vector<Complex> b(size, 0.0);
  b[0] = 1.0;
  for (std::size_t j = 1; j < n; ++j) b[j] = b[size - j] = std::conj(chirp(j));
  for (std::size_t j = 0; j < n; ++j) a[j] = detail::multiply(a[j], std::conj(b[j]));
  a.resize(size, 0.0);
  detail::forward_to_bit_reversed(a, w);
  detail::forward_to_bit_reversed(b, w);
  for (std::size_t i = 0; i < size; ++i) a[i] = detail::multiply(a[i], b[i]);
  detail::inverse_from_bit_reversed(a, w);
  const double scale = 1.0 / static_cast<double>(size);
  for (std::size_t k = 0; k < n; ++k) a[k] = detail::multiply(chirp(k), a[k]) * scale;
  a.resize(n);
}

// X_0..X_{⌊(n−1)/2⌋+1} of real x with its mean removed (n ≥ 3). Even n: one complex DFT of half
// the length, of z_j = x_{2j} + i x_{2j+1}, then X_k = E_k + e^{−2πik/n} O_k, E_k = (Z_k + conj Z_{h−k})/2,
// O_k = (Z_k − conj Z_{h−k})/(2i), h = n/2, indices mod h; computed in place for k and h − k together.
inline std::vector<Complex> real_dft(const std::vector<double>& x, double mean) {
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
    z[k] = even + detail::multiply(rotation, odd);
    z[h - k] = std::conj(even) - std::conj(detail::multiply(rotation, odd));
  }
  z[0] = z0.real() + z0.imag();
  z.push_back(z0.real() - z0.imag());  // X_h, the Nyquist term: the reserved slot, no reallocation
  return z;
}

}  // namespace fitbench::fft
