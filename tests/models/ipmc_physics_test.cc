// The IPMC and hybrid-tail frequency responses (fitbench/models/ipmc_physics.h) with the values of
// 000 (Chen, Shatara, Tan 2010) Tables II–IV. Every assertion is a physical bound or an independent
// computation: the constants against CODATA and 000's printed digits, the generalised-force
// quadrature against the exact integral (written out here in exponentials), the Gauss–Legendre
// rule against known nodes and polynomial exactness, the mode shape against Simpson quadrature
// and its boundary conditions, the DC limit against its closed form, the resonance against
// ω1 √(1 − 2ζ²), the hybrid-tail solve against the fin's force and moment solved by Eigen, and the
// Jet derivatives against central differences. Measured values are printed as "[ipmc] ...".
#include "fitbench/models/ipmc_physics.h"
#include "../support/complex_check.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <iostream>
#include <vector>

#include <Eigen/Dense>
#include <ceres/jet.h>
#include <gtest/gtest.h>

namespace fitbench::models::ipmc {
namespace {

using Cd = std::complex<double>;

using testing_support::relative_error;
using testing_support::to_std;
double relative_error(double got, double want) { return std::abs(got - want) / std::abs(want); }

// 000 Table III (electrical; d in m²/s, printed "m/s"), Table II (beam; h = 115 µm is the half
// thickness), §IV-B (ω1 = 54 rad/s, ξ1 = 0.14 in water), Table II μ_v = 0.2 kg/m.
Electrical<double> table3() {
  Electrical<double> el;
  el.kappa_e = 2.48e-5;
  el.alpha0 = 0.08;
  el.r1 = 210.0;
  el.r2 = 0.04;
  el.R_p = 38.0;
  el.d = 5.39e-9;
  el.T_K = 300.0;
  el.C_minus = 1091.0;
  return el;
}
constexpr BeamGeometry kBeam{0.023, 0.015, 115e-6};
FirstMode<double> table2_mode() { return {54.0, 0.14, 0.2}; }
// 000 Table IV tail 1: L0 = 18 mm, b0 = 20 mm, b1 = 40 mm, D = 40 mm, so L1 = 58 mm.
constexpr FinGeometry kTail1{0.018, 0.058, 0.020, 0.040};
constexpr double kRhoWater = 1000.0;
const Complex<double> kGamma2(1.0, 0.1);

// The mode shape written out here from 000 eq. 15 (independent of the header's functions).
struct ReferenceMode {
  double L;
  double C1 = 1.8751040687119611664;  // more digits than the header's constant
  double lambda() const { return C1 / L; }
  double beta() const {
    return (std::sinh(C1) - std::sin(C1)) / (std::cosh(C1) + std::cos(C1));
  }
  double phi(double z) const {
    const double u = lambda() * z;
    return std::cosh(u) - std::cos(u) - beta() * (std::sinh(u) - std::sin(u));
  }
  double dphi(double z) const {
    const double u = lambda() * z;
    return lambda() * (std::sinh(u) + std::sin(u) - beta() * (std::cosh(u) - std::cos(u)));
  }
  double d3phi(double z) const {
    const double u = lambda() * z;
    return std::pow(lambda(), 3) *
           (std::sinh(u) - std::sin(u) - beta() * (std::cosh(u) + std::cos(u)));
  }
};

// ∫_0^L cosh(c(L − z)) φ1''(z) dz exactly. cosh(c(L − z)) = (e^{cL} e^{−cz} + e^{−cL} e^{cz})/2 and
// φ1''/λ² = cosh λz + cos λz − β (sinh λz + sin λz) = Σ_μ a_μ e^{μz} with
//   μ = λ: (1 − β)/2,  μ = −λ: (1 + β)/2,  μ = iλ: (1 + iβ)/2,  μ = −iλ: (1 − iβ)/2,
// so every term is a_μ e^{±cL}/2 · ∫_0^L e^{(μ ∓ c)z} dz = a_μ e^{±cL}/2 · (e^{(μ ∓ c)L} − 1)/(μ ∓ c).
// Valid for c ≠ ±λ, ±iλ (the callers stay well away: |μ ∓ c| L ≥ 0.2).
Cd closed_form_profile_integral(Cd c, double L) {
  const ReferenceMode m{L};
  const double lambda = m.lambda();
  const double beta = m.beta();
  const Cd i(0.0, 1.0);
  const Cd mu[4] = {lambda, -lambda, i * lambda, -i * lambda};
  const Cd a[4] = {(1.0 - beta) / 2.0, (1.0 + beta) / 2.0, (1.0 + i * beta) / 2.0,
                   (1.0 - i * beta) / 2.0};
  Cd total = 0.0;
  for (int k = 0; k < 4; ++k) {
    for (int sign : {-1, 1}) {
      const Cd exponent = mu[k] + double(sign) * c;
      EXPECT_GE(std::abs(exponent) * L, 0.2);
      total += a[k] * std::exp(-double(sign) * c * L) / 2.0 * (std::exp(exponent * L) - 1.0) /
               exponent;
    }
  }
  return lambda * lambda * total;
}

// Composite Simpson on [a, b] with n (even) intervals.
template <typename F>
double simpson(F f, double a, double b, int n) {
  const double h = (b - a) / n;
  double sum = f(a) + f(b);
  for (int k = 1; k < n; ++k) sum += (k % 2 ? 4.0 : 2.0) * f(a + k * h);
  return sum * h / 3.0;
}

// Interior local maxima of |values| on a grid: indices i with v[i−1] < v[i] > v[i+1].
std::vector<size_t> local_maxima(const std::vector<double>& v) {
  std::vector<size_t> out;
  for (size_t i = 1; i + 1 < v.size(); ++i) {
    if (v[i] > v[i - 1] && v[i] > v[i + 1]) out.push_back(i);
  }
  return out;
}

TEST(IpmcPhysics, ConstantsAndRateK) {
  // CODATA 2018 exact values, and 000 Table III's 96487 and 8.3143 within 2e-5 of them.
  EXPECT_EQ(kFaradayConstant, 96485.33212);
  EXPECT_EQ(kGasConstant, 8.314462618);
  EXPECT_LT(std::abs(96487.0 / kFaradayConstant - 1.0), 2e-5);
  EXPECT_LT(std::abs(8.3143 / kGasConstant - 1.0), 2e-5);
  // C1 is the first root of 1 + cos C cosh C (|slope| ≈ 4.1 there; C1 is rounded to 15 digits).
  EXPECT_LT(std::abs(1.0 + std::cos(kClampedFreeRoot1) * std::cosh(kClampedFreeRoot1)), 1e-13);
  EXPECT_GT(kClampedFreeRoot1, 1.8751);
  EXPECT_LT(kClampedFreeRoot1, 1.8752);

  const Electrical<double> el = table3();
  const double K = rate_K_1_s(el);
  const double expected =
      kFaradayConstant * kFaradayConstant * el.d * el.C_minus / (el.kappa_e * kGasConstant * el.T_K);
  EXPECT_LE(relative_error(K, expected), 2e-15);
  EXPECT_GT(K, 8.80e5);
  EXPECT_LT(K, 8.90e5);

  // γ(0) = h √(K/d), real; 000's h = 115 µm as HALF thickness gives γ ≈ 1.5e3.
  const ElectricalResponse<double> e0 = electrical_response(el, kBeam, 0.0);
  EXPECT_GT(e0.gamma.re, 1400.0);
  EXPECT_LT(e0.gamma.re, 1550.0);
  EXPECT_EQ(e0.gamma.im, 0.0);
  EXPECT_LE(relative_error(e0.gamma.re, kBeam.h_m * std::sqrt(K / el.d)), 1e-15);
  std::cout << "[ipmc] K = " << K << " 1/s, gamma0 = " << e0.gamma.re << "\n";
}

TEST(IpmcPhysics, LowFrequencyMomentIsTheLimitOfTheMoment) {
  const Electrical<double> el = table3();
  const double M0 = low_frequency_moment_per_volt(el, kBeam);
  std::cout << "[ipmc] low-frequency moment = " << M0 << " N m/V\n";
  // The notes' plausibility figure "about 4e-5 N m/V".
  EXPECT_GT(M0, 3.5e-5);
  EXPECT_LT(M0, 5.0e-5);
  const double gamma0 = kBeam.h_m * std::sqrt(rate_K_1_s(el) / el.d);
  const double expected =
      el.alpha0 * kBeam.W_m * el.kappa_e * (gamma0 - std::tanh(gamma0)) / std::tanh(gamma0);
  EXPECT_LE(relative_error(M0, expected), 1e-15);

  // M(0, jω)/V → M0 as ω → 0, with an error ∝ ω (θ ∝ s).
  EXPECT_LE(relative_error(to_std(moment_per_volt(el, kBeam, 0.0, 0.0)), Cd(M0)), 1e-14);
  const double err6 = relative_error(to_std(moment_per_volt(el, kBeam, 0.0, 1e-6)), Cd(M0));
  const double err4 = relative_error(to_std(moment_per_volt(el, kBeam, 0.0, 1e-4)), Cd(M0));
  EXPECT_LT(err6, 1e-5);
  EXPECT_LT(err6, err4 / 50.0);
  EXPECT_GT(err4, 0.0);
}

TEST(IpmcPhysics, ElectricalChainMatchesStdComplex) {
  // γ, θ, B, c and M(z)/V re-evaluated from the header comment's equations with std::complex.
  const Electrical<double> el = table3();
  const double K = kFaradayConstant * kFaradayConstant * el.d * el.C_minus /
                   (el.kappa_e * kGasConstant * el.T_K);
  for (double f_hz : {0.0, 0.01, 0.3, 2.0, 8.6, 50.0}) {
    const double omega = 2.0 * kPi * f_hz;
    const Cd s(0.0, omega);
    const Cd gamma = kBeam.h_m * std::sqrt((s + K) / el.d);
    const Cd tg = std::tanh(gamma);
    const Cd theta =
        kBeam.W_m * el.kappa_e * s * gamma * (s + K) / (kBeam.h_m * (s * gamma + K * tg));
    const Cd B = el.r1 * (theta / (1.0 + el.r2 * theta) + 2.0 / el.R_p);
    const Cd c = std::sqrt(B);
    const ElectricalResponse<double> e = electrical_response(el, kBeam, omega);
    EXPECT_EQ(to_std(e.s), s);
    EXPECT_LE(relative_error(to_std(e.gamma), gamma), 1e-14) << f_hz;
    if (f_hz > 0.0) {
      EXPECT_LE(relative_error(to_std(e.theta_S_m), theta), 1e-13) << f_hz;
    }
    EXPECT_LE(relative_error(to_std(e.B_1_m2), B), 1e-13) << f_hz;
    EXPECT_LE(relative_error(to_std(e.c_1_m), c), 1e-13) << f_hz;
    for (double z : {0.0, 0.01, kBeam.L_m}) {
      const Cd M = el.alpha0 * kBeam.W_m * K * el.kappa_e * (gamma - tg) / (s * gamma + K * tg) *
                   std::cosh(c * (kBeam.L_m - z)) / std::cosh(c * kBeam.L_m) /
                   (1.0 + el.r2 * theta);
      EXPECT_LE(relative_error(to_std(moment_per_volt(el, kBeam, z, omega)), M), 1e-13)
          << f_hz << " Hz, z = " << z;
    }
  }
  // Capacitive at low frequency: θ ≈ jω W κe γ0/h (the double layer's capacitance per length),
  // with a leading relative correction jωγ0/K ≈ 1.7e-8 at ω = 1e-5 rad/s.
  const double omega = 1e-5;
  const double gamma0 = kBeam.h_m * std::sqrt(K / el.d);
  const Cd theta = to_std(electrical_response(el, kBeam, omega).theta_S_m);
  EXPECT_LE(relative_error(theta, Cd(0.0, omega * kBeam.W_m * el.kappa_e * gamma0 / kBeam.h_m)),
            1e-7);
}

TEST(IpmcPhysics, LowFrequencyLimitOfAThinSampleKeepsTanhGamma) {
  // With 000's h, γ0 ≈ 1474 and tanh γ0 = 1 in double, so K and K tanh γ are indistinguishable. A
  // 40 nm half thickness gives γ0 ≈ 0.51: there the s → 0 limit of α0 W K κe (γ − tanh γ)/(sγ +
  // K tanh γ) is α0 W κe (γ0 − tanh γ0)/tanh γ0 (computed here), which 000's printed K would miss by
  // the factor tanh γ0 ≈ 0.47.
  const Electrical<double> el = table3();
  const BeamGeometry thin{kBeam.L_m, kBeam.W_m, 40e-9};
  const double gamma0 = thin.h_m * std::sqrt(rate_K_1_s(el) / el.d);
  EXPECT_GT(gamma0, 0.4);
  EXPECT_LT(gamma0, 0.6);
  const double expected =
      el.alpha0 * thin.W_m * el.kappa_e * (gamma0 - std::tanh(gamma0)) / std::tanh(gamma0);
  EXPECT_LE(relative_error(low_frequency_moment_per_volt(el, thin), expected), 1e-14);
  EXPECT_LE(relative_error(to_std(moment_per_volt(el, thin, 0.0, 0.0)), Cd(expected)), 1e-14);
  EXPECT_LE(relative_error(to_std(moment_per_volt(el, thin, 0.0, 1e-6)), Cd(expected)), 1e-6);
}

TEST(IpmcPhysics, MomentProfileIsThePapersForm) {
  // cosh(c(L − z))/cosh(cL) = cosh(cz) − sinh(cz) tanh(cL) (000 eq. 21's profile), computed here
  // with std::complex; and the moment decays along the beam (electrode resistance).
  const Electrical<double> el = table3();
  for (double f_hz : {0.05, 1.0, 8.6}) {
    const double omega = 2.0 * kPi * f_hz;
    const ElectricalResponse<double> e = electrical_response(el, kBeam, omega);
    const Cd c = to_std(e.c_1_m);
    EXPECT_GE(c.real(), 0.0);
    EXPECT_LE(relative_error(c * c, to_std(e.B_1_m2)), 1e-14);
    const Cd root = to_std(e.root_moment_per_volt);
    for (double z : {0.0, 0.005, 0.0115, 0.02, 0.023}) {
      const Cd paper =
          root * (std::cosh(c * z) - std::sinh(c * z) * std::tanh(c * kBeam.L_m));
      EXPECT_LE(relative_error(to_std(moment_per_volt(el, kBeam, z, omega)), paper), 1e-13)
          << f_hz << " Hz, z = " << z;
    }
    EXPECT_LT(abs(moment_per_volt(el, kBeam, kBeam.L_m, omega)),
              abs(moment_per_volt(el, kBeam, 0.0, omega)));
  }
}

TEST(IpmcPhysics, TipDisplacementAtThreeVoltsIsMillimetres) {
  const TipResponse<double> r =
      ipmc_tip_response(table3(), kBeam, table2_mode(), 2.0 * kPi * 0.05);
  const double amplitude_mm = 3.3 * abs(r.w_per_V) * 1e3;
  std::cout << "[ipmc] tip amplitude at 3.3 V, 0.05 Hz = " << amplitude_mm << " mm\n";
  EXPECT_GT(amplitude_mm, 0.5);
  EXPECT_LT(amplitude_mm, 20.0);
}

TEST(IpmcPhysics, GaussLegendreRule) {
  // Known rules: n = 2 at ±1/√3 with weights 1; n = 3 at 0, ±√(3/5) with 8/9, 5/9.
  // (1/√3 = 0.5773502691896257645…; 1.0/std::sqrt(3.0) is itself 1 ulp above the nearest double.)
  const GaussLegendreRule& two = gauss_legendre_rule(2);
  EXPECT_NEAR(two.x[1], 1.0 / std::sqrt(3.0), 2.3e-16);
  EXPECT_NEAR(two.x[0], -1.0 / std::sqrt(3.0), 2.3e-16);
  EXPECT_NEAR(two.w[0], 1.0, 1e-15);
  const GaussLegendreRule& three = gauss_legendre_rule(3);
  EXPECT_EQ(three.x[1], 0.0);
  EXPECT_NEAR(three.x[2], std::sqrt(0.6), 1e-16);
  EXPECT_NEAR(three.w[1], 8.0 / 9.0, 1e-15);
  EXPECT_NEAR(three.w[2], 5.0 / 9.0, 1e-15);
  for (int n : {1, 2, 5, 7, 24, 40, kMaxQuadratureNodes}) {
    const GaussLegendreRule& rule = gauss_legendre_rule(n);
    ASSERT_EQ(rule.n, n);
    double weight_sum = 0.0;
    for (int i = 0; i < n; ++i) {
      weight_sum += rule.w[i];
      EXPECT_GT(rule.w[i], 0.0);
      EXPECT_GT(rule.x[i], -1.0);
      EXPECT_LT(rule.x[i], 1.0);
      if (i > 0) {
        EXPECT_LT(rule.x[i - 1], rule.x[i]);
      }
      EXPECT_EQ(rule.x[i], -rule.x[n - 1 - i]);
    }
    EXPECT_NEAR(weight_sum, 2.0, 1e-14);
    // Exact for x^k, k ≤ 2n − 1: ∫_{−1}^{1} x^k = 2/(k + 1) for even k, 0 for odd k.
    for (int k = 0; k <= 2 * n - 1; ++k) {
      double q = 0.0;
      for (int i = 0; i < n; ++i) q += rule.w[i] * std::pow(rule.x[i], k);
      EXPECT_NEAR(q, k % 2 ? 0.0 : 2.0 / (k + 1), 2e-15) << "n = " << n << ", k = " << k;
    }
    if (n <= 7) {  // and not for x^{2n} (the error constant is still visible for small n)
      double q = 0.0;
      for (int i = 0; i < n; ++i) q += rule.w[i] * std::pow(rule.x[i], 2 * n);
      EXPECT_GT(std::abs(q - 2.0 / (2 * n + 1)), 1e-6) << "n = " << n;
    }
  }
}

TEST(IpmcPhysics, QuadratureMatchesTheClosedForm) {
  const Electrical<double> el = table3();
  const FirstMode<double> mode = table2_mode();
  const double L = kBeam.L_m;
  double max_error = 0.0;
  // c from 000's parameters at 0.01–20 Hz (|c|L from 0.18 to 1.66, arg c from π/4 to 0).
  for (double f_hz : {0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 8.6, 20.0}) {
    const double omega = 2.0 * kPi * f_hz;
    const ElectricalResponse<double> e = electrical_response(el, kBeam, omega);
    const Cd c = to_std(e.c_1_m);
    const Cd exact = closed_form_profile_integral(c, L) / std::cosh(c * L);
    const double err = relative_error(to_std(moment_profile_integral(e.c_1_m, L)), exact);
    max_error = std::max(max_error, err);
    EXPECT_LE(err, 1e-12) << f_hz << " Hz, |c|L = " << std::abs(c) * L;
    // The generalised force is the root moment times this integral over M1.
    const Cd f1 = to_std(generalized_force_per_volt(el, kBeam, mode, omega));
    const Cd expected_f1 =
        to_std(moment_per_volt(el, kBeam, 0.0, omega)) * exact / (mode.mu_v_kg_m * L);
    EXPECT_LE(relative_error(f1, expected_f1), 1e-12) << f_hz << " Hz";
  }
  // Synthetic c with |c|L up to 20 (far beyond 000's parameters) at arg c = 0 … π/3.
  for (double cL : {0.1, 0.5, 1.0, 3.0, 5.0, 10.0, 15.0, 20.0}) {
    for (double angle : {0.0, kPi / 8.0, kPi / 4.0, kPi / 3.0}) {
      const Cd c = std::polar(cL / L, angle);
      const Cd exact = closed_form_profile_integral(c, L) / std::cosh(c * L);
      const double err =
          relative_error(to_std(moment_profile_integral(Complex<double>(c.real(), c.imag()), L)),
                         exact);
      max_error = std::max(max_error, err);
      EXPECT_LE(err, 1e-12) << "|c|L = " << cL << ", arg c = " << angle;
      // Even in c: −c gives the same integral.
      EXPECT_LE(relative_error(
                    to_std(moment_profile_integral(Complex<double>(-c.real(), -c.imag()), L)),
                    exact),
                1e-12);
    }
  }
  std::cout << "[ipmc] 24-node quadrature vs closed form: max relative difference " << max_error
            << "\n";
}

TEST(IpmcPhysics, FirstModeShape) {
  const double L = kBeam.L_m;
  const ReferenceMode ref{L};
  // ∫_0^L φ1² dz = L by composite Simpson (4000 intervals: error ~1e-14 relative).
  const double integral =
      simpson([&](double z) { return std::pow(first_mode_phi(L, z), 2); }, 0.0, L, 4000);
  EXPECT_LE(relative_error(integral, L), 1e-12);
  const double tip = first_mode_phi(L, L);
  std::cout << "[ipmc] phi1(L) - 2 = " << tip - 2.0 << ", int phi1^2 / L - 1 = " << integral / L - 1.0
            << "\n";
  EXPECT_LE(std::abs(tip - 2.0), 1e-13);
  // Clamped root, free end (zero moment and shear).
  EXPECT_EQ(first_mode_phi(L, 0.0), 0.0);
  EXPECT_EQ(first_mode_dphi(L, 0.0), 0.0);
  const double lambda = ref.lambda();
  // φ1''(L) = 0 is the eigenvalue condition 1 + cos C cosh C = 0 (φ1'''(L) = 0 is β1's definition).
  EXPECT_LE(std::abs(first_mode_d2phi(L, L)) / (lambda * lambda), 1e-13);
  EXPECT_LE(std::abs(ref.d3phi(L)) / std::pow(lambda, 3), 1e-13);
  EXPECT_LE(relative_error(first_mode_beta(), ref.beta()), 1e-14);
  EXPECT_LE(relative_error(first_mode_lambda_1_m(L), lambda), 1e-15);
  EXPECT_NEAR(first_mode_beta(), 0.7340955, 1e-7);  // the classical σ1 = 0.7340955
  // Against the reference formula and against central differences of φ1, φ1'.
  for (double z : {0.002, 0.007, 0.0115, 0.018, 0.021}) {
    EXPECT_LE(relative_error(first_mode_phi(L, z), ref.phi(z)), 1e-13) << z;
    EXPECT_LE(relative_error(first_mode_dphi(L, z), ref.dphi(z)), 1e-14) << z;
    const double h = 1e-6 * L;
    const double fd1 = (first_mode_phi(L, z + h) - first_mode_phi(L, z - h)) / (2 * h);
    const double fd2 = (first_mode_dphi(L, z + h) - first_mode_dphi(L, z - h)) / (2 * h);
    EXPECT_LE(relative_error(first_mode_dphi(L, z), fd1), 1e-7) << z;
    EXPECT_LE(relative_error(first_mode_d2phi(L, z), fd2), 1e-7) << z;
  }
}

TEST(IpmcPhysics, DcLimitOfTheTipResponse) {
  // H1(L, 0) = φ1(L) f1(0)/ω1², f1(0) = M0 ∫ cosh(c0(L − z))/cosh(c0 L) φ1'' dz / M1 with
  // c0 = √(2 r1/R_p) (θ = 0 at s = 0), all computed here.
  const Electrical<double> el = table3();
  const FirstMode<double> mode = table2_mode();
  const double L = kBeam.L_m;
  const double gamma0 = kBeam.h_m * std::sqrt(rate_K_1_s(el) / el.d);
  const double M0 =
      el.alpha0 * kBeam.W_m * el.kappa_e * (gamma0 - std::tanh(gamma0)) / std::tanh(gamma0);
  const double c0 = std::sqrt(2.0 * el.r1 / el.R_p);
  const Cd profile = closed_form_profile_integral(Cd(c0), L) / std::cosh(c0 * L);
  EXPECT_LT(std::abs(profile.imag()), 1e-12 * std::abs(profile));
  const double f1_0 = M0 * profile.real() / (mode.mu_v_kg_m * L);
  const double dc = ReferenceMode{L}.phi(L) * f1_0 / (mode.omega1_rad_s * mode.omega1_rad_s);
  std::cout << "[ipmc] DC tip response = " << dc << " m/V\n";
  EXPECT_GT(dc, 0.0);
  EXPECT_LE(relative_error(to_std(ipmc_tip_response(el, kBeam, mode, 0.0).w_per_V), Cd(dc)),
            1e-12);
  double previous = 1.0;
  for (double omega : {1e-2, 1e-3, 1e-4, 1e-5}) {
    const Cd h = to_std(ipmc_tip_response(el, kBeam, mode, omega).w_per_V);
    const double magnitude_error = std::abs(std::abs(h) / dc - 1.0);
    const double phase = std::abs(std::arg(h));
    EXPECT_LT(phase, 10.0 * omega) << omega;  // phase ∝ ω
    EXPECT_LT(magnitude_error, 10.0 * omega) << omega;
    EXPECT_LT(phase, previous);
    previous = phase;
  }
}

TEST(IpmcPhysics, ResonanceOfTheIpmcAlone) {
  const Electrical<double> el = table3();
  const FirstMode<double> mode = table2_mode();
  std::vector<double> omega;
  std::vector<double> magnitude;
  for (int k = 0; k <= 9900; ++k) {
    omega.push_back(1.0 + 0.01 * k);
    magnitude.push_back(abs(ipmc_tip_response(el, kBeam, mode, omega.back()).w_per_V));
  }
  const std::vector<size_t> peaks = local_maxima(magnitude);
  ASSERT_EQ(peaks.size(), 1u);
  const double peak = omega[peaks[0]];
  const double zeta = mode.zeta1;
  const double predicted = mode.omega1_rad_s * std::sqrt(1.0 - 2.0 * zeta * zeta);
  const size_t global = std::max_element(magnitude.begin(), magnitude.end()) - magnitude.begin();
  std::cout << "[ipmc] IPMC alone: resonance peak at " << peak << " rad/s (omega1 sqrt(1-2 zeta^2) = "
            << predicted << "), |H1| there " << magnitude[peaks[0]] << " m/V; global maximum on "
            << "1-100 rad/s at " << omega[global] << " rad/s (" << magnitude[global] << " m/V)\n";
  EXPECT_GT(peak, 0.85 * predicted);
  EXPECT_LT(peak, 1.15 * predicted);
  // Q1 is causal and dissipative under e^{+jωt}: Im Q1 < 0 for ω > 0, and Q1(ω1) = −j/(2 ζ1 ω1²).
  for (double w : {1.0, 30.0, 54.0, 80.0, 300.0}) {
    EXPECT_LT(modal_receptance_Q1(mode, w).im, 0.0) << w;
  }
  const double w1 = mode.omega1_rad_s;
  EXPECT_LE(relative_error(to_std(modal_receptance_Q1(mode, w1)), Cd(0.0, -1.0 / (2.0 * zeta * w1 * w1))),
            1e-15);
  EXPECT_LE(relative_error(to_std(modal_receptance_Q1(mode, 0.0)), Cd(1.0 / (w1 * w1))), 1e-15);
}

TEST(IpmcPhysics, HybridTailWithoutFluidIsTheIpmcAtL0) {
  const Electrical<double> el = table3();
  const FirstMode<double> mode = table2_mode();
  for (double omega : {0.3, 5.0, 54.0}) {
    const TipResponse<double> at_L0 = ipmc_response_at(el, kBeam, mode, kTail1.L0_m, omega);
    const HybridTailSystem<double> sys =
        hybrid_tail_system(el, kBeam, mode, kTail1, Complex<double>(0.0, 0.0), kRhoWater, omega);
    EXPECT_EQ(sys.w0_per_V.re, at_L0.w_per_V.re);
    EXPECT_EQ(sys.w0_per_V.im, at_L0.w_per_V.im);
    EXPECT_EQ(sys.slope0_per_V.re, at_L0.slope_per_V.re);
    EXPECT_EQ(sys.slope0_per_V.im, at_L0.slope_per_V.im);
    const TipResponse<double> tip =
        hybrid_tail_response(el, kBeam, mode, kTail1, Complex<double>(0.0, 0.0), kRhoWater, omega);
    const double D = kTail1.L1_m - kTail1.L0_m;
    EXPECT_EQ(tip.w_per_V.re, at_L0.w_per_V.re + D * at_L0.slope_per_V.re);
    EXPECT_EQ(tip.w_per_V.im, at_L0.w_per_V.im + D * at_L0.slope_per_V.im);
    EXPECT_EQ(tip.slope_per_V.re, at_L0.slope_per_V.re);
    EXPECT_EQ(tip.slope_per_V.im, at_L0.slope_per_V.im);
  }
}

TEST(IpmcPhysics, HybridTailResonatesBelowTheIpmcAlone) {
  // 000: "the cutoff frequency of the hybrid tail is much lower than that of an IPMC alone".
  const Electrical<double> el = table3();
  const FirstMode<double> mode = table2_mode();
  std::vector<double> omega;
  std::vector<double> tail;
  std::vector<double> alone;
  for (int k = 0; k <= 19900; ++k) {
    omega.push_back(0.5 + 0.005 * k);
    tail.push_back(abs(
        hybrid_tail_response(el, kBeam, mode, kTail1, kGamma2, kRhoWater, omega.back()).w_per_V));
    alone.push_back(abs(ipmc_tip_response(el, kBeam, mode, omega.back()).w_per_V));
  }
  const std::vector<size_t> tail_peaks = local_maxima(tail);
  const std::vector<size_t> alone_peaks = local_maxima(alone);
  ASSERT_EQ(tail_peaks.size(), 1u);
  ASSERT_EQ(alone_peaks.size(), 1u);
  const double tail_peak = omega[tail_peaks[0]];
  const double alone_peak = omega[alone_peaks[0]];
  std::cout << "[ipmc] tail 1 (Gamma2 = 1 + 0.1i): peak at " << tail_peak << " rad/s ("
            << tail_peak / (2.0 * kPi) << " Hz), fin-tip amplitude there "
            << 3.3e3 * tail[tail_peaks[0]] << " mm at 3.3 V; IPMC alone peaks at " << alone_peak
            << " rad/s\n";
  EXPECT_LT(tail_peak, 0.5 * alone_peak);
  // At the peak the mechanical phase is ≈ −π/2 on top of the electrical lag (≈ −0.25π here): the
  // fin's fluid damping is dissipative. Using Γ2 unconjugated under e^{+jωt} would make it negative
  // and the mechanical phase ≈ +π/2, failing this window.
  const Cd at_peak = to_std(
      hybrid_tail_response(el, kBeam, mode, kTail1, kGamma2, kRhoWater, tail_peak).w_per_V);
  EXPECT_LT(std::arg(at_peak), -0.25 * kPi);
  EXPECT_GT(std::arg(at_peak), -0.9 * kPi);
}

TEST(IpmcPhysics, HybridTailSolveAgreesWithEigen) {
  const Electrical<double> el = table3();
  const FirstMode<double> mode = table2_mode();
  const double L = kBeam.L_m;
  const double L0 = kTail1.L0_m;
  const double D = kTail1.L1_m - L0;
  const double b0 = kTail1.b0_m;
  const double slope = (kTail1.b1_m - b0) / D;
  auto b2 = [&](double xi) { return std::pow(b0 + slope * xi, 2); };
  // The fin moments from their definitions, by Simpson (polynomials of degree ≤ 4).
  const double ka = simpson([&](double xi) { return b2(xi) * xi * xi; }, 0.0, D, 2000);
  const double kb = simpson([&](double xi) { return b2(xi) * xi; }, 0.0, D, 2000);
  const double kc = simpson([&](double xi) { return b2(xi); }, 0.0, D, 2000);
  const FinMoments k = fin_moments(kTail1);
  EXPECT_LE(relative_error(k.k_a_m5, ka), 1e-12);
  EXPECT_LE(relative_error(k.k_b_m4, kb), 1e-12);
  EXPECT_LE(relative_error(k.k_c_m3, kc), 1e-12);

  const ReferenceMode ref{L};
  const double phi = ref.phi(L0);
  const double dphi = ref.dphi(L0);
  const double M1 = mode.mu_v_kg_m * L;
  for (double omega : {1.0, 4.73, 10.0, 54.0, 150.0}) {
    const HybridTailSystem<double> sys =
        hybrid_tail_system(el, kBeam, mode, kTail1, kGamma2, kRhoWater, omega);
    const TipResponse<double> at_L0 = ipmc_response_at(el, kBeam, mode, L0, omega);
    const Cd A = to_std(sys.A);
    const Cd E = to_std(sys.E);
    EXPECT_EQ(A, to_std(at_L0.w_per_V));
    EXPECT_EQ(E, to_std(at_L0.slope_per_V));

    // Unknowns x = (w0, w0'). The rigid fin moves as w0 + w0' ξ; the fluid (e^{+jωt}, hence conj Γ2)
    // loads it with −M_s b² (w0 + w0' ξ), M_s = (π/4) ρ (jω)² conj(Γ2); its force and moment about
    // L0 enter the first mode's generalised force as (φ F + φ' M)/M1, and w0 = φ q, w0' = φ' q with
    // q = Q1 (f1 + (φ F + φ' M)/M1), Q1 = 1/(ω1² − ω² + 2jζ1ω1ω).
    const Cd s(0.0, omega);
    const Cd Ms = kPi / 4.0 * kRhoWater * s * s * std::conj(to_std(kGamma2));
    const Cd Q1 = 1.0 / Cd(mode.omega1_rad_s * mode.omega1_rad_s - omega * omega,
                           2.0 * mode.zeta1 * mode.omega1_rad_s * omega);
    const Cd g = Q1 * Ms / M1;
    // F = −Ms (kc w0 + kb w0'), M = −Ms (kb w0 + ka w0'), so φF + φ'M = −Ms (u·x) with
    const Eigen::Vector2cd u(Cd(phi * kc + dphi * kb), Cd(phi * kb + dphi * ka));
    Eigen::Matrix2cd matrix;
    matrix.row(0) = Eigen::RowVector2cd(Cd(1.0), Cd(0.0)) + (g * phi) * u.transpose();
    matrix.row(1) = Eigen::RowVector2cd(Cd(0.0), Cd(1.0)) + (g * dphi) * u.transpose();
    const Eigen::Vector2cd rhs(A, E);
    const Eigen::Vector2cd x = matrix.fullPivLu().solve(rhs);
    EXPECT_LE(relative_error(to_std(sys.w0_per_V), x(0)), 1e-12) << omega;
    EXPECT_LE(relative_error(to_std(sys.slope0_per_V), x(1)), 1e-12) << omega;
    // The header's B, C, F, J satisfy 000 eqs. 66, 67 with that solution.
    const Cd B = to_std(sys.B_s), C = to_std(sys.C_s), F = to_std(sys.F_s), J = to_std(sys.J_s);
    EXPECT_LE(std::abs((1.0 + C) * x(0) + B * x(1) - A) / std::abs(A), 1e-12) << omega;
    EXPECT_LE(std::abs(J * x(0) + (1.0 + F) * x(1) - E) / std::abs(E), 1e-12) << omega;
    // And the fin tip follows the rigid fin.
    const TipResponse<double> tip =
        hybrid_tail_response(el, kBeam, mode, kTail1, kGamma2, kRhoWater, omega);
    EXPECT_LE(relative_error(to_std(tip.w_per_V), x(0) + D * x(1)), 1e-12) << omega;
    EXPECT_LE(relative_error(to_std(tip.slope_per_V), x(1)), 1e-12) << omega;
  }
}

// |H3| and arg H3 of tail 1 as functions of (κe, α0, r2, ω1, Re Γ2), other values from the tables.
template <typename T>
void tail_magnitude_and_phase(const T* p, double omega_rad_s, T* magnitude, T* phase) {
  Electrical<T> el;
  el.kappa_e = p[0];
  el.alpha0 = p[1];
  el.r1 = T(210.0);
  el.r2 = p[2];
  el.R_p = T(38.0);
  el.d = T(5.39e-9);
  el.T_K = 300.0;
  el.C_minus = 1091.0;
  FirstMode<T> mode{p[3], T(0.14), T(0.2)};
  const Complex<T> gamma2(p[4], T(0.1));
  const TipResponse<T> r =
      hybrid_tail_response(el, kBeam, mode, kTail1, gamma2, kRhoWater, omega_rad_s);
  *magnitude = abs(r.w_per_V);
  *phase = arg(r.w_per_V);
}

TEST(IpmcPhysics, JetDerivativesMatchCentralDifferences) {
  using J = ceres::Jet<double, 5>;
  const double p[5] = {2.48e-5, 0.08, 0.04, 54.0, 1.0};
  const char* names[5] = {"kappa_e", "alpha0", "r2", "omega1", "Gamma2_re"};
  for (double omega : {3.0, 4.73, 20.0}) {
    J pj[5];
    for (int i = 0; i < 5; ++i) pj[i] = J(p[i], i);
    J magnitude, phase;
    tail_magnitude_and_phase(pj, omega, &magnitude, &phase);
    double m0, ph0;
    tail_magnitude_and_phase(p, omega, &m0, &ph0);
    EXPECT_LE(relative_error(magnitude.a, m0), 1e-13);
    EXPECT_LE(std::abs(phase.a - ph0), 1e-13);
    ASSERT_LT(std::abs(ph0), 0.95 * kPi) << "phase near the ±π cut: differences would wrap";
    for (int i = 0; i < 5; ++i) {
      double plus[5], minus[5];
      std::copy(p, p + 5, plus);
      std::copy(p, p + 5, minus);
      const double h = 1e-5 * p[i];
      plus[i] += h;
      minus[i] -= h;
      double m_plus, ph_plus, m_minus, ph_minus;
      tail_magnitude_and_phase(plus, omega, &m_plus, &ph_plus);
      tail_magnitude_and_phase(minus, omega, &m_minus, &ph_minus);
      const double fd_magnitude = (m_plus - m_minus) / (2.0 * h);
      const double fd_phase = (ph_plus - ph_minus) / (2.0 * h);
      // Relative 1e-6, with a floor for derivatives that vanish (arg H3 does not depend on the
      // pure gain α0): 1e-9 of the function's own scale per unit relative change of p_i.
      const double floor_magnitude = 1e-9 * m0 / p[i];
      const double floor_phase = 1e-9 / p[i];
      EXPECT_LE(std::abs(magnitude.v[i] - fd_magnitude), 1e-6 * std::abs(fd_magnitude) + floor_magnitude)
          << names[i] << " at " << omega << " rad/s: jet " << magnitude.v[i] << " fd " << fd_magnitude;
      EXPECT_LE(std::abs(phase.v[i] - fd_phase), 1e-6 * std::abs(fd_phase) + floor_phase)
          << names[i] << " at " << omega << " rad/s: jet " << phase.v[i] << " fd " << fd_phase;
    }
    // α0 is a pure gain: ∂|H3|/∂α0 = |H3|/α0 and ∂ arg H3/∂α0 = 0.
    EXPECT_LE(relative_error(magnitude.v[1], m0 / p[1]), 1e-12);
    EXPECT_LE(std::abs(phase.v[1]), 1e-12 / p[1]);
    // The other four derivatives are genuinely nonzero (else the relative test above is vacuous).
    for (int i : {0, 2, 3, 4}) {
      EXPECT_GT(std::abs(magnitude.v[i]) * p[i], 1e-4 * m0) << names[i];
    }
  }
}

// ---- Higher clamped-free modes (mode_*, for the second_mode effect) -----------------------------

constexpr double kC2Reference = 4.6940911329741745764;  // 20 digits (mpmath), more than the header's
constexpr double kC3Reference = 7.8547574382376125649;

TEST(IpmcPhysics, ClampedFreeRootsOfTheFrequencyEquation) {
  // C2 is the second root of 1 + cos C cosh C = 0: the function changes sign within ±1e-13 of it
  // (slope ≈ −54 there, so ±5e-12, against a rounding of ~1e-14 in cos C cosh C ≈ −1).
  const auto g = [](double C) { return 1.0 + std::cos(C) * std::cosh(C); };
  EXPECT_LT(std::abs(g(kClampedFreeRoot2)), 1e-12);
  EXPECT_LT(g(kClampedFreeRoot2 - 1e-13) * g(kClampedFreeRoot2 + 1e-13), 0.0);
  EXPECT_NEAR(kClampedFreeRoot2, kC2Reference, 1e-14);
  // The generic root: C1, C2 are the constants; C3 by Newton's method; each the n-th root.
  EXPECT_EQ(clamped_free_root(1), kClampedFreeRoot1);
  EXPECT_EQ(clamped_free_root(2), kClampedFreeRoot2);
  EXPECT_NEAR(clamped_free_root(3), kC3Reference, 1e-14);
  EXPECT_LT(std::abs(g(clamped_free_root(3))), 1e-11);
  for (int n = 1; n <= 6; ++n) {
    const double C = clamped_free_root(n);
    EXPECT_GT(C, (n - 1) * kPi) << n;  // one root per interval ((n − 1)π, nπ) …
    EXPECT_LT(C, n * kPi) << n;
    EXPECT_LT(std::abs(g(C)) / std::cosh(C), 1e-14) << n;  // … relative to the size of cos C cosh C
    if (n >= 3) {
      EXPECT_NEAR(C, (2 * n - 1) * kPi / 2, 0.02) << n;  // near the asymptote (2n − 1)π/2
    }
  }
  // The vacuum frequency ratio the second_mode effect's null takes: (C2/C1)² = 6.2669.
  const double ratio = std::pow(kClampedFreeRoot2 / kClampedFreeRoot1, 2);
  std::cout << "[ipmc] (C2/C1)^2 = " << ratio << ", C3 = " << clamped_free_root(3) << "\n";
  EXPECT_NEAR(ratio, 6.27, 0.005);
}

TEST(IpmcPhysics, ModeOneOfTheGenericFunctionsIsTheFirstModeBitForBit) {
  const double L = kBeam.L_m;
  EXPECT_EQ(mode_lambda_1_m(1, L), first_mode_lambda_1_m(L));
  EXPECT_EQ(mode_beta(1), first_mode_beta());
  for (double z : {0.0, 0.001, 0.0077, 0.0115, 0.02, L}) {
    EXPECT_EQ(mode_phi(1, L, z), first_mode_phi(L, z)) << z;
    EXPECT_EQ(mode_dphi(1, L, z), first_mode_dphi(L, z)) << z;
    EXPECT_EQ(mode_d2phi(1, L, z), first_mode_d2phi(L, z)) << z;
  }
  const Electrical<double> el = table3();
  const FirstMode<double> mode = table2_mode();
  for (double f_hz : {0.05, 1.0, 8.6}) {
    const double omega = 2.0 * kPi * f_hz;
    const ElectricalResponse<double> e = electrical_response(el, kBeam, omega);
    const Complex<double> a = moment_profile_integral(e.c_1_m, L);
    const Complex<double> b = moment_profile_integral_mode(e.c_1_m, L, 1);
    EXPECT_EQ(a.re, b.re);
    EXPECT_EQ(a.im, b.im);
    const Complex<double> f1 = generalized_force_per_volt(el, kBeam, mode, omega);
    const Complex<double> g1 = generalized_force_per_volt_mode(el, kBeam, mode, omega, 1);
    EXPECT_EQ(f1.re, g1.re);
    EXPECT_EQ(f1.im, g1.im);
  }
}

TEST(IpmcPhysics, SecondModeShapeIsOrthonormalToTheFirst) {
  const double L = kBeam.L_m;
  // By composite Simpson (8000 intervals; error ~1e-15 relative for λ2 L = 4.7) and, independently of
  // Simpson's error, by the 64-node Gauss–Legendre rule (exact to rounding for these entire functions).
  const auto simpson_of = [&](auto f) { return simpson(f, 0.0, L, 8000); };
  const auto gauss_of = [&](auto f) {
    const GaussLegendreRule& rule = gauss_legendre_rule(kMaxQuadratureNodes);
    double sum = 0.0;
    for (int i = 0; i < rule.n; ++i) sum += rule.w[i] * f(0.5 * L * (1.0 + rule.x[i]));
    return 0.5 * L * sum;
  };
  const auto phi1 = [&](double z) { return mode_phi(1, L, z); };
  const auto phi2 = [&](double z) { return mode_phi(2, L, z); };
  const auto phi3 = [&](double z) { return mode_phi(3, L, z); };
  const auto p12 = [&](double z) { return phi1(z) * phi2(z); };
  const auto p22 = [&](double z) { return phi2(z) * phi2(z); };
  const auto p13 = [&](double z) { return phi1(z) * phi3(z); };
  const auto p23 = [&](double z) { return phi2(z) * phi3(z); };
  const auto p33 = [&](double z) { return phi3(z) * phi3(z); };
  EXPECT_LE(std::abs(simpson_of(p12)) / L, 1e-12) << "Simpson: int phi1 phi2 / L = " << simpson_of(p12) / L;
  EXPECT_LE(std::abs(gauss_of(p12)) / L, 1e-12) << "Gauss: int phi1 phi2 / L = " << gauss_of(p12) / L;
  EXPECT_LE(relative_error(simpson_of(p22), L), 1e-12);
  EXPECT_LE(relative_error(gauss_of(p22), L), 1e-12);
  // Mode 3 (more cancellation in cosh − β sinh: still orthonormal to 1e-11).
  EXPECT_LE(std::abs(gauss_of(p13)) / L, 1e-11);
  EXPECT_LE(std::abs(gauss_of(p23)) / L, 1e-11);
  EXPECT_LE(relative_error(gauss_of(p33), L), 1e-11);
  std::cout << "[ipmc] int phi1 phi2 / L = " << gauss_of(p12) / L << ", int phi2^2 / L - 1 = " << gauss_of(p22) / L - 1.0
            << " (64-node Gauss-Legendre), phi2(L) + 2 = " << mode_phi(2, L, L) + 2.0 << "\n";

  // Shape: φ2(L) = −2, clamped root, free end, the classical β2 = 1.0184673, one node inside the beam
  // (at z = 0.7834 L), and the reference formula written out here with 20 digits of C2.
  EXPECT_LE(std::abs(mode_phi(2, L, L) + 2.0), 1e-13);
  EXPECT_LE(std::abs(mode_phi(3, L, L) - 2.0), 1e-11);
  EXPECT_EQ(mode_phi(2, L, 0.0), 0.0);
  EXPECT_EQ(mode_dphi(2, L, 0.0), 0.0);
  const ReferenceMode ref{L, kC2Reference};
  const double lambda = ref.lambda();
  EXPECT_LE(std::abs(mode_d2phi(2, L, L)) / (lambda * lambda), 1e-13);
  EXPECT_LE(std::abs(ref.d3phi(L)) / std::pow(lambda, 3), 1e-13);
  EXPECT_NEAR(mode_beta(2), 1.0184673, 1e-7);
  EXPECT_LE(relative_error(mode_beta(2), ref.beta()), 1e-13);
  EXPECT_LE(relative_error(mode_lambda_1_m(2, L), lambda), 2e-15);  // C2 has 15 digits
  EXPECT_GT(mode_phi(2, L, 0.78 * L), 0.0);
  EXPECT_LT(mode_phi(2, L, 0.79 * L), 0.0);
  for (double z : {0.002, 0.007, 0.0115, 0.018, 0.021}) {
    EXPECT_NEAR(mode_phi(2, L, z), ref.phi(z), 1e-13) << z;
    EXPECT_NEAR(mode_dphi(2, L, z), ref.dphi(z), 1e-13 * lambda) << z;
    const double h = 1e-6 * L;
    const double fd1 = (mode_phi(2, L, z + h) - mode_phi(2, L, z - h)) / (2 * h);
    const double fd2 = (mode_dphi(2, L, z + h) - mode_dphi(2, L, z - h)) / (2 * h);
    EXPECT_NEAR(mode_dphi(2, L, z), fd1, 1e-7 * lambda) << z;
    EXPECT_NEAR(mode_d2phi(2, L, z), fd2, 1e-7 * lambda * lambda) << z;
  }
}

}  // namespace
}  // namespace fitbench::models::ipmc
