#pragma once
// Frequency response of an IPMC (ionic polymer–metal composite) cantilever in water and of the
// "hybrid tail" (IPMC plus a passive rigid fin), from voltage to tip displacement and slope, first
// bending mode only. Header-only and templated on the real scalar T (double or
// ceres::Jet<double, N>) so it can be called from Ceres autodiff residual functors.
//
// References. "000" = Z. Chen, S. Shatara, X. Tan, "Modeling of biomimetic robotic fish propelled by
// an ionic polymer–metal composite caudal fin", IEEE/ASME Trans. Mechatronics, 2010 (text in
// shared/seeds/000_*.txt); equation and table numbers below are that paper's. The electrical model
// is its ref. [38] (Chen & Tan, IEEE/ASME Trans. Mechatronics 13(5), 519–529, 2008). shared/notes/models.md §4 lists the
// misprints of 000; the forms below are the corrected ones.
//
// Units: SI throughout (m, s, kg, V, A, Ω, F, C, mol, K). Laplace variable s = jω, time dependence
// e^{+jωt}; every function takes the angular frequency ω = omega_rad_s ≥ 0 as a double (it is
// data, not a fit parameter). All transfer functions are per volt of drive amplitude.
//
// ---- Electrical dynamics (000 eq. 21 and the definitions under it, corrected) ----------------
//   K    = F² d C⁻ / (κe R T)                         [1/s]   (000 takes 1 − C⁻ΔV = 1)
//   γ(s) = h √((s + K)/d)                              [1]     (printed without h: not dimensionless)
//   θ(s) = W κe s γ (s + K) / (h (s γ + K tanh γ))     [S/m]   (printed with K for K tanh γ; equal
//                                                               to rounding when γ ≳ 19)
//   B(s) = r1 (θ/(1 + r2 θ) + 2/R_p)                   [1/m²]  (printed with an extra √)
//   c(s) = √B(s), principal root (Re c ≥ 0)            [1/m]
//   M(z, s)/V = α0 W K κe (γ − tanh γ)/(s γ + K tanh γ) · cosh(c (L − z))/cosh(c L) / (1 + r2 θ)
//                                                      [N m/V]
// The profile cosh(c(L − z))/cosh(cL) equals 000's cosh(cz) − sinh(cz) tanh(cL) exactly
// (cosh(cL − cz) = cosh cL cosh cz − sinh cL sinh cz); it is evaluated by cosh_ratio, which stays
// finite for any |c|L. Its z-derivative vanishes at z = L (000's F_c(L) ≡ 0).
// At s → 0: θ → 0, c → √(2 r1/R_p), and M(0, s)/V → α0 W κe (γ0 − tanh γ0)/tanh γ0 with
// γ0 = h √(K/d); low_frequency_moment_per_volt returns that limit (with 000's values γ0 ≈ 1474,
// tanh γ0 = 1 in double, so it is α0 W κe (γ0 − tanh γ0), ≈ 4.38e-5 N m/V).
//
// Parameters (Electrical<T>, 000 Table III; the T-typed ones are fit parameters):
//   kappa_e κe [F/m] effective dielectric constant of the polymer; alpha0 α0 [J/C] electromechanical
//   coupling; r1 [Ω/m] electrode resistance per unit length along the beam; r2 [Ω m] electrode
//   resistance through the thickness (per unit length); R_p [Ω m] through-polymer resistance (per
//   unit length); d [m²/s] ionic diffusivity (printed "m/s"); T_K [K] temperature; C_minus C⁻
//   [mol/m³] anion concentration. BeamGeometry: length L, width W and HALF thickness h (the beam is
//   2h thick; 000 Table II's h = 115 µm is the half thickness, giving γ0 ≈ 1.47e3).
//
// Physical constants: CODATA 2018 exact values F = 96485.33212 C/mol, R = 8.314462618 J/(mol K).
// 000 Table III prints F = 96487 and R = 8.3143: relative differences +1.7e-5 and −2.0e-5 (about
// 2e-5 each), which add in K = F² d C⁻/(κe R T) (000's constants give K larger by 5.4e-5 relative);
// negligible against any fitted parameter, but a table regenerator that wants 000's digits must
// substitute them.
//
// ---- First bending mode of the clamped-free beam (000 eqs. 14–17) -----------------------------
//   λ = C1/L with C1 = 1.87510406871196 the first root of 1 + cos C cosh C = 0,
//   β1 = (sinh λL − sin λL)/(cosh λL + cos λL),
//   φ1(z) = cosh λz − cos λz − β1 (sinh λz − sin λz)   (dimensionless; φ1', φ1'' in 1/m, 1/m²).
// Normalisation ∫_0^L φ1² dz = L. At the exact root, φ1(L) = 2 sinh C1 sin C1/(cosh C1 + cos C1) = 2
// exactly (because (sinh C sin C)² = (cosh C + cos C)² when cos C cosh C = −1); with C1 rounded as
// above φ1(L) = 2 to within 1 ulp (tests/models/ipmc_physics_test.cc). Free-end conditions
// φ1''(L) = φ1'''(L) = 0 hold to rounding. The mode shape does not depend on fit parameters, so
// these functions are double-only.
//
// ---- Higher clamped-free modes n ≥ 1 (for the `second_mode` effect of `ipmc`) ------------------
// The same forms with C_n the n-th positive root of 1 + cos C cosh C = 0 (C1 above, C2 =
// 4.69409113297418; n ≥ 3 by Newton's method on cos C + 1/cosh C from (2n − 1)π/2):
//   λ_n = C_n/L,  β_n = (sinh C_n − sin C_n)/(cosh C_n + cos C_n),
//   φ_n(z) = cosh λ_n z − cos λ_n z − β_n (sinh λ_n z − sin λ_n z),
// orthonormal, ∫_0^L φ_m φ_n dz = L δ_mn, with φ_n(L) = 2 (−1)^{n+1}. For n = 1 every mode_*
// function returns exactly (bit for bit) what the first_mode_* function returns. cosh − β sinh
// cancels near z = L: the absolute error of φ_n is about e^{C_n} ulps (1e-14 for n = 2, 3e-13 for
// n = 3, 6e-12 for n = 4), so these are meant for the first few modes only.
//   f_n(s) = (1/M_n) ∫_0^L M(z, s)/V φ_n''(z) dz,   M_n = μ_v L (the same normalisation for every n)
// by the same Gauss–Legendre quadrature as f1 (generalized_force_per_volt_mode). μ_v is FirstMode's
// (the virtual mass at ω1; the added fluid mass at ω_n differs by Γ1(ω_n)/Γ1(ω1), a few per cent for
// 000's beam, which a caller's amplitude factor absorbs).
//
// ---- Modal dynamics in fluid (000 eqs. 14, 24, 31, 32) ----------------------------------------
// FirstMode<T>: in-fluid natural frequency ω1 [rad/s], damping ratio ζ1 [1], virtual mass per unit
// length μ_v [kg/m] (beam plus added fluid mass, 000 eq. 11). Generalised mass M1 = μ_v L [kg].
//   f1(s) = (1/M1) ∫_0^L M(z, s)/V φ1''(z) dz          [m/(s² V)]
// This is 000 eq. 24, (1/M1)(∫_0^L M'' φ1 dz + M(L) φ1'(L)), integrated by parts twice: the
// boundary terms are M'(L)φ1(L) − M(L)φ1'(L) − M'(0)φ1(0) + M(0)φ1'(0) = −M(L)φ1'(L) (M'(L) = 0,
// clamped root φ1(0) = φ1'(0) = 0), which cancels eq. 24's concentrated tip moment exactly; it is the
// virtual work of the distributed moment on the mode's curvature. (The printed closed form, eqs.
// 26–30, is OCR-damaged; it is not used.)
// The integral is evaluated by n-point Gauss–Legendre quadrature on [0, L] (default n = 24).
// Measured agreement with the exact closed form (exponential expansion, in the test): maximum
// relative difference 2.3e-15 over c from 000's parameters at 0.01–20 Hz (|c|L ≤ 1.7) and
// synthetic |c|L ≤ 20 with arg c ∈ [0, π/3].
//   Q1(s)  = 1/(s² + 2 ζ1 ω1 s + ω1²)                   [s²]
//   H1(z, s)  = φ1(z)  f1(s) Q1(s)   [m/V]   displacement of the IPMC alone at z (000 eq. 31, i = 1)
//   H1d(z, s) = φ1'(z) f1(s) Q1(s)   [rad/V] slope at z (000 eq. 32, i = 1)
//
// ---- Hybrid tail (000 eqs. 33–48, Appendix C) --------------------------------------------------
// A passive, massless, rigid fin on [L0, L1] (clamped to the IPMC over [L0, L]), width linear from
// b0 at L0 to b1 at L1, loaded by the fluid through its hydrodynamic function Γ2. Γ2 is given in
// Sader's e^{−iωt} convention (Im Γ2 ≥ 0 is dissipation, as fitbench/models/hydrodynamics.h);
// with s = jω the load therefore uses conj(Γ2): writing Γ2 itself (as the printed eq. 33 does
// under the e^{+jωt} convention) would make the fin's fluid damping negative.
//   D = L1 − L0, k = (b1 − b0)/D, b(z) = b0 + k (z − L0),
//   M_s = (π/4) ρ s² conj(Γ2)                          [kg/(m³ s²)]
//   k_a = ∫_0^D b² ξ² dξ = k²D⁵/5 + k b0 D⁴/2 + b0² D³/3     [m⁵]  (eq. 47, whose 2k b0 D⁴/4 is this)
//   k_b = ∫_0^D b² ξ dξ  = k²D⁴/4 + 2k b0 D³/3 + b0² D²/2    [m⁴]
//   k_c = ∫_0^D b² dξ    = k²D³/3 + k b0 D² + b0² D          [m³]
// Derivation check: the rigid fin moves as w(z) = w0 + w0'(z − L0), so its fluid force density is
// −M_s b(z)² (w0 + w0'(z − L0)); its resultant force and moment about L0 are
//   F_tail = −M_s (k_c w0 + k_b w0'),   M_tail = −M_s (k_b w0 + k_a w0'),
// and the first-mode generalised force gains (φ F_tail + φ' M_tail)/M1 (eq. 60). With
// A = H1(L0, s), E = H1d(L0, s) (the IPMC-alone response at L0, f1 over the full length L, eq. 42),
// φ = φ1(L0), φ' = φ1'(L0), q = Q1(s)/M1:
//   B_s = φ q M_s (φ' k_a + φ k_b) [m],    C_s = φ q M_s (φ' k_b + φ k_c) [1],
//   F_s = φ' q M_s (φ' k_a + φ k_b) [1],   J_s = φ' q M_s (φ' k_b + φ k_c) [1/m]   (eqs. 43–46)
//   (1 + C_s) w0 + B_s w0' = A,   J_s w0 + (1 + F_s) w0' = E                      (eqs. 66, 67)
//   det = (1 + C_s)(1 + F_s) − B_s J_s
//   H2  = w0/V  = ((1 + F_s) A − B_s E)/det    [m/V]    (eq. 40)
//   H2d = w0'/V = ((1 + C_s) E − A J_s)/det    [rad/V]  (eq. 41)
//   H3  = H2 + D H2d  (fin-tip displacement at z = L1),  H3d = H2d  (slope)   (eq. 48)
// With Γ2 = 0 the fin is unloaded and H2 = A, H2d = E exactly.
//
// ---- Numbers with 000's values (Tables II–IV; tests/models/ipmc_physics_test.cc) --------------
// K = 8.850e5 1/s, γ0 = 1473.6, low-frequency moment 4.38e-5 N m/V, IPMC tip amplitude 2.56 mm at
// 3.3 V and 0.05 Hz. The actuation falls with frequency: at 52 rad/s the factor 1/(1 + r2 θ) is
// 0.10 in modulus (|r2 θ| ≈ 0.19 s · ω) and the moment's decay along the beam (|c|L = 1.66 against
// 0.076 at DC) takes another factor 0.71 off f1. So |H1(L)| has its global maximum on 1–100 rad/s
// at 1 rad/s, and its resonance is only a local maximum, at 51.8 rad/s (ω1 √(1 − 2ζ1²) = 52.9).
// Tail 1 with ρ = 1000 kg/m³, Γ2 = 1 + 0.1i peaks at 4.73 rad/s.
//
// ---- Preconditions and failure behaviour -------------------------------------------------------
// Every function runs inside Ceres cost functions: nothing throws and nothing is validated in
// release builds. Preconditions (checked with assert in debug builds only): κe, α0, r1, r2, R_p, d,
// T_K, C⁻ > 0; L, W, h > 0; 0 ≤ z ≤ L; ω ≥ 0; ω1 > 0, ζ1 ≥ 0, μ_v > 0; 0 < L0 ≤ L < L1 (the fin
// starts on the beam and ends beyond it; the formulas only need L0 ≤ L and L1 > L0); b0, b1 ≥ 0;
// ρ > 0; 1 ≤ nodes ≤ kMaxQuadratureNodes (out-of-range counts are clamped in release). Outside them
// the results are whatever the formulas give (NaN, inf or nonsense).
//
// Threading: the Gauss–Legendre rules are built once, on first use, in a function-local static
// (thread-safe initialisation); afterwards everything is read-only, so residuals may be evaluated
// from several threads.
#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>

#include "fitbench/constants.h"
#include "fitbench/models/complex_math.h"

namespace fitbench::models::ipmc {

// CODATA 2018 exact values (000 Table III prints 96487 and 8.3143; see the header comment).
inline constexpr double kFaradayConstant = 96485.33212;  // [C/mol]
inline constexpr double kGasConstant = 8.314462618;      // [J/(mol K)]
// First root of 1 + cos C cosh C = 0 (clamped-free beam), 000 eq. 16 (printed as 1.8751).
inline constexpr double kClampedFreeRoot1 = 1.87510406871196;
// Second root of 1 + cos C cosh C = 0 (000 eq. 18 prints 4.6941).
inline constexpr double kClampedFreeRoot2 = 4.69409113297418;
using fitbench::kPi;

// Gauss–Legendre node counts for the generalised-force integral.
inline constexpr int kDefaultQuadratureNodes = 24;
inline constexpr int kMaxQuadratureNodes = 64;

// Electrical parameters of the IPMC (000 Table III). T-typed members are fit parameters.
template <typename T>
struct Electrical {
  T kappa_e;        // effective dielectric constant [F/m]
  T alpha0;         // electromechanical coupling [J/C]
  T r1;             // electrode resistance per length, length direction [Ω/m]
  T r2;             // electrode resistance (thickness direction) [Ω m]
  T R_p;            // through-polymer resistance [Ω m]
  T d;              // ionic diffusivity [m²/s]
  double T_K;       // temperature [K]
  double C_minus;   // anion concentration [mol/m³]
};

// IPMC beam: length L, width W, HALF thickness h (the beam is 2h thick) [m].
struct BeamGeometry {
  double L_m;
  double W_m;
  double h_m;
};

// First bending mode in fluid: natural frequency, damping ratio, virtual mass per length (beam plus
// added fluid mass).
template <typename T>
struct FirstMode {
  T omega1_rad_s;    // [rad/s]
  T zeta1;           // [1]
  T mu_v_kg_m;       // [kg/m] (a T: it may depend on ω1 through the fluid loading Γ1(ω1))
};

// Passive fin from z = L0 to z = L1 (D = L1 − L0), width linear from b0 at L0 to b1 at L1 [m].
struct FinGeometry {
  double L0_m;
  double L1_m;
  double b0_m;
  double b1_m;
};

// Displacement and slope per volt at one point: w_per_V [m/V], slope_per_V [rad/V].
template <typename T>
struct TipResponse {
  Complex<T> w_per_V;
  Complex<T> slope_per_V;
};

// ---- Gauss–Legendre quadrature ------------------------------------------------------------------

// The n-point Gauss–Legendre rule on [−1, 1]: nodes x[0] < … < x[n−1] (symmetric: x[n−1−i] = −x[i])
// and weights w[i] > 0 summing to 2; exact for polynomials of degree ≤ 2n − 1.
struct GaussLegendreRule {
  int n = 0;
  std::array<double, kMaxQuadratureNodes> x{};
  std::array<double, kMaxQuadratureNodes> w{};
};

namespace detail {

// P_n(x) and P_n'(x) (Legendre polynomial and derivative) for |x| < 1, by the three-term recurrence
// k P_k = (2k − 1) x P_{k−1} − (k − 1) P_{k−2} and P_n' = n (x P_n − P_{n−1})/(x² − 1).
inline void legendre_and_derivative(int n, double x, double* p_n, double* dp_n) {
  double p_prev = 1.0;  // P_0
  double p = x;         // P_1
  for (int k = 2; k <= n; ++k) {
    const double p_next = ((2.0 * k - 1.0) * x * p - (k - 1.0) * p_prev) / k;
    p_prev = p;
    p = p_next;
  }
  *p_n = p;
  *dp_n = n * (x * p - p_prev) / (x * x - 1.0);
}

// The n-point rule (1 ≤ n ≤ kMaxQuadratureNodes): the positive roots of P_n by Newton's method from
// Tricomi's estimate cos(π (i + 3/4)/(n + 1/2)), iterated to |step| ≤ 1e-15 and then once more;
// weights 2/((1 − x²) P_n'(x)²); negative nodes by symmetry (the middle node of odd n is 0).
inline GaussLegendreRule build_gauss_legendre_rule(int n) {
  GaussLegendreRule rule;
  rule.n = n;
  for (int i = 0; i < (n + 1) / 2; ++i) {
    double x = std::cos(kPi * (i + 0.75) / (n + 0.5));
    double p = 0.0;
    double dp = 0.0;
    for (int iteration = 0; iteration < 100; ++iteration) {
      legendre_and_derivative(n, x, &p, &dp);
      const double step = p / dp;
      x -= step;
      if (std::abs(step) <= 1e-15) {
        legendre_and_derivative(n, x, &p, &dp);
        x -= p / dp;
        break;
      }
    }
    const bool middle = 2 * i + 1 == n;  // the root 0 of odd n
    if (middle) x = 0.0;
    legendre_and_derivative(n, x, &p, &dp);
    const double weight = 2.0 / ((1.0 - x * x) * dp * dp);
    rule.x[i] = middle ? 0.0 : -x;  // Tricomi's ordering: i = 0 is the largest root
    rule.w[i] = weight;
    rule.x[n - 1 - i] = x;
    rule.w[n - 1 - i] = weight;
  }
  return rule;
}

// Debug-only precondition checks (see the header comment); no-ops under NDEBUG.
template <typename T>
void assert_valid([[maybe_unused]] const Electrical<T>& el,
                  [[maybe_unused]] const BeamGeometry& geom,
                  [[maybe_unused]] double omega_rad_s) {
  assert(value_of(el.kappa_e) > 0.0 && value_of(el.alpha0) > 0.0 && value_of(el.r1) > 0.0);
  assert(value_of(el.r2) > 0.0 && value_of(el.R_p) > 0.0 && value_of(el.d) > 0.0);
  assert(el.T_K > 0.0 && el.C_minus > 0.0);
  assert(geom.L_m > 0.0 && geom.W_m > 0.0 && geom.h_m > 0.0);
  assert(omega_rad_s >= 0.0);
}

template <typename T>
void assert_valid([[maybe_unused]] const FirstMode<T>& mode) {
  assert(value_of(mode.omega1_rad_s) > 0.0 && value_of(mode.zeta1) >= 0.0 && value_of(mode.mu_v_kg_m) > 0.0);
}

}  // namespace detail

// The cached n-point Gauss–Legendre rule on [−1, 1]. All rules for n = 1 … kMaxQuadratureNodes are
// computed on the first call (thread-safe static initialisation, about 2 ms) and never again.
// Precondition 1 ≤ n ≤ kMaxQuadratureNodes (asserted in debug, clamped in release).
inline const GaussLegendreRule& gauss_legendre_rule(int n) {
  assert(n >= 1 && n <= kMaxQuadratureNodes);
  static const std::array<GaussLegendreRule, kMaxQuadratureNodes + 1> rules = [] {
    std::array<GaussLegendreRule, kMaxQuadratureNodes + 1> all{};
    for (int m = 1; m <= kMaxQuadratureNodes; ++m) all[m] = detail::build_gauss_legendre_rule(m);
    return all;
  }();
  return rules[std::clamp(n, 1, kMaxQuadratureNodes)];
}

// ---- First clamped-free mode shape (doubles: independent of the fit parameters) -----------------

// λ = C1/L [1/m] for a beam of length L_m.
inline double first_mode_lambda_1_m(double L_m) { return kClampedFreeRoot1 / L_m; }

// β1 = (sinh C1 − sin C1)/(cosh C1 + cos C1) ≈ 0.734096 [1] (the same for every L).
inline double first_mode_beta() {
  static const double beta = (std::sinh(kClampedFreeRoot1) - std::sin(kClampedFreeRoot1)) /
                             (std::cosh(kClampedFreeRoot1) + std::cos(kClampedFreeRoot1));
  return beta;
}

// φ1(z) = cosh λz − cos λz − β1 (sinh λz − sin λz) [1], 0 ≤ z ≤ L; ∫_0^L φ1² = L, φ1(L) = 2.
inline double first_mode_phi(double L_m, double z_m) {
  const double u = first_mode_lambda_1_m(L_m) * z_m;
  return std::cosh(u) - std::cos(u) - first_mode_beta() * (std::sinh(u) - std::sin(u));
}

// φ1'(z) = λ (sinh λz + sin λz − β1 (cosh λz − cos λz)) [1/m].
inline double first_mode_dphi(double L_m, double z_m) {
  const double lambda = first_mode_lambda_1_m(L_m);
  const double u = lambda * z_m;
  return lambda * (std::sinh(u) + std::sin(u) - first_mode_beta() * (std::cosh(u) - std::cos(u)));
}

// φ1''(z) = λ² (cosh λz + cos λz − β1 (sinh λz + sin λz)) [1/m²]; φ1''(L) = 0 (free end).
inline double first_mode_d2phi(double L_m, double z_m) {
  const double lambda = first_mode_lambda_1_m(L_m);
  const double u = lambda * z_m;
  return lambda * lambda *
         (std::cosh(u) + std::cos(u) - first_mode_beta() * (std::sinh(u) + std::sin(u)));
}

// ---- Clamped-free mode n ≥ 1 (doubles; the first-mode functions above are these for n = 1) -------

// C_n, the n-th positive root of 1 + cos C cosh C = 0 (n ≥ 1): kClampedFreeRoot1, kClampedFreeRoot2,
// and for n ≥ 3 Newton's method on g(C) = cos C + 1/cosh C (the same roots; g is bounded) from the
// asymptote (2n − 1)π/2, to |step| ≤ 1e-15 C.
inline double clamped_free_root(int n) {
  assert(n >= 1);
  if (n <= 1) return kClampedFreeRoot1;
  if (n == 2) return kClampedFreeRoot2;
  double C = (2.0 * n - 1.0) * kPi / 2.0;
  for (int iteration = 0; iteration < 50; ++iteration) {
    const double g = std::cos(C) + 1.0 / std::cosh(C);
    const double dg = -std::sin(C) - std::tanh(C) / std::cosh(C);
    const double step = g / dg;
    C -= step;
    if (std::abs(step) <= 1e-15 * C) break;
  }
  return C;
}

// λ_n = C_n/L [1/m].
inline double mode_lambda_1_m(int n, double L_m) { return clamped_free_root(n) / L_m; }

// β_n = (sinh C_n − sin C_n)/(cosh C_n + cos C_n) [1] (β1 ≈ 0.734096, β2 ≈ 1.018467).
inline double mode_beta(int n) {
  const double C = clamped_free_root(n);
  return (std::sinh(C) - std::sin(C)) / (std::cosh(C) + std::cos(C));
}

// φ_n(z) = cosh λz − cos λz − β_n (sinh λz − sin λz) [1], λ = λ_n; ∫_0^L φ_n² = L, φ_n(L) = 2 (−1)^{n+1}.
inline double mode_phi(int n, double L_m, double z_m) {
  const double u = mode_lambda_1_m(n, L_m) * z_m;
  return std::cosh(u) - std::cos(u) - mode_beta(n) * (std::sinh(u) - std::sin(u));
}

// φ_n'(z) = λ (sinh λz + sin λz − β_n (cosh λz − cos λz)) [1/m].
inline double mode_dphi(int n, double L_m, double z_m) {
  const double lambda = mode_lambda_1_m(n, L_m);
  const double u = lambda * z_m;
  return lambda * (std::sinh(u) + std::sin(u) - mode_beta(n) * (std::cosh(u) - std::cos(u)));
}

// φ_n''(z) = λ² (cosh λz + cos λz − β_n (sinh λz + sin λz)) [1/m²]; φ_n''(L) = 0 (free end).
inline double mode_d2phi(int n, double L_m, double z_m) {
  const double lambda = mode_lambda_1_m(n, L_m);
  const double u = lambda * z_m;
  return lambda * lambda * (std::cosh(u) + std::cos(u) - mode_beta(n) * (std::sinh(u) + std::sin(u)));
}

// ---- Electrical dynamics --------------------------------------------------------------------------

// K = F² d C⁻/(κe R T) [1/s].
template <typename T>
T rate_K_1_s(const Electrical<T>& el) {
  return (kFaradayConstant * kFaradayConstant * el.C_minus / (kGasConstant * el.T_K)) * el.d /
         el.kappa_e;
}

// The frequency-dependent electrical quantities at s = jω, each with its unit.
template <typename T>
struct ElectricalResponse {
  Complex<T> s;                     // jω [1/s]
  Complex<T> gamma;                 // γ = h √((s + K)/d) [1]
  Complex<T> theta_S_m;             // θ [S/m]
  Complex<T> B_1_m2;                // B [1/m²]
  Complex<T> c_1_m;                 // c = √B, Re c ≥ 0 [1/m]
  Complex<T> root_moment_per_volt;  // M(0, s)/V [N m/V]
};

// γ, θ, B, c and the root moment M(0, s)/V at ω = omega_rad_s (formulas in the header comment).
template <typename T>
ElectricalResponse<T> electrical_response(const Electrical<T>& el, const BeamGeometry& geom,
                                          double omega_rad_s) {
  detail::assert_valid(el, geom, omega_rad_s);
  ElectricalResponse<T> out;
  const T K = rate_K_1_s(el);
  out.s = Complex<T>(T(0.0), T(omega_rad_s));
  out.gamma = geom.h_m * sqrt((out.s + K) / el.d);
  const Complex<T> tanh_gamma = tanh(out.gamma);
  const Complex<T> den = out.s * out.gamma + K * tanh_gamma;  // s γ + K tanh γ [1/s]
  out.theta_S_m = (el.kappa_e * (geom.W_m / geom.h_m)) * (out.s * out.gamma * (out.s + K)) / den;
  const Complex<T> one_plus_r2_theta = 1.0 + el.r2 * out.theta_S_m;
  out.B_1_m2 = el.r1 * (out.theta_S_m / one_plus_r2_theta + 2.0 / el.R_p);
  out.c_1_m = sqrt(out.B_1_m2);
  out.root_moment_per_volt = (el.alpha0 * geom.W_m * el.kappa_e * K) * (out.gamma - tanh_gamma) /
                             (den * one_plus_r2_theta);
  return out;
}

// M(z, s)/V [N m/V] at 0 ≤ z_m ≤ L: the root moment times cosh(c(L − z))/cosh(cL).
template <typename T>
Complex<T> moment_per_volt(const Electrical<T>& el, const BeamGeometry& geom, double z_m,
                           double omega_rad_s) {
  assert(z_m >= 0.0 && z_m <= geom.L_m);
  const ElectricalResponse<T> e = electrical_response(el, geom, omega_rad_s);
  return e.root_moment_per_volt * cosh_ratio(e.c_1_m * (geom.L_m - z_m), e.c_1_m * geom.L_m);
}

// lim_{ω→0} M(0, jω)/V = α0 W κe (γ0 − tanh γ0)/tanh γ0, γ0 = h √(K/d) [N m/V] (real, > 0).
template <typename T>
T low_frequency_moment_per_volt(const Electrical<T>& el, const BeamGeometry& geom) {
  using std::sqrt;
  using std::tanh;
  detail::assert_valid(el, geom, 0.0);
  const T gamma0 = geom.h_m * sqrt(rate_K_1_s(el) / el.d);
  const T tanh_gamma0 = tanh(gamma0);
  return el.alpha0 * geom.W_m * el.kappa_e * (gamma0 - tanh_gamma0) / tanh_gamma0;
}

// ∫_0^L cosh(c(L − z))/cosh(cL) φ_n''(z) dz [1/m] for clamped-free mode n by `nodes`-point
// Gauss–Legendre (c may be any complex number away from the poles of 1/cosh(cL)). Uses the evenness of
// the profile in c to take Re c ≥ 0, then cosh(c(L − z))/cosh(cL) = (e^{−cz} + e^{−c(2L − z)})/(1 + e^{−2cL}),
// every exponential of modulus ≤ 1: finite for any |c|L.
template <typename T>
Complex<T> moment_profile_integral_mode(const Complex<T>& c_1_m, double L_m, int mode_number,
                                        int nodes = kDefaultQuadratureNodes) {
  const GaussLegendreRule& rule = gauss_legendre_rule(nodes);
  const Complex<T> c = value_of(c_1_m.re) < 0.0 ? -c_1_m : c_1_m;
  Complex<T> sum;
  for (int i = 0; i < rule.n; ++i) {
    const double z = 0.5 * L_m * (1.0 + rule.x[i]);
    const Complex<T> profile = exp(-z * c) + exp(-(2.0 * L_m - z) * c);
    sum = sum + (rule.w[i] * mode_d2phi(mode_number, L_m, z)) * profile;
  }
  return (0.5 * L_m) * sum / (1.0 + exp(-2.0 * L_m * c));
}

// ∫_0^L cosh(c(L − z))/cosh(cL) φ1''(z) dz [1/m]: the profile integral of f1, mode 1 of the above.
template <typename T>
Complex<T> moment_profile_integral(const Complex<T>& c_1_m, double L_m,
                                   int nodes = kDefaultQuadratureNodes) {
  return moment_profile_integral_mode(c_1_m, L_m, 1, nodes);
}

// f1(s) = (1/M1) ∫_0^L M(z, s)/V φ1''(z) dz [m/(s² V)], M1 = μ_v L, by `nodes`-point Gauss–Legendre.
template <typename T>
Complex<T> generalized_force_per_volt(const Electrical<T>& el, const BeamGeometry& geom,
                                      const FirstMode<T>& mode, double omega_rad_s,
                                      int nodes = kDefaultQuadratureNodes) {
  detail::assert_valid(mode);
  const ElectricalResponse<T> e = electrical_response(el, geom, omega_rad_s);
  const T M1_kg = mode.mu_v_kg_m * geom.L_m;
  return e.root_moment_per_volt * moment_profile_integral(e.c_1_m, geom.L_m, nodes) / M1_kg;
}

// f_n(s) = (1/M_n) ∫_0^L M(z, s)/V φ_n''(z) dz [m/(s² V)], M_n = μ_v L with `mode`'s μ_v (the
// virtual mass at ω1; see the header comment), by `nodes`-point Gauss–Legendre; mode_number = 1 is
// generalized_force_per_volt bit for bit.
template <typename T>
Complex<T> generalized_force_per_volt_mode(const Electrical<T>& el, const BeamGeometry& geom,
                                           const FirstMode<T>& mode, double omega_rad_s,
                                           int mode_number, int nodes = kDefaultQuadratureNodes) {
  detail::assert_valid(mode);
  const ElectricalResponse<T> e = electrical_response(el, geom, omega_rad_s);
  const T M_kg = mode.mu_v_kg_m * geom.L_m;
  return e.root_moment_per_volt * moment_profile_integral_mode(e.c_1_m, geom.L_m, mode_number, nodes) /
         M_kg;
}

// Q1(s) = 1/(s² + 2 ζ1 ω1 s + ω1²) = 1/((ω1² − ω²) + 2i ζ1 ω1 ω) [s²].
template <typename T>
Complex<T> modal_receptance_Q1(const FirstMode<T>& mode, double omega_rad_s) {
  detail::assert_valid(mode);
  const T w1 = mode.omega1_rad_s;
  return 1.0 / Complex<T>(w1 * w1 - omega_rad_s * omega_rad_s,
                          2.0 * omega_rad_s * mode.zeta1 * w1);
}

// IPMC alone at 0 ≤ z_m ≤ L: H1(z, s) = φ1(z) f1 Q1 [m/V] and H1d(z, s) = φ1'(z) f1 Q1 [rad/V].
template <typename T>
TipResponse<T> ipmc_response_at(const Electrical<T>& el, const BeamGeometry& geom,
                                const FirstMode<T>& mode, double z_m, double omega_rad_s) {
  assert(z_m >= 0.0 && z_m <= geom.L_m);
  const Complex<T> modal = generalized_force_per_volt(el, geom, mode, omega_rad_s) *
                           modal_receptance_Q1(mode, omega_rad_s);
  return {first_mode_phi(geom.L_m, z_m) * modal, first_mode_dphi(geom.L_m, z_m) * modal};
}

// IPMC alone at its tip z = L: {H1(L, s), H1d(L, s)} (000 eqs. 31, 32, first mode).
template <typename T>
TipResponse<T> ipmc_tip_response(const Electrical<T>& el, const BeamGeometry& geom,
                                 const FirstMode<T>& mode, double omega_rad_s) {
  return ipmc_response_at(el, geom, mode, geom.L_m, omega_rad_s);
}

// Fin width moments (000 eq. 47): k_a = ∫b²ξ² [m⁵], k_b = ∫b²ξ [m⁴], k_c = ∫b² [m³] over ξ ∈ [0, D].
struct FinMoments {
  double k_a_m5;
  double k_b_m4;
  double k_c_m3;
};

// k_a, k_b, k_c of the fin (closed forms in the header comment). Precondition L1 > L0.
inline FinMoments fin_moments(const FinGeometry& fin) {
  assert(fin.L1_m > fin.L0_m && fin.b0_m >= 0.0 && fin.b1_m >= 0.0);
  const double D = fin.L1_m - fin.L0_m;
  const double k = (fin.b1_m - fin.b0_m) / D;
  const double b0 = fin.b0_m;
  FinMoments m;
  m.k_a_m5 = k * k * std::pow(D, 5) / 5.0 + k * b0 * std::pow(D, 4) / 2.0 + b0 * b0 * D * D * D / 3.0;
  m.k_b_m4 = k * k * std::pow(D, 4) / 4.0 + 2.0 * k * b0 * D * D * D / 3.0 + b0 * b0 * D * D / 2.0;
  m.k_c_m3 = k * k * D * D * D / 3.0 + k * b0 * D * D + b0 * b0 * D;
  return m;
}

// Everything of the hybrid-tail 2×2 solve at one frequency (000 eqs. 40–46; units in the header
// comment): the IPMC-alone response A, E at L0, the loading coefficients, and the solution
// w0_per_V = H2(L0, s) [m/V], slope0_per_V = H2d(L0, s) [rad/V].
template <typename T>
struct HybridTailSystem {
  Complex<T> A, E;                 // H1(L0, s) [m/V], H1d(L0, s) [rad/V]
  Complex<T> B_s, C_s, F_s, J_s;   // [m], [1], [1], [1/m]
  Complex<T> w0_per_V;             // H2
  Complex<T> slope0_per_V;         // H2d
};

// The hybrid tail's 2×2 system and its solution at ω. Gamma2 is the fin's hydrodynamic function in
// Sader's e^{−iωt} convention (Im ≥ 0 dissipative); rho_fluid_kg_m3 the fluid density.
template <typename T>
HybridTailSystem<T> hybrid_tail_system(const Electrical<T>& el, const BeamGeometry& geom,
                                       const FirstMode<T>& mode, const FinGeometry& fin,
                                       const Complex<T>& Gamma2, double rho_fluid_kg_m3,
                                       double omega_rad_s) {
  assert(fin.L0_m > 0.0 && fin.L0_m <= geom.L_m && fin.L1_m > fin.L0_m && rho_fluid_kg_m3 > 0.0);
  HybridTailSystem<T> out;
  const Complex<T> f1 = generalized_force_per_volt(el, geom, mode, omega_rad_s);
  const Complex<T> Q1 = modal_receptance_Q1(mode, omega_rad_s);
  const double phi = first_mode_phi(geom.L_m, fin.L0_m);
  const double dphi = first_mode_dphi(geom.L_m, fin.L0_m);
  const Complex<T> modal = f1 * Q1;
  out.A = phi * modal;
  out.E = dphi * modal;

  const FinMoments k = fin_moments(fin);
  const T M1_kg = mode.mu_v_kg_m * geom.L_m;
  // M_s q = (π/4) ρ s² conj(Γ2) Q1/M1 with s² = −ω² [s²/kg · kg/(m³ s²) = 1/m³].
  const Complex<T> Ms_q =
      (-0.25 * kPi * rho_fluid_kg_m3 * omega_rad_s * omega_rad_s / M1_kg) * (conj(Gamma2) * Q1);
  const double load_slope = dphi * k.k_a_m5 + phi * k.k_b_m4;  // φ' k_a + φ k_b [m⁴]
  const double load_disp = dphi * k.k_b_m4 + phi * k.k_c_m3;   // φ' k_b + φ k_c [m³]
  out.B_s = (phi * load_slope) * Ms_q;
  out.C_s = (phi * load_disp) * Ms_q;
  out.F_s = (dphi * load_slope) * Ms_q;
  out.J_s = (dphi * load_disp) * Ms_q;

  const Complex<T> one_plus_C = 1.0 + out.C_s;
  const Complex<T> one_plus_F = 1.0 + out.F_s;
  const Complex<T> det = one_plus_C * one_plus_F - out.B_s * out.J_s;
  out.w0_per_V = (one_plus_F * out.A - out.B_s * out.E) / det;
  out.slope0_per_V = (one_plus_C * out.E - out.A * out.J_s) / det;
  return out;
}

// Hybrid tail at the fin tip z = L1: {H3 = H2 + D H2d [m/V], H3d = H2d [rad/V]} (000 eq. 48).
template <typename T>
TipResponse<T> hybrid_tail_response(const Electrical<T>& el, const BeamGeometry& geom,
                                    const FirstMode<T>& mode, const FinGeometry& fin,
                                    const Complex<T>& Gamma2, double rho_fluid_kg_m3,
                                    double omega_rad_s) {
  const HybridTailSystem<T> sys =
      hybrid_tail_system(el, geom, mode, fin, Gamma2, rho_fluid_kg_m3, omega_rad_s);
  const double D = fin.L1_m - fin.L0_m;
  return {sys.w0_per_V + D * sys.slope0_per_V, sys.slope0_per_V};
}

}  // namespace fitbench::models::ipmc
