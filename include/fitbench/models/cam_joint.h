#pragma once
// Model `cam_joint`: the link angles of a three-link tail driven by a chain of spatial cam joints,
// with the exact cam output law.
//
//     tan θ_j = λ_j sin(2π f t + δ_j)              (004 eq. 5; the cam angle φ = 2π f t − π/2, so
//                                                   the paper's cos(φ + δ_j) is this sine)
//     p_1 = θ_1,  p_2 = θ_1 + θ_2,  p_3 = θ_1 + θ_2 + θ_3   (the cam chain, 004 §3)
//
// For small λ_j the link angles are the harmonics of `link_harmonics` with
// λ_j e^{iδ_j} = A_j e^{iΔ_j} − A_{j−1} e^{iΔ_{j−1}}; the exact law adds odd harmonics (arctan).
// Multi-output data like link_harmonics: channels p1, p2, p3 (one column each) and t.
// Variables:  t [s] (input), link [1] (set by the loader), p [rad] (output; channels p1, p2, p3)
// Parameters (order of the block):
//   0  f        shaft frequency        [Hz]   bounds [0, ∞)
//   1  lambda1  cam 1 ratio h/L        [1]    bounds [0, 5] (θ_max = atan λ ≤ 79°)   2  delta1 [rad]
//   3  lambda2  cam 2 ratio h/L        [1]    bounds [0, 5]                          4  delta2 [rad]
//   5  lambda3  cam 3 ratio h/L        [1]    bounds [0, 5]                          6  delta3 [rad]
//   (phases bounded to [−2π, 2π] and reported in (−π, π])
// Derived: each joint's peak angle θ_max,j = atan λ_j [deg].
//
// The data-driven start is link_harmonics' start turned into cam parameters by the phasor relation
// (each increment's fundamental amplitude A inverted through A = 2 tan(atan(λ)/2)).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "fitbench/models/kinematics.h"
#include "fitbench/models/link_harmonics.h"
#include "fitbench/models/model.h"

namespace fitbench::models {

struct CamJoint {
  static constexpr int kNumParameters = 7;
  static constexpr int kLinks = 3;

  double t_s;    // observed time
  int link;      // 1, 2 or 3
  double p_rad;  // observed absolute angle of that link

  template <typename T>
  bool operator()(const T* const p, T* residual) const {
    using std::atan;
    using std::sin;
    T angle = T(0.0);
    for (int j = 1; j <= link; ++j) angle += atan(p[2 * j - 1] * sin(2.0 * kinematics::kPi * t_s * p[0] + p[2 * j]));
    residual[0] = angle - p_rad;
    return true;
  }

  static ModelSpec spec() {
    ModelSpec s;
    s.name = "cam_joint";
    s.title = "Link angles of a cam-joint chain, exact cam law";
    s.equation = "tan theta_j = lambda_j sin(2 pi f t + delta_j); p_j = theta_1 + ... + theta_j";
    s.reference = "004 eq. 5 and Table 3";
    declare_link_angle_data(s);
    const double two_pi = 2 * kinematics::kPi;
    s.parameters = {{"f", "Hz", 1.0, 0.0, kInf, "shaft frequency"},
                    {"lambda1", "1", 0.1, 0.0, 5.0, "cam 1 ratio h/L"},
                    {"delta1", "rad", 0.0, -two_pi, two_pi, "cam 1 phase"},
                    {"lambda2", "1", 0.1, 0.0, 5.0, "cam 2 ratio h/L"},
                    {"delta2", "rad", 0.0, -two_pi, two_pi, "cam 2 phase"},
                    {"lambda3", "1", 0.1, 0.0, 5.0, "cam 3 ratio h/L"},
                    {"delta3", "rad", 0.0, -two_pi, two_pi, "cam 3 phase"}};
    // 004 Table 3: h/L = 4/54, 11.8/26, 6.3/14; δ = 0, −0.57, −2.35 rad; f = 1 Hz, two periods at 50 Hz.
    s.example.parameters = {1.0, 4.0 / 54.0, 0.0, 11.8 / 26.0, -0.57, 6.3 / 14.0, -2.35};
    s.example.input_min = 0.0;
    s.example.input_max = 1.98;
    s.example.points = 100;
    return s;
  }

  static CamJoint observation(const Observations& data, std::size_t i) {
    return CamJoint{data.variable("t")[i], static_cast<int>(data.variable("link")[i]), data.variable("p")[i]};
  }

  static std::vector<double> initial_guess(const Observations& data) {
    const std::vector<double> h = LinkHarmonics::initial_guess(data);
    if (h.empty()) return {};
    std::vector<kinematics::Harmonic> links;
    for (int j = 1; j <= kLinks; ++j) links.push_back({h[2 * j - 1], h[2 * j]});
    const auto cams = kinematics::cam_from_link_harmonics(links);
    std::vector<double> p = {h[0]};
    // The fundamental of atan(λ sin x) has amplitude A = 2 tan(atan(λ)/2), so λ = 4A / (4 − A²).
    for (const auto& c : cams) {
      const double a = std::min(c.amplitude, 1.9);
      p.push_back(std::min(4.0 * a / (4.0 - a * a), 5.0));
      p.push_back(c.phase_rad);
    }
    return p;
  }

  // Same layout of phases as link_harmonics: (f, λ1, δ1, λ2, δ2, λ3, δ3).
  static void canonicalize(std::vector<double>& p) { LinkHarmonics::canonicalize(p); }

  static std::vector<DerivedValue> derived(const std::vector<double>& p, const Observations&) {
    std::vector<DerivedValue> out;
    for (int j = 1; j <= kLinks; ++j) {
      out.push_back({"theta_max" + std::to_string(j), std::atan(p[2 * j - 1]) * 180.0 / kinematics::kPi, "deg",
                     "peak angle of joint " + std::to_string(j) + ", atan lambda_j"});
    }
    return out;
  }
};

}  // namespace fitbench::models
