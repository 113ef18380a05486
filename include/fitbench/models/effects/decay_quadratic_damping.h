#pragma once
// Effect `quadratic_damping` of model `decay`: fluid drag that grows with the square of the speed.
//
// Equation of motion (x = y − offset):
//     x'' + 2ζω x' + κ |x'| x' + ω² x = 0
// Closed form used (first-order averaging, Krylov–Bogoliubov): the phase is the base model's, the
// amplitude obeys dA/dt = −a A − b A² with
//     a = ζω,   b = 4κω/(3π)        (⟨|sin|³⟩ over a cycle = 4/(3π); the speed amplitude of the
//                                    damped linear oscillation is exactly A ω)
//     A(t) = y0 e^{−at} / (1 + (b y0 / a)(1 − e^{−at}))
//     y(t) = A(t) cos(ω √(1−ζ²) t + φ) + offset
// At a → 0 the factor (1 − e^{−at})/a → t (pure quadratic damping, A = y0 / (1 + b y0 t)); it is
// written t·E(at), E(u) = (1 − e^{−u})/u, with E from its Taylor series for |u| < 1e-3, so values and
// autodiff derivatives stay finite at ζ = 0.
//
// Parameters:  0  kappa  κ, quadratic (form-drag) coefficient per unit displacement  [1/{y}]
//                        null 0, bounds [0, ∞)
// Why the bounds: drag only removes energy (κ < 0 would pump the oscillation up). κ is a
// displacement⁻¹: for a beam of width W and virtual mass per length μ_v in a fluid of density ρ,
// form drag ½ ρ C_D W |v| v per length gives κ of the order of ρ C_D W / (2 μ_v) times a mode-shape
// factor of order one (tens to hundreds of 1/m for the 000 IPMC beam, C_D of order one).
//
// Accuracy (tests/models/effects/decay_effects_test.cc integrates the ODE with RK4, step 1e-6 s):
// - ODE started from the closed form's own position and velocity at t = 0, on the decay example
//   (ω = 54 rad/s, ζ = 0.14, y0 = 1 mm, φ = 0, 0.6 s) with κ = 100 /m (b y0/a = 0.30, the example
//   strength): largest deviation 3.3e-6 m = 0.33 % of y0, about 5 % of the effect itself (6.3e-5 m),
//   largest in the first cycles; it grows roughly ∝ κ y0 (0.07 % of y0 at κ = 20 /m, 0.57 % at 200,
//   1.0 % at 400). It depends on the starting phase: the worst φ gives 0.92 % of y0 at κ = 100 /m.
//   The error is the neglected third harmonic (|x'|x' is not sinusoidal) and the way the averaged
//   solution meets the initial state; the first-order phase drift −(σ/ω_d) ln(1 + (b y0/a)(1 − e^{−at}))
//   is left out (the phase stays the base model's, κ acts on the envelope only): adding it does not
//   lower the worst case.
// - Fitted by least squares to noise-free ODE data (600 samples, κ = 100 /m, φ = 0 and −1.1): rmse
//   0.04 % of y0 (4e-7 m), κ biased high by 2–3 % (102.8 and 102.3 /m). So against data with noise
//   above ~0.05 % of the amplitude the approximation is not the limit; below it, integrate the ODE.
// Before t = 0 the back-extrapolated amplitude diverges where 1 + (b y0/a)(1 − e^{−at}) ≤ 0: rows
// there cannot be evaluated and the residual returns false.
//
// Reference: ../shared/notes/models.md §2 (plausible decay effects) and §7 (this envelope matches
// ODE-simulated data); the method: first-order Krylov–Bogoliubov averaging of a weakly nonlinear
// oscillator (e.g. Nayfeh & Mook, "Nonlinear Oscillations", 1979).
#include <cmath>

#include <ceres/jet.h>

#include "fitbench/models/decay.h"
#include "fitbench/models/effect.h"

namespace fitbench::models {

struct DecayQuadraticDamping {
  using Base = Decay;
  static constexpr int kNumParameters = 1;

  template <typename T>
  static bool residual(const Decay& row, const T* base, const T* effect, T* r) {
    using std::cos;
    using std::exp;
    using std::sqrt;
    constexpr double kFourOverThreePi = 4.0 / (3.0 * 3.14159265358979323846);
    const T& y0 = base[0];
    const T& zeta = base[1];
    const T& omega = base[2];
    const T& phi = base[3];
    const T& offset = base[4];
    const T& kappa = effect[0];
    const double t = row.t_s;
    const T b = kFourOverThreePi * kappa * omega;
    // 1 + (b y0 / a)(1 − e^{−at}) with (1 − e^{−at})/a = t E(at).
    const T growth = 1.0 + b * y0 * t * one_minus_exp_over(zeta * omega * t);
    if (!(scalar(growth) > 0.0)) return false;
    const T omega_d = omega * sqrt(1.0 - zeta * zeta);
    // x * (1.0 / y), not x / y: a Jet divides by multiplying with the reciprocal, and the value must
    // not depend on whether derivatives are asked for.
    r[0] = y0 * exp(-zeta * omega * t) * (1.0 / growth) * cos(omega_d * t + phi) + offset - row.y;
    return true;
  }

  static EffectSpec spec() {
    EffectSpec s;
    s.name = "quadratic_damping";
    s.model = "decay";
    s.title = "Quadratic (form-drag) fluid damping";
    s.equation =
        "x'' + 2 zeta omega x' + kappa |x'| x' + omega^2 x = 0 (x = y - offset), averaged: "
        "y = y0 exp(-a t) / (1 + (b y0/a)(1 - exp(-a t))) cos(omega sqrt(1-zeta^2) t + phi) + offset, "
        "a = zeta omega, b = 4 kappa omega / (3 pi)";
    s.physics =
        "form drag of the fluid on the vibrating beam, proportional to |v| v, so the damping grows with the "
        "amplitude; kappa >= 0 because drag dissipates energy";
    s.parameters = {{"kappa", "1/{y}", 0.0, 0.0, kInf, "quadratic damping coefficient per unit displacement"}};
    // b y0 / a = 0.30: the amplitude falls to 0.90 of the linear one after 0.1 s.
    s.example = {100.0};
    return s;
  }

  // E(u) = (1 − e^{−u}) / u, E(0) = 1; Taylor series near 0 so that Jets never divide by zero.
  template <typename T>
  static T one_minus_exp_over(const T& u) {
    using std::expm1;
    if (std::abs(scalar(u)) < 1e-3) {
      return 1.0 + u * (-1.0 / 2.0 + u * (1.0 / 6.0 + u * (-1.0 / 24.0 + u * (1.0 / 120.0))));
    }
    return -expm1(-u) * (1.0 / u);
  }

 private:
  static double scalar(double x) { return x; }
  template <int N>
  static double scalar(const ceres::Jet<double, N>& x) { return x.a; }
};

}  // namespace fitbench::models
