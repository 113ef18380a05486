#pragma once
// The hydrodynamic function of a long beam of rectangular cross section (width W, thickness ≪ W)
// oscillating transversely at angular frequency ω in a viscous fluid (Sader 1998, J. Appl. Phys. 84,
// 64; used as Γ1 in 000 eq. 9 and notes/models.md §4). SI throughout: W [m], ω [rad/s], ρ [kg/m³],
// η [Pa s]; Re and Γ are dimensionless.
//
//   Re      = ρ W² ω / (4 η)                          (the beam's oscillatory Reynolds number)
//   Γ_circ  = 1 + 4 K1(z) / (z K0(z)),   z = −i √(i Re) = √Re e^{−iπ/4}   (circular cylinder of
//             diameter W, exact; K0, K1 are the modified Bessel functions of the second kind)
//   Ω(Re)   = Ω_r + i Ω_i, Sader's rational fit in τ = log10 Re (coefficients in the .cc, as
//             notes/models.md §4 gives them)
//   Γ_rect  = Ω(Re) Γ_circ(Re)
//
// Convention. Sader's Γ is for the time dependence e^{−iωt}: the fluid force per unit length on the
// beam is F = (π/4) ρ W² ω² Γ(ω) w for a deflection amplitude w, i.e. an added mass per length
// m_d Re Γ and a viscous damping coefficient per length m_d ω Im Γ ≥ 0, with m_d = ρ π W²/4 (the
// mass of fluid in the circumscribed cylinder, 000 eq. 11). With the Laplace variable s = iω (time
// dependence e^{+iωt}, as in 000 eqs. 8 and 10) the same force is −m_d s² conj(Γ) w; writing Γ
// itself there turns the fluid damping negative.
//
// Large- and small-Re limits (asymptotic series of K0, K1, used by the tests as independent checks):
//   Γ_circ = 1 + 4/z + 2/z² − 1/(2 z³) + O(z⁻⁴) = 1 + 2√2 (1 + i)/√Re + 2i/Re + O(Re^{−3/2});
//   Γ_circ ≈ 1 + 4 / (z² (−ln(z/2) − γ_E))  for Re → 0 (γ_E = 0.5772…).
// As Re → ∞ the fit gives Ω → 1: the inviscid added mass of a thin plate equals m_d.
//
// Ranges and failures. Every function below throws fitbench::InputError (where = the function and
// argument, e.g. "hydrodynamic_function_rectangular(Re)") for a non-finite or out-of-range input and
// never extrapolates:
//   * W, ω, ρ, η must be finite and > 0.
//   * Γ_circ: kCircularReynoldsMin ≤ Re ≤ kCircularReynoldsMax, the Bessel domain below (|z| = √Re).
//   * Ω and Γ_rect: kSaderReynoldsMin ≤ Re ≤ kSaderReynoldsMax = [1e-6, 1e4], the range over which
//     Sader (1998) states the fit accurate to 0.1 % (quoted from that paper, which is not among the
//     seeds: not re-checked here). Above 1e4 the fit still tends to 1 but is unverified,
//     so it is refused rather than returned with a warning: a caller that wants an estimate there
//     must choose it (e.g. Γ_rect ≈ Γ_circ, the circle's boundary layer, or Ω ≈ 1).
//
// Bessel functions of complex argument (no Debian package provides them; Boost.Math, GSL and
// std::cyl_bessel_k are real-only). For Re z > 0,
//     e^{z} K_ν(z) = ∫_0^∞ exp(−z (cosh t − 1)) cosh(ν t) dt,
// an integrand analytic and doubly-exponentially decaying in the strip |Im t| < π/2 − |arg z|. The
// trapezoidal rule with step h is applied to it (Trefethen & Weideman, "The exponentially convergent
// trapezoidal rule", SIAM Review 56 (2014), Thm 5.1): with a = (π/2 − |arg z|)/2 (π/8 on the ray of
// Γ_circ) and  M = 2 e^{Re z} K_ν(|z| cos(|arg z| + a))  (real K_ν, std::cyl_bessel_k), which bounds
// ∫|f(x + iy)| dx over the strip |y| ≤ a because Re(z (cosh t − 1)) ≥ |z| (cosh x cos(|arg z| + |y|)
// − cos arg z), the error of the half-line sum is at most M / (e^{2πa/h} − 1). The step starts at
// h = 2πa/40 and is halved (reusing the nodes) until that bound, divided by the computed |e^z K_ν|,
// is ≤ 1e-16; the sum is truncated at the X where |z| cos(arg z) (cosh X − 1) = 50 + ν X, beyond which
// the terms add less than 1e-20 relative. On the domain below this takes at most 3 halvings and
// 200 nodes. What remains is rounding. Claimed relative error, |computed − exact| / |exact|:
// ≤ kBesselRelativeAccuracy (1e-14) for kBesselMinModulus ≤ |z| ≤ kBesselMaxModulus, |arg z| ≤ π/4;
// proven by tests/models/hydrodynamics_test.cc against scipy.special.kv (AMOS) at 54 points covering
// that domain (measured maximum 1.2e-15 for K0, K1 and Γ_circ). K itself is returned unscaled (down
// to ~1e-219 at |z| = 500); the *_scaled forms return e^{z} K_ν(z), which is what Γ_circ uses.
//
// Plain double complex for now; fitting through Ceres Jets would need the two functions templated.
#include <complex>

namespace fitbench::models::hydrodynamics {

// Water as 000 states it: ρ_w = 1000 kg/m³ (Table I) and ν = η/ρ = 1e-6 m²/s (§II), so η = 1.0e-3
// Pa s. (Water at 20 °C: 998.2 kg/m³, 1.002e-3 Pa s; at 000's T = 300 K: 996.5 kg/m³, 0.85e-3 Pa s.)
inline constexpr double kWaterDensity = 1000.0;   // [kg/m³]
inline constexpr double kWaterViscosity = 1.0e-3;  // [Pa s]

// Domain of bessel_k0/k1 and of their accuracy claim: kBesselMinModulus ≤ |z| ≤ kBesselMaxModulus,
// |arg z| ≤ kBesselMaxArgument (π/4, plus 1e-12 rad so that a rounded √Re e^{−iπ/4} qualifies).
inline constexpr double kBesselMinModulus = 1.0e-3;
inline constexpr double kBesselMaxModulus = 500.0;
inline constexpr double kBesselMaxArgument = 0.78539816339744830962 + 1.0e-12;  // [rad]
inline constexpr double kBesselRelativeAccuracy = 1.0e-14;

// Γ_circ's range: |z|² over the Bessel domain.
inline constexpr double kCircularReynoldsMin = kBesselMinModulus * kBesselMinModulus;  // 1e-6
inline constexpr double kCircularReynoldsMax = kBesselMaxModulus * kBesselMaxModulus;  // 2.5e5
// Sader's fit Ω (and Γ_rect): the range of Sader 1998's stated 0.1 % accuracy.
inline constexpr double kSaderReynoldsMin = 1.0e-6;
inline constexpr double kSaderReynoldsMax = 1.0e4;

// K0(z), K1(z) and e^{z} K0(z), e^{z} K1(z), to kBesselRelativeAccuracy on the domain above.
std::complex<double> bessel_k0(std::complex<double> z);
std::complex<double> bessel_k1(std::complex<double> z);
std::complex<double> bessel_k0_scaled(std::complex<double> z);
std::complex<double> bessel_k1_scaled(std::complex<double> z);

// Re = ρ W² ω / (4 η) [1] from W [m], ω [rad/s], ρ [kg/m³], η [Pa s] (each finite and > 0).
double beam_reynolds_number(double width_m, double omega_rad_s, double rho_kg_m3 = kWaterDensity,
                            double eta_pa_s = kWaterViscosity);

// Γ_circ(Re) for kCircularReynoldsMin ≤ Re ≤ kCircularReynoldsMax; relative error ≤
// 2 kBesselRelativeAccuracy (that of the ratio K1/K0; measured ≤ 1.2e-15).
std::complex<double> hydrodynamic_function_circular(double reynolds);

// Sader's correction Ω(Re) for kSaderReynoldsMin ≤ Re ≤ kSaderReynoldsMax (Ω(1) = 0.91324 − 0.024134i).
std::complex<double> sader_correction(double reynolds);

// Γ_rect(Re) = Ω(Re) Γ_circ(Re) for kSaderReynoldsMin ≤ Re ≤ kSaderReynoldsMax. The rounding error is
// that of Γ_circ; the model error is Sader's 0.1 %.
std::complex<double> hydrodynamic_function_rectangular(double reynolds);

// Everything `fitbench hydro` prints, for a beam of width W [m] at ω [rad/s] in a fluid ρ [kg/m³],
// η [Pa s]. Throws as beam_reynolds_number and hydrodynamic_function_rectangular do.
struct BeamHydrodynamics {
  double reynolds = 0.0;                     // [1]
  std::complex<double> gamma_circular;       // [1]
  std::complex<double> correction;           // Ω [1]
  std::complex<double> gamma_rectangular;    // Γ = Ω Γ_circ [1]
  double displaced_mass_per_length = 0.0;    // m_d = ρ π W²/4 [kg/m]
  double added_mass_per_length = 0.0;        // m_d Re Γ [kg/m]
  double damping_per_length = 0.0;           // m_d ω Im Γ [kg/(m s)]
};
BeamHydrodynamics beam_hydrodynamics(double width_m, double omega_rad_s, double rho_kg_m3 = kWaterDensity,
                                     double eta_pa_s = kWaterViscosity);

}  // namespace fitbench::models::hydrodynamics
