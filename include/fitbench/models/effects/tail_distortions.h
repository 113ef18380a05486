#pragma once
// Distortions of a sinusoidal joint angle, shared by the effects of `tail_sine` and `link_harmonics`
// (each effect's header states its equation and bounds). Templated for Ceres Jets.
#include <cmath>

namespace fitbench::models::tail_distortions {

// s sin(n x) + c cos(n x): the n-th harmonic in the phase x of the fundamental.
template <typename T>
T harmonic(int n, const T& x, const T& s, const T& c) {
  using std::cos;
  using std::sin;
  return s * sin(double(n) * x) + c * cos(double(n) * x);
}

// The angle a joint that cannot pass ±limit shows when driven to `angle` (limit ≥ 0).
template <typename T>
T clip(const T& angle, const T& limit) {
  if (angle > limit) return limit;
  if (angle < -limit) return -limit;
  return angle;
}

}  // namespace fitbench::models::tail_distortions
