#pragma once
// Effect `cam_law` of model `link_harmonics`: the joints follow the exact cam law, not its sine.
//
//     p_j = f_j + c_cam ( Σ_{i≤j} atan(f_i − f_{i−1}) − f_j ),   f_j = A_j sin(2π f t + Δ_j), f_0 = 0
//
// Parameters:  0  c_cam  share of the exact cam law  [1]  null 0, bounds [0, 2]
// Each cam joint turns the shaft angle into tan θ_j = λ_j cos(φ + δ_j) (004 eq. 5); the harmonic fit
// reads the chain p_j = θ_1 + … + θ_j in its small-λ form, where θ_j = f_j − f_{j−1} (the phasor
// relation of kinematics.h). At c_cam = 1 the prediction is exactly the cam chain with those λ_j, δ_j:
// odd harmonics from each arctan, added along the chain with each joint's phase. Bounds as for
// tail_sine's cam_law (tail_cam_law.h).
#include <cmath>

#include "fitbench/models/effect.h"
#include "fitbench/models/link_harmonics.h"

namespace fitbench::models {

struct LinkCamLaw {
  using Base = LinkHarmonics;
  static constexpr int kNumParameters = 1;

  template <typename T>
  static bool residual(const LinkHarmonics& row, const T* base, const T* effect, T* r) {
    using std::atan;
    T previous = T(0.0), exact = T(0.0);
    for (int i = 1; i <= row.link; ++i) {
      const T fi = row.link_angle(base, i);
      exact += atan(fi - previous);
      previous = fi;
    }
    r[0] = previous + effect[0] * (exact - previous) - row.p_rad;
    return true;
  }

  static EffectSpec spec() {
    EffectSpec s;
    s.name = "cam_law";
    s.model = "link_harmonics";
    s.title = "Exact cam law along the chain instead of its sine approximation";
    s.equation = "p_j = f_j + c_cam (sum_{i<=j} atan(f_i - f_{i-1}) - f_j)";
    s.physics = "tan theta_j = lambda_j cos(phi + delta_j) (004 eq. 5) read as sines: c_cam = 1 is the exact chain; bounds [0, 2]";
    s.parameters = {{"c_cam", "1", 0.0, 0.0, 2.0, "share of the exact cam law"}};
    s.example = {1.0};
    return s;
  }
};

}  // namespace fitbench::models
