#pragma once
// Effect `quadratic_damping` of model `decay`: fluid drag that grows with the square of the speed.
//
// Equation of motion (x = y − offset), integrated numerically:
//     x'' + 2ζω x' + κ |x'| x' + ω² x = 0
// started at t = 0 from the base model's own state there: x(0) = x0, x'(0) = v0 (base parameters 0
// and 3). A release from rest at X therefore has the same base truth as for the linear model:
// x0 = X, v0 = 0.
//
// Prediction: y = f(t) + (x_κ(t) − x_0(t)), f the base model's closed form, x_κ and x_0 the ODE with
// this κ and with κ = 0, integrated together with IDENTICAL steps by the shared integrator
// decay_ode.h (grid, row branching, exact nesting at κ = 0: the acceleration
// ((−2ζω) − κ|x'|) x' + (−ω²) x is the linear one bit for bit at κ = 0).
//
// Parameters:  0  kappa  κ, quadratic (form-drag) coefficient per unit displacement  [1/{y}]
//                        null 0, bounds [0, ∞)
// Why the bounds: drag only removes energy (κ < 0 would pump the oscillation up). κ is a
// displacement⁻¹: for a beam of width W and virtual mass per length μ_v in a fluid of density ρ,
// form drag ½ ρ C_D W |v| v per length gives κ of the order of ρ C_D W / (2 μ_v) times a mode-shape
// factor of order one (tens to hundreds of 1/m for the 000 IPMC beam, C_D of order one).
//
// Step: h = decay_ode::step(ω, max(1, κ A, 2ζ)), the largest power of two ≤ (2π/ω)/(64 max(1, κA, 2ζ)),
// A = √(x0² + (v0/ω)²) the initial amplitude: between T/128 and T/64 of the period T for light drag
// and damping; the κ A factor keeps the drag rate κ|x'| ≈ κ A ω resolved when the drag is strong, the
// 2ζ factor the fast real rate ≈ 2ζω of a heavily overdamped base. No step lands on the velocity
// zeros, where |x'|x' is not smooth (x''' has a kink); the measured accuracy below includes that.
//
// Range: κ A ≤ kMaxDragToSpring = 100, the peak drag κ(Aω)² at most 100 times the peak spring force
// ω²A at the start; an evaluation beyond it returns false (the solver then rejects the step). κ A is
// that force ratio, and past a few units the first half-swing takes the amplitude down to about
// 3/(4κ) (the loss per half-swing is (4/3) κ A²) whatever A was: the rest of the record no longer
// depends on the initial state, so x0 and v0 run off along a flat valley while the step (∝ 1/(κA))
// makes each evaluation κA times dearer. That happened on forced-start records, where the fit's
// state at t = 0 is extrapolated back through the excluded rows: fits wandered to κA ≈ 2000 and took
// minutes (decay_110 at seed 10018: 221 s for one candidate fit; with the range the whole refine takes
// 4.7 s and ends with the same result). 100 is ten times the strongest drag whose accuracy was checked
// by hand (κ y0 = 10 below) and admits strong physical drag (a plate with κ of hundreds per metre
// swinging a decimetre).
//
// Accuracy (tests/models/effects/decay_effects_test.cc), decay example ω = 54 rad/s, ζ = 0.14,
// y0 = 1 mm, rows every 1 ms over 0.6 s, h = 2^-10 s ≈ T/119, κ = 150 /m (the decay_101 strength;
// the effect x_κ − x_0 reaches 1.0e-4 m):
//   - against an RK4 written in the test with a 1e-6 s step, five initial states (the damped cosine of
//     amplitude 1 mm with phase φ in {−ψ, 0, 1, 2.5, −2}, ψ = asin ζ, i.e. x0 = y0 cos φ,
//     v0 = −y0 (ζω cos φ + ω_d sin φ)): largest
//     |error| 1.3e-10 m = 1.3e-7 y0 = 1.2e-6 of the effect;
//   - the difference term against this integrator with a 100× smaller step: 0.5–1.0e-10 m; at
//     h = T/64 exactly (the worst step the rule allows) 3.9–5.0e-10 m = 5e-7 y0 = 5e-6 of the effect;
//   - 0.1 s backwards (the amplitude grows to 2.4 y0): 6e-7 of the largest |x|;
//   - strong drag, κ = 1e3, 3e3, 1e4 /m (κ y0 up to 10, h down to 2^-13 s; checked by hand, not a
//     test): ≤ 1.1e-7 y0;
//   - fit of decay + quadratic_damping to noise-free ODE data of a release from rest (κ = 150 /m,
//     600 samples): κ, x0, ζ, ω recovered to ≤ 1e-5 relative (v0 = 0 to 1e-5 X ω);
//   - decay_101 (`fitbench refine`, by hand, in the former (y0, φ) parameters): κ 150.3 ± 1.7 /m, and every
//     base parameter inside its 95 % interval of the truth, rmse 2.01e-6 m ≈ σ.
// Speed (Release -O3, one core of the build machine, decay example): 600 rows per evaluation take
// about 0.12 ms with DiffJet (8 derivatives; 0.025 ms of it the base closed form) and 0.035 ms with
// doubles. decay_ode.h's flatten attribute inlines Eigen's Jet arithmetic into the step: left to the compiler it
// stayed out of line and the same evaluation took 0.35–0.8 ms depending on the translation unit.
//
// Why not the closed form: the first-order averaged (Krylov–Bogoliubov) envelope
// A = y0 e^{−at}/(1 + (b y0/a)(1 − e^{−at})), a = ζω, b = 4κω/(3π), used here before, is off the
// ODE by 0.33 % of y0 at κ = 100 /m (0.92 % at the worst phase): the neglected third harmonic and
// the way the averaged solution meets the initial state. On decay_101 (κ = 150 /m, σ = 2 µm, 600
// samples at 1 kHz) its refined fit reached the noise but biased the BASE parameters beyond their
// 95 % intervals: phase −0.199 vs truth −0.140 rad, ω 53.905 vs 54, amplitude 1.0207e-3 vs 1.0099e-3 m (notes
// §7: where an approximation's error is comparable to the noise, integrate the equation of motion).
//
// Reference: ../shared/notes/models.md §2 (plausible decay effects) and §7.
#include <algorithm>
#include <cmath>
#include <vector>

#include <ceres/jet.h>

#include "fitbench/models/decay.h"
#include "fitbench/models/effect.h"
#include "fitbench/models/effects/decay_ode.h"

namespace fitbench::models {

struct DecayQuadraticDamping {
  using Base = Decay;
  static constexpr int kNumParameters = 1;

  // The RK4 step for the base model's initial amplitude A = √(x0² + (v0/ω)²), ζ, ω and κ (see above),
  // or 0 when there is none (ω not positive and finite).
  static double step(double amplitude, double zeta, double omega, double kappa) {
    return decay_ode::step(omega, std::max({1.0, std::abs(kappa * amplitude), 2.0 * zeta}));
  }

  // The largest κ A an evaluation accepts (see Range above).
  static constexpr double kMaxDragToSpring = 100.0;

  template <typename T>
  static bool residuals(const std::vector<Decay>& rows, const T* base, const T* effect, T* r) {
    const double omega = Decay::scalar(base[2]);
    const double amplitude = decay_ode::amplitude(Decay::scalar(base[0]), omega, Decay::scalar(base[3]));
    const double kappa = Decay::scalar(effect[0]);
    if (!(std::abs(kappa * amplitude) <= kMaxDragToSpring)) return false;
    return residuals_with_step(rows, base, effect, r, step(amplitude, Decay::scalar(base[1]), omega, kappa));
  }

  // As residuals() with a given step h > 0 (tests use it to measure the discretisation error).
  template <typename T>
  static bool residuals_with_step(const std::vector<Decay>& rows, const T* base, const T* effect, T* r, double h) {
    using ceres::abs;
    using std::abs;
    const T& kappa = effect[0];
    // At κ = 0 (value) this is the linear acceleration bit for bit (−2ζω − 0 = −2ζω), in values and
    // in the derivatives with respect to the base parameters.
    const auto accel = [&kappa](const T& x, const T& v, const T& damping, const T& stiffness) {
      return (damping - kappa * abs(v)) * v + stiffness * x;
    };
    return decay_ode::integrate(rows, base, h, accel, [](double) {}, r);
  }

  static EffectSpec spec() {
    EffectSpec s;
    s.name = "quadratic_damping";
    s.model = "decay";
    s.title = "Quadratic (form-drag) fluid damping";
    s.equation =
        "x'' + 2 zeta omega x' + kappa |x'| x' + omega^2 x = 0 (x = y - offset), integrated by RK4 from the base "
        "model's position and velocity at t = 0; y = f + (x_kappa - x_0), x_0 the same integration at kappa = 0";
    s.physics =
        "form drag of the fluid on the vibrating beam, proportional to |v| v, so the damping grows with the "
        "amplitude; kappa >= 0 because drag dissipates energy, and kappa A <= 100 (A the initial amplitude: peak "
        "drag at most 100 times the peak spring force; beyond it the record no longer depends on the initial state)";
    s.parameters = {{"kappa", "1/{y}", 0.0, 0.0, kInf, "quadratic damping coefficient per unit displacement"}};
    // κ y0 = 0.1 on the example: the amplitude falls to about 0.90 of the linear one after 0.1 s.
    s.example = {100.0};
    return s;
  }

};

}  // namespace fitbench::models

