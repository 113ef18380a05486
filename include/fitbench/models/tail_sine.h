#pragma once
// Model `tail_sine`: the tail angle of a wire-driven tail against the drive (disc) angle.
//
//     θ = k sin(γ + γ0)                      (002 eq. 30; Table 2 fits k with γ0 = 0)
//
// Variables:  gamma  drive angle of the disc   [rad]  (input; the paper samples 0°, 30°, …, 330°)
//             theta  measured tail angle       [rad]  (output)
// Parameters (order of the block):
//   0  k       tail amplitude θ_max            [rad]  bounds [0, π/2]: a tail angle beyond 90° is no tail
//   1  gamma0  phase of the tail               [rad]  bounds [−π, π]; FIXED at 0 unless the card frees
//                                                     it ("parameters": {"gamma0": {"fixed": false}})
// Constants (card `constants`, optional): the wire geometry of 002 eq. 32,
//   epsilon  inclination of the wire           [rad]  (002 Table 2: 0.1309)
//   d        anchor distance of the wire       [m]    (002 Table 2: 0.07 and 0.1)
// Derived (with both constants): the pulley lever arm a = cos ε (d − (√2/2) d) / k [m] (002 eq. 32),
// and k in degrees.
//
// Linear in k for a fixed phase; the data-driven start is the linear least-squares fit of
// s sin γ + c cos γ: k = √(s² + c²), γ0 = atan2(c, s) (used only when γ0 is free).
#include <cmath>
#include <cstddef>
#include <vector>

#include "fitbench/models/kinematics.h"
#include "fitbench/models/model.h"

namespace fitbench::models {

struct TailSine {
  static constexpr int kNumParameters = 2;

  double gamma_rad;  // observed drive angle
  double theta_rad;  // observed tail angle

  template <typename T>
  T prediction(const T* p) const {
    using std::sin;
    return p[0] * sin(gamma_rad + p[1]);
  }

  template <typename T>
  bool operator()(const T* const p, T* residual) const {
    residual[0] = prediction(p) - theta_rad;
    return true;
  }

  static ModelSpec spec() {
    ModelSpec s;
    s.name = "tail_sine";
    s.title = "Tail angle of a wire-driven tail against the drive angle";
    s.equation = "theta = k sin(gamma + gamma0)";
    s.reference = "002 eq. 30, eq. 32 for the derived lever arm";
    s.inputs = {{"gamma", "rad", "drive (disc) angle"}};
    s.output = {"theta", "rad", "tail angle"};
    s.parameters = {{"k", "rad", 0.5, 0.0, kinematics::kPi / 2, "tail amplitude theta_max"},
                    {"gamma0", "rad", 0.0, -kinematics::kPi, kinematics::kPi, "phase of the tail (fixed at 0 by default, as in 002)", true}};
    s.constants = {{"epsilon", "rad", false, "inclination of the driving wire (002 Table 2)", false},
                   {"d", "m", false, "anchor distance of the driving wire (002 Table 2)"}};
    // 002 Table 2, small tail: a1 = 0.0401 m gives k = 0.507 rad; ε = 0.1309, d1 = 0.07 m.
    s.example.parameters = {0.507, 0.0};
    s.example.constants = {{"epsilon", 0.1309}, {"d", 0.07}};
    s.example.input_min = 0.0;
    s.example.input_max = 11.0 * kinematics::kPi / 6.0;  // 0°, 30°, …, 330°
    s.example.points = 12;
    return s;
  }

  static TailSine observation(const Observations& data, std::size_t i) {
    return TailSine{data.variable("gamma")[i], data.variable("theta")[i]};
  }

  static std::vector<double> initial_guess(const Observations& data) {
    const auto& g = data.variable("gamma");
    const auto& y = data.variable("theta");
    double ss = 0, sc = 0, cc = 0, ys = 0, yc = 0;
    for (std::size_t i = 0; i < g.size(); ++i) {
      const double s = std::sin(g[i]), c = std::cos(g[i]);
      ss += s * s;
      sc += s * c;
      cc += c * c;
      ys += y[i] * s;
      yc += y[i] * c;
    }
    const double det = ss * cc - sc * sc;
    if (!(std::abs(det) > 1e-12 * (ss * cc + 1e-300))) return {};  // the angles do not span a sine
    const double a = (ys * cc - yc * sc) / det, b = (yc * ss - ys * sc) / det;
    return {std::hypot(a, b), std::atan2(b, a)};
  }

  static void canonicalize(std::vector<double>& p) { p[1] = kinematics::wrap_angle(p[1]); }

  static std::vector<DerivedValue> derived(const std::vector<double>& p, const Observations& data) {
    std::vector<DerivedValue> out = {{"theta_max_deg", p[0] * 180.0 / kinematics::kPi, "deg", "tail amplitude k in degrees"}};
    if (data.has_constant("epsilon") && data.has_constant("d")) {
      out.push_back({"a", kinematics::wire_tail_lever_arm_m(p[0], data.constant("epsilon"), data.constant("d")), "m",
                     "pulley lever arm a = cos(epsilon) (d - (sqrt2/2) d) / k (002 eq. 32)"});
    }
    return out;
  }
};

}  // namespace fitbench::models
