#pragma once
// Effects `harmonic2` and `harmonic3` of model `link_harmonics`: every link's angle carries
// harmonic N of the common frequency (LinkHarmonic<2>, LinkHarmonic<3>; one registration line each).
//
//     p_j = f_j + hN_sin_j sin(N x_j) + hN_cos_j cos(N x_j),   x_j = 2π f t + Δ_j
//
// Parameters (in this order): hN_sin1, hN_cos1, hN_sin2, hN_cos2, hN_sin3, hN_cos3  [rad]
//   null 0, bounds [−0.3, 0.3] each
// Physics as for tail_sine's harmonic effects (tail_harmonic.h): an even harmonic from an asymmetric
// transmission (backlash or compliance that differs between the two strokes), an odd one from a
// symmetric distortion; Cartesian form so that no direction vanishes at the null.
#include <string>

#include "fitbench/models/effect.h"
#include "fitbench/models/effects/tail_distortions.h"
#include "fitbench/models/link_harmonics.h"

namespace fitbench::models {

template <int N>
struct LinkHarmonic {
  static_assert(N >= 2, "the fundamental is the base model");
  using Base = LinkHarmonics;
  static constexpr int kNumParameters = 6;

  template <typename T>
  static bool residual(const LinkHarmonics& row, const T* base, const T* effect, T* r) {
    const int j = row.link;
    r[0] = row.link_angle(base, j) +
           tail_distortions::harmonic(N, row.link_phase(base, j), effect[2 * j - 2], effect[2 * j - 1]) - row.p_rad;
    return true;
  }

  static EffectSpec spec() {
    const std::string n = std::to_string(N);
    EffectSpec s;
    s.name = "harmonic" + n;
    s.model = "link_harmonics";
    s.title = "Harmonic " + n + " in every link angle";
    s.equation = "p_j = f_j + h" + n + "_sin_j sin(" + n + " x_j) + h" + n + "_cos_j cos(" + n + " x_j), x_j = 2 pi f t + Delta_j";
    s.physics = N % 2 == 0 ? "an even harmonic: a transmission that differs between the two strokes; each part <= 0.3 rad"
                           : "an odd harmonic: a symmetric distortion of every swing; each part <= 0.3 rad";
    for (int j = 1; j <= 3; ++j) {
      const std::string l = std::to_string(j);
      s.parameters.push_back({"h" + n + "_sin" + l, "rad", 0.0, -0.3, 0.3, "in-phase part of harmonic " + n + ", link " + l});
      s.parameters.push_back({"h" + n + "_cos" + l, "rad", 0.0, -0.3, 0.3, "quadrature part of harmonic " + n + ", link " + l});
    }
    s.example = {0.01, 0.005, 0.02, -0.01, 0.03, 0.02};
    return s;
  }
};

}  // namespace fitbench::models
