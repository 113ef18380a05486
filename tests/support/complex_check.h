#pragma once
// Test support: fitbench's Complex<double> (models/complex_math.h) against std::complex references.
#include <complex>

#include "fitbench/models/complex_math.h"

namespace fitbench::testing_support {

inline std::complex<double> to_std(const models::Complex<double>& z) { return {z.re, z.im}; }

// |got - want| / |want|.
inline double relative_error(std::complex<double> got, std::complex<double> want) {
  return std::abs(got - want) / std::abs(want);
}

}  // namespace fitbench::testing_support
