#pragma once
// Effect `second_mode` of model `decay`: the beam's second bending mode rings down with the first.
//
//     y = f(t) + A2 e^{−ζ2 ω2 t} cos(ω2 √(1−ζ2²) t + φ2),   ω2 = ratio · ω
//
// Parameters (order of the effect's block):
//   0  A2     amplitude of the second mode at t = 0   [{y}]  null 0,     bounds [0, ∞)   (the sign lives in φ2)
//   1  zeta2  damping ratio of the second mode        [1]    null 0.05,  bounds [0.001, 0.5]
//   2  ratio  ω2 / ω                                  [1]    null 6.27,  bounds [2.5, 12]
//   3  phi2   phase of the second mode at t = 0       [rad]  null 0,     bounds [−π, π]
// Why the bounds (../shared/notes/models.md §7): unbounded, two nearby damped modes imitate any slow
// change of envelope or frequency (Coulomb friction, quadratic damping, a hardening spring) and would
// "explain" everything. A clamped-free beam in vacuum has ω2/ω1 = (C2/C1)² = (4.6941/1.8751)² = 6.27
// (000 eq. 18); fluid loading changes the added mass and hence the ratio, so the ratio is allowed in
// [2.5, 12] — well away from 1, where it would be a copy of the first mode. ζ2 ≥ 0.001 (a mode, not an
// undamped tone such as electrical pickup) and ≤ 0.5 (underdamped; anything faster is a start-up
// transient, not a mode); with the 000 paper's frequency-independent C_v (eq. 19) ζ2 = ζ1 ω1/ω2, about
// 0.02 for the 000 beam. φ2 is bounded to one turn so that a global search can sample it; canonicalize
// wraps it into (−π, π].
// At A2 = 0 (the null) the prediction does not depend on zeta2, ratio or phi2: their directions
// vanish, so the score test at the null is degenerate in them (refine evaluates it on a grid over
// zeta2, ratio and phi2). The cost has a minimum per candidate frequency: spec().multimodal = true.
// Reference: 000 eq. 18 (C1 = 1.8751, C2 = 4.6941), ../shared/notes/models.md §2 and §7.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "fitbench/constants.h"
#include "fitbench/models/decay.h"
#include "fitbench/models/effect.h"

namespace fitbench::models {

struct DecaySecondMode {
  using Base = Decay;
  static constexpr int kNumParameters = 4;

  // The second mode's contribution at the row (an additive effect: effect.h, `change`).
  template <typename T>
  static bool change(const Decay& row, const T* base, const T* effect, T* dr) {
    using std::cos;
    using std::exp;
    using std::sqrt;
    const T& a2 = effect[0];
    const T& zeta2 = effect[1];
    const T& ratio = effect[2];
    const T& phi2 = effect[3];
    const T omega2 = ratio * base[2];
    const double t = row.t_s;
    dr[0] = a2 * exp(-zeta2 * omega2 * t) * cos(omega2 * sqrt(1.0 - zeta2 * zeta2) * t + phi2);
    return true;
  }

  template <typename T>
  static bool residual(const Decay& row, const T* base, const T* effect, T* r) {
    return additive_residual<DecaySecondMode>(row, base, effect, r);
  }

  static EffectSpec spec() {
    EffectSpec s;
    s.name = "second_mode";
    s.model = "decay";
    s.title = "Second bending mode";
    s.equation = "y = f + A2 exp(-zeta2 omega2 t) cos(omega2 sqrt(1-zeta2^2) t + phi2), omega2 = ratio omega";
    s.physics =
        "the beam's second bending mode, excited by the tap; ratio = omega2/omega in [2.5, 12] around the "
        "clamped-free value (4.6941/1.8751)^2 = 6.27 (fluid loading shifts it), zeta2 in [0.001, 0.5], A2 >= 0; "
        "bounded because two free damped modes can imitate any slow change of the envelope";
    s.parameters = {{"A2", "{y}", 0.0, 0.0, kInf, "second-mode amplitude at t = 0"},
                    {"zeta2", "1", 0.05, 0.001, 0.5, "second-mode damping ratio"},
                    {"ratio", "1", 6.27, 2.5, 12.0, "second-mode to first-mode frequency ratio"},
                    {"phi2", "rad", 0.0, -kPi, kPi, "second-mode phase at t = 0"}};
    // 10 % of the example's 1 mm amplitude, decaying with 1/(ζ2 ω2) = 0.05 s.
    s.example = {1e-4, 0.07, 5.5, 0.6};
    s.parameters[3].periodic = true;
    s.multimodal = true;
    return s;
  }
  // A second mode larger than the first at t = 0, or one that decays to 1/e within two of its own
  // periods (ζ2/√(1−ζ2²) ≥ 1/(4π), ζ2 ≥ 0.079), is a stand-in for a transient (a push, a start-up),
  // not a mode of the beam ringing down with the first.
  static std::string implausible(const std::vector<double>& base, const std::vector<double>& effect,
                                 const Observations&) {
    const double x0 = base[0], zeta = base[1], omega = base[2], v0 = base[3];
    const double first = zeta < 1.0 ? std::hypot(x0, (v0 + zeta * omega * x0) / (omega * std::sqrt(1.0 - zeta * zeta)))
                                    : std::abs(x0) + std::abs(v0) / omega;
    char buf[160];
    if (effect[0] > first) {
      std::snprintf(buf, sizeof buf, "its amplitude (A2 = %.4g) is larger than the first mode's at t = 0 (%.4g)", effect[0], first);
      return buf;
    }
    const double zeta2 = effect[1];
    if (zeta2 / std::sqrt(1.0 - zeta2 * zeta2) >= 1.0 / (4.0 * kPi)) {
      std::snprintf(buf, sizeof buf, "it decays to 1/e within two of its own periods (zeta2 = %.3g >= 0.079): a transient, not a mode",
                    zeta2);
      return buf;
    }
    return "";
  }

  // Wraps φ2 into (−π, π] (inside its bounds); the prediction is unchanged.
  static void canonicalize(std::vector<double>& p) {
    constexpr double kTwoPi = 2.0 * kPi;
    double phi2 = std::remainder(p[3], kTwoPi);
    if (phi2 <= -kPi) phi2 += kTwoPi;
    if (phi2 > kPi) phi2 = kPi;
    p[3] = phi2;
  }
};

}  // namespace fitbench::models
