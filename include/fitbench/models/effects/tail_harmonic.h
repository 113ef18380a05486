#pragma once
// Effects `harmonic2` and `harmonic3` of model `tail_sine`: the tail angle carries harmonic N of the
// drive (TailHarmonic<2>, TailHarmonic<3>; one registration line each).
//
//     θ = f + hN_sin sin(N x) + hN_cos cos(N x),   x = γ + γ0,   f = k sin x
//
// Parameters:  0  hN_sin  in-phase part of harmonic N     [rad]  null 0, bounds [−0.3, 0.3]
//              1  hN_cos  quadrature part of harmonic N   [rad]  null 0, bounds [−0.3, 0.3]
// Physics: N = 2, asymmetric wire stretch (the pulling stroke stretches the wire more than the return,
// so the two half-swings differ: an even harmonic); N = 3, a symmetric distortion of the swing (lag
// at the extremes, catching up through the centre). Written in Cartesian form (not amplitude and
// phase) so that no direction vanishes at the null; each part bounded to ±0.3 rad: a distortion, not
// a second drive.
#include <string>

#include "fitbench/models/effect.h"
#include "fitbench/models/effects/tail_distortions.h"
#include "fitbench/models/tail_sine.h"

namespace fitbench::models {

template <int N>
struct TailHarmonic {
  static_assert(N >= 2, "the fundamental is the base model");
  using Base = TailSine;
  static constexpr int kNumParameters = 2;

  template <typename T>
  static bool residual(const TailSine& row, const T* base, const T* effect, T* r) {
    const T x = row.gamma_rad + base[1];
    r[0] = row.prediction(base) + tail_distortions::harmonic(N, x, effect[0], effect[1]) - row.theta_rad;
    return true;
  }

  static EffectSpec spec() {
    const std::string n = std::to_string(N);
    EffectSpec s;
    s.name = "harmonic" + n;
    s.model = "tail_sine";
    s.title = "Harmonic " + n + " of the drive in the tail angle";
    s.equation = "theta = f + h" + n + "_sin sin(" + n + " x) + h" + n + "_cos cos(" + n + " x), x = gamma + gamma0";
    s.physics = N % 2 == 0 ? "an even harmonic: asymmetric wire stretch between the pulling and the return stroke; each part <= 0.3 rad"
                           : "an odd harmonic: a symmetric distortion of the swing; each part <= 0.3 rad";
    s.parameters = {{"h" + n + "_sin", "rad", 0.0, -0.3, 0.3, "in-phase part of harmonic " + n},
                    {"h" + n + "_cos", "rad", 0.0, -0.3, 0.3, "quadrature part of harmonic " + n}};
    s.example = {0.04, 0.02};
    return s;
  }
};

}  // namespace fitbench::models
