#pragma once
// Effect `coulomb_friction` of model `decay`: dry (Coulomb) friction in the clamp or pivot.
//
// Equation of motion (x = y − offset, Δ = F_c / k the friction force over the stiffness):
//     x'' + 2ζω x' + ω² x = −ω² Δ sign(x'),     sticking for good when, at a velocity zero, |x| ≤ Δ
// EXACT piecewise solution (no envelope approximation: ../shared/notes/models.md §7 found that a
// linear-envelope closed form leaves about 2 % excess RMSE against ODE data), for every ζ the base
// model covers (under-, critically and overdamped). Between two velocity zeros x' keeps its sign s,
// and the motion is the linearly damped free response about the shifted equilibrium −sΔ. With
// σ = ζω, λ = ω²(1 − ζ²) and the base model's C, S (decay.h), the base velocity is
//     f'(t) = e^{−σt} [v0 C(t) − b S(t)],   b = σ v0 + ω² x0,
// and the unit response started at rest is g(τ) = e^{−στ} (C(τ) + σ S(τ)) (g(0) = 1, g'(0) = 0).
//   t_1, the first velocity zero after t = 0 (the first root of S/C = v0/b):
//       λ > 0: t_1 = θ/√λ, θ = atan2(v0 √λ, b) moved into (0, π] (0 < t_1 ≤ π/√λ);
//       v0/b = q > 0 and |λ q²| < 1/4: t_1 = q Σ_k (−λq²)^k/(2k+1) (the same root as an entire
//           function of λ: finite derivatives through ζ = 1);
//       λ < 0: t_1 = atanh(√−λ q)/√−λ if 0 < √−λ q < 1, else there is none (an overdamped or critically
//           damped response has at most one velocity zero, and none after a release from rest);
//   later velocity zeros (λ > 0 only): spaced π/ω_d, ω_d = √λ; segment j ≥ 1 starts at
//       T_j = t_1 + (j−1)π/ω_d; for λ ≤ 0 segment 1 lasts for ever (g has no velocity zero);
//   segment 0 (t ≤ t_1, including every t < 0; every t when there is no t_1):
//       y = offset + c0 + f(t) − offset,  c0 = −Δ sign(D1), D1 = x-excursion of the base at t_1
//       (the motion runs towards the excursion D1, so friction pushes the other way); with no t_1,
//       c0 = −Δ sign(f'(0+)) (sign(v0), or sign(−b) when v0 = 0);
//   segment j ≥ 1 (T_j < t ≤ T_{j+1}), starting at rest, τ = t − T_j:
//       y = offset + c_j + B_j g(τ),  c_j = Δ sign(B_j),
//       |B_1| = |D1| − 2Δ,  |B_j| = |B_{j−1}| r − 2Δ, r = e^{−σπ/ω_d}, signs alternating
//       (sign B_j = sign(D1) (−1)^{j−1}), closed form |B_j| = |B_1| r^{j−1} − 2Δ (1 − r^{j−1})/(1 − r)
//       ((1 − r^n)/(1 − r) → n at ζ = 0);
//   sticking: the first j with |B_j| ≤ 0 (i.e. |x(T_j)| ≤ Δ); from T_j on y = offset + x(T_j),
//       x(T_j) = sign(B_j) (Δ + |B_j|) (valid whether or not the mass sticks there).
// Since the base model itself is sign(B_j) |D1| r^{j−1} g(τ) on segment j (at rest at every T_j), a
// moving row is evaluated as the equivalent
//       y = f(t) + sign(B_j) Δ (1 − 2 g(τ) (1 − r^j)/(1 − r))      (segment 0: f(t) + c0),
// f the base prediction: exactly linear in Δ and bit-for-bit the base model at Δ = 0 (f is the base
// model's own functor).
// Every row is evaluated in closed form: the segment index and the sticking segment (a binary search
// over the monotone |B_j|, at most log2(j) steps) come from the scalar parts of the Jets, the
// derivatives flow through the rest. y is continuous and, across segment boundaries, continuously
// differentiable in t and in the parameters (both sides have x' = 0 there); at the onset of sticking
// the parameter derivatives have a kink (the physics: a stuck mass no longer feels ω or ζ).
//
// Parameterisation: segment 0 is exactly the base model shifted by c0, so at Δ = 0 the effect IS the
// base model for every parameter value, and the motion before t = 0 is not re-checked for sticking
// (the record is assumed to show a moving mass at t = 0). Because c_j and B_j are linear in Δ, the
// derivative ∂y/∂Δ at Δ = 0+ exists (one-sided; the bounds stop at 0, and no row sticks for small
// enough Δ): −sign(D1) on segment 0 and sign(B_j)(1 − 2 g(τ)(1 − r^j)/(1 − r)) on segment j, so the
// score test at the null is well defined.
// A ring-down released from rest at x(0) = X0 > Δ has base v0 = 0 and x0 = X0 − Δ (c0 = +Δ), at any ζ.
// Checked against an RK4 integration of the equation of motion with event location of the velocity
// zeros and the stick test (tests/models/effects/decay_effects_test.cc): agreement within 1e-10 X0
// for a decay that sticks within the record, a lightly damped one, ζ = 0, a record whose time
// axis starts at 2.5 s (43 half cycles after t_1), and overdamped releases and overshoots (ζ = 1, 1.5).
//
// Parameters:  0  Delta  Δ = F_c/k, friction force over stiffness (half-width of the dead band)  [{y}]
//                        null 0, bounds [0, ∞)
// Why the bounds: dry friction always opposes the motion and its magnitude is ≥ 0; a negative Δ
// would feed energy in.
// Reference: ../shared/notes/models.md §2 (Coulomb/clamp friction) and §7.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include <ceres/jet.h>

#include "fitbench/constants.h"
#include "fitbench/models/decay.h"
#include "fitbench/models/effect.h"

namespace fitbench::models {

struct DecayCoulombFriction {
  using Base = Decay;
  static constexpr int kNumParameters = 1;

  // What does not depend on the row: the first velocity zero t_1, the excursion there and the
  // segment geometry, for one evaluation's parameters (residuals() computes it once for all rows).
  template <typename T>
  struct Segments {
    bool has_t1 = false;
    double s0 = 0.0;  // no t_1: the sign of the initial motion
    T t1 = T(0.0);
    double s1 = 0.0;  // sign(D1)
    T sigma = T(0.0), lambda = T(0.0), half_period = T(0.0), q = T(0.0), beta1 = T(0.0);
    double hs = 0.0;  // π/ω_d (∞ without oscillation)
  };

  // Fills `s` for the parameters; false where t_1 is not positive (cannot happen for finite
  // parameters; guards rounding).
  template <typename T>
  static bool segments(const T* base, const T* effect, Segments<T>& s) {
    using std::atan2;
    using std::sqrt;
    const T& x0 = base[0];
    const T& zeta = base[1];
    const T& omega = base[2];
    const T& v0 = base[3];
    const T& delta = effect[0];
    s.sigma = zeta * omega;
    s.lambda = omega * omega * ((1.0 - zeta) * (1.0 + zeta));
    const T& sigma = s.sigma;
    const T& lambda = s.lambda;
    // Divisions are written x * (1.0 / y): a Jet divides by multiplying with the reciprocal, and the
    // value must not depend on whether derivatives are asked for (batch and row costs agree bitwise).
    const T b = sigma * v0 + omega * omega * x0;

    // t_1 (see the header): branch on the scalar parts, derivatives through the chosen formula.
    const double ls = scalar(lambda), bs = scalar(b), vs = scalar(v0);
    const double qs = bs != 0.0 ? vs / bs : 0.0;
    T& t1 = s.t1;
    if (qs > 0.0 && std::abs(ls * qs * qs) < 0.25) {  // near critical damping: the series root
      const T q = v0 * (1.0 / b);
      const T m = -lambda * q * q;
      T sum = T(1.0 / 61.0);
      for (int k = 29; k >= 0; --k) sum = 1.0 / (2.0 * k + 1.0) + m * sum;
      t1 = q * sum;
      s.has_t1 = true;
    } else if (ls > 0.0) {
      const T w = sqrt(lambda);
      T theta = atan2(v0 * w, b);
      theta -= std::floor(scalar(theta) / kPi) * kPi;
      if (!(scalar(theta) > 0.0)) theta += kPi;
      t1 = theta * (1.0 / w);
      s.has_t1 = true;
    } else if (qs > 0.0 && -ls * qs * qs < 1.0) {  // overdamped, overshooting once
      using std::log1p;
      const T kappa = sqrt(-lambda);
      const T z = kappa * v0 * (1.0 / b);
      t1 = 0.5 * (log1p(z) - log1p(-z)) * (1.0 / kappa);  // atanh(z)/κ
      s.has_t1 = true;
    }
    if (!s.has_t1) {  // no velocity zero after t = 0 (λ ≤ 0): friction opposes the initial motion for good
      s.s0 = vs != 0.0 ? sign(vs) : sign(-bs);
      return true;
    }
    if (!(scalar(t1) > 0.0)) return false;  // cannot happen for finite parameters; guard rounding
    // D1 = f(t_1) − offset, the excursion at the first velocity zero.
    T ec, es;
    Decay::basis(sigma, lambda, omega, t1, &ec, &es);
    const T d1 = x0 * ec + (v0 + sigma * x0) * es;
    s.s1 = sign(scalar(d1));

    // Half period π/ω_d (for ever when λ ≤ 0: one segment after t_1).
    const bool oscillates = ls > 0.0;
    s.half_period = oscillates ? kPi * (1.0 / sqrt(lambda)) : T(0.0);
    s.hs = oscillates ? scalar(s.half_period) : std::numeric_limits<double>::infinity();
    s.q = sigma * s.half_period;        // r = e^{−q} (used only when j ≥ 2, which needs λ > 0)
    s.beta1 = s.s1 * d1 - 2.0 * delta;  // |B_1|
    return true;
  }

  // The residual of one row given its evaluation's segments (which must come from the same base
  // and effect parameters).
  template <typename T>
  static bool residual_in(const Decay& row, const Segments<T>& s, const T* base, const T* effect, T* r) {
    const T& offset = base[4];
    const T& delta = effect[0];
    const double t = row.t_s;
    if (!row(base, r)) return false;  // the base model's residual f(t) − y, bit for bit
    if (!s.has_t1) {
      r[0] += -s.s0 * delta;
      return true;
    }
    // While moving, y is the base model plus a correction linear in Δ (so that Δ = 0 reproduces the
    // base model bit for bit): on segment j the base model is sign(B_j) |D1| r^{j−1} g(τ), and
    // |B_j| − |D1| r^{j−1} = −2Δ (1 − r^j)/(1 − r), hence
    //     y = f(t) + sign(B_j) Δ (1 − 2 (1 − r^j)/(1 − r) g(τ)),   (segment 0: f(t) − sign(D1) Δ).
    if (t <= scalar(s.t1)) {  // segment 0: the base model about the shifted equilibrium c0
      r[0] += -s.s1 * delta;
      return true;
    }
    const double jd = 1.0 + std::floor((t - scalar(s.t1)) / s.hs);
    if (!std::isfinite(jd)) return false;
    if (scalar(amplitude(s.beta1, s.q, delta, jd)) > 0.0) {  // moving in segment j
      const T tau = jd == 1.0 ? t - s.t1 : t - (s.t1 + (jd - 1.0) * s.half_period);
      T gc, gs;
      Decay::basis(s.sigma, s.lambda, base[2], tau, &gc, &gs);
      const T shape = gc + s.sigma * gs;
      r[0] += segment_sign(s.s1, jd) * delta * (1.0 - 2.0 * geometric(s.q, jd) * shape);
      return true;
    }
    // Stuck: the first segment whose |B| ≤ 0 (|B_j| decreases with j; |B_1| + 2Δ/(1 − r) = |D1| ≥ 0).
    const double b1 = scalar(s.beta1), qq = scalar(s.q), ds = scalar(delta);
    double lo = 1.0, hi = jd;  // amplitude(hi) <= 0
    while (lo < hi) {
      const double mid = std::floor(0.5 * (lo + hi));
      if (amplitude(b1, qq, ds, mid) <= 0.0) {
        hi = mid;
      } else {
        lo = mid + 1.0;
      }
    }
    r[0] = offset + segment_sign(s.s1, hi) * (delta + amplitude(s.beta1, s.q, delta, hi)) - row.y;
    return true;
  }

  template <typename T>
  static bool residual(const Decay& row, const T* base, const T* effect, T* r) {
    Segments<T> s;
    if (!segments(base, effect, s)) return false;
    return residual_in(row, s, base, effect, r);
  }

  // All rows, the segments computed once: the same values as residual() row by row, bit for bit.
  template <typename T>
  static bool residuals(const std::vector<Decay>& rows, const T* base, const T* effect, T* r) {
    if (rows.empty()) return true;
    Segments<T> s;
    if (!segments(base, effect, s)) return false;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      if (!residual_in(rows[i], s, base, effect, &r[i])) return false;
    }
    return true;
  }

  static EffectSpec spec() {
    EffectSpec s;
    s.name = "coulomb_friction";
    s.model = "decay";
    s.title = "Coulomb (dry) friction in the clamp, exact stick-slip solution";
    s.equation =
        "x'' + 2 zeta omega x' + omega^2 x = -omega^2 Delta sign(x') (x = y - offset), sticking at a velocity "
        "zero with |x| <= Delta; exact piecewise solution anchored to the base model before the first "
        "velocity zero t1 > 0";
    s.physics =
        "dry friction of a clamp or pivot: a constant force F_c = k Delta opposing the motion, which shifts the "
        "equilibrium by Delta against the velocity, shrinks each half-cycle's excursion by 2 Delta and stops the "
        "motion inside the dead band; Delta >= 0 because friction only removes energy";
    s.parameters = {{"Delta", "{y}", 0.0, 0.0, kInf, "friction force over stiffness (dead-band half-width)"}};
    // 2 % of y0: the excursion loses 0.04 mm per half cycle and the beam sticks at about 0.34 s.
    s.example = {2e-5};
    return s;
  }

  // A dead band at least as wide as the largest excursion from the rest level, max |y − offset|,
  // would hold the beam still from the start: it cannot be what a swinging record shows.
  static std::string implausible(const std::vector<double>& base, const std::vector<double>& effect,
                                 const Observations& data) {
    const auto& y = data.variable("y");
    double swing = 0.0;
    for (double v : y) swing = std::max(swing, std::abs(v - base[4]));
    if (effect[0] < swing) return "";
    char buf[160];
    std::snprintf(buf, sizeof buf, "its dead band (Delta = %.4g) is not smaller than the response amplitude (%.4g, the largest |y - offset|)",
                  effect[0], swing);
    return buf;
  }

  // |B_j| = |B_1| r^{j−1} − 2Δ (1 − r^{j−1})/(1 − r) with r = e^{−q}.
  template <typename T>
  static T amplitude(const T& beta1, const T& q, const T& delta, double j) {
    using std::exp;
    if (j == 1.0) return beta1;
    return beta1 * exp(-(j - 1.0) * q) - 2.0 * delta * geometric(q, j - 1.0);
  }

  // (1 − r^n)/(1 − r) = Σ_{k<n} r^k = n E(nq)/E(q), E(u) = (1 − e^{−u})/u, so that ζ = 0 (q = 0,
  // r = 1, the sum is n) needs no special case.
  template <typename T>
  static T geometric(const T& q, double n) {
    if (n == 0.0) return T(0.0);
    if (n == 1.0) return T(1.0);
    return n * one_minus_exp_over(n * q) * (1.0 / one_minus_exp_over(q));
  }

 private:
  template <typename T>
  static T one_minus_exp_over(const T& u) {
    using std::expm1;
    if (std::abs(scalar(u)) < 1e-3) {
      return 1.0 + u * (-1.0 / 2.0 + u * (1.0 / 6.0 + u * (-1.0 / 24.0 + u * (1.0 / 120.0))));
    }
    return -expm1(-u) * (1.0 / u);
  }
  static double sign(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }
  // sign(B_j) = sign(D1) (−1)^{j−1}
  static double segment_sign(double s1, double j) { return std::fmod(j - 1.0, 2.0) == 0.0 ? s1 : -s1; }
  static double scalar(double x) { return x; }
  template <int N>
  static double scalar(const ceres::Jet<double, N>& x) { return x.a; }
};

}  // namespace fitbench::models
