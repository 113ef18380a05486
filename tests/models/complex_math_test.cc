// Complex<T> (fitbench/models/complex_math.h): every operation against std::complex<double> (an
// independent implementation: libstdc++ / glibc) at points spread over the plane, the large-|Re|
// behaviour of tanh and cosh_ratio where a naive formula gives NaN, the principal branch of sqrt,
// overflow-safe division and abs, and derivatives through ceres::Jet against central differences.
#include "fitbench/constants.h"
#include "fitbench/models/complex_math.h"

#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "../support/complex_check.h"

namespace fitbench::models {
namespace {

using Std = std::complex<double>;
using C = Complex<double>;

using testing_support::to_std;
C from_std(const Std& z) { return {z.real(), z.imag()}; }

// |got − want| / |want| for complex values.
double relative_error(const C& got, const Std& want) {
  return std::abs(to_std(got) - want) / std::abs(want);
}
double relative_error(double got, double want) { return std::abs(got - want) / std::abs(want); }

constexpr double kTolerance = 1e-14;

// Points in all four quadrants, on both axes, tiny and moderately large. None is near z = 1 (where
// log z ≈ 0 makes any relative measure of log meaningless) or near a pole of tanh.
const std::vector<Std>& points() {
  static const std::vector<Std> p = {
      {0.3, 0.7},  {-1.2, 2.5},  {5.0, -3.0},   {-0.001, -0.002}, {2.0, 0.0},  {0.0, -1.5},
      {-4.0, 0.25}, {17.0, 40.0}, {1e-8, 3e-9}, {-30.0, -0.5},    {0.05, 9.0}, {-2.5, 0.0}};
  return p;
}

TEST(ComplexMath, ConstructionAndParts) {
  const C a(2.5);
  EXPECT_EQ(a.re, 2.5);
  EXPECT_EQ(a.im, 0.0);
  const C b(1.0, -2.0);
  EXPECT_EQ(b.re, 1.0);
  EXPECT_EQ(b.im, -2.0);
  const C zero;
  EXPECT_EQ(zero.re, 0.0);
  EXPECT_EQ(zero.im, 0.0);
  using J = ceres::Jet<double, 2>;
  const Complex<J> j(3.0, 4.0);  // from doubles: constant parts
  EXPECT_EQ(j.re.a, 3.0);
  EXPECT_EQ(j.im.a, 4.0);
  EXPECT_EQ(j.re.v.norm(), 0.0);
  EXPECT_EQ(value_of(J(1.5, 0)), 1.5);
  EXPECT_EQ(value_of(1.5), 1.5);
}

TEST(ComplexMath, ArithmeticMatchesStdComplex) {
  for (const Std& a : points()) {
    for (const Std& b : points()) {
      const C ca = from_std(a);
      const C cb = from_std(b);
      EXPECT_LE(relative_error(ca + cb, a + b), kTolerance) << a << " + " << b;
      if (a != b) {
        EXPECT_LE(relative_error(ca - cb, a - b), kTolerance) << a << " - " << b;
      }
      EXPECT_LE(relative_error(ca * cb, a * b), kTolerance) << a << " * " << b;
      EXPECT_LE(relative_error(ca / cb, a / b), kTolerance) << a << " / " << b;
    }
    const C ca = from_std(a);
    for (double s : {2.0, -0.37, 1e-5}) {
      EXPECT_LE(relative_error(ca + s, a + s), kTolerance);
      EXPECT_LE(relative_error(s + ca, s + a), kTolerance);
      if (a != Std(s, 0.0)) {
        EXPECT_LE(relative_error(ca - s, a - s), kTolerance);
        EXPECT_LE(relative_error(s - ca, s - a), kTolerance);
      }
      EXPECT_LE(relative_error(ca * s, a * s), kTolerance);
      EXPECT_LE(relative_error(s * ca, s * a), kTolerance);
      EXPECT_LE(relative_error(ca / s, a / s), kTolerance);
      EXPECT_LE(relative_error(s / ca, s / a), kTolerance) << s << " / " << a;
    }
    EXPECT_LE(relative_error(-ca, -a), 0.0);
    EXPECT_LE(relative_error(conj(ca), std::conj(a)), 0.0);
  }
}

TEST(ComplexMath, DivisionAndAbsDoNotOverflow) {
  // |b|² = 2e600 overflows a textbook division; Smith's algorithm never forms it.
  const C big(1e300, 1e300);
  const C q = big / big;
  EXPECT_NEAR(q.re, 1.0, 1e-15);
  EXPECT_NEAR(q.im, 0.0, 1e-15);
  const C r = C(3e300, -1e300) / C(1e300, 2e300);  // = (1 − 7i)/5
  EXPECT_LE(relative_error(r, Std(0.2, -1.4)), kTolerance);
  const C tiny = C(1e-300, 2e-300) / C(3e-300, -1e-300);  // |b|² underflows to 0 naively
  EXPECT_LE(relative_error(tiny, Std(1.0, 2.0) / Std(3.0, -1.0)), kTolerance);
  EXPECT_LE(relative_error(2.0 / C(1e300, 1e300), Std(1e-300, -1e-300)), kTolerance);
  EXPECT_LE(relative_error(abs(C(3e300, 4e300)), 5e300), kTolerance);
  EXPECT_LE(relative_error(abs(C(3e-300, -4e-300)), 5e-300), kTolerance);
  EXPECT_EQ(abs(C(0.0, 0.0)), 0.0);
}

TEST(ComplexMath, RealValuedFunctionsMatchStd) {
  for (const Std& z : points()) {
    const C c = from_std(z);
    EXPECT_LE(relative_error(abs(c), std::abs(z)), kTolerance) << z;
    EXPECT_LE(relative_error(norm(c), std::norm(z)), kTolerance) << z;
    if (z.imag() != 0.0 || z.real() < 0.0) {
      EXPECT_LE(relative_error(arg(c), std::arg(z)), kTolerance) << z;
    } else {
      EXPECT_EQ(arg(c), 0.0);
    }
  }
  EXPECT_EQ(arg(C(-1.0, 0.0)), std::arg(Std(-1.0, 0.0)));    // +π
  EXPECT_EQ(arg(C(-1.0, -0.0)), std::arg(Std(-1.0, -0.0)));  // −π
}

TEST(ComplexMath, ElementaryFunctionsMatchStd) {
  for (const Std& z : points()) {
    const C c = from_std(z);
    EXPECT_LE(relative_error(exp(c), std::exp(z)), kTolerance) << "exp " << z;
    EXPECT_LE(relative_error(log(c), std::log(z)), kTolerance) << "log " << z;
    EXPECT_LE(relative_error(sqrt(c), std::sqrt(z)), kTolerance) << "sqrt " << z;
    EXPECT_LE(relative_error(sinh(c), std::sinh(z)), kTolerance) << "sinh " << z;
    EXPECT_LE(relative_error(cosh(c), std::cosh(z)), kTolerance) << "cosh " << z;
    EXPECT_LE(relative_error(tanh(c), std::tanh(z)), kTolerance) << "tanh " << z;
    for (const Std& w : points()) {
      const Std want = std::cosh(z) / std::cosh(w);
      EXPECT_LE(relative_error(cosh_ratio(c, from_std(w)), want), 4 * kTolerance)
          << "cosh_ratio " << z << ", " << w;
    }
  }
}

TEST(ComplexMath, SqrtIsThePrincipalBranch) {
  // On the cut, the sign of a zero imaginary part selects the side, as in std.
  const C up = sqrt(C(-4.0, 0.0));
  EXPECT_EQ(up.re, 0.0);
  EXPECT_EQ(up.im, 2.0);
  const C down = sqrt(C(-4.0, -0.0));
  EXPECT_EQ(down.re, 0.0);
  EXPECT_EQ(down.im, -2.0);
  const C zero = sqrt(C(0.0, 0.0));
  EXPECT_EQ(zero.re, 0.0);
  EXPECT_EQ(zero.im, 0.0);
  // Re √z ≥ 0 everywhere, √z² = z, and just either side of the cut the root jumps from +i to −i.
  for (double r : {1e-6, 0.5, 3.0, 1e6}) {
    for (int k = -12; k <= 12; ++k) {
      const double t = kPi * k / 12.0;
      const C z(r * std::cos(t), r * std::sin(t));
      const C s = sqrt(z);
      EXPECT_GE(s.re, 0.0);
      EXPECT_LE(relative_error(s * s, to_std(z)), kTolerance);
    }
  }
  const C above = sqrt(C(-9.0, 1e-12));
  const C below = sqrt(C(-9.0, -1e-12));
  EXPECT_NEAR(above.im, 3.0, 1e-12);
  EXPECT_NEAR(below.im, -3.0, 1e-12);
  EXPECT_GT(above.re, 0.0);
  EXPECT_GT(below.re, 0.0);
}

TEST(ComplexMath, TanhAndCoshRatioStayFiniteForLargeRealParts) {
  // cosh(1500) overflows, so sinh/cosh gives inf/inf = NaN; the e^{−2|x|} forms do not.
  const C t = tanh(C(1500.0, 0.7));
  EXPECT_EQ(t.re, 1.0);
  EXPECT_EQ(t.im, 0.0);
  const C tn = tanh(C(-1500.0, 2.0));
  EXPECT_EQ(tn.re, -1.0);
  EXPECT_EQ(tn.im, 0.0);
  // Near the overflow threshold the imaginary part is 4 e^{−2x} sin y cos y to leading order.
  const C t20 = tanh(C(20.0, 0.4));
  EXPECT_LE(relative_error(t20, std::tanh(Std(20.0, 0.4))), kTolerance);
  EXPECT_NEAR(t20.im, 2.0 * std::exp(-40.0) * std::sin(0.8), 1e-30);

  // cosh(1500 + 0.3i)/cosh(1499 + 0.1i) = e^{1 + 0.2i} (the e^{−3000} corrections vanish).
  const C r = cosh_ratio(C(1500.0, 0.3), C(1499.0, 0.1));
  EXPECT_LE(relative_error(r, std::exp(Std(1.0, 0.3 - 0.1))), kTolerance);
  // cosh is even: cosh(−1500 + 0.3i) = cosh(1500 − 0.3i).
  const C rn = cosh_ratio(C(-1500.0, 0.3), C(1499.0, 0.1));
  EXPECT_LE(relative_error(rn, std::exp(Std(1.0, -0.3 - 0.1))), kTolerance);
  // A ratio that underflows is 0, not NaN.
  const C small = cosh_ratio(C(3.0, 1.0), C(1500.0, 0.0));
  EXPECT_TRUE(std::isfinite(small.re) && std::isfinite(small.im));
  EXPECT_LE(abs(small), 1e-300);
  // The IPMC profile cosh(c(L − z))/cosh(cL) with |c|L = 1500: e^{−cz} to rounding.
  const C c(1000.0, 700.0);
  const C profile = cosh_ratio(c * 1.0, c * 1.5);
  EXPECT_LE(relative_error(profile, std::exp(-to_std(c) * 0.5)), kTolerance);
}

// f(x) = |tanh(√(x + 2ix))| at x = 0.7: the derivative through Jets against a central difference.
template <typename T>
T tanh_sqrt_abs(const T& x) {
  return abs(tanh(sqrt(Complex<T>(x, 2.0 * x))));
}

// A composition through every other operation, mixing real T and double operands.
template <typename T>
T everything(const T& x) {
  const Complex<T> a(x, 1.0 - x);
  const Complex<T> b(2.0 * x, T(0.5));
  const Complex<T> q = (a * b + 3.0) / (conj(a) - 0.5 * x) + 1.0 / b - b / x + x / b;
  const Complex<T> e = exp(-q * 0.1) + log(a) * sinh(b) - cosh(a) * 0.25 + x * 2.0;
  const Complex<T> r = cosh_ratio(a * 40.0, b * 30.0);
  return 0.1 * arg(e) + norm(e) + abs(r) + r.im;  // no cancellation between the terms
}

template <typename F>
void expect_jet_matches_central_difference(F f_jet, double (*f)(double), double x,
                                           double tolerance) {
  using J = ceres::Jet<double, 1>;
  const J y = f_jet(J(x, 0));
  EXPECT_LE(relative_error(y.a, f(x)), 1e-14);  // Jet division multiplies by 1/g
  const double h = 1e-5 * std::abs(x);
  const double fd = (f(x + h) - f(x - h)) / (2.0 * h);
  EXPECT_LE(relative_error(y.v[0], fd), tolerance) << "jet " << y.v[0] << " fd " << fd;
}

TEST(ComplexMath, JetDerivativesMatchCentralDifferences) {
  using J = ceres::Jet<double, 1>;
  for (double x : {0.7, 0.05, 3.0}) {
    expect_jet_matches_central_difference([](const J& v) { return tanh_sqrt_abs(v); },
                                          [](double v) { return tanh_sqrt_abs(v); }, x, 1e-7);
    expect_jet_matches_central_difference([](const J& v) { return everything(v); },
                                          [](double v) { return everything(v); }, x, 1e-7);
  }
  // Where sinh/cosh would give NaN, the derivative is finite: ∂ tanh(re + i)/∂re = 0 at re = 1500.
  const Complex<J> t = tanh(Complex<J>(J(1500.0, 0), J(1.0)));
  EXPECT_EQ(t.re.a, 1.0);
  EXPECT_EQ(t.re.v[0], 0.0);
  EXPECT_EQ(t.im.v[0], 0.0);
}

}  // namespace
}  // namespace fitbench::models
