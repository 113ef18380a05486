#pragma once
// Effect `offset` of model `drag`: the force gauge's zero is off.
//
//     F = ½ ρ C_D S U² + F0
//
// Parameters:  0  F0  gauge zero offset  [N]  null 0, unbounded (either sign)
// A load cell re-zeroed with the body at rest in the flume reads the hydrostatic/preload drift as
// a constant force at every speed; a drag fit without it biases C_D to absorb the offset.
#include "fitbench/models/drag.h"
#include "fitbench/models/effect.h"

namespace fitbench::models {

struct DragOffset {
  using Base = Drag;
  static constexpr int kNumParameters = 1;

  template <typename T>
  static bool residual(const Drag& row, const T* base, const T* effect, T* r) {
    if (!row(base, r)) return false;
    r[0] += effect[0];
    return true;
  }

  static EffectSpec spec() {
    EffectSpec s;
    s.name = "offset";
    s.model = "drag";
    s.title = "Force-gauge zero offset";
    s.equation = "F = f + F0";
    s.physics = "a constant force at every speed (load-cell zero drift); either sign";
    s.parameters = {{"F0", "N", 0.0, -kInf, kInf, "gauge zero offset"}};
    s.example = {2e-4};  // about 5% of the largest drag of the example
    return s;
  }
};

}  // namespace fitbench::models
