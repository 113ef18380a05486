// fitbench refine on data simulated from the physics (sim/scenarios.h), whose cards do not name the
// effect in them: the shipped files under datasets/, and the behaviour over many seeds.
//
// Statistical tests (names contain "Statistical"): 100 seeded datasets per scenario at the shipped
// strength, on small, fast records (drag: the shipped 12 speeds; ring-downs: the first 300 samples
// of the 1 kHz record, where the effects are largest; tails, links and Bode sweeps: the shipped
// records). Required: clean controls get an effect in at most 2% of seeds; each effect is found
// first in at least 95% of seeds, and a second effect is added in at most 2%. The sanitizer build
// skips them (tools/test.sh): they exercise no code the shipped-dataset tests do not.
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "fitbench/constants.h"
#include "fitbench/core/dataset.h"
#include "fitbench/io/card.h"
#include "fitbench/models/registry.h"
#include "fitbench/refine/refine.h"
#include "fitbench/sim/scenarios.h"
#include "../support/shipped_fit.h"

namespace fitbench {
namespace {

std::string datasets_dir() { return std::string(FITBENCH_SOURCE_DIR) + "/datasets"; }

nlohmann::json truth_of(const std::string& stem) {
  std::ifstream in(datasets_dir() + "/truth/" + stem + ".truth.json");
  return nlohmann::json::parse(in);
}

struct Refined {
  core::Dataset dataset;
  refine::RefineResult result;
};

Refined refine_file(const std::string& stem) {
  const io::Card card = io::read_card(datasets_dir() + "/" + stem + ".json", datasets_dir() + "/" + stem + ".csv");
  const models::Model& m = *models::Registry::instance().find(card.model);
  Refined out;
  out.dataset = core::load_dataset(card, m);
  const core::ParameterTable table = core::make_parameter_table(m, out.dataset);
  out.result = refine::refine(m, out.dataset, table);
  return out;
}

constexpr std::size_t kSeedsForWindows = 100;

using testing_support::covers;

class ShippedUndeclaredEffect : public testing::TestWithParam<std::string> {};

// The right effect first, the final error at the noise level, the base parameters recovered within
// their intervals, and the baseline ones biased (at least one interval missing the truth).
TEST_P(ShippedUndeclaredEffect, RefineNamesTheEffectAndRecoversTheBaseParameters) {
  const std::string stem = GetParam();
  const auto truth = truth_of(stem);
  const Refined r = refine_file(stem);
  const auto& res = r.result;
  ASSERT_FALSE(res.effects_added.empty()) << res.report();
  EXPECT_EQ(res.effects_added.front(), truth["effect"].get<std::string>()) << res.report();
  EXPECT_EQ(res.verdict, "explained") << res.verdict_detail;
  // A free decay from its first sample: the effect, not a window, carries what the base model misses.
  EXPECT_FALSE(res.free_decay.adopted) << res.free_decay.reason;
  const double sigma = truth["noise_sigma"]["value"].get<double>();
  EXPECT_NEAR(res.after.rmse / sigma, 1.0, 0.2) << "final rmse " << res.after.rmse << " against noise " << sigma;
  EXPECT_GT(res.before.rmse, 1.3 * sigma);
  bool baseline_biased = false;
  for (std::size_t k = 0; k < res.bias.size(); ++k) {
    const std::string& name = res.bias[k].name;
    const double t = truth["base_truth"][name]["value"].get<double>();
    if (res.final_fit.parameters[k].parameter.fixed) {  // held by the model (tail_sine's gamma0): no interval
      EXPECT_EQ(res.final_fit.parameters[k].parameter.value, t) << name;
      continue;
    }
    EXPECT_TRUE(covers(res.final_fit.parameters[k], t))
        << name << " = " << res.final_fit.parameters[k].parameter.value << ", truth " << t;
    baseline_biased = baseline_biased || !covers(res.baseline.parameters[k], t);
  }
  if (stem == "tail_101") {
    // A constant offset is orthogonal to k sin γ over a full revolution of evenly spaced angles: the
    // baseline k is unbiased, and with the card's sigma its interval is not widened either.
    EXPECT_FALSE(baseline_biased) << "a bias of the tail angle should not move k";
  } else {
    EXPECT_TRUE(baseline_biased) << "no baseline interval misses the truth: the effect did not bias the base model";
  }
  // The effect's own parameters, too.
  for (const auto& [name, v] : truth["effect_truth"].items()) {
    const core::ParameterEstimate* e = nullptr;
    for (const auto& p : res.final_fit.parameters) {
      if (p.parameter.name == name) e = &p;
    }
    ASSERT_NE(e, nullptr) << name;
    EXPECT_TRUE(covers(*e, v["value"].get<double>())) << name << " = " << e->parameter.value << ", truth " << v["value"];
  }
}

INSTANTIATE_TEST_SUITE_P(Datasets, ShippedUndeclaredEffect,
                         testing::Values("drag_101", "drag_102", "decay_101", "decay_102", "decay_103", "tail_101",
                                         "tail_102", "links_101", "ipmc_101", "ipmc_102"),
                         [](const testing::TestParamInfo<std::string>& info) { return info.param; });

TEST(ShippedCleanControl, NothingIsAddedAndTheResidualIsWhite) {
  for (const std::string stem : {"drag_100", "decay_100", "tail_100", "links_100", "ipmc_100"}) {
    const Refined r = refine_file(stem);
    EXPECT_TRUE(r.result.effects_added.empty()) << stem << "\n" << r.result.report();
    EXPECT_EQ(r.result.verdict, "white") << stem << ": " << r.result.verdict_detail;
    EXPECT_FALSE(r.result.free_decay.adopted) << stem << ": " << r.result.free_decay.reason;
  }
}

// decay_104's hardening spring, x'' + 2ζω x' + ω² x (1 + β x²) = 0, ended `unexplained` until the
// library had amplitude_stiffness, whose e3 is β.
TEST(ShippedHardeningSpring, IsExplainedByAmplitudeStiffnessWithItsBeta) {
  const Refined r = refine_file("decay_104");
  const auto truth = truth_of("decay_104");
  ASSERT_EQ(truth["effect"], "outside_library:hardening_spring");
  ASSERT_FALSE(r.result.effects_added.empty()) << r.result.report();
  EXPECT_EQ(r.result.effects_added.front(), "amplitude_stiffness") << r.result.report();
  EXPECT_EQ(r.result.verdict, "explained") << r.result.verdict_detail;
  EXPECT_FALSE(r.result.free_decay.adopted) << r.result.free_decay.reason;
  const core::ParameterEstimate* e3 = nullptr;
  for (const auto& p : r.result.final_fit.parameters) {
    if (p.parameter.name == "e3") e3 = &p;
  }
  ASSERT_NE(e3, nullptr);
  EXPECT_TRUE(covers(*e3, truth["effect_truth"]["beta"]["value"].get<double>())) << e3->parameter.value;
}

TEST(ShippedOutsideTheLibrary, PeriodicForcingEndsUnexplainedWithoutAWrongEffect) {
  const Refined r = refine_file("decay_115");
  ASSERT_EQ(truth_of("decay_115")["effect"], "outside_library:periodic_forcing");
  EXPECT_EQ(r.result.verdict, "unexplained") << r.result.report();
  EXPECT_TRUE(r.result.effects_added.empty()) << r.result.report();
  EXPECT_NE(r.result.verdict_detail.find("no known effect explains it"), std::string::npos) << r.result.verdict_detail;
  EXPECT_NE(r.result.verdict_detail.find("structured"), std::string::npos) << r.result.verdict_detail;
  EXPECT_FALSE(r.result.free_decay.adopted) << r.result.free_decay.reason;
}

// Ring-downs whose noise is coloured (AR(2), narrow-band AR(3)) and carry no effect: refine adopts the
// AR noise model of the simulated order, adds no effect, and calls the innovations white; every base
// parameter and noise coefficient lies within 3 of its standard errors of the truth (7 to 8 checks on
// one file: 3 standard errors keep the family's false-alarm rate near 2%; the calibration of the 95%
// intervals themselves is tested over 100 seeds in tests/core/noise_test.cc). On decay_105 ζ and v0
// lie 1.98 and 2.28 standard errors from the truth: outside their 95% intervals, inside this.
TEST(ShippedColouredNoise, ArNoiseOfTheSimulatedOrderAndNoEffect) {
  for (const std::string stem : {"decay_105", "decay_106"}) {
    const Refined r = refine_file(stem);
    const auto truth = truth_of(stem);
    const auto& res = r.result;
    EXPECT_EQ(res.verdict, "white") << stem << ": " << res.verdict_detail;
    EXPECT_TRUE(res.effects_added.empty()) << stem << "\n" << res.report();
    ASSERT_EQ(res.noise.kind, core::NoiseKind::kAutoregressive) << stem;
    EXPECT_EQ(res.noise.order(), truth["noise"]["order"].get<std::size_t>()) << stem;
    EXPECT_NE(res.verdict_detail.find("coloured noise: under AR("), std::string::npos) << res.verdict_detail;
    EXPECT_FALSE(res.free_decay.adopted) << stem << ": " << res.free_decay.reason;
    ASSERT_TRUE(res.final_fit.noise.has_value());
    const auto within3 = [](const core::ParameterEstimate& e, double t) {
      return e.stderr_value && std::abs(e.parameter.value - t) <= 3 * *e.stderr_value;
    };
    const auto& a = truth["noise"]["coefficients"];
    ASSERT_EQ(res.final_fit.noise->coefficients.size(), a.size()) << stem;
    for (std::size_t j = 0; j < a.size(); ++j) {
      EXPECT_TRUE(within3(res.final_fit.noise->coefficients[j], a[j].get<double>())) << stem << " a" << j + 1;
    }
    for (std::size_t k = 0; k < res.final_fit.parameters.size(); ++k) {
      const std::string& name = res.final_fit.parameters[k].parameter.name;
      EXPECT_TRUE(within3(res.final_fit.parameters[k], truth["base_truth"][name]["value"].get<double>())) << stem << " " << name;
    }
  }
}

// Ring-downs with coloured noise that DO carry an effect (issue 13: a noise model must never hide a
// deterministic effect): decay_107, Coulomb friction under AR(2) noise; decay_108, a fast-decaying
// second mode (zeta2 0.05 at 6.3 times the frequency: gone after the first fifth of the record) under
// narrow-band AR(3). refine adds that effect and no other, adopts AR noise, ends `explained`, and
// every base and effect parameter lies within 3 standard errors of the truth (as above). decay_107
// used to gain a spurious drift, which only moved the friction's round-1 dead band into a better
// optimum (refine.h: "A better optimum of the current model"); decay_108's second mode failed the
// held-out test while the folds were contiguous blocks, the first of them holding all of the mode.
TEST(ShippedColouredNoise, EffectUnderArNoiseIsFoundAndNothingElse) {
  for (const std::string stem : {"decay_107", "decay_108"}) {
    const Refined r = refine_file(stem);
    const auto truth = truth_of(stem);
    const auto& res = r.result;
    ASSERT_EQ(res.effects_added.size(), 1u) << stem << "\n" << res.report();
    EXPECT_EQ(res.effects_added.front(), truth["effect"].get<std::string>()) << stem;
    EXPECT_EQ(res.verdict, "explained") << stem << ": " << res.verdict_detail;
    EXPECT_EQ(res.noise.kind, core::NoiseKind::kAutoregressive) << stem << "\n" << res.report();
    EXPECT_FALSE(res.free_decay.adopted) << stem << ": " << res.free_decay.reason;
    const auto within3 = [](const core::ParameterEstimate& e, double t) {
      return e.stderr_value && std::abs(e.parameter.value - t) <= 3 * *e.stderr_value;
    };
    for (const auto& p : res.final_fit.parameters) {
      const std::string& name = p.parameter.name;
      const auto& group = truth["base_truth"].contains(name) ? truth["base_truth"] : truth["effect_truth"];
      ASSERT_TRUE(group.contains(name)) << stem << " " << name;
      EXPECT_TRUE(within3(p, group[name]["value"].get<double>()))
          << stem << " " << name << " = " << p.parameter.value << " +- " << p.stderr_value.value_or(0) << ", truth "
          << group[name]["value"];
    }
  }
}

// A ring-down shaken by random ambient forcing: refine adopts the ambient-forcing noise model (no
// deterministic effect) and recovers its intensity q within the reported interval.
TEST(ShippedAmbientForcing, AmbientForcingIsAdoptedAndItsIntensityRecovered) {
  const Refined r = refine_file("decay_109");
  const auto truth = truth_of("decay_109");
  const auto& res = r.result;
  EXPECT_EQ(res.verdict, "white") << res.verdict_detail;
  EXPECT_TRUE(res.effects_added.empty()) << res.report();
  ASSERT_EQ(res.noise.kind, core::NoiseKind::kAmbientForcing) << res.report();
  EXPECT_FALSE(res.free_decay.adopted) << res.free_decay.reason;
  ASSERT_TRUE(res.final_fit.noise && res.final_fit.noise->q && res.final_fit.noise->q_stderr);
  const double q = truth["effect_truth"]["q"]["value"].get<double>();
  EXPECT_NEAR(*res.final_fit.noise->q, q, 1.96 * *res.final_fit.noise->q_stderr)
      << *res.final_fit.noise->q << " +- " << *res.final_fit.noise->q_stderr;
  EXPECT_NEAR(res.final_fit.noise->innovation_sigma, truth["noise_sigma"]["value"].get<double>(),
              0.1 * truth["noise_sigma"]["value"].get<double>());
}

// --- where the free decay begins ---------------------------------------------------------------

double truth_number(const nlohmann::json& truth, const char* group, const char* name) {
  return truth[group][name]["value"].get<double>();
}

// decay_110 is pushed near resonance for two drive periods and released at t_release: refine finds
// the start within one damped period of the release, lists the excluded rows, adds no effect and
// recovers the free decay's zeta and omega within their intervals (the whole-record fit misses both).
TEST(ShippedForcedStart, FreeDecayFoundWithinOnePeriodOfTheRelease) {
  const Refined r = refine_file("decay_110");
  const auto truth = truth_of("decay_110");
  const auto& res = r.result;
  const auto& fd = res.free_decay;
  ASSERT_TRUE(fd.checked) << fd.skipped;
  ASSERT_TRUE(fd.adopted) << fd.reason;
  EXPECT_TRUE(fd.grows) << fd.reason;
  const double zeta = truth_number(truth, "base_truth", "zeta"), omega = truth_number(truth, "base_truth", "omega");
  const double period = 2.0 * kPi / (omega * std::sqrt(1.0 - zeta * zeta));
  EXPECT_LE(std::abs(fd.start_s - truth_number(truth, "effect_truth", "t_release")), period) << fd.start_s;
  EXPECT_TRUE(res.effects_added.empty()) << res.report();
  EXPECT_EQ(res.verdict, "white") << res.verdict_detail;
  EXPECT_NE(res.verdict_detail.find("on the free decay from t = "), std::string::npos) << res.verdict_detail;
  EXPECT_EQ(res.final_fit.metrics.n + fd.rows_excluded, r.dataset.size());
  EXPECT_LT(*fd.rmse_window_after, *fd.rmse_window_before);
  for (const char* name : {"zeta", "omega"}) {
    const double t = truth_number(truth, "base_truth", name);
    const auto& after = res.final_fit.parameters[name == std::string("zeta") ? 1 : 2];
    const auto& before = res.baseline.parameters[name == std::string("zeta") ? 1 : 2];
    ASSERT_EQ(after.parameter.name, name);
    EXPECT_TRUE(covers(after, t)) << name << " = " << after.parameter.value << ", truth " << t;
    EXPECT_FALSE(covers(before, t)) << name << ": the whole-record fit should be biased by the push";
  }
  const nlohmann::json j = res.to_json()["free_decay"];
  EXPECT_TRUE(j["adopted"].get<bool>());
  EXPECT_EQ(j["excluded"]["rows"].get<std::size_t>(), fd.rows_excluded);
  EXPECT_EQ(j["excluded"]["unit"], "s");
  EXPECT_EQ(j["segments"].size(), fd.segments.size());
}

// The overdamped and critically damped releases (decay_111, 112) and the clean ring-downs are free
// decays from their first sample: nothing is excluded (the overdamped fast rate is poorly predicted
// back in time, and the stability test sees that dropping the start changes nothing).
TEST(ShippedFreeDecay, NothingIsExcludedFromFreeDecays) {
  for (const std::string stem : {"decay_000_ipmc_water", "decay_111", "decay_112", "decay_113", "decay_114"}) {
    const Refined r = refine_file(stem);
    EXPECT_FALSE(r.result.free_decay.adopted) << stem << ": " << r.result.free_decay.reason;
    EXPECT_EQ(r.result.final_fit.metrics.n, r.dataset.size()) << stem;
    // Adversarial: every effect of decay is offered; the linear releases get none.
    if (stem != "decay_113" && stem != "decay_114") EXPECT_TRUE(r.result.effects_added.empty()) << stem << "\n" << r.result.report();
    // Damped past and at critical: zeta (>= 1 for decay_111) and omega recovered within their intervals.
    if (stem == "decay_111" || stem == "decay_112") {
      const auto truth = truth_of(stem);
      for (std::size_t k : {1u, 2u}) {
        const auto& p = r.result.final_fit.parameters[k];
        EXPECT_TRUE(covers(p, truth_number(truth, "base_truth", p.parameter.name.c_str())))
            << stem << " " << p.parameter.name << " = " << p.parameter.value;
      }
      if (stem == "decay_111") EXPECT_GT(*r.result.final_fit.parameters[1].ci95_low, 1.0) << "overdamped: zeta > 1";
    }
  }
}

// Adversarial, the false attributions: decay_110's push with the free-decay check switched
// off. Every effect is offered; none is added, and the surrogates are stopped by the attribution
// guards (a second mode larger than the first and at its bounds; friction that needs zeta = 0).
TEST(AttributionGuards, PushWithoutTheWindowGetsNoEffect) {
  const io::Card card0 = io::read_card(datasets_dir() + "/decay_110.json", datasets_dir() + "/decay_110.csv");
  const models::Model& m = *models::Registry::instance().find(card0.model);
  core::Dataset ds = core::load_dataset(card0, m);
  refine::RefineOptions o;
  o.free_decay_check = false;
  o.noise_models = false;  // the guards act on the effects of round 1; the noise models are the slow part
  const auto res = refine::refine(m, ds, core::make_parameter_table(m, ds), o);
  EXPECT_TRUE(res.effects_added.empty()) << res.report();
  bool second_mode_guarded = false;
  for (const auto& c : res.candidates) {
    if (c.effect == "second_mode" && c.fitted && !c.guard.empty()) second_mode_guarded = true;
    if (!c.guard.empty()) {
      EXPECT_FALSE(c.accepted) << c.effect;
      EXPECT_NE(c.reason.find("guard: " + c.guard), std::string::npos) << c.reason;
      EXPECT_EQ(res.to_json()["candidates"][&c - res.candidates.data()]["guard"], c.guard);
    }
  }
  EXPECT_TRUE(second_mode_guarded) << res.report();
}

// The card can switch the check off: every row is kept and the report says why it did not run.
TEST(ShippedForcedStart, CardSwitchesTheCheckOff) {
  const io::Card card0 = io::read_card(datasets_dir() + "/decay_110.json", datasets_dir() + "/decay_110.csv");
  io::Card card = card0;
  card.refine_free_decay_check = false;
  const models::Model& m = *models::Registry::instance().find(card.model);
  core::Dataset ds = core::load_dataset(card, m);
  refine::RefineOptions o;
  o.noise_models = false;  // not what this test is about, and the slowest part of a refine
  const auto res = refine::refine(m, ds, core::make_parameter_table(m, ds), o);
  EXPECT_FALSE(res.free_decay.checked);
  EXPECT_FALSE(res.free_decay.adopted);
  EXPECT_EQ(res.free_decay.skipped, "turned off by the card (\"refine\": {\"free_decay_check\": false})");
  EXPECT_EQ(res.final_fit.metrics.n, ds.size());
  EXPECT_EQ(res.to_json()["free_decay"]["checked"], false);
}

// The two real seismometer ring-downs (../shared/realdata; skipped when absent). The issue's
// independent analysis: the pendulum is still being pushed in the first seconds (Q4_5: the
// half-swing amplitude grows over the first 10 s; Q2_20: a 3 Hz burst in 2.5-7 s), and fitted from
// t >= 10.6 s (Q4_5) or t >= 7 s (Q2_20) the plain fit is at the noise with zeta = 0.115. refine
// must find a forced start within one damped period (about 9 s, SOURCE.md) of those times, add no
// effect, and give a free-decay zeta whose interval holds 0.115.
class RealForcedStart : public testing::TestWithParam<std::pair<std::string, double>> {};

TEST_P(RealForcedStart, FreeDecayFoundAndItsDampingReported) {
  const auto& [name, t_free] = GetParam();
  const std::string card_path = datasets_dir() + "/external/seismometer_" + name + ".json";
  const io::Card card = io::read_card(card_path, "");
  if (!std::ifstream(card.data_path)) {
    GTEST_SKIP() << "real data absent: " << card.data_path << " (../shared/realdata is not on this machine)";
  }
  const models::Model& m = *models::Registry::instance().find(card.model);
  core::Dataset ds = core::load_dataset(card, m);
  const auto res = refine::refine(m, ds, core::make_parameter_table(m, ds));
  ASSERT_TRUE(res.free_decay.adopted) << res.free_decay.reason;
  constexpr double kDampedPeriodS = 9.0;  // SOURCE.md
  EXPECT_LE(std::abs(res.free_decay.start_s - t_free), kDampedPeriodS) << res.free_decay.start_s;
  EXPECT_TRUE(res.effects_added.empty()) << res.report();
  const auto& zeta = res.final_fit.parameters[1];
  ASSERT_EQ(zeta.parameter.name, "zeta");
  EXPECT_TRUE(covers(zeta, 0.115)) << zeta.parameter.value << " [" << zeta.ci95_low.value_or(0) << ", "
                                   << zeta.ci95_high.value_or(0) << "]";
}

INSTANTIATE_TEST_SUITE_P(RealData, RealForcedStart,
                         testing::Values(std::make_pair(std::string("Q4_5"), 10.6), std::make_pair(std::string("Q2_20"), 7.0)),
                         [](const auto& info) { return info.param.first; });

// Over 100 seeds of the forced start: the window is found within one damped period of the release
// and no effect is added in at least 95 of them (issue 14).
TEST(FreeDecayStatistical, ForcedStartFoundInAtLeast95PercentOfSeeds) {
  const sim::Scenario& s = *sim::find_scenario("decay_110");
  const models::Model& m = *models::Registry::instance().find(s.model);
  const double period = 2.0 * kPi / (s.ring.omega * std::sqrt(1.0 - s.ring.zeta * s.ring.zeta));
  std::size_t right = 0, effects = 0;
  for (std::size_t i = 0; i < kSeedsForWindows; ++i) {
    const sim::Simulated simulated = sim::simulate(s, 9100 + 17 * i);
    core::Dataset ds = sim::in_memory_dataset(simulated);
    const auto r = refine::refine(m, ds, core::make_parameter_table(m, ds));
    if (!r.effects_added.empty()) ++effects;
    if (r.free_decay.adopted && std::abs(r.free_decay.start_s - s.ring.force_end) <= period && r.effects_added.empty()) ++right;
  }
  std::cout << "[ stats    ] decay_110: forced start found within a period in " << right << "/" << kSeedsForWindows
            << ", effects added in " << effects << "\n";
  EXPECT_GE(right, kSeedsForWindows * 95 / 100);
  EXPECT_LE(effects, kSeedsForWindows * 2 / 100);
}

// --- adversarial: each effect offered alone to each record shape of issue 14 ---------------------

// The forced start, the over- and critically damped releases and the softening and hardening
// springs (decay_110..114, shipped files), with ONE candidate effect at a time: an effect is added
// only where the record carries it (amplitude_stiffness on the springs), never as a surrogate for a
// push, a damping past critical or a frequency drift. Full-length records: optimised build only.
class AdversarialRefine : public testing::TestWithParam<std::tuple<std::string, std::string>> {};

TEST_P(AdversarialRefine, AnEffectOfferedAloneIsAddedOnlyWhereItIs) {
  const auto& [stem, effect] = GetParam();
  const io::Card card = io::read_card(datasets_dir() + "/" + stem + ".json", datasets_dir() + "/" + stem + ".csv");
  const models::Model& m = *models::Registry::instance().find(card.model);
  core::Dataset ds = core::load_dataset(card, m);
  refine::RefineOptions o;
  for (const models::Effect* e : models::Registry::instance().effects_for("decay")) {
    if (e->spec.name == effect) o.candidates.push_back(e);
  }
  ASSERT_EQ(o.candidates.size(), 1u) << effect;
  const auto r = refine::refine(m, ds, core::make_parameter_table(m, ds), o);
  const nlohmann::json te = truth_of(stem)["effect"];
  const std::string there = te.is_string() ? te.get<std::string>() : "";
  if (there == effect) {
    EXPECT_EQ(r.effects_added, std::vector<std::string>{effect}) << r.report();
  } else {
    EXPECT_TRUE(r.effects_added.empty()) << stem << " (" << there << ") got " << effect << "\n" << r.report();
  }
  // The window: found on the forced start, never on the releases. The springs' early swings, which
  // the linear model cannot carry, are the oscillation itself departing, not a push: no start is
  // claimed, and unless the stiffness effect is offered nothing explains them (no noise model
  // either): the verdict says so.
  EXPECT_EQ(r.free_decay.adopted, stem == "decay_110") << r.report();
  const bool spring = stem == "decay_113" || stem == "decay_114";
  EXPECT_EQ(r.free_decay.departs, spring) << r.free_decay.reason;
  const nlohmann::json fd = r.to_json()["free_decay"];
  EXPECT_EQ(fd.contains("departs") && !fd.at("departs").is_null(), spring) << fd.dump();
  if (spring) EXPECT_GE(fd.at("oscillation_share").get<double>(), refine::kOscillationShare) << fd.dump();
  if (spring && effect != "amplitude_stiffness") {
    EXPECT_EQ(r.verdict, "unexplained") << r.verdict_detail;
    EXPECT_NE(r.verdict_detail.find("departs from the model's own oscillation"), std::string::npos) << r.verdict_detail;
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, AdversarialRefine,
                         testing::Combine(testing::Values("decay_110", "decay_111", "decay_112", "decay_113", "decay_114"),
                                          testing::Values("drift", "quadratic_damping", "coulomb_friction", "second_mode",
                                                          "amplitude_stiffness")),
                         [](const auto& info) { return std::get<0>(info.param) + "_" + std::get<1>(info.param); });

// Over 100 seeds of the softening spring (decay_113, first 300 samples) with every effect offered
// but amplitude_stiffness, the one it carries: no start is claimed (the early swings are the
// oscillation departing, not a push), no effect is added, and the verdict is "unexplained" in at
// least 95 of them; a window or an effect, the false attributions, in at most 2.
TEST(FreeDecayStatistical, SpringWithoutItsEffectIsUnexplainedInAtLeast95PercentOfSeeds) {
  const sim::Scenario& s = *sim::find_scenario("decay_113");
  const models::Model& m = *models::Registry::instance().find(s.model);
  refine::RefineOptions o;
  for (const models::Effect* e : models::Registry::instance().effects_for("decay")) {
    if (e->spec.name != s.effect) o.candidates.push_back(e);
  }
  ASSERT_EQ(s.effect, "amplitude_stiffness");
  std::size_t right = 0, false_attributions = 0;
  for (std::size_t i = 0; i < kSeedsForWindows; ++i) {
    core::Dataset ds = sim::in_memory_dataset(sim::simulate(s, 7000 + i, 300));
    const auto r = refine::refine(m, ds, core::make_parameter_table(m, ds), o);
    if (r.free_decay.adopted || !r.effects_added.empty()) ++false_attributions;
    if (!r.free_decay.adopted && r.effects_added.empty() && r.verdict == "unexplained") ++right;
  }
  std::cout << "[ stats    ] decay_113 without amplitude_stiffness: unexplained without a window or effect in " << right
            << "/" << kSeedsForWindows << ", a window or an effect in " << false_attributions << "\n";
  EXPECT_GE(right, kSeedsForWindows * 95 / 100);
  EXPECT_LE(false_attributions, kSeedsForWindows * 2 / 100);
}

// --- short records: every path of the loop, fast enough for the sanitizer build ----------------

// The first 300 samples of each decay scenario at the first seed of the statistical tests below (7000;
// at the shipped seed, decay_108's 300 samples get a spurious amplitude_stiffness after the second
// mode and AR(3) noise, LR p = 0.0006: one of the rare extra effects the statistical test counts):
// refine names the scenario's effect and no other (nothing for the clean AR-noise
// control), under AR noise where the scenario's noise is AR. Together these run the score tests, the
// multistart global stage, the ODE effects, the guards, the noise candidates, the optimum restart and
// the free-decay check on records short enough for the instrumented build, where tools/test.sh skips
// the full-length shipped-file refines above (they take minutes each there).
class ShortRecordRefine : public testing::TestWithParam<std::string> {};

TEST_P(ShortRecordRefine, TheScenariosEffectAndNoOther) {
  const sim::Scenario& s = *sim::find_scenario(GetParam());
  const models::Model& m = *models::Registry::instance().find(s.model);
  core::Dataset ds = sim::in_memory_dataset(sim::simulate(s, 7000, 300));
  const auto r = refine::refine(m, ds, core::make_parameter_table(m, ds));
  if (s.effect.empty()) {
    EXPECT_TRUE(r.effects_added.empty()) << r.report();
    EXPECT_EQ(r.verdict, "white") << r.verdict_detail;
  } else {
    ASSERT_EQ(r.effects_added.size(), 1u) << r.report();
    EXPECT_EQ(r.effects_added.front(), s.effect) << r.report();
    EXPECT_EQ(r.verdict, "explained") << r.verdict_detail;
  }
  EXPECT_EQ(r.noise.kind, s.ar.coefficients.empty() ? core::NoiseKind::kWhite : core::NoiseKind::kAutoregressive)
      << r.report();
  EXPECT_FALSE(r.free_decay.adopted) << r.free_decay.reason;
}

INSTANTIATE_TEST_SUITE_P(Scenarios, ShortRecordRefine,
                         testing::Values("decay_101", "decay_102", "decay_103", "decay_113", "decay_105", "decay_107",
                                         "decay_108"),
                         [](const testing::TestParamInfo<std::string>& info) { return info.param; });

// --- over seeds --------------------------------------------------------------------------------

struct SeedCase {
  std::string stem;
  std::size_t points;  // 0: the shipped count
};

void PrintTo(const SeedCase& c, std::ostream* os) { *os << c.stem << " (" << c.points << " points)"; }

class StatisticalRefine : public testing::TestWithParam<SeedCase> {};

constexpr std::size_t kSeeds = 100;

TEST_P(StatisticalRefine, RightEffectFirstOrNothingForCleanData) {
  const SeedCase& c = GetParam();
  const sim::Scenario& s = *sim::find_scenario(c.stem);
  const models::Model& m = *models::Registry::instance().find(s.model);
  std::size_t right = 0, added_any = 0, windows = 0, extra = 0;
  std::map<std::string, int> first;
  for (std::size_t i = 0; i < kSeeds; ++i) {
    const sim::Simulated simulated = sim::simulate(s, 7000 + 13 * i, c.points);
    core::Dataset ds = sim::in_memory_dataset(simulated);
    const core::ParameterTable table = core::make_parameter_table(m, ds);
    const auto r = refine::refine(m, ds, table);
    if (r.free_decay.adopted) ++windows;
    if (!r.effects_added.empty()) {
      ++added_any;
      ++first[r.effects_added.front()];
      if (r.effects_added.front() == s.effect) ++right;
      if (r.effects_added.size() > 1) ++extra;  // a second effect where the record carries one at most
    }
  }
  std::string summary;
  for (const auto& [e, k] : first) summary += " " + e + ":" + std::to_string(k);
  if (s.effect.empty()) {
    EXPECT_LE(added_any, kSeeds * 2 / 100) << c.stem << ": effects added to clean data in " << added_any << " of "
                                           << kSeeds << " seeds (first effects:" << summary << ")";
  } else {
    EXPECT_GE(right, kSeeds * 95 / 100) << c.stem << ": " << s.effect << " found first in " << right << " of " << kSeeds
                                        << " seeds (first effects:" << summary << ")";
  }
  // Every record carries one effect at most: a second one is a false attribution.
  EXPECT_LE(extra, kSeeds * 2 / 100) << c.stem << ": a second effect added in " << extra << " of " << kSeeds << " seeds";
  // None of these records has a forced start: a window adopted is a false attribution.
  EXPECT_LE(windows, kSeeds * 2 / 100) << c.stem << ": a forced start claimed in " << windows << " of " << kSeeds << " seeds";
  std::cout << "[ stats    ] " << c.stem << ": " << (s.effect.empty() ? "clean" : s.effect) << ", effect added in "
            << added_any << "/" << kSeeds << ", right first " << right << ", a second effect " << extra << ", windows "
            << windows << "; first:" << summary
            << "\n";
}

// A ring-down shaken by ambient forcing over 100 seeds (decay_109's strength, the first 1000 samples):
// refine adopts the ambient-forcing noise model and adds no effect in at least 95 of them, and adds
// an effect in at most 2. (On the first 500 samples an effect that follows the random swings is kept
// under ambient forcing in about 1 seed of 20: quadratic_damping at LR p = 0.001 on seed 7000.)
TEST(AmbientRefineStatistical, AmbientForcingFoundAndNoEffectInAtLeast95PercentOfSeeds) {
  const sim::Scenario& s = *sim::find_scenario("decay_109");
  const models::Model& m = *models::Registry::instance().find(s.model);
  std::size_t right = 0, effects = 0;
  std::map<std::string, int> noise;
  for (std::size_t i = 0; i < kSeeds; ++i) {
    core::Dataset ds = sim::in_memory_dataset(sim::simulate(s, 7000 + 13 * i, 1000));
    const auto r = refine::refine(m, ds, core::make_parameter_table(m, ds));
    if (!r.effects_added.empty()) ++effects;
    ++noise[r.noise.name()];
    if (r.noise.kind == core::NoiseKind::kAmbientForcing && r.effects_added.empty()) ++right;
  }
  std::string summary;
  for (const auto& [name, k] : noise) summary += " " + name + ":" + std::to_string(k);
  std::cout << "[ stats    ] decay_109 (1000 samples): ambient forcing and no effect in " << right << "/" << kSeeds
            << ", effects added in " << effects << "; noise models:" << summary << "\n";
  EXPECT_GE(right, kSeeds * 95 / 100) << summary;
  EXPECT_LE(effects, kSeeds * 2 / 100);
}

// Effects a noise model explains (refine.h): on the first 500 samples of decay_109 with seed 7013,
// amplitude_stiffness beats both noise models in round 1 (a surrogate for the random swings) and
// ambient forcing is adopted in round 2; under it the stiffness is no longer needed and is removed,
// so nothing is named. The JSON says when it was removed.
TEST(EffectsUnderTheNoiseModel, AnEffectTheAdoptedNoiseModelExplainsIsRemoved) {
  const sim::Scenario& s = *sim::find_scenario("decay_109");
  const models::Model& m = *models::Registry::instance().find(s.model);
  core::Dataset ds = sim::in_memory_dataset(sim::simulate(s, 7013, 500));
  const auto r = refine::refine(m, ds, core::make_parameter_table(m, ds));
  EXPECT_TRUE(r.effects_added.empty()) << r.report();
  EXPECT_EQ(r.noise.kind, core::NoiseKind::kAmbientForcing) << r.report();
  const nlohmann::json j = r.to_json();
  std::size_t removed = 0;
  for (std::size_t k = 0; k < r.candidates.size(); ++k) {
    const auto& c = r.candidates[k];
    if (!c.removed_in_round) {
      EXPECT_TRUE(j["candidates"][k]["removed_in_round"].is_null());
      continue;
    }
    ++removed;
    EXPECT_TRUE(c.added) << c.effect;
    EXPECT_GT(*c.removed_in_round, c.round) << c.effect;
    EXPECT_NE(c.reason.find("removed in round " + std::to_string(*c.removed_in_round) + ": under ambient forcing"),
              std::string::npos) << c.reason;
    EXPECT_EQ(j["candidates"][k]["removed_in_round"], *c.removed_in_round);
  }
  EXPECT_GE(removed, 1u) << r.report();
}

// The over- and critically damped releases over 100 seeds (the first 300 samples): refine adds no
// effect and claims no forced start (each in at most 2 seeds), and the final zeta's 95% interval
// covers the truth in at least 90 seeds (a 95% interval misses in 5 on average; 90 is the lower
// edge of what 100 seeds of a calibrated interval give, P(fewer) ~ 3%); the overdamped fit also
// says zeta > 1 in at least 95.
TEST(ReleaseStatistical, OverAndCriticallyDampedReleasesGetNoEffectAndTheirZeta) {
  for (const char* stem : {"decay_111", "decay_112"}) {
    const sim::Scenario& s = *sim::find_scenario(stem);
    const models::Model& m = *models::Registry::instance().find(s.model);
    std::size_t effects = 0, windows = 0, covered = 0, above_one = 0;
    for (std::size_t i = 0; i < kSeeds; ++i) {
      core::Dataset ds = sim::in_memory_dataset(sim::simulate(s, 8300 + 11 * i, 300));
      const auto r = refine::refine(m, ds, core::make_parameter_table(m, ds));
      if (!r.effects_added.empty()) ++effects;
      if (r.free_decay.adopted) ++windows;
      const auto& zeta = r.final_fit.parameters[1];
      EXPECT_EQ(zeta.parameter.name, "zeta");
      if (covers(zeta, s.ring.zeta)) ++covered;
      if (zeta.parameter.value > 1.0) ++above_one;
    }
    std::cout << "[ stats    ] " << stem << " (zeta " << s.ring.zeta << "): effects " << effects << ", windows " << windows
              << ", zeta covered " << covered << ", zeta > 1 " << above_one << " of " << kSeeds << "\n";
    EXPECT_LE(effects, kSeeds * 2 / 100) << stem;
    EXPECT_LE(windows, kSeeds * 2 / 100) << stem;
    EXPECT_GE(covered, kSeeds * 90 / 100) << stem;
    if (s.ring.zeta > 1.0) EXPECT_GE(above_one, kSeeds * 95 / 100) << stem;
  }
}

INSTANTIATE_TEST_SUITE_P(Scenarios, StatisticalRefine,
                         testing::Values(SeedCase{"drag_100", 0}, SeedCase{"drag_101", 0}, SeedCase{"drag_102", 0},
                                         SeedCase{"decay_100", 300}, SeedCase{"decay_101", 300},
                                         SeedCase{"decay_102", 300}, SeedCase{"decay_103", 300},
                                         SeedCase{"decay_113", 300}, SeedCase{"decay_114", 300},
                                         SeedCase{"decay_105", 300}, SeedCase{"decay_106", 300},
                                         SeedCase{"decay_107", 300}, SeedCase{"decay_108", 300},
                                         SeedCase{"tail_100", 0}, SeedCase{"tail_101", 0}, SeedCase{"tail_102", 0},
                                         SeedCase{"links_100", 0}, SeedCase{"links_101", 0},
                                         SeedCase{"ipmc_100", 0}, SeedCase{"ipmc_101", 0}, SeedCase{"ipmc_102", 0}),
                         [](const testing::TestParamInfo<SeedCase>& info) { return info.param.stem; });

}  // namespace
}  // namespace fitbench
