#pragma once
// Effect `amplitude_stiffness` of model `decay`: a spring whose stiffness depends on the amplitude
// (softening or hardening), so the frequency drifts as the ring-down decays.
//
// Equation of motion (x = y − offset), integrated numerically:
//     x'' + 2ζω x' + ω² (x + e1 |x| x + e3 x³) = 0
// started at t = 0 from the base model's own state there: x(0) = x0, x'(0) = v0 (base parameters 0
// and 3; a release from rest at X is x0 = X, v0 = 0, as for the linear model).
// Prediction: y = f(t) + (x_e(t) − x_0(t)), f the base model's closed form, x_e this equation and x_0
// the linear one (e1 = e3 = 0), integrated together with IDENTICAL RK4 steps by the integrator shared
// with quadratic_damping (decay_ode.h): the discretisation error cancels to first order in the effect,
// and at e1 = e3 = 0 the acceleration (−2ζω) x' + (−ω²)(x + (e1|x| + e3 x²) x) is the linear one bit
// for bit (x + 0 = x), so the extended model equals the base model exactly (values and Jacobian).
//
// Parameters (order of the effect's block):
//   0  e1  coefficient of the quadratic (asymmetric-in-magnitude, |x|x) spring term  [1/{y}]    null 0
//   1  e3  coefficient of the cubic (Duffing) spring term                            [1/{y}^2]  null 0
// Either sign: positive hardens the spring (the frequency rises with the amplitude), negative softens
// it (a pendulum's sin θ ≈ θ − θ³/6 is e3 = −1/6 per rad², a clamp that loosens at large swings, a
// buckling-prone strip). To first order in the nonlinearity, for a swing of amplitude A (harmonic
// balance / Lindstedt; the fundamental Fourier coefficient of cos³ is 3/4, of |cos| cos 8/(3π)):
//     ω_eff ≈ ω (1 + (3/8) e3 A²)            (Duffing)
//     ω_eff ≈ ω (1 + (4/(3π)) e1 A)          (|x| x term)
// both checked against the integration in tests/models/effects/decay_effects_test.cc.
//
// Physical bounds: the spring must stay a restoring, monotone spring over the response: its tangent
// stiffness relative to the linear one, k(x) = 1 + 2 e1 |x| + 3 e3 x², must be ≥ 0.1 for every
// |x| ≤ X, X the largest |x| the integrated trajectory reaches over the rows (k is quadratic in |x|,
// so the minimum is taken at 0, at X or at the vertex |x| = −e1/(3 e3)). At k → 0 a softening spring
// reaches the top of its potential barrier (for e3 < 0 at x² = −1/(3 e3) the force stops growing)
// and the motion no longer returns: that is escape, not a ring-down, and its turning points are
// singular in the parameters. The 10 % margin keeps the fit and the fixed RK4 step away from that
// limit; it still admits the strongly softening records seen on real instruments (a 20 % rise of the
// damped frequency as the amplitude fell needs e1 A ≈ −0.4, k(A) ≈ 0.15). An evaluation outside the
// range returns false (the solver then rejects the step). The bound depends on the amplitude the
// data show, so it cannot be a constant box on e1, e3 in the spec: the spec's bounds are (−∞, ∞).
// Hardening has no physical limit (a stiffening spring stays a spring); the step shrinks with it.
//
// Range: k_A = 1 + 2|e1| A + 3|e3| A² ≤ kMaxStiffnessRatio = 100 (A below), the spring at the start
// at most 100 times the linear one, its frequency at most ten times ω; an evaluation beyond it
// returns false (the solver then rejects the step), as quadratic_damping's κ A ≤ 100 does. Past that
// the base model's ω no longer describes the start of the record at all, and each evaluation costs
// √k_A times the linear one (the step below). Fits wandered there along flat valleys of an effect
// the data do not carry (e3 with a standard error of 5e8 /m² on a forced-start record, decay_110 at
// seed 9253, k_A ≈ 2400: 31 s for one candidate fit that ended rejected). It admits hardening and
// softening far beyond what a record of a swimming robot's structure shows (the hardening spring of
// the decay_104 scenario has k_A = 1.3).
//
// Step: h = decay_ode::step(ω, max(1, √k_A, 2ζ)), k_A = 1 + 2|e1| A + 3|e3| A², A = √(x0² + (v0/ω)²):
// the stiffened spring's frequency √k_A ω is resolved by at least 64 steps per period.
// Accuracy (tests/models/effects/decay_effects_test.cc): against an RK4 with a 1e-6 s step on the
// decay example, e1 = −30 /m, e3 = 1e5 /m² (the example below).
//
// Example: e1 = −30 /m and e3 = 1e5 /m² on the decay example (A = 1 mm): (4/(3π)) e1 A = −1.3 % and
// (3/8) e3 A² = +3.75 % (the hardening of the decay_104 scenario), a net +2.5 % frequency shift at
// the start that fades as the swing decays: about a quarter of a cycle by 0.3 s.
//
// Reference: ../shared/notes/models.md §2 (decay effects: amplitude-dependent frequency) and §7
// (integrate the equation of motion where a closed-form approximation's error reaches the noise).
#include <algorithm>
#include <cmath>
#include <vector>

#include <ceres/jet.h>

#include "fitbench/models/decay.h"
#include "fitbench/models/effect.h"
#include "fitbench/models/effects/decay_ode.h"

namespace fitbench::models {

struct DecayAmplitudeStiffness {
  using Base = Decay;
  static constexpr int kNumParameters = 2;

  // Smallest relative tangent stiffness k(x) allowed over the response (see the header).
  static constexpr double kMinTangentStiffness = 0.1;

  // The largest k_A an evaluation accepts (see Range above).
  static constexpr double kMaxStiffnessRatio = 100.0;

  // k_A = 1 + 2|e1| A + 3|e3| A²: the spring's largest relative stiffness for the amplitude A.
  static double stiffness_ratio(double amplitude, double e1, double e3) {
    return 1.0 + 2.0 * std::abs(e1) * amplitude + 3.0 * std::abs(e3) * amplitude * amplitude;
  }

  // The RK4 step for k_A = stiffness_ratio(A, e1, e3), ζ and ω (see above); 0 when there is none.
  static double step(double k_A, double zeta, double omega) {
    return decay_ode::step(omega, std::max({1.0, std::sqrt(k_A), 2.0 * zeta}));
  }

  // min over 0 ≤ |x| ≤ X of k(x) = 1 + 2 e1 |x| + 3 e3 x².
  static double min_tangent_stiffness(double e1, double e3, double X) {
    const auto k = [&](double a) { return 1.0 + 2.0 * e1 * a + 3.0 * e3 * a * a; };
    double lowest = std::min(k(0.0), k(X));
    if (e3 > 0.0) {
      const double vertex = -e1 / (3.0 * e3);
      if (vertex > 0.0 && vertex < X) lowest = std::min(lowest, k(vertex));
    }
    return lowest;
  }

  template <typename T>
  static bool residuals(const std::vector<Decay>& rows, const T* base, const T* effect, T* r) {
    const double omega = Decay::scalar(base[2]);
    const double amplitude = decay_ode::amplitude(Decay::scalar(base[0]), omega, Decay::scalar(base[3]));
    const double k_A = stiffness_ratio(amplitude, Decay::scalar(effect[0]), Decay::scalar(effect[1]));
    if (!(k_A <= kMaxStiffnessRatio)) return false;
    return residuals_with_step(rows, base, effect, r, step(k_A, Decay::scalar(base[1]), omega));
  }

  // As residuals() with a given step h > 0 (tests use it to measure the discretisation error).
  template <typename T>
  static bool residuals_with_step(const std::vector<Decay>& rows, const T* base, const T* effect, T* r, double h) {
    using ceres::abs;
    using std::abs;
    const T& e1 = effect[0];
    const T& e3 = effect[1];
    const auto accel = [&e1, &e3](const T& x, const T& v, const T& damping, const T& stiffness) {
      return damping * v + stiffness * (x + (e1 * abs(x) + e3 * (x * x)) * x);
    };
    double largest = 0.0;
    const auto visit = [&largest](double x) { largest = std::max(largest, std::abs(x)); };
    if (!decay_ode::integrate(rows, base, h, accel, visit, r)) return false;
    return min_tangent_stiffness(Decay::scalar(e1), Decay::scalar(e3), largest) >= kMinTangentStiffness;
  }

  static EffectSpec spec() {
    EffectSpec s;
    s.name = "amplitude_stiffness";
    s.model = "decay";
    s.title = "Amplitude-dependent stiffness (softening or hardening spring)";
    s.equation =
        "x'' + 2 zeta omega x' + omega^2 (x + e1 |x| x + e3 x^3) = 0 (x = y - offset), integrated by RK4 from the "
        "base model's x0, v0 at t = 0; y = f + (x_e - x_0), x_0 the same integration at e1 = e3 = 0";
    s.physics =
        "a spring whose stiffness changes with the swing (hardening e > 0, softening e < 0: a loosening clamp, a "
        "pendulum's sin, a strip near buckling), so the frequency drifts as the amplitude decays (first order: "
        "omega (1 + 3/8 e3 A^2 + 4/(3 pi) e1 A)); either sign, but the tangent stiffness 1 + 2 e1 |x| + 3 e3 x^2 "
        "must stay >= 0.1 over the response (a restoring spring, no escape over the potential barrier), and "
        "1 + 2 |e1| A + 3 |e3| A^2 <= 100 (A the initial amplitude: the spring at the start at most 100 times the "
        "linear one)";
    s.parameters = {{"e1", "1/{y}", 0.0, -kInf, kInf, "quadratic spring coefficient (|x| x term)"},
                    {"e3", "1/{y}^2", 0.0, -kInf, kInf, "cubic (Duffing) spring coefficient"}};
    // On the decay example (A = 1 mm): −1.3 % and +3.75 % of frequency at the start.
    s.example = {-30.0, 1e5};
    return s;
  }
};

}  // namespace fitbench::models
