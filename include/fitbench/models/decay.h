#pragma once
// Model `decay`: free vibration of a damped first mode (a tapped cantilever, a pendulum), under-,
// critically or overdamped, with ONE set of five parameters for all three.
//
//     y(t) = offset + e^{−ζωt} [ x0 C(t) + (v0 + ζω x0) S(t) ],     λ = ω² (1 − ζ²)
//     C(t) = cos(√λ t),   S(t) = sin(√λ t)/√λ        (λ > 0, underdamped)
//     C(t) = cosh(√−λ t), S(t) = sinh(√−λ t)/√−λ     (λ < 0, overdamped)
//     C(t) = 1,           S(t) = t                   (λ = 0, critically damped)
// the solution of x'' + 2ζω x' + ω² x = 0 (x = y − offset) with x(0) = x0, x'(0) = v0 (000 §IV-B,
// eq. 53, written as an initial-value problem, plus a sensor offset). C and S are ENTIRE functions
// of λ: C = Σ_k (−λt²)^k/(2k)!, S = t Σ_k (−λt²)^k/(2k+1)!. Where |λ| t² < 1 they are evaluated by
// that series (13 terms, truncation < 1e-23 relative), so values and Jets (derivatives in ζ and ω
// through λ) are finite and smooth through ζ = 1, where √λ and its derivative are not; elsewhere by
// the closed forms, the overdamped one as (e^{−r_s t} ± e^{−r_f t})/2 with the two real rates
// r_f = ζω + √−λ and r_s = ω²/r_f (no cosh overflow, no cancellation at large ζ). For ζ < 1 this is
// the classic y = y0 e^{−ζωt} cos(ω_d t + φ) + offset with ω_d = √λ, x0 = y0 cos φ and
// v0 + ζω x0 = −ω_d y0 sin φ (derived below).
//
// Variables:  t  time                      [s]      (input)
//             y  displacement or signal    any unit (output; converted to its coherent SI unit: mm → m, mV → V)
// Parameters (order of the block):
//   0  x0      displacement at t = 0 relative to the offset, y(0) − offset  [unit of y]  unbounded (either sign)
//   1  zeta    damping ratio ζ             [1]          bounds [0, 50]
//   2  omega   undamped natural frequency  [rad/s]      bounds (0, ∞)
//   3  v0      velocity dy/dt at t = 0     [unit of y/s]  unbounded (either sign)
//   4  offset  sensor zero, the rest level [unit of y]  unbounded
// A release from rest at X (relative to the rest level) is x0 = X, v0 = 0, at every ζ.
// Why ζ ≤ 50: the model covers ζ ≥ 1 continuously (a structure damped past critical, e.g. a pendulum
// in oil), so the bound must not stop a real record at critical damping. Far past critical, though, the
// record determines only the two real rates r_s ≈ ω/(2ζ) and r_f ≈ 2ζω (ω² = r_s r_f, 2ζω = r_s + r_f);
// at ζ = 50 they are 1e4 apart, so the fast one is over within 1e-4 of the slow decay time: beyond
// that the fast exponential is a step at t = 0 that a sampled record cannot resolve, and ζ and ω
// become a single combination ω/(2ζ). 50 keeps the parameterisation identifiable on any record that
// resolves both rates and keeps the exponentials in range; a record that needs more is a single
// exponential, not a damped oscillator.
// Constants: none required. Optional beam geometry enables the derived quantities of the 000 paper
// (§III-B, eqs. 11, 18, 19), all in SI:
//   L [m] beam length, W [m] beam width, h [m] HALF thickness (I = W (2h)³ / 12),
//   rho [kg/m^3] fluid density, Gamma1_re [1] real part of the hydrodynamic function Γ1 at ω1,
//   and the beam's own mass as mu_m [kg/m] (per length) or rho_beam [kg/m^3] (μ_m = ρ_beam W 2h);
//   alternatively mu_v [kg/m] (the virtual mass per length) directly.
// Derived, in this order (the delta method matches them by position: the regime-dependent ones come
// last so that the list before them does not change with ζ):
//   always: f_n = ω/2π [Hz], Q = 1/(2ζ) [1];
//   with geometry: m_d = ρ π W²/4, μ_v = μ_m + m_d Re Γ1, C_v = 2 μ_v ω ζ (eq. 19),
//     Y = μ_v ω² L⁴ / (C1⁴ I) with C1 = 1.8751 (eq. 18);
//   ζ < 1: damped period T_d = 2π/ω_d [s], amplitude y0 = √(x0² + ((v0 + ζωx0)/ω_d)²) [unit of y] and
//     phase φ = atan2(−(v0 + ζωx0)/ω_d, x0) [rad] in (−π, π] (so y = y0 e^{−ζωt} cos(ω_d t + φ) + offset);
//   ζ ≥ 1: the decay rates r_s = ω (ζ − √(ζ²−1)) and r_f = ω (ζ + √(ζ²−1)) [1/s] (equal, ω, at ζ = 1).
//
// Initial guess: the frequency from the periodogram peak (uniform sampling) or zero crossings, then a
// variable-projection grid over decay rate and frequency (signal_estimates.h); beside it a grid over
// the two real rates of a critically or overdamped response (estimate_overdamped); the one with the
// smaller residual wins, converted to x0, v0 at t = 0. Real ring-downs and overdamped releases then
// converge without hand-tuned starts.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include <ceres/jet.h>

#include "fitbench/constants.h"
#include "fitbench/models/model.h"
#include "fitbench/models/signal_estimates.h"
#include "fitbench/models/sin_cos.h"

namespace fitbench::models {

// First root of the clamped-free beam frequency equation cos C cosh C = −1.
inline constexpr double kClampedFreeC1 = 1.8751;

// Upper bound of decay's zeta (see the header comment).
inline constexpr double kDecayZetaMax = 50.0;

// a_j = (j+1)/(2j+3)!, j = 0..12: the series of ∂S/∂λ = −t³ Σ_j a_j (−λt²)^j used where |λ|t² < 1
// (a_13 < 1e-28 a_0). Built by a_{j+1} = a_j (j+2) / ((j+1)(2j+4)(2j+5)), a_0 = 1/6.
inline constexpr std::array<double, 13> kDecaySLambdaSeries = [] {
  std::array<double, 13> a{};
  a[0] = 1.0 / 6.0;
  for (std::size_t j = 0; j + 1 < a.size(); ++j) {
    const double k = static_cast<double>(j);
    a[j + 1] = a[j] * (k + 2.0) / ((k + 1.0) * (2.0 * k + 4.0) * (2.0 * k + 5.0));
  }
  return a;
}();

struct Decay {
  static constexpr int kNumParameters = 5;

  double t_s;  // observed time
  double y;    // observed displacement / signal, SI unit of the y column

  template <typename T>
  bool operator()(const T* const p, T* residual) const {
    const T& x0 = p[0];
    const T& zeta = p[1];
    const T& omega = p[2];
    const T& v0 = p[3];
    const T& offset = p[4];
    const T sigma = zeta * omega;
    T ec, es;
    basis(sigma, omega * omega * ((1.0 - zeta) * (1.0 + zeta)), omega, t_s, &ec, &es);
    residual[0] = offset + x0 * ec + (v0 + sigma * x0) * es - y;
    return true;
  }

  // The same residual and its Jacobian row (∂r/∂p in the block's order) in closed form, for the
  // batch residual block (BatchCost uses it instead of Jets: about 5× less work per row). The
  // residual is operator()'s to the bit; the conformance test checks the row against the Jets.
  // With b = v0 + σ x0 and the basis as functions of σ and λ:
  //   ∂ec/∂σ = −t ec,  ∂es/∂σ = −t es,  ∂ec/∂λ = −t es/2,  ∂es/∂λ = e^{−σt} ∂S/∂λ = (t ec − es)/(2λ)
  // (C and S entire in λ with ∂C/∂λ = −tS/2, ∂S/∂λ = (tC − S)/(2λ)); where |λ| t² < 1 the last is
  // −e^{−σt} t³ Σ_j a_j (−λt²)^j (kDecaySLambdaSeries: no division by a small λ); then σ = ζω,
  // λ = ω²(1 − ζ²) by the chain rule.
  bool residual_and_jacobian(const double* p, double* residual, double* jacobian) const {
    const double x0 = p[0], zeta = p[1], omega = p[2], v0 = p[3], offset = p[4];
    const double sigma = zeta * omega;
    const double lambda = omega * omega * ((1.0 - zeta) * (1.0 + zeta));
    double ec = 0.0, es = 0.0;
    basis(sigma, lambda, omega, t_s, &ec, &es);
    const double b = v0 + sigma * x0;
    *residual = offset + x0 * ec + b * es - y;
    const double u = lambda * (t_s * t_s);
    double es_lambda = 0.0;
    if (std::abs(u) < 1.0) {
      double d = 0.0;  // Σ_j a_j (−u)^j by Horner
      for (std::size_t j = kDecaySLambdaSeries.size(); j-- > 0;) d = kDecaySLambdaSeries[j] - u * d;
      es_lambda = -std::exp(-sigma * t_s) * (t_s * t_s * t_s) * d;
    } else {
      es_lambda = (t_s * ec - es) / (2.0 * lambda);
    }
    const double d_sigma = x0 * es - t_s * (x0 * ec + b * es);
    const double d_lambda = b * es_lambda - 0.5 * t_s * x0 * es;
    jacobian[0] = ec + sigma * es;
    jacobian[1] = omega * d_sigma - 2.0 * zeta * omega * omega * d_lambda;
    jacobian[2] = zeta * d_sigma + 2.0 * omega * ((1.0 - zeta) * (1.0 + zeta)) * d_lambda;
    jacobian[3] = es;
    jacobian[4] = 1.0;
    return true;
  }

  // The two free responses at time t, damping included: *ec = e^{−σt} C(t), *es = e^{−σt} S(t), with
  // σ = ζω, λ = ω² − σ² = ω²(1 − ζ²) (the caller passes it, computed as ω²(1 − ζ)(1 + ζ)) and C, S
  // the entire functions of the header (C(0) = 1, S(0) = 0, S' = C, C' = −λ S). Effects use it too
  // (the unit rest-start response is ec + σ es). Values do not depend on whether T carries
  // derivatives (the branch is chosen on the scalar part; divisions are multiplications by a
  // reciprocal, as Jets do them).
  template <typename T, typename R>
  static void basis(const T& sigma, const T& lambda, const T& omega, const R& t, T* ec, T* es) {
    using std::cos;
    using std::exp;
    using std::sin;
    using std::sqrt;
    const T u = lambda * (t * t);
    const double us = scalar(u);
    if (std::abs(us) < 1.0) {
      // Horner in −u: C = Σ_{k≤12} (−u)^k/(2k)!, S/t = Σ_{k≤12} (−u)^k/(2k+1)!.
      constexpr int kTerms = 12;
      T c = T(1.0), s = T(1.0);
      for (int k = kTerms; k >= 1; --k) {
        c = 1.0 - u * (1.0 / ((2.0 * k - 1.0) * (2.0 * k))) * c;
        s = 1.0 - u * (1.0 / ((2.0 * k) * (2.0 * k + 1.0))) * s;
      }
      const T e = exp(-sigma * t);
      *ec = e * c;
      *es = e * (t * s);
      return;
    }
    if (scalar(lambda) > 0.0) {
      const T w = sqrt(lambda);
      const T e = exp(-sigma * t);
      T s, c;
      sin_cos(w * t, &s, &c);  // the bits of sin and cos, in one call (sin_cos.h)
      *ec = e * c;
      *es = e * s * (1.0 / w);
      return;
    }
    const T kappa = sqrt(-lambda);
    const T fast = sigma + kappa;
    const T slow = omega * omega * (1.0 / fast);  // σ − κ without cancellation (σ² − κ² = ω²)
    const T e_slow = exp(-slow * t), e_fast = exp(-fast * t);
    *ec = 0.5 * (e_slow + e_fast);
    *es = (e_slow - e_fast) * (0.5 / kappa);
  }

  static ModelSpec spec() {
    ModelSpec s;
    s.name = "decay";
    s.title = "Free-vibration decay (damped first mode: under-, critically or overdamped)";
    s.equation =
        "y = offset + exp(-zeta omega t) [x0 C(t) + (v0 + zeta omega x0) S(t)], lambda = omega^2 (1 - zeta^2), "
        "C = cos(sqrt(lambda) t), S = sin(sqrt(lambda) t)/sqrt(lambda) (cosh, sinh for lambda < 0; 1, t at "
        "lambda = 0)";
    s.reference = "000 sec. IV-B (eq. 53) as an initial-value problem, eqs. 11, 18, 19 for derived quantities";
    s.inputs = {{"t", "s", "time"}};
    s.output = {"y", "", "displacement or sensor signal (any unit)"};
    s.time_series = true;
    s.parameters = {{"x0", "{y}", 1.0, -kInf, kInf, "displacement at t = 0 relative to the offset, y(0) - offset"},
                    {"zeta", "1", 0.05, 0.0, kDecayZetaMax, "damping ratio"},
                    {"omega", "rad/s", 1.0, 0.0, kInf, "undamped natural angular frequency"},
                    {"v0", "{y}/s", 0.0, -kInf, kInf, "velocity dy/dt at t = 0"},
                    {"offset", "{y}", 0.0, -kInf, kInf, "sensor offset (rest level)"}};
    s.constants = {{"L", "m", false, "beam length"},
                   {"W", "m", false, "beam width"},
                   {"h", "m", false, "beam half thickness"},
                   {"rho", "kg/m^3", false, "fluid density"},
                   {"Gamma1_re", "1", false, "real part of the hydrodynamic function at omega"},
                   {"mu_m", "kg/m", false, "beam mass per unit length"},
                   {"rho_beam", "kg/m^3", false, "beam density"},
                   {"mu_v", "kg/m", false, "virtual mass per length (beam + added fluid)"}};
    // 000 §IV-B: IPMC in water, ω1 = 54 rad/s, ζ1 = 0.14; a tap of about 1 mm at the tip: the damped
    // cosine of amplitude 1 mm and phase 0 at t = 0, i.e. x0 = 1 mm, v0 = −ζω x0 = −7.56 mm/s.
    s.parameters[4].output_level = true;  // the rest level lies within the record
    // x0, v0 and the offset describe this record (how it was started, where the sensor sits), not the beam.
    s.parameters[0].record_property = s.parameters[3].record_property = s.parameters[4].record_property = true;
    s.example.parameters = {1.0e-3, 0.14, 54.0, -0.14 * 54.0 * 1.0e-3, 0.0};
    s.example.input_min = 0.0;
    s.example.input_max = 0.6;
    s.example.points = 600;
    s.example.output_unit = "m";
    return s;
  }

  static Decay observation(const Observations& data, std::size_t i) {
    return Decay{data.variable("t")[i], data.variable("y")[i]};
  }

  static std::vector<double> initial_guess(const Observations& data) {
    const auto& t = data.variable("t");
    const auto& y = data.variable("y");
    const DampedCosineEstimate e = estimate_damped_cosine(t, y);
    const OverdampedEstimate o = estimate_overdamped(t, y);
    const double t0 = t.empty() ? 0.0 : t.front();
    if (o.found && (!e.found || o.ssr < e.ssr)) {
      // The estimate's state (x, v) at t0, carried back to t = 0 by the model's own solution.
      const double rs = o.rate_slow_1_s, rf = o.rate_fast_1_s;
      const double omega = std::sqrt(rs * rf);
      const double zeta = std::min(kDecayZetaMax, 0.5 * (rs + rf) / omega);
      const double sigma = zeta * omega, lambda = omega * omega * ((1.0 - zeta) * (1.0 + zeta));
      double ec = 1.0, es = 0.0;
      basis(sigma, lambda, omega, -t0, &ec, &es);
      const double x0 = o.x_t0 * ec + (o.v_t0 + sigma * o.x_t0) * es;
      const double v0 = o.v_t0 * ec - (sigma * o.v_t0 + omega * omega * o.x_t0) * es;
      return {x0, zeta, omega, v0, o.offset};
    }
    if (!e.found) return {};  // no oscillation and no decay: the caller reports it and uses the defaults
    const double omega = std::hypot(e.omega_d_rad_s, e.sigma_1_s);
    const double zeta = std::min(0.95, e.sigma_1_s / omega);
    // The estimate's damped cosine A e^{−σ(t−t0)} cos(ω_d (t−t0) + φ) at t = 0: amplitude A e^{σ t0},
    // phase φ − ω_d t0; its position and velocity there.
    const double a = e.amplitude * std::exp(e.sigma_1_s * t0), phase = e.phase_rad - e.omega_d_rad_s * t0;
    const double x0 = a * std::cos(phase);
    const double v0 = -a * (e.sigma_1_s * std::cos(phase) + e.omega_d_rad_s * std::sin(phase));
    return {x0, zeta, omega, v0, e.offset};
  }

  static std::vector<DerivedValue> derived(const std::vector<double>& p, const Observations& data) {
    const double x0 = p[0], zeta = p[1], omega = p[2], v0 = p[3];
    std::vector<DerivedValue> out = {{"f_n", omega / (2 * kPi), "Hz", "undamped natural frequency omega/2pi"},
                                     {"Q", 1.0 / (2 * zeta), "1", "quality factor 1/(2 zeta)"}};
    const auto has = [&](const char* n) { return data.has_constant(n); };
    const auto c = [&](const char* n) { return data.constant(n); };
    double mu_v = 0.0;
    if (has("mu_v")) {
      mu_v = c("mu_v");
    } else if (has("W") && has("rho") && has("Gamma1_re") && (has("mu_m") || (has("rho_beam") && has("h")))) {
      const double m_d = c("rho") * kPi * c("W") * c("W") / 4.0;
      const double mu_m = has("mu_m") ? c("mu_m") : c("rho_beam") * c("W") * 2.0 * c("h");
      mu_v = mu_m + m_d * c("Gamma1_re");
      out.push_back({"m_d", m_d, "kg/m", "added fluid mass per length rho pi W^2/4 (000 eq. 11)"});
      out.push_back({"mu_v", mu_v, "kg/m", "virtual mass per length mu_m + m_d Re Gamma1 (000 eq. 11)"});
    }
    if (mu_v > 0.0) {
      out.push_back({"C_v", 2.0 * mu_v * omega * zeta, "kg/(m.s)",
                     "viscous damping coefficient 2 mu_v omega zeta (000 eq. 19)"});
      if (has("L") && has("W") && has("h")) {
        const double I = c("W") * std::pow(2.0 * c("h"), 3) / 12.0;
        const double L = c("L");
        out.push_back({"Y", mu_v * omega * omega * std::pow(L, 4) / (std::pow(kClampedFreeC1, 4) * I), "Pa",
                       "Young's modulus implied by omega (000 eq. 18, I = W (2h)^3/12)"});
      }
    }
    const auto unit = data.units.find("y");
    const std::string yu = unit != data.units.end() ? unit->second : "{y}";
    if (zeta < 1.0) {
      const double omega_d = omega * std::sqrt((1.0 - zeta) * (1.0 + zeta));
      const double q = (v0 + zeta * omega * x0) / omega_d;  // −y0 sin φ
      out.push_back({"T_d", 2 * kPi / omega_d, "s", "damped period 2 pi/(omega sqrt(1 - zeta^2))", true});
      out.push_back({"y0", std::hypot(x0, q), yu, "amplitude at t = 0 of y = y0 exp(-zeta omega t) cos(omega_d t + phi)"});
      out.push_back({"phi", std::atan2(-q, x0), "rad", "phase at t = 0, x0 = y0 cos phi, in (-pi, pi]"});
    } else {
      const double root = std::sqrt((zeta - 1.0) * (zeta + 1.0));
      out.push_back({"rate_slow", omega / (zeta + root), "1/s", "slower decay rate omega (zeta - sqrt(zeta^2 - 1))"});
      out.push_back({"rate_fast", omega * (zeta + root), "1/s", "faster decay rate omega (zeta + sqrt(zeta^2 - 1))"});
    }
    return out;
  }

  static double scalar(double x) { return x; }
  template <int N>
  static double scalar(const ceres::Jet<double, N>& x) { return x.a; }
};

}  // namespace fitbench::models
