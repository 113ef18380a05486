#pragma once
// Model `decay`: free vibration of a lightly damped first mode (a tapped cantilever, a pendulum).
//
//     y(t) = y0 e^{−ζ ω t} cos(ω √(1−ζ²) t + φ) + offset        (000 §IV-B, eq. 53 plus a sensor offset)
//
// Variables:  t  time                      [s]      (input)
//             y  displacement or signal    any unit (output; converted to its coherent SI unit: mm → m, mV → V)
// Parameters (order of the block):
//   0  y0      amplitude at t = 0          [unit of y]  bounds [0, ∞)   (the sign lives in φ)
//   1  zeta    damping ratio ζ             [1]          bounds [0, 0.999] (underdamped: the model needs √(1−ζ²))
//   2  omega   undamped natural frequency  [rad/s]      bounds (0, ∞)
//   3  phi     phase at t = 0              [rad]        unbounded; reported wrapped into (−π, π]
//   4  offset  sensor zero                 [unit of y]  unbounded
// Constants: none required. Optional beam geometry enables the derived quantities of the 000 paper
// (§III-B, eqs. 11, 18, 19), all in SI:
//   L [m] beam length, W [m] beam width, h [m] HALF thickness (I = W (2h)³ / 12),
//   rho [kg/m^3] fluid density, Gamma1_re [1] real part of the hydrodynamic function Γ1 at ω1,
//   and the beam's own mass as mu_m [kg/m] (per length) or rho_beam [kg/m^3] (μ_m = ρ_beam W 2h);
//   alternatively mu_v [kg/m] (the virtual mass per length) directly.
// Derived (always): f_n = ω/2π [Hz], damped period T_d = 2π/(ω√(1−ζ²)) [s], Q = 1/(2ζ) [1].
// Derived (with geometry): m_d = ρ π W²/4, μ_v = μ_m + m_d Re Γ1, C_v = 2 μ_v ω ζ (eq. 19),
//   Y = μ_v ω² L⁴ / (C1⁴ I) with C1 = 1.8751 (eq. 18).
//
// Initial guess: the frequency from the periodogram peak (uniform sampling) or zero crossings, then a
// variable-projection grid over decay rate and frequency (signal_estimates.h), so real ring-downs
// converge without hand-tuned starts.
#include <cmath>
#include <cstddef>
#include <vector>

#include "fitbench/models/model.h"
#include "fitbench/models/signal_estimates.h"

namespace fitbench::models {

// First root of the clamped-free beam frequency equation cos C cosh C = −1.
inline constexpr double kClampedFreeC1 = 1.8751;

struct Decay {
  static constexpr int kNumParameters = 5;

  double t_s;  // observed time
  double y;    // observed displacement / signal, SI unit of the y column

  template <typename T>
  bool operator()(const T* const p, T* residual) const {
    const T& y0 = p[0];
    const T& zeta = p[1];
    const T& omega = p[2];
    const T& phi = p[3];
    const T& offset = p[4];
    using std::cos;
    using std::exp;
    using std::sqrt;
    const T omega_d = omega * sqrt(1.0 - zeta * zeta);
    residual[0] = y0 * exp(-zeta * omega * t_s) * cos(omega_d * t_s + phi) + offset - y;
    return true;
  }

  static ModelSpec spec() {
    ModelSpec s;
    s.name = "decay";
    s.title = "Free-vibration decay (damped first mode)";
    s.equation = "y = y0 exp(-zeta omega t) cos(omega sqrt(1-zeta^2) t + phi) + offset";
    s.reference = "000 sec. IV-B (eq. 53), eqs. 11, 18, 19 for derived quantities";
    s.inputs = {{"t", "s", "time"}};
    s.output = {"y", "", "displacement or sensor signal (any unit)"};
    s.time_series = true;
    s.parameters = {{"y0", "{y}", 1.0, 0.0, kInf, "amplitude at t = 0"},
                    {"zeta", "1", 0.05, 0.0, 0.999, "damping ratio"},
                    {"omega", "rad/s", 1.0, 0.0, kInf, "undamped natural angular frequency"},
                    {"phi", "rad", 0.0, -kInf, kInf, "phase at t = 0"},
                    {"offset", "{y}", 0.0, -kInf, kInf, "sensor offset"}};
    s.constants = {{"L", "m", false, "beam length"},
                   {"W", "m", false, "beam width"},
                   {"h", "m", false, "beam half thickness"},
                   {"rho", "kg/m^3", false, "fluid density"},
                   {"Gamma1_re", "1", false, "real part of the hydrodynamic function at omega"},
                   {"mu_m", "kg/m", false, "beam mass per unit length"},
                   {"rho_beam", "kg/m^3", false, "beam density"},
                   {"mu_v", "kg/m", false, "virtual mass per unit length (beam + added fluid)"}};
    // 000 §IV-B: IPMC in water, ω1 = 54 rad/s, ζ1 = 0.14; a tap of about 1 mm at the tip.
    s.example.parameters = {1.0e-3, 0.14, 54.0, 0.0, 0.0};
    s.example.input_min = 0.0;
    s.example.input_max = 0.6;
    s.example.points = 600;
    s.example.output_unit = "m";
    return s;
  }

  static Decay observation(const Observations& data, std::size_t i) {
    return Decay{data.variable("t")[i], data.variable("y")[i]};
  }

  // Wraps φ into (−π, π]; the prediction is unchanged.
  static void canonicalize(std::vector<double>& p) {
    constexpr double kTwoPi = 6.283185307179586476925;
    p[3] = std::remainder(p[3], kTwoPi);
    if (p[3] <= -kTwoPi / 2) p[3] += kTwoPi;
  }

  static std::vector<double> initial_guess(const Observations& data) {
    const auto& t = data.variable("t");
    const auto& y = data.variable("y");
    const DampedCosineEstimate e = estimate_damped_cosine(t, y);
    if (!e.found) return {};  // no oscillation: the caller reports it and uses the defaults
    const double omega = std::hypot(e.omega_d_rad_s, e.sigma_1_s);
    const double zeta = std::min(0.95, e.sigma_1_s / omega);
    const double t0 = t.front();
    std::vector<double> p = {e.amplitude * std::exp(e.sigma_1_s * t0), zeta, omega,
                             e.phase_rad - e.omega_d_rad_s * t0, e.offset};
    canonicalize(p);
    return p;
  }

  static std::vector<DerivedValue> derived(const std::vector<double>& p, const Observations& data) {
    constexpr double kPi = 3.14159265358979323846;
    const double zeta = p[1], omega = p[2];
    std::vector<DerivedValue> out = {
        {"f_n", omega / (2 * kPi), "Hz", "undamped natural frequency omega/2pi"},
        {"T_d", 2 * kPi / (omega * std::sqrt(1 - zeta * zeta)), "s", "damped period"},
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
    return out;
  }
};

}  // namespace fitbench::models
