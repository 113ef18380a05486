#pragma once
// Effect `cam_law` of model `tail_sine`: the joint follows a tangent law, not a sine.
//
//     θ = f + c (atan f − f),   f = k sin(γ + γ0)
//
// Parameters:  0  c_cam  share of the exact cam law  [1]  null 0, bounds [0, 2]
// A cam (or a crank with a sliding pivot) turns the drive into tan θ = λ sin(γ + γ0) (004 eq. 5), which
// the sine fit reads with λ = k: at c = 1 the prediction is exactly atan(k sin(γ + γ0)). The arctan
// flattens the peaks: odd harmonics, about k³/12 of the third for small k. c between 0 and 1 is a law
// between sine and tangent (a linkage); up to 2 allows a cam profile steeper than the design; c < 0
// would sharpen the peaks, which no cam does.
#include <cmath>

#include "fitbench/models/effect.h"
#include "fitbench/models/tail_sine.h"

namespace fitbench::models {

struct TailCamLaw {
  using Base = TailSine;
  static constexpr int kNumParameters = 1;

  template <typename T>
  static bool residual(const TailSine& row, const T* base, const T* effect, T* r) {
    using std::atan;
    const T f = row.prediction(base);
    r[0] = f + effect[0] * (atan(f) - f) - row.theta_rad;
    return true;
  }

  static EffectSpec spec() {
    EffectSpec s;
    s.name = "cam_law";
    s.model = "tail_sine";
    s.title = "Exact cam (tangent) law instead of its sine approximation";
    s.equation = "theta = f + c_cam (atan(f) - f)";
    s.physics = "tan theta = lambda sin(...) (004 eq. 5) read as a sine: c_cam = 1 is the exact law; bounds [0, 2]";
    s.parameters = {{"c_cam", "1", 0.0, 0.0, 2.0, "share of the exact cam law"}};
    s.example = {1.0};
    return s;
  }
};

}  // namespace fitbench::models
