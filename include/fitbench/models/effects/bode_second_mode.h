#pragma once
// Effect `second_mode` of the Bode model `ipmc` (BodeSecondMode<Ipmc>; the IPMC alone only, see
// below): the beam's second bending mode, driven by the same distributed electrical moment as the
// first.
//
//     H = H1 + c2 · φ2(L) f2(jω) Q2(jω)
//     f2 = (1/(μ_v L)) ∫_0^L M(z, jω)/V φ2''(z) dz,   Q2 = 1/(s² + 2 ζ1 ω2 s + ω2²),   ω2 = ratio · ω1
// with H1 = φ1(L) f1 Q1 the base model (ipmc.h), φ2 the clamped-free second mode shape (C2 =
// 4.69409113297418, β2 from the same formula as β1; φ2(L) = −2) and f2 by the same 24-node
// Gauss–Legendre quadrature as f1 (ipmc_physics.h, generalized_force_per_volt_mode). Unlike the
// other Bode effects this one adds to H, so it is evaluated on the complex response and then turned
// into the row's residual by bode::residual.
// Parameters (order of the effect's block):
//   0  c2            amplitude of mode 2 relative to the first-mode physics  [1]  null 0,    bounds [0, 3]
//   1  omega2_ratio  ω2/ω1                                                   [1]  null 6.27, bounds [2.5, 10]
// Physics: c2 = 1 is the second mode exactly as the first mode's physics predicts it (same moment
// M(z)/V, same virtual mass per length μ_v and damping ratio ζ1; every clamped-free mode has the
// generalised mass μ_v L). c2 absorbs what that prediction leaves out: the added fluid mass at ω2
// (Sader's Re Γ1 falls with frequency, a few per cent between ω1 and 6 ω1 for 000's beam), and a
// moment profile along the beam that differs from the model's (a nonuniform electrode). c2 ≥ 0: the
// same moment drives both modes, so the sign of the mode-2 term is the physics' (a negative c2 would be
// a gain error in disguise); ≤ 3: a correction of the predicted mode, not a free amplitude.
// ratio: a uniform clamped-free beam has ω2/ω1 = (C2/C1)² = (4.6941/1.8751)² = 6.27 (000 eq. 18) —
// the null; the fluid loads mode 2 less than mode 1 (ratio a little above 6.27) and a compliant clamp
// or a stiffening electrode moves it. Bounded to [2.5, 10] (as the decay model's second mode,
// notes/models.md §7): a second mode must stay where it can physically be, ω2 ≥ 2.5 ω1, well away
// from the first mode; free, it would imitate any change of the resonance or the roll-off.
// ζ2 = ζ1 is assumed (with 000's frequency-independent C_v it would be ζ1 ω1/ω2): in a 0.05–10 Hz
// band ω ≤ 63 rad/s ≪ ω2 ≥ 135 rad/s, so mode 2 is a quasi-static correction (Q2 ≈ 1/ω2²) whose
// damping barely matters — and c2 and the ratio are then nearly degenerate (≈ c2/ratio² is what the
// band sees). In that band the term is small against mode 1 (tests/models/effects/
// bode_effects_test.cc reports |H2|/|H1|).
// At c2 = 0 (the null) nothing depends on omega2_ratio: its direction vanishes, so refine's score test
// is a sup-score over a grid of the ratio between its bounds; the cost has a minimum per candidate
// ratio: spec().multimodal = true.
// Why not `ipmc_fin`: the fin's fluid load couples the modes (000 eqs. 40–47 project it on mode 1
// only); a second mode of the hybrid tail is a second row and column of that solve, not a term added
// to H3.
#include <type_traits>

#include "fitbench/models/bode.h"
#include "fitbench/models/effect.h"
#include "fitbench/models/ipmc.h"
#include "fitbench/models/ipmc_physics.h"

namespace fitbench::models {

template <typename Model>
struct BodeSecondMode {
  static_assert(std::is_same_v<Model, Ipmc>,
                "second_mode is additive only for the IPMC alone: the hybrid tail couples the modes through the fin");
  using Base = Model;
  static constexpr int kNumParameters = 2;

  // c2 φ2(L) f2 Q2 [m/V]: the second mode's contribution to the tip response at f_hz.
  template <typename T>
  static Complex<T> contribution(const Model& row, const T* base, const T* effect, double f_hz) {
    const double omega = 2.0 * ipmc::kPi * f_hz;
    const double L = row.beam.geometry.L_m;
    const ipmc::FirstMode<T> mode1{base[6], base[7], row.beam.virtual_mass(base[6])};
    const Complex<T> f2 =
        ipmc::generalized_force_per_volt_mode(ipmc_detail::electrical(base, row.beam), row.beam.geometry, mode1, omega, 2);
    const ipmc::FirstMode<T> mode2{effect[1] * base[6], base[7], mode1.mu_v_kg_m};
    const Complex<T> Q2 = ipmc::modal_receptance_Q1(mode2, omega);
    return (effect[0] * ipmc::mode_phi(2, L, L)) * (f2 * Q2);
  }

  template <typename T>
  static bool residual(const Model& row, const T* base, const T* effect, T* r) {
    // Outside the physics' domain the first mode is undefined (ipmc.h, in_domain): a failed step.
    if (!ipmc_detail::in_domain(base, row.beam)) return false;
    const Complex<T> H = row.response(base, row.f_hz).w_per_V + contribution(row, base, effect, row.f_hz);
    return bode::residual(H, row.component, row.observed, r);
  }

  static EffectSpec spec() {
    EffectSpec s;
    s.name = "second_mode";
    s.model = Model::spec().name;
    s.title = "Second bending mode of the IPMC beam";
    s.equation = "H = H1 + c2 phi2(L) f2 Q2, f2 = (1/(mu_v L)) int_0^L M/V phi2'' dz, "
                 "Q2 = 1/(s^2 + 2 zeta1 omega2 s + omega2^2), omega2 = omega2_ratio omega1";
    s.physics =
        "the beam's second bending mode, driven by the same electrical moment: c2 = 1 is the mode as the "
        "first-mode physics predicts it, 0 <= c2 <= 3 (added mass at omega2, moment profile); "
        "omega2_ratio in [2.5, 10] around the clamped-free (4.6941/1.8751)^2 = 6.27, away from the first "
        "mode; zeta2 = zeta1. In a band below omega2 it is a quasi-static correction";
    s.parameters = {{"c2", "1", 0.0, 0.0, 3.0, "second-mode amplitude relative to the first-mode physics"},
                    {"omega2_ratio", "1", 6.27, 2.5, 10.0, "second-mode to first-mode frequency ratio"}};
    // The predicted mode (c2 = 1) at ω2 = 3 ω1. Not at the null ratio 6.27: an example must differ
    // from the null in every parameter, and must change some prediction by 1 % of the output's range
    // (conformance_test.cc), which on Bode data is the phase's (about 6 rad on the ipmc example, its
    // phases wrapping past −π), while the mode-2 term, nearly in phase with H1, moves the phase by at
    // most 0.023 rad at ratio 6.27 (its ≤ 8.8 % change of |H| counts in m/V there, i.e. not at all).
    // At ratio 3 the phase moves by 0.084 rad (1.4 % of the range).
    s.example = {1.0, 3.0};
    s.multimodal = true;
    return s;
  }
};

}  // namespace fitbench::models
