#pragma once
// Minimal complex arithmetic over a real scalar T that is double or ceres::Jet<double, N>, for
// physics evaluated inside Ceres autodiff residuals (fitbench/models/ipmc_physics.h).
// The C++ standard leaves std::complex<T> unspecified for T other than float, double and long
// double; libstdc++'s generic fallback (used for T = Jet) divides through |b|² formed directly
// (/usr/include/c++/12/complex, operator/=), which overflows for |b| > 1e154, and its other
// functions were not written with Jets in mind. Complex<T> keeps every operation in plain T
// arithmetic, so the derivative parts of a Jet follow the same formulas as the values.
//
// Conventions, shared by every function below:
//   * Branches (which part is larger, which sign, which side of a branch cut) are chosen on the
//     double VALUE of the parts, value_of(x); the arithmetic stays in T. A branch therefore never
//     depends on derivative parts, and for Jets each branch is a smooth formula of the inputs.
//   * Results agree with std::complex<double> to a few ulps (tested to 1e-14 relative, as
//     |ours − std| / |std|) for finite inputs away from overflow, except where stated.
//   * Branch cuts and principal values are those of std::complex: arg ∈ (−π, π], log and sqrt
//     have their cut on the negative real axis, continuous from above for im = +0 and from below
//     for im = −0.
//   * Nothing throws and nothing is checked: these run inside Ceres cost functions. Division by
//     zero gives inf / NaN as in IEEE arithmetic.
//   * Functions that std also names (exp, log, sqrt, ...) are found by ADL on Complex<T>; inside
//     each one `using std::f;` brings in the double overloads and ADL finds ceres' Jet overloads.
#include <cmath>
#include <type_traits>
#include <utility>

#include <ceres/jet.h>

#include "fitbench/models/sin_cos.h"

namespace fitbench::models {

// The double value of a real scalar: x itself. Used only to choose branches.
inline double value_of(double x) { return x; }
// The double value of a Jet: its scalar part x.a (the derivative parts are ignored).
template <int N>
double value_of(const ceres::Jet<double, N>& x) {
  return x.a;
}

// z = re + i im over the real scalar T (double or ceres::Jet<double, N>).
template <typename T>
struct Complex {
  T re;
  T im;

  // z = 0.
  Complex() : re(0.0), im(0.0) {}
  // z = re_part + 0i: a real T is a complex number (implicit on purpose).
  Complex(const T& re_part) : re(re_part), im(0.0) {}
  // z = re_part + i im_part.
  Complex(const T& re_part, const T& im_part) : re(re_part), im(im_part) {}
  // From doubles when T is a Jet: z = re_part + i im_part with zero derivative parts.
  template <typename U = T, std::enable_if_t<!std::is_same_v<U, double>, int> = 0>
  Complex(double re_part, double im_part = 0.0) : re(re_part), im(im_part) {}
};

// A real operand S that may be mixed with Complex<T>: T itself or double (a constant; for
// T = Jet, Jet ⊕ double is ceres' own overload, so no Jet is built for it).
template <typename S, typename T>
inline constexpr bool kIsRealOperand = std::is_same_v<S, T> || std::is_same_v<S, double>;

// ---- Arithmetic ------------------------------------------------------------------------------

// a + b.
template <typename T>
Complex<T> operator+(const Complex<T>& a, const Complex<T>& b) {
  return {a.re + b.re, a.im + b.im};
}
// a + s for real s.
template <typename T, typename S, std::enable_if_t<kIsRealOperand<S, T>, int> = 0>
Complex<T> operator+(const Complex<T>& a, const S& s) {
  return {a.re + s, a.im};
}
// s + a for real s.
template <typename T, typename S, std::enable_if_t<kIsRealOperand<S, T>, int> = 0>
Complex<T> operator+(const S& s, const Complex<T>& a) {
  return {s + a.re, a.im};
}

// a − b.
template <typename T>
Complex<T> operator-(const Complex<T>& a, const Complex<T>& b) {
  return {a.re - b.re, a.im - b.im};
}
// a − s for real s.
template <typename T, typename S, std::enable_if_t<kIsRealOperand<S, T>, int> = 0>
Complex<T> operator-(const Complex<T>& a, const S& s) {
  return {a.re - s, a.im};
}
// s − a for real s.
template <typename T, typename S, std::enable_if_t<kIsRealOperand<S, T>, int> = 0>
Complex<T> operator-(const S& s, const Complex<T>& a) {
  return {s - a.re, -a.im};
}
// −a.
template <typename T>
Complex<T> operator-(const Complex<T>& a) {
  return {-a.re, -a.im};
}

// a b (the textbook product; no special handling of inf · 0).
template <typename T>
Complex<T> operator*(const Complex<T>& a, const Complex<T>& b) {
  return {a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re};
}
// a s for real s.
template <typename T, typename S, std::enable_if_t<kIsRealOperand<S, T>, int> = 0>
Complex<T> operator*(const Complex<T>& a, const S& s) {
  return {a.re * s, a.im * s};
}
// s a for real s.
template <typename T, typename S, std::enable_if_t<kIsRealOperand<S, T>, int> = 0>
Complex<T> operator*(const S& s, const Complex<T>& a) {
  return {s * a.re, s * a.im};
}

// a / b by Smith's algorithm (Smith 1962, CACM 5, 435): divides by the larger-magnitude part of b
// first, so |b|² is never formed and neither overflows nor underflows for representable a / b.
template <typename T>
Complex<T> operator/(const Complex<T>& a, const Complex<T>& b) {
  using std::abs;
  if (abs(value_of(b.re)) >= abs(value_of(b.im))) {
    const T r = b.im / b.re;
    const T den = b.re + b.im * r;
    return {(a.re + a.im * r) / den, (a.im - a.re * r) / den};
  }
  const T r = b.re / b.im;
  const T den = b.re * r + b.im;
  return {(a.re * r + a.im) / den, (a.im * r - a.re) / den};
}
// a / s for real s.
template <typename T, typename S, std::enable_if_t<kIsRealOperand<S, T>, int> = 0>
Complex<T> operator/(const Complex<T>& a, const S& s) {
  return {a.re / s, a.im / s};
}
// s / b for real s (Smith's algorithm with a zero imaginary numerator).
template <typename T, typename S, std::enable_if_t<kIsRealOperand<S, T>, int> = 0>
Complex<T> operator/(const S& s, const Complex<T>& b) {
  using std::abs;
  if (abs(value_of(b.re)) >= abs(value_of(b.im))) {
    const T r = b.im / b.re;
    const T den = b.re + b.im * r;
    return {s / den, -(s * r) / den};
  }
  const T r = b.re / b.im;
  const T den = b.re * r + b.im;
  return {(s * r) / den, -s / den};
}

// ---- Elementary functions --------------------------------------------------------------------

// conj(z) = re − i im.
template <typename T>
Complex<T> conj(const Complex<T>& z) {
  return {z.re, -z.im};
}

// |z| = √(re² + im²), scaled like hypot (max · √(1 + (min/max)²)) so it does not overflow or
// underflow for representable |z|; |0| = 0 (derivative parts then those of |re|).
template <typename T>
T abs(const Complex<T>& z) {
  using std::abs;
  using std::sqrt;
  T big = abs(z.re);
  T small = abs(z.im);
  if (value_of(big) < value_of(small)) std::swap(big, small);
  if (value_of(big) == 0.0) return big;
  const T r = small / big;
  return big * sqrt(1.0 + r * r);
}

// arg z = atan2(im, re) ∈ (−π, π].
template <typename T>
T arg(const Complex<T>& z) {
  using std::atan2;
  return atan2(z.im, z.re);
}

// norm(z) = |z|² = re² + im² (std::norm's meaning; unscaled, may overflow for |z| > 1e154).
template <typename T>
T norm(const Complex<T>& z) {
  return z.re * z.re + z.im * z.im;
}

// e^z = e^{re} (cos im + i sin im); overflows like std::exp for re > 709.78.
template <typename T>
Complex<T> exp(const Complex<T>& z) {
  using std::exp;
  const T m = exp(z.re);
  T s, c;
  sin_cos(z.im, &s, &c);  // the bits of cos and sin, in one call (sin_cos.h)
  return {m * c, m * s};
}

// Principal log z = ln|z| + i arg z, arg ∈ (−π, π]. ln|z| is formed from the scaled |z|, so its
// absolute error is a few ulps of 1 (relative accuracy is lost only where log z ≈ 0, i.e. z ≈ 1).
template <typename T>
Complex<T> log(const Complex<T>& z) {
  using std::log;
  return {log(abs(z)), arg(z)};
}

// Principal √z, Re √z ≥ 0 (cut on the negative real axis: √(−x ± 0i) = ±i√x as for std). Stable
// form: t = √((|re| + |z|)/2); for re ≥ 0, √z = t + i im/(2t); else √z = |im|/(2t) ± i t with the
// sign of im. No cancellation anywhere. √0 = 0 (not differentiable there: derivative parts 0).
template <typename T>
Complex<T> sqrt(const Complex<T>& z) {
  using std::abs;
  using std::sqrt;
  if (value_of(z.re) == 0.0 && value_of(z.im) == 0.0) return Complex<T>(T(0.0), T(0.0));
  const T t = sqrt(0.5 * abs(z.re) + 0.5 * abs(z));
  if (value_of(z.re) >= 0.0) return {t, z.im / (2.0 * t)};
  const T u = abs(z.im) / (2.0 * t);
  if (std::signbit(value_of(z.im))) return {u, -t};
  return {u, t};
}

// sinh z = sinh re cos im + i cosh re sin im; overflows like std for |re| > 710.
template <typename T>
Complex<T> sinh(const Complex<T>& z) {
  using std::cosh;
  using std::sinh;
  T s, c;
  sin_cos(z.im, &s, &c);
  return {sinh(z.re) * c, cosh(z.re) * s};
}

// cosh z = cosh re cos im + i sinh re sin im; overflows like std for |re| > 710.
template <typename T>
Complex<T> cosh(const Complex<T>& z) {
  using std::cosh;
  using std::sinh;
  T s, c;
  sin_cos(z.im, &s, &c);
  return {cosh(z.re) * c, sinh(z.re) * s};
}

// tanh z for any z (finite for every |re|: tanh(±1500 + iy) = ±1 + 0i). With x = |re|,
// e = e^{−2x} ∈ (0, 1] and m = e − 1 = expm1(−2x):
//   tanh z = [sgn(re) (1 − e²) + 4i e sin(im) cos(im)] / [m² + 4 e cos²(im)],
// which is (sinh 2re + i sin 2im)/(cosh 2re + cos 2im) multiplied through by 2e; 1 − e² = −m(1 + e)
// and the denominator (1 − e)² + 4e cos² im have no cancellation. Poles at re = 0, im = π/2 + kπ.
template <typename T>
Complex<T> tanh(const Complex<T>& z) {
  using std::exp;
  using std::expm1;
  const bool negative = value_of(z.re) < 0.0;
  const T x = negative ? T(-z.re) : z.re;
  const T e = exp(-2.0 * x);
  const T m = expm1(-2.0 * x);
  T s, c;
  sin_cos(z.im, &s, &c);
  const T den = m * m + 4.0 * e * c * c;
  const T re_abs = -(m * (1.0 + e)) / den;
  return {negative ? T(-re_abs) : re_abs, 4.0 * e * s * c / den};
}

// cosh(a) / cosh(b) for any a, b, without forming either cosh: cosh is even, so each argument is
// first reflected to Re ≥ 0 (a → −a if Re a < 0), then
//   cosh a / cosh b = e^{a − b} (1 + e^{−2a}) / (1 + e^{−2b}),   |e^{−2a}|, |e^{−2b}| ≤ 1.
// Overflows only when the ratio itself does (Re a − Re b > 709 after reflection); e.g.
// cosh_ratio(1500 + 0.3i, 1499 + 0.1i) = e^{1 + 0.2i}. Poles where cosh b = 0 (b = i(π/2 + kπ)).
template <typename T>
Complex<T> cosh_ratio(const Complex<T>& a, const Complex<T>& b) {
  const Complex<T> ar = value_of(a.re) < 0.0 ? -a : a;
  const Complex<T> br = value_of(b.re) < 0.0 ? -b : b;
  return exp(ar - br) * (1.0 + exp(-2.0 * ar)) / (1.0 + exp(-2.0 * br));
}

}  // namespace fitbench::models
