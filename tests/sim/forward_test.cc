// Forward models fed by a fit JSON (fitbench/sim/forward.h): 000 eq. 52 reduces to eq. 51, the
// thrust balances the drag at the self-propelled speed, Lighthill's travelling-wave efficiency, the
// efficiency bound of a tail whose slope is in phase with its displacement, the Bode columns against
// the model's own response, phase unwrapping, the reader's errors, and the prediction's standard
// deviation from the fit's covariance against a Monte Carlo spread.
#include "fitbench/sim/forward.h"

#include <cmath>
#include <complex>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../support/example_fit_json.h"
#include "fitbench/core/fit.h"
#include "fitbench/core/synth.h"
#include "fitbench/errors.h"
#include "fitbench/models/bode.h"
#include "fitbench/models/ipmc.h"
#include "fitbench/models/ipmc_fin.h"
#include "../support/common.h"

namespace fitbench::sim::forward {
namespace {

using nlohmann::json;
using testing_support::kPi;

using testing_support::example_fit_json;

TailModel ipmc_tail() { return TailModel::from_json(example_fit_json<models::Ipmc>(), "ipmc.json", false); }
TailModel fin_tail() { return TailModel::from_json(example_fit_json<models::IpmcFin>(), "fin.json", false); }

// 000 Table I.
BodyDrag table1_drag() { return {0.12, 218e-4, 1000.0}; }

std::string error_of(const json& j, bool allow_unconverged = false) {
  try {
    TailModel::from_json(j, "fit.json", allow_unconverged);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

using testing_support::contains;

// ---- speed: 000 eqs. 51, 52 -----------------------------------------------------------------------

TEST(ForwardSpeed, Eq52WithOneHarmonicIsEq51AtFourOverPiTheAmplitude) {
  const BodyDrag drag = table1_drag();
  const double m = virtual_mass_per_length(0.04, 1000.0, 1.0);
  for (const double A : {0.5, 3.3}) {
    for (const double omega : {0.7, 6.0, 20.0}) {
      for (const double H : {1e-4, 3e-3}) {
        const double Hd = 0.05;
        const double u52 = speed_eq52(m, A, omega, {H}, {Hd}, drag);
        const double u51 = speed_eq51(m, 4.0 * A / kPi, omega, H, Hd, drag);
        EXPECT_NEAR(u52, u51, 1e-12 * u51) << "A " << A << " omega " << omega << " |H| " << H;
      }
    }
  }
}

TEST(ForwardSpeed, TimeAveragesReproduceEqs51And52OfTheModelResponse) {
  const TailModel tail = fin_tail();
  const BodyDrag drag = table1_drag();
  const double m = virtual_mass_per_length(tail.tail_width_m(), 1000.0, 1.0);
  for (const double f : {0.2, 0.8, 2.5}) {
    const double omega = 2.0 * kPi * f;
    Drive sine{Wave::kSine, 3.3, 1};
    const double u = self_propelled_speed(tip_averages(tip_harmonics(tail, sine, f), f), m, drag);
    const TipPhasors r = tail.response(f);
    EXPECT_NEAR(u, speed_eq51(m, 3.3, omega, std::abs(r.H), std::abs(r.H_d), drag), 1e-12 * u);

    Drive square{Wave::kSquare, 3.3, 3};
    const double us = self_propelled_speed(tip_averages(tip_harmonics(tail, square, f), f), m, drag);
    std::vector<double> H, Hd;
    for (int n : {1, 3, 5}) {
      H.push_back(std::abs(tail.response(n * f).H));
      Hd.push_back(std::abs(tail.response(n * f).H_d));
    }
    EXPECT_NEAR(us, speed_eq52(m, 3.3, omega, H, Hd, drag), 1e-12 * us);
  }
}

TEST(ForwardSpeed, SquareWaveHarmonicsAreTheFourierSeries) {
  const auto h = drive_harmonics({Wave::kSquare, 2.0, 3});
  ASSERT_EQ(h.size(), 3u);
  EXPECT_EQ(h[0].n, 1);
  EXPECT_EQ(h[1].n, 3);
  EXPECT_EQ(h[2].n, 5);
  EXPECT_DOUBLE_EQ(h[0].amplitude_V, 8.0 / kPi);
  EXPECT_DOUBLE_EQ(h[2].amplitude_V, 8.0 / (5.0 * kPi));
  // The partial sums converge to the square wave: at ωt = π/2 the series is (4A/π)(1 − 1/3 + 1/5 − …).
  const auto many = drive_harmonics({Wave::kSquare, 2.0, 20000});
  double v = 0.0;
  for (const auto& k : many) v += k.amplitude_V * std::sin(k.n * kPi / 2.0);
  EXPECT_NEAR(v, 2.0, 1e-4);
  EXPECT_THROW(drive_harmonics({Wave::kSquare, 2.0, 0}), InputError);
  EXPECT_THROW(drive_harmonics({Wave::kSine, -1.0, 1}), InputError);
}

// ---- Lighthill: thrust, power, efficiency -------------------------------------------------------

TEST(ForwardLighthill, ThrustAtTheSelfPropelledSpeedIsTheDrag) {
  const BodyDrag drag = table1_drag();
  for (const TailModel& tail : {ipmc_tail(), fin_tail()}) {
    const double m = virtual_mass_per_length(tail.tail_width_m(), 1000.0, 1.0);
    for (const Wave wave : {Wave::kSine, Wave::kSquare}) {
      for (const double f : {0.1, 0.7, 3.0}) {
        const Swimming s = self_propelled(tip_averages(tip_harmonics(tail, {wave, 3.3, 3}, f), f), m, drag);
        ASSERT_GT(s.U_m_s, 0.0);
        EXPECT_NEAR(s.thrust_N, drag.force_N(s.U_m_s), 1e-10 * drag.force_N(s.U_m_s)) << tail.model() << " f " << f;
      }
    }
  }
}

TEST(ForwardLighthill, TravellingWaveHasLighthillsEfficiency) {
  // w = a sin(ωt − kz): H = a e^{−jkz}, H_d = −jk H; phase speed V = ω/k; η = (1 + U/V)/2, and the
  // power splits into T U plus the wake's ½ m U <W²>, W = ẇ + U w_x = aω(1 − U/V) cos(·).
  const double a = 2e-3, k = 30.0, f = 1.5, omega = 2.0 * kPi * f, V = omega / k, m = 0.4;
  const std::complex<double> H = a * std::exp(std::complex<double>(0.0, -k * 0.05));
  const std::vector<TipHarmonic> tip = {{1, 1.0, {H, std::complex<double>(0.0, -k) * H}}};
  const TipAverages avg = tip_averages(tip, f);
  EXPECT_NEAR(avg.wdot_wx, -0.5 * a * a * omega * k, 1e-12 * a * a * omega * k);
  for (const double ratio : {0.0, 0.3, 0.8}) {
    const double U = ratio * V;
    const Swimming s = swimming_at_speed(avg, m, U);
    EXPECT_NEAR(s.thrust_N, 0.25 * m * a * a * (omega * omega - U * U * k * k), 1e-12 * m * a * a * omega * omega);
    if (U > 0.0) {
      EXPECT_NEAR(s.efficiency, 0.5 * (1.0 + ratio), 1e-12);
      const double wake = 0.5 * m * U * 0.5 * std::pow(a * omega * (1.0 - ratio), 2);
      EXPECT_NEAR(s.power_W, s.thrust_N * U + wake, 1e-12 * s.power_W);
    }
  }
}

TEST(ForwardLighthill, InPhaseSlopeBoundsTheEfficiencyByOneHalfNotZero) {
  // ipmc: H1d(L) = φ1'(L)/φ1(L) H1(L), a real positive ratio, so <ẇ w_x> = 0 and at the speed of
  // eq. 51 η = C_D ρ S / (2 C_D ρ S + m A² |H_d|²) ≤ ½, tending to ½ (not 0) as A, and U, go to 0.
  const TailModel tail = ipmc_tail();
  const BodyDrag drag = table1_drag();
  const double m = virtual_mass_per_length(tail.tail_width_m(), 1000.0, 1.0);
  const double cds = drag.C_D * drag.rho_kg_m3 * drag.S_m2;
  for (const double f : {0.1, 1.0, 8.6, 20.0}) {
    const TipPhasors r = tail.response(f);
    const std::complex<double> ratio = r.H_d / r.H;
    EXPECT_NEAR(ratio.imag(), 0.0, 1e-12 * std::abs(ratio));
    EXPECT_NEAR(ratio.real(), models::ipmc::first_mode_dphi(0.023, 0.023) / models::ipmc::first_mode_phi(0.023, 0.023),
                1e-12 * std::abs(ratio));
    for (const double A : {3.3, 1e-3, 1e-7}) {
      const Swimming s = self_propelled(tip_averages(tip_harmonics(tail, {Wave::kSine, A, 1}, f), f), m, drag);
      const double Hd = std::abs(r.H_d);
      const double expected = cds / (2.0 * cds + m * A * A * Hd * Hd);
      EXPECT_NEAR(s.efficiency, expected, 1e-12) << "f " << f << " A " << A;
      EXPECT_LE(s.efficiency, 0.5);
      EXPECT_GT(s.efficiency, 0.0);
      if (A == 1e-7) {
        EXPECT_LT(s.U_m_s, 1e-6);
        EXPECT_NEAR(s.efficiency, 0.5, 1e-9);  // U → 0, η → ½
      }
    }
  }
}

TEST(ForwardLighthill, FinTailEfficiencyIsBetweenZeroAndOneAndPowerSplits) {
  const TailModel tail = fin_tail();
  const BodyDrag drag = table1_drag();
  const double m = virtual_mass_per_length(tail.tail_width_m(), 1000.0, 1.0);
  for (const double f : {0.1, 0.5, 1.0, 3.0, 10.0}) {
    for (const Wave wave : {Wave::kSine, Wave::kSquare}) {
      const TipAverages a = tip_averages(tip_harmonics(tail, {wave, 3.3, 3}, f), f);
      const Swimming s = self_propelled(a, m, drag);
      EXPECT_GT(s.efficiency, 0.0);
      EXPECT_LE(s.efficiency, 1.0);
      // E = ½ m U <W²>, <W²> = <ẇ²> + 2U<ẇ w_x> + U²<w_x²>; P = T U + E.
      const double U = s.U_m_s;
      const double wake = 0.5 * m * U * (a.wdot2 + 2.0 * U * a.wdot_wx + U * U * a.wx2);
      EXPECT_NEAR(s.power_W, s.thrust_N * U + wake, 1e-12 * s.power_W);
      // The fin tail's slope is in phase with its displacement too (forward.h): η ≤ ½.
      EXPECT_LE(s.efficiency, 0.5 + 1e-12);
    }
  }
}

TEST(ForwardLighthill, FinTailSlopeIsInPhaseWithItsDisplacement) {
  // H3d/H3 = φ1'(L0)/(φ1(L0) + D φ1'(L0)): the 2×2 solve scales both by the same factor.
  const TailModel tail = fin_tail();
  const double phi = models::ipmc::first_mode_phi(0.023, 0.018), dphi = models::ipmc::first_mode_dphi(0.023, 0.018);
  const double expected = dphi / (phi + 0.040 * dphi);
  for (const double f : {0.05, 0.75, 3.0, 30.0}) {
    const TipPhasors r = tail.response(f);
    const std::complex<double> ratio = r.H_d / r.H;
    EXPECT_NEAR(ratio.real(), expected, 1e-12 * expected) << "f " << f;
    EXPECT_NEAR(ratio.imag(), 0.0, 1e-12 * expected) << "f " << f;
  }
}

TEST(ForwardLighthill, CrossTermCarriesThePhaseDifference) {
  // <ẇ w_x> = ½ a² ω |H||H_d| sin(∠H_d − ∠H) for one harmonic.
  const double f = 0.9, omega = 2.0 * kPi * f, a = 2.0;
  for (const double delta : {-2.0, -0.3, 0.0, 0.4, 1.5707963267948966, 3.0}) {
    const std::complex<double> H = std::polar(1.3e-3, 0.7), Hd = std::polar(0.04, 0.7 + delta);
    const TipAverages avg = tip_averages({{1, a, {H, Hd}}}, f);
    const double expected = 0.5 * a * a * omega * std::abs(H) * std::abs(Hd) * std::sin(delta);
    EXPECT_NEAR(avg.wdot_wx, expected, 1e-15 + 1e-12 * std::abs(expected)) << "delta " << delta;
  }
}

// ---- Bode columns ---------------------------------------------------------------------------------

TEST(ForwardBode, MagnitudeIsTheModelsOwnResponse) {
  const json j = example_fit_json<models::Ipmc>();
  const TailModel tail = TailModel::from_json(j, "ipmc.json", false);
  // The model computed directly, as its derived() does.
  models::Observations obs;
  obs.constants = models::Ipmc::spec().example.constants;
  const models::Ipmc row{0.0, models::bode::kMagnitude, 1.0, models::ipmc_detail::BeamConstants::from(obs)};
  const std::vector<double> p = models::Ipmc::spec().example.parameters;
  PredictOptions o;
  const std::vector<double> f = {0.05, 1.0, 7.3};
  const auto rows = predict_table(tail, f, o);
  ASSERT_EQ(rows.size(), 3u);
  for (std::size_t k = 0; k < f.size(); ++k) {
    const auto direct = row.response(p.data(), f[k]);
    const double mag = abs(direct.w_per_V);
    EXPECT_EQ(rows[k][0], f[k]);
    EXPECT_NEAR(rows[k][1], mag, 1e-14 * mag);
    EXPECT_NEAR(rows[k][2], 20.0 * std::log10(mag), 1e-12);
    EXPECT_NEAR(rows[k][4], abs(direct.slope_per_V), 1e-14 * abs(direct.slope_per_V));
  }
  // And through the CSV text (12 significant digits).
  std::istringstream csv(predict_csv(tail, f, o));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "f_Hz,mag_m_per_V,mag_dB_re_1m_per_V,phase_deg,slope_mag_rad_per_V,slope_phase_deg");
  std::getline(csv, line);
  std::getline(csv, line);  // f = 1 Hz
  const double mag_csv = std::stod(line.substr(line.find(',') + 1));
  const double mag = abs(row.response(p.data(), 1.0).w_per_V);
  EXPECT_NEAR(mag_csv, mag, 1e-11 * mag);
}

TEST(ForwardBode, FinTailIsH3AtTheFinTip) {
  const TailModel tail = fin_tail();
  models::Observations obs;
  obs.constants = models::IpmcFin::spec().example.constants;
  obs.variables = {{"f", {1.0}}, {"component", {1.0}}, {"H", {1.0}}};
  const models::IpmcFin row = models::IpmcFin::observation(obs, 0);
  const std::vector<double> p = models::IpmcFin::spec().example.parameters;
  const auto direct = row.response(p.data(), 0.75);
  const TipPhasors r = tail.response(0.75);
  EXPECT_EQ(r.H, std::complex<double>(direct.w_per_V.re, direct.w_per_V.im));
  EXPECT_EQ(r.H_d, std::complex<double>(direct.slope_per_V.re, direct.slope_per_V.im));
}

TEST(ForwardBode, PhaseIsUnwrappedWhereTheRawArgWraps) {
  const TailModel tail = ipmc_tail();
  const std::vector<double> f = frequency_range(0.01, 300.0, 200, true);
  const auto rows = predict_table(tail, f, PredictOptions{});
  bool raw_wraps = false;
  for (std::size_t k = 0; k < f.size(); ++k) {
    const double raw = std::arg(tail.response(f[k]).H) * 180.0 / kPi;
    if (k > 0) {
      const double raw_prev = std::arg(tail.response(f[k - 1]).H) * 180.0 / kPi;
      raw_wraps = raw_wraps || std::abs(raw - raw_prev) > 180.0;
      EXPECT_LT(std::abs(rows[k][3] - rows[k - 1][3]), 180.0) << "f " << f[k];
      EXPECT_LT(std::abs(rows[k][5] - rows[k - 1][5]), 180.0) << "f " << f[k];
    }
    // Unwrapped = raw + a whole number of turns.
    const double turns = (rows[k][3] - raw) / 360.0;
    EXPECT_NEAR(turns, std::round(turns), 1e-9);
  }
  EXPECT_TRUE(raw_wraps) << "the test range should take the raw phase across ±180°";
  EXPECT_GT(rows.front()[3], -180.0);
  EXPECT_LE(rows.front()[3], 180.0);
  EXPECT_LT(rows.back()[3], -180.0);  // past the resonance and the electrical lag
}

TEST(ForwardBode, UnwrapPhaseFollowsTheSmallestSteps) {
  const double d = kPi / 180.0;
  const std::vector<double> raw = {170 * d, 179 * d, -175 * d, -100 * d, 100 * d, 3 * kPi};
  const std::vector<double> u = unwrap_phase(raw);
  const std::vector<double> expected = {170 * d, 179 * d, 185 * d, 260 * d, 100 * d, kPi};
  ASSERT_EQ(u.size(), expected.size());
  for (std::size_t k = 0; k < u.size(); ++k) EXPECT_NEAR(u[k], expected[k], 1e-12) << k;
  EXPECT_NEAR(unwrap_phase({-kPi})[0], kPi, 1e-15);  // the start is in (−π, π]
}

// ---- frequency lists --------------------------------------------------------------------------

TEST(ForwardFrequencies, RangeAndChecks) {
  const auto lin = frequency_range(1.0, 3.0, 5, false);
  EXPECT_EQ(lin, (std::vector<double>{1.0, 1.5, 2.0, 2.5, 3.0}));
  const auto lg = frequency_range(0.1, 10.0, 3, true);
  EXPECT_EQ(lg.front(), 0.1);
  EXPECT_NEAR(lg[1], 1.0, 1e-15);
  EXPECT_EQ(lg.back(), 10.0);
  EXPECT_THROW(frequency_range(0.0, 1.0, 5, true), InputError);
  EXPECT_THROW(frequency_range(2.0, 1.0, 5, false), InputError);
  EXPECT_THROW(frequency_range(1.0, 2.0, 1, false), InputError);
  EXPECT_THROW(check_frequencies({1.0, 1.0}, "x"), InputError);
  EXPECT_THROW(check_frequencies({2.0, 1.0}, "x"), InputError);
  EXPECT_THROW(check_frequencies({0.0}, "x"), InputError);
  EXPECT_THROW(check_frequencies({}, "x"), InputError);
  EXPECT_NO_THROW(check_frequencies({0.5, 1.0, 2.0}, "x"));
}

// ---- reading the fit JSON -------------------------------------------------------------------------

TEST(ForwardReader, ParametersInSpecOrderByName) {
  json j = example_fit_json<models::IpmcFin>();
  j["parameters"]["Gamma2_im"]["value"] = 0.25;
  const TailModel t = TailModel::from_json(j, "fin.json", false);
  ASSERT_EQ(t.parameters().size(), 10u);
  EXPECT_EQ(t.parameters()[9], 0.25);
  EXPECT_EQ(t.parameters()[0], 2.48e-5);
  EXPECT_EQ(t.tail_width_m(), 0.040);
  EXPECT_EQ(*t.fluid_density(), 1000.0);
  EXPECT_EQ(ipmc_tail().tail_width_m(), 0.015);
  EXPECT_FALSE(ipmc_tail().fluid_density());
}

TEST(ForwardReader, UnsupportedModelNamesTheFieldAndTheSupportedOnes) {
  json j = example_fit_json<models::Ipmc>();
  j["model"] = "drag";
  const std::string e = error_of(j);
  EXPECT_TRUE(contains(e, "fit.json: model")) << e;
  EXPECT_TRUE(contains(e, "ipmc, ipmc_fin")) << e;
}

TEST(ForwardReader, UnconvergedIsRefusedUnlessAllowed) {
  json j = example_fit_json<models::Ipmc>();
  j["status"] = "not_converged";
  const std::string e = error_of(j);
  EXPECT_TRUE(contains(e, "fit.json: status")) << e;
  EXPECT_TRUE(contains(e, "--allow-unconverged")) << e;
  EXPECT_EQ(error_of(j, true), "(no error)");
}

TEST(ForwardReader, MissingOrMalformedFieldsAreNamed) {
  json j = example_fit_json<models::IpmcFin>();
  j["constants"].erase("L0");
  EXPECT_TRUE(contains(error_of(j), "fit.json: constants.L0")) << error_of(j);

  j = example_fit_json<models::Ipmc>();
  j["parameters"].erase("zeta1");
  EXPECT_TRUE(contains(error_of(j), "fit.json: parameters.zeta1")) << error_of(j);

  j = example_fit_json<models::Ipmc>();
  j["parameters"]["alpha0"]["value"] = nullptr;  // how fitbench writes a non-finite value
  EXPECT_TRUE(contains(error_of(j), "fit.json: parameters.alpha0.value")) << error_of(j);

  j = example_fit_json<models::Ipmc>();
  j["constants"]["L"]["unit"] = "mm";
  EXPECT_TRUE(contains(error_of(j), "fit.json: constants.L.unit")) << error_of(j);

  j = example_fit_json<models::Ipmc>();
  j["constants"].erase("mu_v");  // no source for the virtual mass: the model's own check, with the file
  EXPECT_TRUE(contains(error_of(j), "fit.json: constants")) << error_of(j);
  EXPECT_TRUE(contains(error_of(j), "mu_v")) << error_of(j);

  j = example_fit_json<models::IpmcFin>();
  j["constants"]["L1"]["value"] = 0.010;  // L1 < L0: the model's fin-geometry rule
  EXPECT_TRUE(contains(error_of(j), "fit.json: constants")) << error_of(j);

  j = example_fit_json<models::Ipmc>();
  j["constants"]["b7"] = {{"value", 1.0}, {"unit", "m"}};
  EXPECT_TRUE(contains(error_of(j), "fit.json: constants.b7")) << error_of(j);

  EXPECT_TRUE(contains(error_of(json::array()), "fit.json")) << error_of(json::array());
  json no_model = example_fit_json<models::Ipmc>();
  no_model.erase("model");
  EXPECT_TRUE(contains(error_of(no_model), "fit.json: model")) << error_of(no_model);
}

TEST(ForwardReader, DragFitJson) {
  const json d = testing_support::fit_document("drag", {{"C_D", 0.12, "1", std::nullopt}},
                                                {{"S", 0.0218, "m^2", std::nullopt}, {"rho", 1000.0, "kg/m^3", std::nullopt}});
  const BodyDrag b = BodyDrag::from_json(d, "drag.json", false);
  EXPECT_EQ(b.C_D, 0.12);
  EXPECT_EQ(b.S_m2, 0.0218);
  EXPECT_EQ(b.rho_kg_m3, 1000.0);
  json no_s = d;
  no_s["constants"].erase("S");
  try {
    BodyDrag::from_json(no_s, "drag.json", false);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "drag.json: constants.S")) << e.what();
  }
  json wrong = d;
  wrong["model"] = "ipmc";
  EXPECT_THROW(BodyDrag::from_json(wrong, "drag.json", false), InputError);
}

TEST(ForwardPredict, SpeedNeedsTheDragAndOneFluid) {
  const TailModel tail = fin_tail();
  PredictOptions o;
  o.quantity = Quantity::kSpeed;
  EXPECT_THROW(predict_table(tail, {1.0}, o), InputError);
  o.drag = BodyDrag{0.12, 218e-4, 998.0};  // the tail was fitted at 1000 kg/m³
  try {
    predict_table(tail, {1.0}, o);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "fin.json: constants.rho")) << e.what();
  }
  o.drag = table1_drag();
  const auto rows = predict_table(tail, {0.5, 1.0}, o);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].size(), 2u);
  EXPECT_GT(rows[1][1], 0.0);
  o.quantity = Quantity::kEfficiency;
  const auto eff = predict_table(tail, {0.5, 1.0}, o);
  EXPECT_EQ(eff[1].size(), 5u);
  EXPECT_EQ(eff[1][1], rows[1][1]);  // the same U
}

// The ipmc example with a covariance of alpha0 and r2: 1% standard errors, correlation 0.7 (the size a
// beam-alone fit with kappa_e held gives, datasets/ipmc_100).
json ipmc_fit_with_covariance() {
  json j = example_fit_json<models::Ipmc>();
  const double a = j["parameters"]["alpha0"]["value"].get<double>(), r = j["parameters"]["r2"]["value"].get<double>();
  const double sa = 0.01 * a, sr = 0.01 * r, rho = 0.7;
  j["covariance"] = {{"available", true},
                     {"parameters", {"alpha0", "r2"}},
                     {"covariance", {{sa * sa, rho * sa * sr}, {rho * sa * sr, sr * sr}}},
                     {"correlation", {{1.0, rho}, {rho, 1.0}}},
                     {"reciprocal_condition", 0.1},
                     {"not_identifiable", json::array()},
                     {"message", ""}};
  return j;
}

// σ of the prediction (linearised, from the fit's covariance) against the spread of 4000 predictions
// at parameters drawn from N(p, C) (seeded): within 5% (the sampling error of a standard deviation
// from 4000 draws is 1.1%) for the Bode level and phase and for the speed under a square wave.
TEST(ForwardSigma, LinearisedSigmaMatchesTheMonteCarloSpread) {
  const json fit = ipmc_fit_with_covariance();
  const TailModel tail = TailModel::from_json(fit, "fit.json", false);
  ASSERT_EQ(tail.free_names(), (std::vector<std::string>{"alpha0", "r2"}));
  const std::vector<double> f = {0.1, 1.0, 5.0};
  PredictOptions bode;
  PredictOptions speed;
  speed.quantity = Quantity::kSpeed;
  speed.drive = {Wave::kSquare, 3.3, 3};
  speed.drag = table1_drag();
  const auto bode_sigma = predict_sigma(tail, f, bode);
  const auto speed_sigma = predict_sigma(tail, f, speed);

  const Eigen::Matrix2d L = tail.covariance().llt().matrixL();
  const Eigen::Vector2d p0(fit["parameters"]["alpha0"]["value"].get<double>(),
                           fit["parameters"]["r2"]["value"].get<double>());
  core::NormalSource normal(20261214);
  constexpr int kDraws = 4000;
  // Running sums of each sampled column: level [dB] (1), phase [deg] (3), speed (speed column 1).
  std::vector<Eigen::Vector3d> sum(f.size(), Eigen::Vector3d::Zero()), sum2(f.size(), Eigen::Vector3d::Zero());
  for (int k = 0; k < kDraws; ++k) {
    const Eigen::Vector2d z(normal.next(), normal.next());
    const Eigen::Vector2d p = p0 + L * z;
    const TailModel drawn = tail.with_parameter("alpha0", p(0)).with_parameter("r2", p(1));
    const auto b = predict_table(drawn, f, bode);
    const auto u = predict_table(drawn, f, speed);
    for (std::size_t i = 0; i < f.size(); ++i) {
      const Eigen::Vector3d v(b[i][2], b[i][3], u[i][1]);
      sum[i] += v;
      sum2[i] += v.cwiseProduct(v);
    }
  }
  for (std::size_t i = 0; i < f.size(); ++i) {
    const Eigen::Vector3d mean = sum[i] / kDraws;
    const Eigen::Vector3d sd = ((sum2[i] / kDraws - mean.cwiseProduct(mean)) * kDraws / (kDraws - 1.0)).cwiseSqrt();
    const double linear[3] = {bode_sigma[i][2], bode_sigma[i][3], speed_sigma[i][1]};
    const char* names[3] = {"level dB", "phase deg", "speed m/s"};
    for (int c = 0; c < 3; ++c) {
      EXPECT_GT(linear[c], 0.0) << names[c] << " at " << f[i] << " Hz";
      EXPECT_NEAR(sd(c) / linear[c], 1.0, 0.05) << names[c] << " at " << f[i] << " Hz: Monte Carlo " << sd(c)
                                                << ", linearised " << linear[c];
    }
  }
  EXPECT_EQ(bode_sigma[0][0], 0.0);  // f itself is exact
}

TEST(ForwardSigma, CsvGivesASigmaColumnAfterEachQuantity) {
  EXPECT_EQ(csv_header(Quantity::kSpeed, true), "f_Hz,U_m_per_s,U_m_per_s_sigma");
  EXPECT_EQ(csv_header(Quantity::kEfficiency, true),
            "f_Hz,U_m_per_s,U_m_per_s_sigma,thrust_N,thrust_N_sigma,power_W,power_W_sigma,efficiency_1,efficiency_1_sigma");
  EXPECT_EQ(csv_header(Quantity::kSpeed), "f_Hz,U_m_per_s");
  const TailModel tail = TailModel::from_json(ipmc_fit_with_covariance(), "fit.json", false);
  PredictOptions o;
  o.quantity = Quantity::kSpeed;
  o.drag = table1_drag();
  o.with_sigma = true;
  const std::string csv = predict_csv(tail, {1.0}, o);
  const auto rows = predict_table(tail, {1.0}, o);
  const auto sigma = predict_sigma(tail, {1.0}, o);
  char expected[200];
  std::snprintf(expected, sizeof expected, "f_Hz,U_m_per_s,U_m_per_s_sigma\n1,%.12g,%.12g\n", rows[0][1], sigma[0][1]);
  EXPECT_EQ(csv, expected);
}

TEST(ForwardSigma, WithoutACovarianceTheSigmaIsRefusedWithTheFitsReason) {
  json j = example_fit_json<models::Ipmc>();
  j["covariance"]["available"] = false;
  j["covariance"]["message"] = "the Jacobian is rank deficient";
  const TailModel tail = TailModel::from_json(j, "fit.json", false);
  PredictOptions o;
  o.with_sigma = true;
  try {
    predict_csv(tail, {1.0}, o);
    FAIL() << "no covariance, yet a sigma";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "fit.json: covariance.available: no covariance of the fitted parameters, so no uncertainty of the "
              "prediction (covariance.available is not true: the Jacobian is rank deficient); drop --sigma, or "
              "refit so that the covariance is available");
  }
  o.with_sigma = false;
  EXPECT_NO_THROW(predict_csv(tail, {1.0}, o));  // the values alone need no covariance
}

TEST(ForwardSigma, MalformedCovarianceIsNamed) {
  json j = ipmc_fit_with_covariance();
  j["covariance"]["parameters"] = {"alpha0", "k"};  // not even a parameter of the document: the fit reader's rule
  EXPECT_TRUE(contains(error_of(j), "fit.json: covariance.parameters[1]: must name a parameter of the document")) << error_of(j);
  // A fit (not read from a document) whose covariance names what the model lacks.
  core::FitResult fit = core::FitResult::from_json(ipmc_fit_with_covariance(), "fit.json");
  fit.free_names[1] = "k";
  try {
    TailModel::from_fit(fit, "fit.json", false);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "fit.json: covariance.parameters: \"k\" is not a parameter of the model");
  }
  j = ipmc_fit_with_covariance();
  j["covariance"]["covariance"] = {{1e-8}};
  EXPECT_TRUE(contains(error_of(j), "fit.json: covariance.covariance: must be a 2 x 2 matrix")) << error_of(j);
  j = ipmc_fit_with_covariance();
  j["covariance"]["covariance"][1][1] = -1.0;
  EXPECT_TRUE(contains(error_of(j), "the variance of r2 is negative")) << error_of(j);
}

}  // namespace
}  // namespace fitbench::sim::forward
