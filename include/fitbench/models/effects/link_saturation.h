#pragma once
// Effect `saturation` of model `link_harmonics`: the links cannot follow beyond a limit angle.
//
//     p_j = clip(f_j, ±(1 − s) A_j),   f_j = A_j sin(2π f t + Δ_j)
//
// Parameters:  0  s  share of each link's swing cut off  [1]  null 0, bounds [0, 0.8]
// The tail meets its stops (or the drive outruns the return stroke) at the same share of every
// link's swing: flat tops. As for tail_sine's saturation (tail_saturation.h), the direction of s
// vanishes at s = 0 and refine fits it directly.
#include "fitbench/models/effect.h"
#include "fitbench/models/effects/tail_distortions.h"
#include "fitbench/models/link_harmonics.h"

namespace fitbench::models {

struct LinkSaturation {
  using Base = LinkHarmonics;
  static constexpr int kNumParameters = 1;

  template <typename T>
  static bool residual(const LinkHarmonics& row, const T* base, const T* effect, T* r) {
    const int j = row.link;
    r[0] = tail_distortions::clip(row.link_angle(base, j), (1.0 - effect[0]) * base[2 * j - 1]) - row.p_rad;
    return true;
  }

  static EffectSpec spec() {
    EffectSpec s;
    s.name = "saturation";
    s.model = "link_harmonics";
    s.title = "Links saturate at a limit angle";
    s.equation = "p_j = clip(f_j, +-(1 - s) A_j)";
    s.physics = "every link stops at (1 - s) of its swing; s in [0, 0.8]";
    s.parameters = {{"s", "1", 0.0, 0.0, 0.8, "share of each swing cut off"}};
    s.example = {0.15};
    return s;
  }
};

}  // namespace fitbench::models
