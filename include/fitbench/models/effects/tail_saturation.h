#pragma once
// Effect `saturation` of model `tail_sine`: the tail cannot follow the drive beyond a limit angle.
//
//     θ = clip(f, ±(1 − s) k),   f = k sin(γ + γ0)
//
// Parameters:  0  s  share of the swing cut off  [1]  null 0, bounds [0, 0.8]
// When the drive outruns the return stroke (002 reports it above w ≈ 12.9 rad/s) or the tail meets a
// stop, the angle stays at the limit (1 − s) k through the top of each swing: flat tops. s ≤ 0.8 keeps
// a swing at all. At s = 0 no row is clipped, so the direction of s vanishes at the null and refine
// fits it directly (the score test cannot see it).
#include "fitbench/models/effect.h"
#include "fitbench/models/effects/tail_distortions.h"
#include "fitbench/models/tail_sine.h"

namespace fitbench::models {

struct TailSaturation {
  using Base = TailSine;
  static constexpr int kNumParameters = 1;

  template <typename T>
  static bool residual(const TailSine& row, const T* base, const T* effect, T* r) {
    r[0] = tail_distortions::clip(row.prediction(base), (1.0 - effect[0]) * base[0]) - row.theta_rad;
    return true;
  }

  static EffectSpec spec() {
    EffectSpec s;
    s.name = "saturation";
    s.model = "tail_sine";
    s.title = "Tail saturates at a limit angle";
    s.equation = "theta = clip(f, +-(1 - s) k)";
    s.physics = "the tail stops at (1 - s) k (a mechanical stop, or the drive outrunning the return stroke); s in [0, 0.8]";
    s.parameters = {{"s", "1", 0.0, 0.0, 0.8, "share of the swing cut off"}};
    s.example = {0.15};
    return s;
  }
};

}  // namespace fitbench::models
