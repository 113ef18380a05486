#pragma once
// Effect `quadratic_damping` of model `decay`: fluid drag that grows with the square of the speed.
//
// Equation of motion (x = y − offset), integrated numerically:
//     x'' + 2ζω x' + κ |x'| x' + ω² x = 0
// started at t = 0 from the base model's own state there (base parameters y0, ζ, ω, φ, offset):
//     x(0)  = y0 cos φ
//     x'(0) = −y0 (ζω cos φ + ω_d sin φ),   ω_d = ω √(1−ζ²)
// i.e. exactly the position and velocity of the base damped cosine at t = 0. A release from rest at
// X therefore has the same base truth as for the linear model: φ = −ψ, y0 = X / cos ψ, sin ψ = ζ.
//
// Prediction: y = f(t) + (x_κ(t) − x_0(t)), f the base model's closed form, x_κ and x_0 the ODE with
// this κ and with κ = 0, integrated together with IDENTICAL steps. The discretisation error then
// cancels to first order in κ, and at κ = 0 the two trajectories are the same floating-point
// computation, so the extended model equals the base model exactly (values and Jacobian).
//
// Parameters:  0  kappa  κ, quadratic (form-drag) coefficient per unit displacement  [1/{y}]
//                        null 0, bounds [0, ∞)
// Why the bounds: drag only removes energy (κ < 0 would pump the oscillation up). κ is a
// displacement⁻¹: for a beam of width W and virtual mass per length μ_v in a fluid of density ρ,
// form drag ½ ρ C_D W |v| v per length gives κ of the order of ρ C_D W / (2 μ_v) times a mode-shape
// factor of order one (tens to hundreds of 1/m for the 000 IPMC beam, C_D of order one).
//
// Integrator: classical RK4 on a fixed grid t_k = k h (k h ≤ |t|, backwards for negative times),
// h the largest power of two ≤ (2π/ω) / (64 max(1, κ y0)) from the scalar parts of the parameters
// (between T/128 and T/64 of the period T; the κ y0 factor keeps the drag rate κ|x'| ≈ κ y0 ω resolved
// when the drag is strong). Each row branches off the grid point below its time with one partial
// step of τ = |t| − k h < h, so its value depends only on the parameters and its own time: rows may
// come in any order, the row cost (one row, integrated from 0 to its time) equals the batch to the
// bit, and a power-of-two h keeps k h and τ exact. (Cutting each gap between sorted rows into
// equal steps would give a row other steps alone than among its neighbours, and the conformance
// test requires the row cost to equal the batch exactly.) Cost: one grid step per h of the record plus one
// partial step per row, for both trajectories — linear in the record length. More than 1e7 grid
// steps (|t| ≳ 1e7 h), or a trajectory that overflows (backwards in time drag amplifies), returns
// false. Autodiff flows through the steps (h is not differentiated: it is piecewise constant).
// No step lands on the velocity zeros, where |x'|x' is not smooth (x''' has a kink); the measured
// accuracy below includes that.
//
// Accuracy (tests/models/effects/decay_effects_test.cc), decay example ω = 54 rad/s, ζ = 0.14,
// y0 = 1 mm, rows every 1 ms over 0.6 s, h = 2^-10 s ≈ T/119, κ = 150 /m (the decay_101 strength;
// the effect x_κ − x_0 reaches 1.0e-4 m):
//   - against an RK4 written in the test with a 1e-6 s step, φ in {−ψ, 0, 1, 2.5, −2}: largest
//     |error| 1.3e-10 m = 1.3e-7 y0 = 1.2e-6 of the effect;
//   - the difference term against this integrator with a 100× smaller step: 0.5–1.0e-10 m; at
//     h = T/64 exactly (the worst step the rule allows) 3.9–5.0e-10 m = 5e-7 y0 = 5e-6 of the effect;
//   - 0.1 s backwards (the amplitude grows to 2.4 y0): 6e-7 of the largest |x|;
//   - strong drag, κ = 1e3, 3e3, 1e4 /m (κ y0 up to 10, h down to 2^-13 s; checked by hand, not a
//     test): ≤ 1.1e-7 y0;
//   - fit of decay + quadratic_damping to noise-free ODE data of a release from rest (κ = 150 /m,
//     600 samples): κ, y0, ζ, ω recovered to ≤ 9e-7 relative, φ to 7e-8 rad;
//   - decay_101 (`fitbench refine`, by hand): κ 150.3 ± 1.7 /m, and every base parameter inside its 95 %
//     interval of the truth (φ −0.1402, ω 54.0015, y0 1.00958e-3, ζ 0.14006), rmse 2.01e-6 m ≈ σ.
// Speed (Release -O3, one core of the build machine, decay example): 600 rows per evaluation take
// about 0.12 ms with DiffJet (8 derivatives; 0.025 ms of it the base closed form) and 0.035 ms with
// doubles. FITBENCH_QD_FLATTEN inlines Eigen's Jet arithmetic into the step: left to the compiler it
// stayed out of line and the same evaluation took 0.35–0.8 ms depending on the translation unit.
//
// Why not the closed form: the first-order averaged (Krylov–Bogoliubov) envelope
// A = y0 e^{−at}/(1 + (b y0/a)(1 − e^{−at})), a = ζω, b = 4κω/(3π), used here before, is off the
// ODE by 0.33 % of y0 at κ = 100 /m (0.92 % at the worst phase): the neglected third harmonic and
// the way the averaged solution meets the initial state. On decay_101 (κ = 150 /m, σ = 2 µm, 600
// samples at 1 kHz) its refined fit reached the noise but biased the BASE parameters beyond their
// 95 % intervals: φ −0.199 vs truth −0.140, ω 53.905 vs 54, y0 1.0207e-3 vs 1.0099e-3 (notes
// §7: where an approximation's error is comparable to the noise, integrate the equation of motion).
//
// Reference: ../shared/notes/models.md §2 (plausible decay effects) and §7.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include <ceres/jet.h>

#include "fitbench/models/decay.h"
#include "fitbench/models/effect.h"

// Inline Eigen's Jet arithmetic into the RK4 step whatever the translation unit's inlining budget
// (left out of line it made the step 3-6x slower, see Speed above).
#if defined(__GNUC__) || defined(__clang__)
#define FITBENCH_QD_FLATTEN __attribute__((flatten))
#else
#define FITBENCH_QD_FLATTEN
#endif

namespace fitbench::models {

struct DecayQuadraticDamping {
  using Base = Decay;
  static constexpr int kNumParameters = 1;

  // Grid steps allowed per direction before an evaluation gives up.
  static constexpr double kMaxGridSteps = 1e7;

  // The RK4 step for base parameters (y0, ω) and κ: the largest power of two ≤ (2π/ω)/(64 max(1, κ y0)),
  // or 0 when there is none (ω not positive and finite).
  static double step(double y0, double omega, double kappa) {
    constexpr double kTwoPi = 6.283185307179586476925;
    if (!(omega > 0.0) || !std::isfinite(omega)) return 0.0;
    const double strength = std::abs(kappa * y0);
    const double h_max = kTwoPi / omega / (64.0 * (strength > 1.0 && std::isfinite(strength) ? strength : 1.0));
    if (!(h_max > 0.0) || !std::isfinite(h_max)) return 0.0;
    int e = 0;
    std::frexp(h_max, &e);  // h_max = m 2^e, m in [0.5, 1)
    return std::ldexp(1.0, e - 1);
  }

  template <typename T>
  static bool residuals(const std::vector<Decay>& rows, const T* base, const T* effect, T* r) {
    return residuals_with_step(rows, base, effect, r, step(scalar(base[0]), scalar(base[2]), scalar(effect[0])));
  }

  // As residuals() with a given step h > 0 (tests use it to measure the discretisation error).
  template <typename T>
  static bool residuals_with_step(const std::vector<Decay>& rows, const T* base, const T* effect, T* r, double h) {
    using std::cos;
    using std::sin;
    using std::sqrt;
    if (!(h > 0.0) || !std::isfinite(h)) return false;
    const std::size_t n = rows.size();
    for (std::size_t i = 0; i < n; ++i) {
      if (!rows[i](base, &r[i])) return false;  // the base model's residual, bit for bit
    }
    const T& y0 = base[0];
    const T& zeta = base[1];
    const T& omega = base[2];
    const T& phi = base[3];
    const T& kappa = effect[0];
    const T omega_d = omega * sqrt(1.0 - zeta * zeta);
    const T cos_phi = cos(phi);
    State<T> start;
    start.x = y0 * cos_phi;
    start.v = -y0 * (zeta * omega * cos_phi + omega_d * sin(phi));
    start.x_lin = start.x;
    start.v_lin = start.v;
    const Coefficients<T> c{-2.0 * zeta * omega, -(omega * omega), kappa};

    // Rows forward (t ≥ 0) and backward (t < 0) from 0, each in order of |t|.
    std::vector<std::size_t> forward, backward;
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(rows[i].t_s)) return false;
      (rows[i].t_s < 0.0 ? backward : forward).push_back(i);
    }
    const auto by_time = [&](std::size_t a, std::size_t b) {
      const double ta = std::abs(rows[a].t_s), tb = std::abs(rows[b].t_s);
      return ta < tb || (ta == tb && a < b);
    };
    std::sort(forward.begin(), forward.end(), by_time);
    std::sort(backward.begin(), backward.end(), by_time);
    for (const auto* list : {&forward, &backward}) {
      const double direction = list == &forward ? 1.0 : -1.0;
      State<T> s = start;
      double k = 0.0;  // grid index of s (an integer, exact in a double)
      for (std::size_t i : *list) {
        const double span = std::abs(rows[i].t_s);
        const double ki = std::floor(span / h);  // exact when h is a power of two (step())
        if (ki > kMaxGridSteps) return false;
        for (; k < ki; k += 1.0) rk4(s, direction * h, c);
        const double tau = span - ki * h;  // in [0, h); exact when h is a power of two
        State<T> at = s;
        if (tau > 0.0) rk4(at, direction * tau, c);
        r[i] += at.x - at.x_lin;
        if (!std::isfinite(scalar(r[i]))) return false;
      }
    }
    return true;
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
        "amplitude; kappa >= 0 because drag dissipates energy";
    s.parameters = {{"kappa", "1/{y}", 0.0, 0.0, kInf, "quadratic damping coefficient per unit displacement"}};
    // κ y0 = 0.1 on the example: the amplitude falls to about 0.90 of the linear one after 0.1 s.
    s.example = {100.0};
    return s;
  }

 private:
  // Both trajectories: with drag (x, v) and without (x_lin, v_lin).
  template <typename T>
  struct State {
    T x, v, x_lin, v_lin;
  };
  template <typename T>
  struct Coefficients {
    T damping;    // −2ζω
    T stiffness;  // −ω²
    T kappa;
  };

  // One classical RK4 step of length dt for both trajectories. The accelerations are
  //     linear:  a = (−2ζω) v + (−ω²) x
  //     drag:    a = ((−2ζω) − κ|v|) v + (−ω²) x
  // so at κ = 0 (value) the drag trajectory is the linear one bit for bit (−2ζω − 0 = −2ζω), in
  // values and in the derivatives with respect to the base parameters.
  template <typename T>
  FITBENCH_QD_FLATTEN static void rk4(State<T>& s, double dt, const Coefficients<T>& c) {
    using ceres::abs;
    using std::abs;
    const double half = 0.5 * dt, sixth = dt / 6.0;
    {
      const T x = s.x, v = s.v;
      const T a1 = (c.damping - c.kappa * abs(v)) * v + c.stiffness * x;
      const T v2 = v + half * a1;
      const T x2 = x + half * v;
      const T a2 = (c.damping - c.kappa * abs(v2)) * v2 + c.stiffness * x2;
      const T v3 = v + half * a2;
      const T x3 = x + half * v2;
      const T a3 = (c.damping - c.kappa * abs(v3)) * v3 + c.stiffness * x3;
      const T v4 = v + dt * a3;
      const T x4 = x + dt * v3;
      const T a4 = (c.damping - c.kappa * abs(v4)) * v4 + c.stiffness * x4;
      s.x = x + sixth * (v + 2.0 * (v2 + v3) + v4);
      s.v = v + sixth * (a1 + 2.0 * (a2 + a3) + a4);
    }
    {
      const T x = s.x_lin, v = s.v_lin;
      const T a1 = c.damping * v + c.stiffness * x;
      const T v2 = v + half * a1;
      const T x2 = x + half * v;
      const T a2 = c.damping * v2 + c.stiffness * x2;
      const T v3 = v + half * a2;
      const T x3 = x + half * v2;
      const T a3 = c.damping * v3 + c.stiffness * x3;
      const T v4 = v + dt * a3;
      const T x4 = x + dt * v3;
      const T a4 = c.damping * v4 + c.stiffness * x4;
      s.x_lin = x + sixth * (v + 2.0 * (v2 + v3) + v4);
      s.v_lin = v + sixth * (a1 + 2.0 * (a2 + a3) + a4);
    }
  }

  static double scalar(double x) { return x; }
  template <int N>
  static double scalar(const ceres::Jet<double, N>& x) { return x.a; }
};

}  // namespace fitbench::models

#undef FITBENCH_QD_FLATTEN
