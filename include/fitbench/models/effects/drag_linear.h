#pragma once
// Effect `linear_drag` of model `drag`: a viscous force proportional to speed.
//
//     F = ½ ρ C_D S U² + b U
//
// Parameters:  0  b  linear drag coefficient  [N.s/m]  null 0, bounds [0, ∞) (it opposes the motion)
// At low Reynolds number (creeping flow past appendages, a towing rod, a tether) the force is linear in
// U; against the quadratic law it shows as too much drag at the lowest speeds.
#include "fitbench/models/drag.h"
#include "fitbench/models/effect.h"

namespace fitbench::models {

struct DragLinear {
  using Base = Drag;
  static constexpr int kNumParameters = 1;

  template <typename T>
  static bool residual(const Drag& row, const T* base, const T* effect, T* r) {
    if (!row(base, r)) return false;
    r[0] += effect[0] * row.U_m_s;
    return true;
  }

  static EffectSpec spec() {
    EffectSpec s;
    s.name = "linear_drag";
    s.model = "drag";
    s.title = "Viscous drag linear in speed";
    s.equation = "F = f + b U";
    s.physics = "creeping-flow (Stokes-like) drag of appendages or a tether; b >= 0 because it opposes the motion";
    s.parameters = {{"b", "N.s/m", 0.0, 0.0, kInf, "linear drag coefficient"}};
    s.example = {5e-3};
    return s;
  }
};

}  // namespace fitbench::models
