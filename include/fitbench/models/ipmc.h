#pragma once
// Model `ipmc`: frequency response of an IPMC beam actuator in water, tip displacement per volt
// (000 §III-B–C, eqs. 14–31 with the corrections of notes/models.md §4; the physics is in
// ipmc_physics.h, the Bode data layout and residuals in bode.h).
//
//     H1(L, jω) = φ1(L) f1(jω) Q1(jω),   f1 = (1/(μ_v L)) ∫_0^L M(z, jω)/V φ1''(z) dz,
//     Q1 = 1/(s² + 2 ζ1 ω1 s + ω1²),    M/V from the electrical dynamics with distributed
//     surface resistance (K, γ, θ, B of 000 eq. 21, corrected).
//
// Variables:  f          drive frequency                     [Hz]   (input)
//             mag, phase |H| [m/V] (or dB(m/V)) and ∠H [rad] (channels of the output H, bode.h)
// Parameters (order of the block; "fixed" ones are held at their value unless the card frees them):
//   0  kappa_e  effective dielectric constant κe      [F/m]    default 2.48e-5 (000 Table III)  free, > 0
//   1  alpha0   electromechanical coupling α0         [J/C]    default 0.08                    free, > 0
//   2  r2       electrode resistance, thickness dir.  [ohm.m]  default 0.04                    free, ≥ 0
//   3  d        ionic diffusivity                     [m^2/s]  default 5.39e-9                 fixed, > 0
//   4  r1       electrode resistance per length       [ohm/m]  default 210                     fixed, ≥ 0
//   5  R_p      through-polymer resistance            [ohm.m]  default 38                      fixed, > 0
//   6  omega1   first natural frequency in the fluid  [rad/s]  default 54 (000 §IV-B)          fixed, > 0
//   7  zeta1    first-mode damping ratio in the fluid [1]      default 0.14                    fixed, [0, 1)
// ω1 and ζ1 are what a free-vibration (`decay`) fit of the same beam in the same fluid identifies:
// `fitbench fit --from fits/<decay>.json` copies them in as fixed values.
// Polarity: α0 > 0 means the response is in phase with the voltage at low frequency; wire the
// measurement that way (or subtract 180° from the phases) rather than letting α0 change sign.
//
// Constants (card `constants`, SI after conversion):
//   L [m] beam length, W [m] width, h [m] HALF thickness, T [K] temperature, C_minus [mol/m^3] anion
//   concentration; and the virtual mass per length EITHER directly as mu_v [kg/m] (000 Table II:
//   0.2 kg/m) OR from the beam's own mass mu_m [kg/m] and the fluid rho [kg/m^3], eta [Pa.s]:
//   μ_v = μ_m + m_d Re Γ1(ω1), m_d = ρ π W²/4, with Γ1 Sader's hydrodynamic function of the beam at
//   ω1 (hydrodynamics.h; 000 eq. 11). Γ1 then follows ω1 when ω1 is free.
//   Missing both, giving both mu_v and mu_m (ambiguous: which mass?), or a Reynolds number ρ W² ω1/(4η)
//   outside Sader's fit, is an InputError naming the constants (the last raised when the residual is
//   first evaluated).
// Physical constants F and R are CODATA values (ipmc_physics.h).
//
// Initial guess: the table's defaults, with α0 scaled so the model's magnitude matches the data's
// at the lowest measured frequency (the response is proportional to α0).
// Identifiability. With d, r1, R_p fixed, a displacement Bode determines two combinations well:
// the low-frequency gain ∝ α0 κe γ0 ∝ α0 √κe (γ0 = h √(K/d), K ∝ 1/κe) and the roll-off through
// r2 θ ∝ r2 √κe; κe itself enters only through the distributed-resistance term r1 θ/(1 + r2 θ) and
// the rate K, weakly in a 0.05–10 Hz band: expect |correlations| near 0.9997 among kappa_e,
// alpha0, r2 and wide intervals, and read the two combinations (derived, below) for what the data
// fix. Fixing κe from an impedance measurement removes the degeneracy.
// Derived: alpha0_sqrt_kappa_e and r2_sqrt_kappa_e (the two combinations above), the low-frequency
// moment per volt M0 [N.m/V], the static tip displacement per volt
// H1(0) [m/V], the electrical rate K [1/s], and the −3 dB cutoff frequency of |H1| [Hz] (the lowest
// frequency at which |H1| falls to |H1(0)|/√2; 000 §IV-B reports about 8.6 Hz).
#include <cmath>
#include <cstddef>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <ceres/jet.h>

#include "fitbench/errors.h"
#include "fitbench/models/bode.h"
#include "fitbench/models/hydrodynamics.h"
#include "fitbench/models/ipmc_physics.h"
#include "fitbench/models/model.h"

namespace fitbench::models {

namespace ipmc_detail {

// The beam's constants from a card (see the header comment). Throws InputError when μ_v has no source.
struct BeamConstants {
  ipmc::BeamGeometry geometry;
  double T_K = 0.0, C_minus = 0.0;
  double mu_v = 0.0;                         // > 0: given directly
  double mu_m = 0.0, rho = 0.0, eta = 0.0;   // else μ_v = μ_m + m_d Re Γ1(ω1)

  static BeamConstants from(const Observations& data) {
    BeamConstants c;
    c.geometry = {data.constant("L"), data.constant("W"), data.constant("h")};
    c.T_K = data.constant("T");
    c.C_minus = data.constant("C_minus");
    if (data.has_constant("mu_v") && data.has_constant("mu_m")) {
      throw InputError("constants.mu_m", "both mu_v and mu_m are given: give the virtual mass per length mu_v "
                                         "[kg/m] directly, or the beam's own mass mu_m [kg/m] with rho and eta, not "
                                         "both (fitbench synth: its example gives mu_v; pass mu_v instead)");
    }
    if (data.has_constant("mu_v")) {
      c.mu_v = data.constant("mu_v");
    } else if (data.has_constant("mu_m") && data.has_constant("rho") && data.has_constant("eta")) {
      c.mu_m = data.constant("mu_m");
      c.rho = data.constant("rho");
      c.eta = data.constant("eta");
    } else {
      throw InputError("constants", "the virtual mass per length has no source: give mu_v [kg/m], or mu_m [kg/m] "
                                    "with rho [kg/m^3] and eta [Pa.s] (then mu_v = mu_m + m_d Re Gamma1(omega1))");
    }
    return c;
  }

  // Whether μ_v is defined at ω1 and at the central difference's two points beside it: given
  // directly, or the beam's Reynolds number there inside Sader's range [kSaderReynoldsMin,
  // kSaderReynoldsMax] (hydrodynamics.h; it is not extrapolated, and throws there). A precondition of
  // virtual_mass: the residuals check it first (in_domain) and fail the step outside it, since
  // nothing may throw inside a residual (ω1 above about 178 rad/s for W = 15 mm in water).
  bool virtual_mass_defined(double omega1_rad_s) const {
    if (mu_v > 0.0) return true;
    for (double w : {omega1_rad_s * (1.0 - kVirtualMassStep), omega1_rad_s * (1.0 + kVirtualMassStep)}) {
      if (!(w > 0.0) || !std::isfinite(w)) return false;
      const double re = rho * geometry.W_m * geometry.W_m * w / (4.0 * eta);
      if (!(re >= hydrodynamics::kSaderReynoldsMin && re <= hydrodynamics::kSaderReynoldsMax)) return false;
    }
    return true;
  }
  static constexpr double kVirtualMassStep = 1e-6;  // relative step of the central difference below

  // Re Γ1(ω) of the beam, by hydrodynamics.h (throws outside its range: check virtual_mass_defined).
  double gamma1_real(double omega_rad_s) const {
    const double re = hydrodynamics::beam_reynolds_number(geometry.W_m, omega_rad_s, rho, eta);
    return hydrodynamics::hydrodynamic_function_rectangular(re).real();
  }
  // μ_v at ω1 [kg/m]; for a Jet, the derivative of Re Γ1 by a central difference (relative step
  // 1e-6; Γ1 is smooth in ω, so the derivative is good to ~1e-9 relative).
  double virtual_mass(double omega1) const {
    if (mu_v > 0.0) return mu_v;
    return mu_m + added_mass_per_length() * gamma1_real(omega1);
  }
  template <int N>
  ceres::Jet<double, N> virtual_mass(const ceres::Jet<double, N>& omega1) const {
    if (mu_v > 0.0) return ceres::Jet<double, N>(mu_v);
    const double w = omega1.a, h = kVirtualMassStep * w;
    const double slope = (gamma1_real(w + h) - gamma1_real(w - h)) / (2 * h);
    ceres::Jet<double, N> out(virtual_mass(w));
    out.v = added_mass_per_length() * slope * omega1.v;
    return out;
  }
  double added_mass_per_length() const { return rho * ipmc::kPi * geometry.W_m * geometry.W_m / 4.0; }
};

// Whether parameters 0–7 are inside the physics' domain (ipmc_physics.h's preconditions: κe, α0, r2,
// d, r1, R_p > 0, ω1 > 0, ζ1 ≥ 0) and μ_v is defined at ω1. A solver's step onto a bound (0) or past
// it is outside: the response is then undefined_response (NaN), the residual returns false and the
// step is rejected; ipmc_physics.h is never called outside its preconditions.
template <typename T>
bool in_domain(const T* p, const BeamConstants& c) {
  for (int k = 0; k < 7; ++k) {
    if (!(value_of(p[k]) > 0.0)) return false;
  }
  return value_of(p[7]) >= 0.0 && c.virtual_mass_defined(value_of(p[6]));
}

template <typename T>
ipmc::TipResponse<T> undefined_response() {
  const T nan(std::numeric_limits<double>::quiet_NaN());
  return {Complex<T>{nan, nan}, Complex<T>{nan, nan}};
}

template <typename T>
ipmc::Electrical<T> electrical(const T* p, const BeamConstants& c) {
  return {p[0], p[1], p[4], p[2], p[5], p[3], c.T_K, c.C_minus};
}

// 000 Table III (kappa_e, alpha0, r2, d, r1, R_p) and sec. IV-B (omega1, zeta1), in block order
// 0–7 and SI: the one home of these numbers (defaults, examples, the simulated Bode scenarios).
inline const std::vector<double>& table3_parameters() {
  static const std::vector<double> p = {2.48e-5, 0.08, 0.04, 5.39e-9, 210.0, 38.0, 54.0, 0.14};
  return p;
}

// The parameters shared by `ipmc` and `ipmc_fin`, in block order 0–7 (defaults: table3_parameters).
inline std::vector<ParameterSpec> actuator_parameters() {
  const std::vector<double>& v = table3_parameters();
  std::vector<ParameterSpec> p = {
      {"kappa_e", "F/m", v[0], 0.0, kInf, "effective dielectric constant"},
      {"alpha0", "J/C", v[1], 0.0, kInf, "electromechanical coupling constant"},
      {"r2", "ohm.m", v[2], 0.0, kInf, "electrode resistance, thickness direction"},
      {"d", "m^2/s", v[3], 0.0, kInf, "ionic diffusivity"},
      {"r1", "ohm/m", v[4], 0.0, kInf, "electrode resistance per length, length direction"},
      {"R_p", "ohm.m", v[5], 0.0, kInf, "through-polymer resistance"},
      {"omega1", "rad/s", v[6], 0.0, kInf, "first natural frequency in the fluid (from a decay fit)"},
      {"zeta1", "1", v[7], 0.0, 0.999, "first-mode damping ratio in the fluid (from a decay fit)"}};
  for (std::size_t k = 3; k < p.size(); ++k) p[k].fixed = true;
  p[6].from_fit = "decay.omega";
  p[7].from_fit = "decay.zeta";
  return p;
}

inline std::vector<ConstantSpec> beam_constants() {
  return {{"L", "m", true, "IPMC beam length"},
          {"W", "m", true, "IPMC beam width"},
          {"h", "m", true, "IPMC HALF thickness (the beam is 2h thick)"},
          {"T", "K", true, "absolute temperature"},
          {"C_minus", "mol/m^3", true, "anion concentration"},
          {"mu_v", "kg/m", false, "virtual mass per length, beam + added fluid (or give mu_m, rho, eta)"},
          {"mu_m", "kg/m", false, "beam mass per length (with rho and eta: mu_v = mu_m + m_d Re Gamma1(omega1))"},
          {"rho", "kg/m^3", false, "fluid density"},
          {"eta", "Pa.s", false, "fluid dynamic viscosity"}};
}

// 000 Tables II–III: the IPMC-alone beam in water.
inline std::map<std::string, double> table_constants() {
  return {{"L", 0.023}, {"W", 0.015}, {"h", 115e-6}, {"T", 300.0}, {"C_minus", 1091.0}, {"mu_v", 0.2}};
}

// Frequency (Hz) at which |H(f)| first falls to |H(0)|/√2 (`dc` = |H(0)|), searched from f_lo on a
// log grid of 10 % steps to f_hi and bisected on log f to 2^-45 of a step; NaN when it does not
// fall that far below f_hi. A dip below the threshold and back within one 10 % step (an
// anti-resonance, or a resonance of damping ratio below ~5 % straddling the threshold) could be missed.
template <typename Response>
double cutoff_frequency_hz(const Response& magnitude_at_hz, double dc, double f_lo, double f_hi) {
  const double target = dc / std::sqrt(2.0);
  double prev = f_lo;
  for (double f = f_lo; f <= f_hi; f *= 1.1) {
    if (magnitude_at_hz(f) < target) {
      double a = prev, b = f;
      for (int i = 0; i < 45; ++i) {
        const double m = std::sqrt(a * b);
        (magnitude_at_hz(m) < target ? b : a) = m;
      }
      return std::sqrt(a * b);
    }
    prev = f;
  }
  return std::nan("");
}

}  // namespace ipmc_detail

struct Ipmc {
  static constexpr int kNumParameters = 8;

  double f_hz;
  int component;    // bode::kMagnitude or bode::kPhase
  double observed;  // |H| [m/V] or ∠H [rad]
  ipmc_detail::BeamConstants beam;

  template <typename T>
  ipmc::TipResponse<T> response(const T* p, double f) const {
    if (!ipmc_detail::in_domain(p, beam)) return ipmc_detail::undefined_response<T>();
    const ipmc::FirstMode<T> mode{p[6], p[7], beam.virtual_mass(p[6])};
    return ipmc::ipmc_tip_response(ipmc_detail::electrical(p, beam), beam.geometry, mode, 2.0 * ipmc::kPi * f);
  }

  template <typename T>
  bool operator()(const T* const p, T* residual) const {
    return bode::residual(response(p, f_hz).w_per_V, component, observed, residual);
  }

  static ModelSpec spec() {
    ModelSpec s;
    s.name = "ipmc";
    s.title = "IPMC actuator in water: Bode response of the tip displacement per volt";
    s.equation = "H1(L,jw) = phi1(L) f1(jw) Q1(jw), f1 = (1/(mu_v L)) int_0^L M(z,jw)/V phi1''(z) dz";
    s.reference = "000 sec. III-B-C, eqs. 14-31 (corrected: notes/models.md sec. 4)";
    bode::declare_bode_data(s, "at the IPMC tip");
    s.parameters = ipmc_detail::actuator_parameters();
    s.constants = ipmc_detail::beam_constants();
    s.example.parameters = ipmc_detail::table3_parameters();
    s.example.constants = ipmc_detail::table_constants();
    s.example.input_min = 0.05;
    s.example.input_max = 10.0;
    s.example.points = 30;
    return s;
  }

  static Ipmc observation(const Observations& data, std::size_t i) {
    return Ipmc{data.variable("f")[i], static_cast<int>(data.variable("component")[i]), data.variable("H")[i],
                ipmc_detail::BeamConstants::from(data)};
  }

  static std::vector<double> initial_guess(const Observations& data) {
    return scaled_coupling_guess<Ipmc>(data);
  }

  static std::vector<DerivedValue> derived(const std::vector<double>& p, const Observations& data) {
    const ipmc_detail::BeamConstants beam = ipmc_detail::BeamConstants::from(data);
    const Ipmc row{0.0, bode::kMagnitude, 1.0, beam};
    const auto magnitude = [&](double f) { return abs(row.response(p.data(), f).w_per_V); };
    const auto el = ipmc_detail::electrical(p.data(), beam);
    const double dc = magnitude(1e-4);
    const double root_kappa = std::sqrt(p[0]);
    return {{"alpha0_sqrt_kappa_e", p[1] * root_kappa, "(J/C)(F/m)^(1/2)",
             "alpha0 sqrt(kappa_e): what the low-frequency magnitude determines"},
            {"r2_sqrt_kappa_e", p[2] * root_kappa, "(ohm.m)(F/m)^(1/2)",
             "r2 sqrt(kappa_e): what the electrical roll-off r2 theta determines"},
            {"M0", ipmc::low_frequency_moment_per_volt(el, beam.geometry), "N.m/V", "low-frequency actuation moment per volt"},
            {"H1_static", dc, "m/V", "static tip displacement per volt (|H1| at 1e-4 Hz)"},
            {"K", ipmc::rate_K_1_s(el), "1/s", "electrical rate F^2 d C-/(kappa_e R T)"},
            {"f_cutoff", ipmc_detail::cutoff_frequency_hz(magnitude, dc, 1e-3, 1e3), "Hz",
             "-3 dB cutoff frequency of |H1|"}};
  }

  // The defaults with α0 scaled to match the magnitude at the lowest measured frequency (shared
  // with ipmc_fin). Empty when there is no magnitude row.
  template <typename M>
  static std::vector<double> scaled_coupling_guess(const Observations& data) {
    const auto& f = data.variable("f");
    const auto& component = data.variable("component");
    const auto& y = data.variable("H");
    std::size_t lowest = f.size();
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (component[i] == bode::kMagnitude && (lowest == f.size() || f[i] < f[lowest])) lowest = i;
    }
    if (lowest == f.size()) return {};
    std::vector<double> p;
    for (const auto& ps : M::spec().parameters) p.push_back(ps.default_initial);
    const M row = M::observation(data, lowest);
    const double model = abs(row.response(p.data(), f[lowest]).w_per_V);
    if (!(model > 0.0) || !std::isfinite(model)) return {};
    p[1] *= y[lowest] / model;
    return p;
  }
};

}  // namespace fitbench::models
