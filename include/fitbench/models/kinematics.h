#pragma once
// Design relations of the tail transmissions, shared by the kinematics models' derived quantities
// and by `fitbench tables` (notes/models.md §3). Plain functions of doubles, SI (angles in rad).
//
// Wire-driven tail (002 §4.1, eq. 32): the tail angle follows θ = k sin γ with
//     a = cos ε (d − (√2/2) d) / k
// where a is the pulley lever arm [m], ε the wire inclination [rad], d the wire anchor distance [m].
//
// Cam-driven tail (004 §3): link j's absolute angle p_j = θ_1 + … + θ_j is fitted as
// A_j sin(φ + Δ_j); each cam joint follows tan θ_j = λ_j cos(φ + δ_j) (004 eq. 5), ≈ λ_j cos(φ + δ_j)
// for small λ_j (a cosine is a sine with a quarter-turn phase; both papers quote δ relative to the
// same φ as Δ, so the phasor relation below holds in either convention). Solving the chain exactly
// in phasors:
//     λ_j e^{iδ_j} = A_j e^{iΔ_j} − A_{j−1} e^{iΔ_{j−1}},   A_0 = 0.
// (The closed forms printed as 004 eqs. 14 and 16 do not satisfy this; see `fitbench tables`.)
//
// Heave of the joint after link n (004 eq. 17 with equal link lengths d):
//     y_n(t) = d Σ_{j≤n} sin p_j(t);
// its fundamental harmonic Y sin(φ + ψ) is returned (amplitude Y [m], phase ψ [rad]), computed by
// an exact DFT of one period of y_n (smooth and periodic, so 256 samples resolve it to rounding).
#include <cmath>
#include <cstddef>
#include <vector>
#include "fitbench/constants.h"

namespace fitbench::models::kinematics {

using fitbench::kPi;
inline constexpr double kHalfSqrt2 = 0.70710678118654752440;

// A sinusoid amplitude · sin(φ + phase_rad).
struct Harmonic {
  double amplitude = 0.0;
  double phase_rad = 0.0;
};

// Wraps an angle into (−π, π].
inline double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
}

// a [m] from the fitted amplitude k [rad] (002 eq. 32).
inline double wire_tail_lever_arm_m(double k_rad, double epsilon_rad, double d_m) {
  return std::cos(epsilon_rad) * (d_m - kHalfSqrt2 * d_m) / k_rad;
}
// The inverse: the tail amplitude θ_max = k [rad] that lever arm a [m] gives.
inline double wire_tail_amplitude_rad(double a_m, double epsilon_rad, double d_m) {
  return std::cos(epsilon_rad) * (d_m - kHalfSqrt2 * d_m) / a_m;
}

// Cam parameters (λ_j as amplitude, δ_j as phase) of the chain whose link angles are `links`.
inline std::vector<Harmonic> cam_from_link_harmonics(const std::vector<Harmonic>& links) {
  std::vector<Harmonic> cams;
  double prev_re = 0.0, prev_im = 0.0;
  for (const Harmonic& p : links) {
    const double re = p.amplitude * std::cos(p.phase_rad), im = p.amplitude * std::sin(p.phase_rad);
    const double dre = re - prev_re, dim = im - prev_im;
    cams.push_back({std::hypot(dre, dim), std::atan2(dim, dre)});
    prev_re = re;
    prev_im = im;
  }
  return cams;
}

// Fundamental harmonic of y(φ) = d Σ_{j<n} sin(A_j sin(φ + Δ_j)) over the first n links.
inline Harmonic heave_fundamental(const std::vector<Harmonic>& links, std::size_t n, double link_length_m) {
  constexpr int kSamples = 256;
  double s = 0.0, c = 0.0;
  for (int k = 0; k < kSamples; ++k) {
    const double phi = 2.0 * kPi * k / kSamples;
    double y = 0.0;
    for (std::size_t j = 0; j < n && j < links.size(); ++j) {
      y += link_length_m * std::sin(links[j].amplitude * std::sin(phi + links[j].phase_rad));
    }
    s += y * std::sin(phi);
    c += y * std::cos(phi);
  }
  s *= 2.0 / kSamples;
  c *= 2.0 / kSamples;
  return {std::hypot(s, c), std::atan2(c, s)};
}

}  // namespace fitbench::models::kinematics
