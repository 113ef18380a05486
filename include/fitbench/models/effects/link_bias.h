#pragma once
// Effect `bias` of model `link_harmonics`: each link oscillates about an offset.
//
//     p_j = f_j + b_j,   f_j = A_j sin(2π f t + Δ_j)
//
// Parameters:  0..2  b1, b2, b3  mounting offset of link j's angle  [rad]  null 0, bounds [−0.3, 0.3]
// A joint assembled (or its marker zeroed) a few degrees off the head axis; the offsets of the
// absolute angles add along the chain, so each link has its own. ±0.3 rad (17°) each.
#include "fitbench/models/effect.h"
#include "fitbench/models/link_harmonics.h"

namespace fitbench::models {

struct LinkBias {
  using Base = LinkHarmonics;
  static constexpr int kNumParameters = 3;

  template <typename T>
  static bool residual(const LinkHarmonics& row, const T* base, const T* effect, T* r) {
    r[0] = row.link_angle(base, row.link) + effect[row.link - 1] - row.p_rad;
    return true;
  }

  static EffectSpec spec() {
    EffectSpec s;
    s.name = "bias";
    s.model = "link_harmonics";
    s.title = "Mounting offset of each link";
    s.equation = "p_j = f_j + b_j";
    s.physics = "links (or their markers) zeroed off the head axis; |b_j| <= 0.3 rad";
    s.parameters = {{"b1", "rad", 0.0, -0.3, 0.3, "offset of link 1"},
                    {"b2", "rad", 0.0, -0.3, 0.3, "offset of link 2"},
                    {"b3", "rad", 0.0, -0.3, 0.3, "offset of link 3"}};
    s.example = {0.02, -0.03, 0.05};
    return s;
  }
};

}  // namespace fitbench::models
