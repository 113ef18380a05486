#pragma once
// Effect `bias` of model `tail_sine`: the tail is mounted off its zero.
//
//     θ = f + b,   f = k sin(γ + γ0)
//
// Parameters:  0  b  mounting offset of the tail angle  [rad]  null 0, bounds [−0.3, 0.3]
// A tail clamped a few degrees off the body axis (or an encoder zeroed off centre) oscillates about
// b instead of 0. Bounded to ±0.3 rad (17°): more is a misassembled rig, not a bias.
#include "fitbench/models/effect.h"
#include "fitbench/models/tail_sine.h"

namespace fitbench::models {

struct TailBias {
  using Base = TailSine;
  static constexpr int kNumParameters = 1;

  template <typename T>
  static bool residual(const TailSine& row, const T* base, const T* effect, T* r) {
    r[0] = row.prediction(base) + effect[0] - row.theta_rad;
    return true;
  }

  static EffectSpec spec() {
    EffectSpec s;
    s.name = "bias";
    s.model = "tail_sine";
    s.title = "Mounting offset of the tail";
    s.equation = "theta = f + b";
    s.physics = "the tail (or its angle sensor) is zeroed off the body axis; |b| <= 0.3 rad";
    s.parameters = {{"b", "rad", 0.0, -0.3, 0.3, "mounting offset"}};
    s.example = {0.05};
    return s;
  }
};

}  // namespace fitbench::models
