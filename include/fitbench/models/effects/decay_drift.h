#pragma once
// Effect `drift` of model `decay`: the sensor's zero drifts linearly during the record.
//
//     y = f(t) + d t
//
// Parameters:  0  d  drift rate  [{y}/s]  null 0, unbounded (either sign)
// Thermal drift of a laser displacement sensor or a strain-gauge bridge; over a ring-down of a few
// seconds it is linear.
#include "fitbench/models/decay.h"
#include "fitbench/models/effect.h"

namespace fitbench::models {

struct DecayDrift {
  using Base = Decay;
  static constexpr int kNumParameters = 1;

  // The drift at the row (an additive effect: effect.h, `change`).
  template <typename T>
  static bool change(const Decay& row, const T* /*base*/, const T* effect, T* dr) {
    dr[0] = effect[0] * row.t_s;
    return true;
  }

  template <typename T>
  static bool residual(const Decay& row, const T* base, const T* effect, T* r) {
    return additive_residual<DecayDrift>(row, base, effect, r);
  }

  static EffectSpec spec() {
    EffectSpec s;
    s.name = "drift";
    s.model = "decay";
    s.title = "Linear sensor drift";
    s.equation = "y = f + d t";
    s.physics = "thermal drift of the sensor zero, linear over the record; either sign";
    s.parameters = {{"d", "{y}/s", 0.0, -kInf, kInf, "drift rate"}};
    s.example = {5e-5};  // 3e-5 m over the 0.6 s example: 3% of the amplitude
    return s;
  }
};

}  // namespace fitbench::models
