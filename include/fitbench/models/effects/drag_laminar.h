#pragma once
// Effect `laminar_friction` of model `drag`: skin friction of a laminar boundary layer.
//
//     F = ½ ρ C_D S U² + c U^1.5
//
// Parameters:  0  c  laminar friction coefficient  [N.s^1.5/m^1.5]  null 0, bounds [0, ∞)
// Blasius: the friction coefficient of a laminar plate falls as Re^−½, so the friction force grows
// as U^1.5; it opposes the motion, hence c >= 0.
#include <cmath>

#include "fitbench/models/drag.h"
#include "fitbench/models/effect.h"

namespace fitbench::models {

struct DragLaminar {
  using Base = Drag;
  static constexpr int kNumParameters = 1;

  template <typename T>
  static bool residual(const Drag& row, const T* base, const T* effect, T* r) {
    if (!row(base, r)) return false;
    r[0] += effect[0] * (row.U_m_s * std::sqrt(row.U_m_s));
    return true;
  }

  static EffectSpec spec() {
    EffectSpec s;
    s.name = "laminar_friction";
    s.model = "drag";
    s.title = "Laminar skin friction (U^1.5)";
    s.equation = "F = f + c U^1.5";
    s.physics = "Blasius laminar boundary layer, friction coefficient ~ Re^-1/2; c >= 0 because it opposes the motion";
    s.parameters = {{"c", "N.s^1.5/m^1.5", 0.0, 0.0, kInf, "laminar friction coefficient"}};
    s.example = {2e-2};
    return s;
  }
};

}  // namespace fitbench::models
