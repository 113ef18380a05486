// Effects of the Bode models `ipmc` and `ipmc_fin` (effects/bode_*.h), each against its physics,
// through the registered extended models (their predictions: |H| on magnitude rows, ∠H on phase
// rows): a delay changes only the phase, by −2πfτ; an extra pole at ω = 1/τ takes 3 dB and π/4; back
// relaxation divides the DC magnitude by 1/(1 − b), leaves high frequencies alone and leads the phase
// in between; the second mode's generalised force against the closed form of its integral, written
// out here with std::complex. The generic checks (nesting, Jacobian, recovery) are in
// tests/models/conformance_test.cc. Measured values are printed as "[bode] ...".
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <ceres/cost_function.h>
#include <gtest/gtest.h>

#include "fitbench/models/bode.h"
#include "fitbench/models/effect.h"
#include "fitbench/models/effects/bode_back_relaxation.h"
#include "fitbench/models/effects/bode_delay.h"
#include "fitbench/models/effects/bode_extra_pole.h"
#include "fitbench/models/effects/bode_second_mode.h"
#include "fitbench/models/ipmc.h"
#include "fitbench/models/ipmc_physics.h"
#include "fitbench/models/registry.h"
#include "../../support/common.h"
#include "../../support/complex_check.h"

namespace fitbench::models {
namespace {

using Cd = std::complex<double>;
using testing_support::kPi;

const Model& registered(const std::string& name) { return *Registry::instance().find(name); }

Model extended(const std::string& model, const std::string& effect) {
  const Effect* e = Registry::instance().find_effect(model, effect);
  EXPECT_NE(e, nullptr) << model << "+" << effect;
  return compose(registered(model), {e});
}

// Bode rows at f_hz: rows 0 … n−1 magnitude (placeholder |H| = 1), rows n … 2n−1 phase (0), with the
// model's example constants; a prediction is then |H| resp. ∠H ∈ (−π, π].
Observations bode_rows(const Model& m, const std::vector<double>& f_hz) {
  Observations d;
  for (int component : {bode::kMagnitude, bode::kPhase}) {
    for (double f : f_hz) {
      d.variables["f"].push_back(f);
      d.variables["component"].push_back(component);
      d.variables["H"].push_back(component == bode::kMagnitude ? 1.0 : 0.0);
    }
  }
  d.constants = m.spec.example.constants;
  return d;
}

// The complex response at frequency k of `bode_rows`, from the model's two predictions.
Cd response(const Model& m, const Observations& d, std::size_t k, const std::vector<double>& p) {
  const std::size_t n = d.size() / 2;
  return std::polar(m.predict(d, k, p), m.predict(d, n + k, p));
}

std::vector<double> with(std::vector<double> base, const std::vector<double>& effect) {
  base.insert(base.end(), effect.begin(), effect.end());
  return base;
}

double wrap(double x) { return std::remainder(x, 2.0 * kPi); }

const char* const kModels[] = {"ipmc", "ipmc_fin"};

// ---- delay --------------------------------------------------------------------------------------

TEST(BodeEffects, DelayChangesOnlyThePhaseByMinusTwoPiFTau) {
  std::vector<double> f;
  for (int k = 0; k < 40; ++k) f.push_back(0.05 + 0.25 * k);  // to 9.8 Hz
  for (const char* name : kModels) {
    const Model& base = registered(name);
    const Model ext = extended(name, "delay");
    const Observations d = bode_rows(base, f);
    const std::size_t n = f.size();
    const std::vector<double>& pb = base.spec.example.parameters;
    for (double tau : {0.005, 0.07}) {
      const std::vector<double> pe = with(pb, {tau});
      int wrapped = 0;
      double worst = 0.0;
      for (std::size_t k = 0; k < n; ++k) {
        // Magnitude rows: the base model's prediction, bit for bit.
        EXPECT_EQ(ext.predict(d, k, pe), base.predict(d, k, pb)) << name << " " << f[k] << " Hz";
        // Phase rows: the base phase minus 2π f τ, modulo whole turns.
        const double lag = 2.0 * kPi * f[k] * tau;
        if (lag > kPi) ++wrapped;
        const double change = ext.predict(d, n + k, pe) - base.predict(d, n + k, pb);
        const double error = std::abs(wrap(change + lag));
        worst = std::max(worst, error);
        EXPECT_LE(error, 1e-12) << name << " " << f[k] << " Hz, tau " << tau;
        EXPECT_LE(ext.predict(d, n + k, pe), kPi);  // still a principal value
        EXPECT_GT(ext.predict(d, n + k, pe), -kPi);
      }
      if (tau > 0.05) {
        EXPECT_GT(wrapped, 10) << "the large delay should take the lag past pi";
      }
      std::cout << "[bode] " << name << " delay " << tau << " s: phase change = -2 pi f tau to " << worst
                << " rad (" << wrapped << " of " << n << " rows lag by more than pi)\n";
    }
  }
}

// At τ = 0 the delay's and the extra pole's directions are the same (−ω on the phase rows, 0 on the
// magnitude rows): the score test cannot tell them apart. Away from τ = 0 the pole's magnitude
// roll-off separates them.
TEST(BodeEffects, DelayAndExtraPoleHaveTheSameDirectionAtTheNull) {
  for (const char* name : kModels) {
    const Model& base = registered(name);
    const Model delay = extended(name, "delay");
    const Model pole = extended(name, "extra_pole");
    const Observations d = bode_rows(base, {0.05, 0.5, 2.0, 5.0, 10.0});
    const std::size_t n = d.size(), P = base.num_parameters() + 1;
    const std::vector<double> p = with(base.spec.example.parameters, {0.0});
    std::vector<double> rd(n), rp(n), Jd(n * P), Jp(n * P);
    const double* blocks[] = {p.data()};
    double* jd[] = {Jd.data()};
    double* jp[] = {Jp.data()};
    std::unique_ptr<ceres::CostFunction> cd(delay.make_batch_cost(d)), cp(pole.make_batch_cost(d));
    ASSERT_TRUE(cd->Evaluate(blocks, rd.data(), jd));
    ASSERT_TRUE(cp->Evaluate(blocks, rp.data(), jp));
    for (std::size_t i = 0; i < n; ++i) {
      const double omega = 2.0 * kPi * d.variable("f")[i];
      const double expected = d.variable("component")[i] == bode::kPhase ? -omega : 0.0;
      EXPECT_NEAR(Jd[i * P + P - 1], expected, 1e-12 * omega) << name << " row " << i;
      EXPECT_NEAR(Jp[i * P + P - 1], expected, 1e-12 * omega) << name << " row " << i;
    }
    // The deviations at the example strengths of equal τ: cosine between them over the example grid.
    const Observations g = bode_rows(base, [] {
      std::vector<double> f;
      for (int k = 0; k < 30; ++k) f.push_back(0.05 + 9.95 * k / 29.0);
      return f;
    }());
    for (double tau : {0.002, 0.01, 0.05}) {
      double dd = 0.0, pp = 0.0, dp = 0.0;
      const std::vector<double> p0 = with(base.spec.example.parameters, {0.0});
      const std::vector<double> pt = with(base.spec.example.parameters, {tau});
      for (std::size_t i = 0; i < g.size(); ++i) {
        const bool log_row = base.logarithmic_row(g, i);
        const auto deviation = [&](const Model& m) {
          const double a = m.predict(g, i, pt), b = m.predict(g, i, p0);
          return log_row ? std::log(a / b) : wrap(a - b);
        };
        const double x = deviation(delay), y = deviation(pole);
        dd += x * x;
        pp += y * y;
        dp += x * y;
      }
      const double cosine = dp / std::sqrt(dd * pp);
      std::cout << "[bode] " << name << ": cosine between the delay's and the extra pole's deviations at tau = "
                << tau << " s (0.05-10 Hz, residual space): " << cosine << "\n";
      EXPECT_LT(cosine, 1.0);
    }
  }
}

// ---- extra pole ---------------------------------------------------------------------------------

TEST(BodeEffects, ExtraPoleAtItsCornerTakesThreeDecibelsAndPiOverFour) {
  for (const char* name : kModels) {
    const Model& base = registered(name);
    const Model ext = extended(name, "extra_pole");
    const std::vector<double>& pb = base.spec.example.parameters;
    for (double tau : {0.003, 0.01, 0.02, 0.05}) {
      const double corner_hz = 1.0 / (2.0 * kPi * tau);
      const Observations d = bode_rows(base, {corner_hz, 100.0 * corner_hz, 0.01 * corner_hz});
      const std::vector<double> pe = with(pb, {tau});
      const double dmag = std::log(ext.predict(d, 0, pe) / base.predict(d, 0, pb));
      const double dphase = wrap(ext.predict(d, 3, pe) - base.predict(d, 3, pb));
      EXPECT_NEAR(dmag, -std::log(std::sqrt(2.0)), 1e-12) << name << " tau " << tau;
      EXPECT_NEAR(dphase, -kPi / 4.0, 1e-12) << name << " tau " << tau;
      // Far above: −20 dB/decade and −π/2 (to (ωτ)^−1 = 0.01); far below: nothing (to (ωτ)² = 1e-4).
      EXPECT_NEAR(std::log(ext.predict(d, 1, pe) / base.predict(d, 1, pb)), -std::log(100.0), 1e-4);
      EXPECT_NEAR(wrap(ext.predict(d, 4, pe) - base.predict(d, 4, pb)), -kPi / 2.0, 0.011);
      EXPECT_NEAR(std::log(ext.predict(d, 2, pe) / base.predict(d, 2, pb)), 0.0, 1e-4);
      EXPECT_NEAR(wrap(ext.predict(d, 5, pe) - base.predict(d, 5, pb)), -0.01, 1e-6);
    }
  }
}

// ---- back relaxation ----------------------------------------------------------------------------

TEST(BodeEffects, BackRelaxationLowersDcByOneMinusBLeavesHighFrequenciesAndLeadsBetween) {
  for (const char* name : kModels) {
    const Model& base = registered(name);
    const Model ext = extended(name, "back_relaxation");
    const std::vector<double>& pb = base.spec.example.parameters;
    double largest_lead = 0.0;
    for (double b : {0.3, 0.7}) {
      for (double tau : {0.5, 5.0, 100.0}) {
        const std::vector<double> pe = with(pb, {b, tau});
        const auto at_x = [&](double x) { return x / (2.0 * kPi * tau); };  // f at ωτ = x
        const std::vector<double> x = {1e-5, 1e6, 0.1, 0.3, std::sqrt(1.0 - b), 1.0, 3.0, 10.0};
        std::vector<double> f;
        for (double xi : x) f.push_back(at_x(xi));
        const Observations d = bode_rows(base, f);
        const std::size_t n = f.size();
        const auto dmag = [&](std::size_t k) { return ext.predict(d, k, pe) / base.predict(d, k, pb); };
        const auto dphase = [&](std::size_t k) { return wrap(ext.predict(d, n + k, pe) - base.predict(d, n + k, pb)); };
        // ω → 0: |H| times (1 − b) (the DC response relaxes back by b), no phase change.
        EXPECT_NEAR(dmag(0), 1.0 - b, 1e-8) << name << " b " << b << " tau " << tau;
        EXPECT_NEAR(dphase(0), 0.0, 1e-4);  // the lead there is b x/(1 − b) ≤ 2.3e-5
        // ω ≫ 1/τ: unchanged.
        EXPECT_NEAR(dmag(1), 1.0, 1e-6) << name << " b " << b << " tau " << tau;
        EXPECT_NEAR(dphase(1), 0.0, 1e-6) << name << " b " << b << " tau " << tau;
        // In between: the factor 1 − b/(1 + jx) (std::complex), a phase LEAD and a magnitude between.
        for (std::size_t k = 2; k < n; ++k) {
          const Cd F = 1.0 - b / Cd(1.0, x[k]);
          EXPECT_NEAR(dmag(k), std::abs(F), 1e-12) << "x = " << x[k];
          EXPECT_NEAR(dphase(k), std::arg(F), 1e-12) << "x = " << x[k];
          EXPECT_GT(dphase(k), 0.0) << "a lead: x = " << x[k];
          EXPECT_GT(dmag(k), 1.0 - b);
          EXPECT_LT(dmag(k), 1.0);
          largest_lead = std::max(largest_lead, dphase(k));
        }
        // The largest lead, atan(b / (2 √(1 − b))), at x = √(1 − b).
        EXPECT_NEAR(dphase(4), std::atan(b / (2.0 * std::sqrt(1.0 - b))), 1e-12);
      }
    }
    std::cout << "[bode] " << name << " back_relaxation: largest phase lead " << largest_lead << " rad (b = 0.7)\n";
  }
}

// ---- second mode --------------------------------------------------------------------------------

// Mode n of the clamped-free beam written out here (000 eq. 15) with 20-digit roots.
struct ReferenceMode {
  double L, C;
  double lambda() const { return C / L; }
  double beta() const { return (std::sinh(C) - std::sin(C)) / (std::cosh(C) + std::cos(C)); }
  double phi(double z) const {
    const double u = lambda() * z;
    return std::cosh(u) - std::cos(u) - beta() * (std::sinh(u) - std::sin(u));
  }
};
constexpr double kC2 = 4.6940911329741745764;

// ∫_0^L cosh(c(L − z)) φ''(z) dz exactly for the mode (L, C): cosh(c(L − z)) = (e^{cL} e^{−cz} +
// e^{−cL} e^{cz})/2 and φ''/λ² = cosh λz + cos λz − β (sinh λz + sin λz) = Σ_μ a_μ e^{μz} with
//   μ = λ: (1 − β)/2,  μ = −λ: (1 + β)/2,  μ = iλ: (1 + iβ)/2,  μ = −iλ: (1 − iβ)/2,
// so each term is a_μ e^{±cL}/2 · (e^{(μ ∓ c)L} − 1)/(μ ∓ c). Valid away from c = ±λ, ±iλ.
Cd closed_form_profile_integral(Cd c, const ReferenceMode& m) {
  const double lambda = m.lambda(), beta = m.beta(), L = m.L;
  const Cd i(0.0, 1.0);
  const Cd mu[4] = {lambda, -lambda, i * lambda, -i * lambda};
  const Cd a[4] = {(1.0 - beta) / 2.0, (1.0 + beta) / 2.0, (1.0 + i * beta) / 2.0, (1.0 - i * beta) / 2.0};
  Cd total = 0.0;
  for (int k = 0; k < 4; ++k) {
    for (int sign : {-1, 1}) {
      const Cd exponent = mu[k] + double(sign) * c;
      EXPECT_GE(std::abs(exponent) * L, 0.2);
      total += a[k] * std::exp(-double(sign) * c * L) / 2.0 * (std::exp(exponent * L) - 1.0) / exponent;
    }
  }
  return lambda * lambda * total;
}

using testing_support::relative_error;
using testing_support::to_std;

TEST(BodeEffects, SecondModeForceMatchesTheClosedFormOfItsIntegral) {
  const Model& base = registered("ipmc");
  const std::vector<double>& p = base.spec.example.parameters;
  const Observations d = bode_rows(base, {1.0});
  const Ipmc row = Ipmc::observation(d, 0);
  const ipmc::Electrical<double> el = ipmc_detail::electrical(p.data(), row.beam);
  const ipmc::BeamGeometry& geom = row.beam.geometry;
  const ipmc::FirstMode<double> mode{p[6], p[7], row.beam.virtual_mass(p[6])};
  const ReferenceMode ref{geom.L_m, kC2};
  double worst = 0.0;
  // c from the example's parameters at 0.01–20 Hz (|c|L ≤ 1.7): f2 = M(0)/V ∫ cosh(c(L−z))/cosh(cL) φ2'' / (μ_v L).
  for (double f_hz : {0.01, 0.05, 0.3, 1.0, 3.0, 8.6, 20.0}) {
    const double omega = 2.0 * kPi * f_hz;
    const ipmc::ElectricalResponse<double> e = ipmc::electrical_response(el, geom, omega);
    const Cd c = to_std(e.c_1_m);
    const Cd exact_profile = closed_form_profile_integral(c, ref) / std::cosh(c * geom.L_m);
    const Cd exact_f2 = to_std(e.root_moment_per_volt) * exact_profile / (mode.mu_v_kg_m * geom.L_m);
    const double err = relative_error(to_std(ipmc::generalized_force_per_volt_mode(el, geom, mode, omega, 2)), exact_f2);
    worst = std::max(worst, err);
    EXPECT_LE(err, 1e-12) << f_hz << " Hz";
  }
  // Synthetic c with |c|L up to 20 at arg c = 0 … π/3, away from c = ±λ2, ±iλ2 (|λ2 L| = 4.69).
  for (double cL : {0.1, 1.0, 3.0, 7.0, 10.0, 20.0}) {
    for (double angle : {0.0, kPi / 8.0, kPi / 3.0}) {
      const Cd c = std::polar(cL / geom.L_m, angle);
      const Cd exact = closed_form_profile_integral(c, ref) / std::cosh(c * geom.L_m);
      const double err = relative_error(
          to_std(ipmc::moment_profile_integral_mode(Complex<double>(c.real(), c.imag()), geom.L_m, 2)), exact);
      worst = std::max(worst, err);
      EXPECT_LE(err, 1e-12) << "|c|L = " << cL << ", arg c = " << angle;
    }
  }
  std::cout << "[bode] mode-2 force: 24-node quadrature vs closed form, max relative difference " << worst << "\n";
}

TEST(BodeEffects, SecondModeIsPhiTwoFTwoQTwoAndSmallAgainstTheFirstMode) {
  const Model& base = registered("ipmc");
  const Model ext = extended("ipmc", "second_mode");
  const std::vector<double>& pb = base.spec.example.parameters;
  std::vector<double> f;
  for (int k = 0; k <= 60; ++k) f.push_back(0.05 * std::pow(200.0, k / 60.0));  // 0.05–10 Hz, log
  const Observations d = bode_rows(base, f);
  const Ipmc row = Ipmc::observation(d, 0);
  const ipmc::Electrical<double> el = ipmc_detail::electrical(pb.data(), row.beam);
  const ipmc::BeamGeometry& geom = row.beam.geometry;
  const double mu_v = row.beam.virtual_mass(pb[6]);
  const double w1 = pb[6], zeta = pb[7];
  const double phi2_tip = ReferenceMode{geom.L_m, kC2}.phi(geom.L_m);
  EXPECT_NEAR(phi2_tip, -2.0, 1e-13);
  for (double ratio : {6.27, 3.0}) {
    const std::vector<double> pe = with(pb, {1.0, ratio});
    double largest = 0.0, at_hz = 0.0, largest_phase = 0.0, largest_log = 0.0;
    for (std::size_t k = 0; k < f.size(); ++k) {
      const double omega = 2.0 * kPi * f[k];
      // Independently: φ2(L) · M(0)/V ∫cosh(c(L − z))/cosh(cL) φ2'' dz/(μ_v L) · 1/(ω2² − ω² + 2jζ1ω2ω).
      const ipmc::ElectricalResponse<double> e = ipmc::electrical_response(el, geom, omega);
      const Cd c = to_std(e.c_1_m);
      const Cd f2 = to_std(e.root_moment_per_volt) * closed_form_profile_integral(c, ReferenceMode{geom.L_m, kC2}) /
                    std::cosh(c * geom.L_m) / (mu_v * geom.L_m);
      const double w2 = ratio * w1;
      const Cd H2 = phi2_tip * f2 / Cd(w2 * w2 - omega * omega, 2.0 * zeta * w2 * omega);
      const Cd H1 = response(base, d, k, pb);
      const Cd H = response(ext, d, k, pe);
      // The registered model: H − H1 (from |H| and ∠H, so to ~1e-15 of |H| over |H2|).
      EXPECT_LE(std::abs((H - H1) - H2), 1e-12 * std::abs(H)) << f[k] << " Hz, ratio " << ratio;
      // The effect's own term, directly.
      const Cd term = to_std(BodeSecondMode<Ipmc>::contribution(row, pb.data(), pe.data() + pb.size(), f[k]));
      EXPECT_LE(relative_error(term, H2), 1e-12) << f[k] << " Hz, ratio " << ratio;
      const double r = std::abs(H2) / std::abs(H1);
      if (r > largest) {
        largest = r;
        at_hz = f[k];
      }
      largest_phase = std::max(largest_phase, std::abs(wrap(std::arg(H) - std::arg(H1))));
      largest_log = std::max(largest_log, std::abs(std::log(std::abs(H) / std::abs(H1))));
    }
    std::cout << "[bode] second_mode c2 = 1, omega2/omega1 = " << ratio << ": max |H2|/|H1| on 0.05-10 Hz = " << largest
              << " (at " << at_hz << " Hz); changes ln|H| by up to " << largest_log << " Np, the phase by up to "
              << largest_phase << " rad\n";
    if (ratio > 6.0) {
      EXPECT_LT(largest, 0.1);  // small: a quasi-static correction ≈ (ω1/ω2)² times the mode-force ratio
      EXPECT_GT(largest, 0.01);  // but not nothing
    }
  }
}

// ---- all four: exact nesting ------------------------------------------------------------------------

TEST(BodeEffects, AtTheNullEveryRowIsTheBaseModelBitForBit) {
  std::vector<double> f;
  for (int k = 0; k < 12; ++k) f.push_back(0.05 + 0.9 * k);
  for (const char* name : kModels) {
    const Model& base = registered(name);
    const Observations d = bode_rows(base, f);
    for (const Effect* e : Registry::instance().effects_for(name)) {
      const Model ext = compose(base, {e});
      const std::vector<double> p = with(base.spec.example.parameters, e->null_values());
      for (std::size_t i = 0; i < d.size(); ++i) {
        EXPECT_EQ(ext.predict(d, i, p), base.predict(d, i, base.spec.example.parameters)) << name << "+" << e->spec.name << " row " << i;
      }
    }
  }
  // The second mode belongs to the IPMC alone; the others to both models.
  for (const char* effect : {"delay", "extra_pole", "back_relaxation"}) {
    EXPECT_NE(Registry::instance().find_effect("ipmc", effect), nullptr) << effect;
    EXPECT_NE(Registry::instance().find_effect("ipmc_fin", effect), nullptr) << effect;
  }
  EXPECT_NE(Registry::instance().find_effect("ipmc", "second_mode"), nullptr);
  EXPECT_EQ(Registry::instance().find_effect("ipmc_fin", "second_mode"), nullptr);
}

}  // namespace
}  // namespace fitbench::models
