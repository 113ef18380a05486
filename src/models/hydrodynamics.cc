#include "fitbench/constants.h"
#include "fitbench/models/hydrodynamics.h"

#include <array>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <string>

#include "fitbench/errors.h"

namespace fitbench::models::hydrodynamics {
namespace {

using Complex = std::complex<double>;

constexpr double kTruncationLog = 50.0;          // the sum stops where the integrand is below e^{-50}
constexpr double kDiscretizationTarget = 1e-16;  // relative trapezoidal error bound to reach
constexpr double kInitialStripSteps = 40.0;      // first step h = 2πa / 40
constexpr int kMaxHalvings = 8;                  // the domain needs at most 3

// Sader's fit of Ω as notes/models.md §4 gives it: coefficients of τ^0, τ^1, … (τ = log10 Re).
constexpr std::array<double, 7> kOmegaRealNumerator = {0.91324, -0.48274, 0.46842, -0.12886,
                                                       0.044055, -0.0035117, 0.00069085};
constexpr std::array<double, 7> kOmegaRealDenominator = {1.0, -0.56964, 0.48690, -0.13444,
                                                         0.045155, -0.0035862, 0.00069085};
constexpr std::array<double, 6> kOmegaImagNumerator = {-0.024134, -0.029256, 0.016294,
                                                       -0.00010961, 0.000064577, -0.000044510};
constexpr std::array<double, 7> kOmegaImagDenominator = {1.0, -0.59702, 0.55182, -0.18357,
                                                         0.079156, -0.014369, 0.0028361};

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void require_positive(double v, const std::string& where) {
  if (!std::isfinite(v) || v <= 0.0) throw InputError(where, "must be finite and > 0, got " + number(v));
}

void require_reynolds(double reynolds, double lowest, double highest, const std::string& where,
                      const std::string& why) {
  if (!std::isfinite(reynolds) || reynolds < lowest || reynolds > highest) {
    throw InputError(where, "Re = " + number(reynolds) + " is outside [" + number(lowest) + ", " + number(highest) +
                                "], " + why);
  }
}

template <std::size_t N>
double polynomial(const std::array<double, N>& ascending, double t) {
  double v = 0.0;
  for (std::size_t k = N; k-- > 0;) v = v * t + ascending[k];
  return v;
}

// e^{z} K_ν(z) for ν = 0, 1 by the trapezoidal rule (the method and its bounds: see the header).
Complex scaled_bessel_k(int nu, Complex z, const char* where) {
  const double r = std::abs(z), theta = std::arg(z);
  if (!std::isfinite(r) || r < kBesselMinModulus || r > kBesselMaxModulus || std::abs(theta) > kBesselMaxArgument) {
    throw InputError(where, "z = " + number(z.real()) + (z.imag() < 0.0 ? " - " : " + ") + number(std::abs(z.imag())) +
                                "i is outside the domain " + number(kBesselMinModulus) + " <= |z| <= " +
                                number(kBesselMaxModulus) + ", |arg z| <= pi/4");
  }
  const double re_z = z.real();
  const double a = (kPi / 2.0 - std::abs(theta)) / 2.0;  // half-width of the strip used in the bound
  // Truncation: Re z (cosh X − 1) = L + ν X (fixed point; acosh makes it converge at once).
  double x_max = std::acosh(1.0 + kTruncationLog / re_z);
  for (int i = 0; i < 3; ++i) x_max = std::acosh(1.0 + (kTruncationLog + nu * x_max) / re_z);
  const auto integrand = [&](double t) {
    const double s = std::sinh(t / 2.0);  // cosh t − 1 = 2 sinh²(t/2), without cancellation
    const Complex e = std::exp(-z * (2.0 * s * s));
    return nu == 0 ? e : e * std::cosh(t);
  };
  // log M, M = 2 e^{Re z} K_ν(|z| cos(|arg z| + a)) ≥ ∫ |integrand(x + iy)| dx for |y| ≤ a.
  const double log_m = std::log(2.0 * std::cyl_bessel_k(static_cast<double>(nu), r * std::cos(std::abs(theta) + a))) + re_z;
  double h = 2.0 * kPi * a / kInitialStripSteps;
  Complex sum = 0.5 * integrand(0.0);
  for (int k = 1; k * h <= x_max; ++k) sum += integrand(k * h);
  Complex value = h * sum;
  for (int halvings = 0; halvings <= kMaxHalvings; ++halvings) {
    const double log_bound = log_m - std::log(std::expm1(2.0 * kPi * a / h)) - std::log(std::abs(value));
    if (log_bound <= std::log(kDiscretizationTarget)) return value;
    h /= 2.0;  // the new nodes are the odd multiples of the new step
    Complex odd = 0.0;
    for (int k = 1; k * h <= x_max; k += 2) odd += integrand(k * h);
    value = 0.5 * value + h * odd;
  }
  assert(false && "trapezoidal bound not reached: the domain constants and the bound disagree");
  return value;
}

}  // namespace

Complex bessel_k0_scaled(Complex z) { return scaled_bessel_k(0, z, "bessel_k0_scaled(z)"); }
Complex bessel_k1_scaled(Complex z) { return scaled_bessel_k(1, z, "bessel_k1_scaled(z)"); }
Complex bessel_k0(Complex z) { return std::exp(-z) * scaled_bessel_k(0, z, "bessel_k0(z)"); }
Complex bessel_k1(Complex z) { return std::exp(-z) * scaled_bessel_k(1, z, "bessel_k1(z)"); }

double beam_reynolds_number(double width_m, double omega_rad_s, double rho_kg_m3, double eta_pa_s) {
  require_positive(width_m, "beam_reynolds_number: width_m");
  require_positive(omega_rad_s, "beam_reynolds_number: omega_rad_s");
  require_positive(rho_kg_m3, "beam_reynolds_number: rho_kg_m3");
  require_positive(eta_pa_s, "beam_reynolds_number: eta_pa_s");
  return rho_kg_m3 * width_m * width_m * omega_rad_s / (4.0 * eta_pa_s);
}

Complex hydrodynamic_function_circular(double reynolds) {
  require_reynolds(reynolds, kCircularReynoldsMin, kCircularReynoldsMax, "hydrodynamic_function_circular(Re)",
                   "the domain of the Bessel functions K0, K1 of z = sqrt(Re) e^{-i pi/4}");
  const double t = std::sqrt(reynolds / 2.0);
  const Complex z(t, -t);  // −i √(i Re), exactly as its principal root gives it
  return 1.0 + 4.0 * scaled_bessel_k(1, z, "hydrodynamic_function_circular(Re)") /
                   (z * scaled_bessel_k(0, z, "hydrodynamic_function_circular(Re)"));
}

Complex sader_correction(double reynolds) {
  require_reynolds(reynolds, kSaderReynoldsMin, kSaderReynoldsMax, "sader_correction(Re)",
                   "the range over which Sader's fit Omega(Re) is stated accurate (0.1 %); it is not extrapolated");
  const double tau = std::log10(reynolds);
  return {polynomial(kOmegaRealNumerator, tau) / polynomial(kOmegaRealDenominator, tau),
          polynomial(kOmegaImagNumerator, tau) / polynomial(kOmegaImagDenominator, tau)};
}

Complex hydrodynamic_function_rectangular(double reynolds) {
  require_reynolds(reynolds, kSaderReynoldsMin, kSaderReynoldsMax, "hydrodynamic_function_rectangular(Re)",
                   "the range over which Sader's fit Omega(Re) is stated accurate (0.1 %); it is not extrapolated");
  return sader_correction(reynolds) * hydrodynamic_function_circular(reynolds);
}

BeamHydrodynamics beam_hydrodynamics(double width_m, double omega_rad_s, double rho_kg_m3, double eta_pa_s) {
  BeamHydrodynamics b;
  b.reynolds = beam_reynolds_number(width_m, omega_rad_s, rho_kg_m3, eta_pa_s);
  b.gamma_rectangular = hydrodynamic_function_rectangular(b.reynolds);
  b.gamma_circular = hydrodynamic_function_circular(b.reynolds);
  b.correction = sader_correction(b.reynolds);
  b.displaced_mass_per_length = rho_kg_m3 * kPi * width_m * width_m / 4.0;
  b.added_mass_per_length = b.displaced_mass_per_length * b.gamma_rectangular.real();
  b.damping_per_length = b.displaced_mass_per_length * omega_rad_s * b.gamma_rectangular.imag();
  return b;
}

}  // namespace fitbench::models::hydrodynamics
