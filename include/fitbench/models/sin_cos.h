#pragma once
// The sine and cosine of one argument in one call, for doubles and for ceres::Jet.
//
// GCC does not merge std::sin(x) and std::cos(x) of the same x into one call unless errno semantics
// are dropped (-fno-math-errno), and a free response needs both for every row. glibc's sincos
// computes both with the same reduction and polynomials as sin and cos, so the values are the same
// bits (checked on 1.6e7 arguments from 1e-8 to 1e300; tests/models/sin_cos_test.cc holds it);
// elsewhere it falls back to std::sin and std::cos. The Jet overload builds exactly what Ceres'
// sin(Jet) and cos(Jet) build, from one scalar sincos.
#include <cmath>

#include <ceres/jet.h>

namespace fitbench::models {

inline void sin_cos(double x, double* s, double* c) {
#if defined(__GLIBC__)
  ::sincos(x, s, c);
#else
  *s = std::sin(x);
  *c = std::cos(x);
#endif
}

template <int N>
inline void sin_cos(const ceres::Jet<double, N>& x, ceres::Jet<double, N>* s, ceres::Jet<double, N>* c) {
  double sa = 0.0, ca = 0.0;
  sin_cos(x.a, &sa, &ca);
  *s = ceres::Jet<double, N>(sa, ca * x.v);   // Ceres: sin(f) = Jet(sin(f.a), cos(f.a) * f.v)
  *c = ceres::Jet<double, N>(ca, -sa * x.v);  // Ceres: cos(f) = Jet(cos(f.a), -sin(f.a) * f.v)
}

}  // namespace fitbench::models
