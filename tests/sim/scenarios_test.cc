// The simulated scenarios: the shipped files are what the table generates, byte for byte, and load as
// the in-memory rows; the cards and CSV comments do not give the effect away; the base model fits the
// clean controls (its 95% intervals cover the base truth) and visibly misses on every effect dataset;
// for the kinematics and Bode scenarios the base model with the effect, at the truth file's values, is
// the simulated physics exactly.
#include "fitbench/constants.h"
#include "fitbench/sim/scenarios.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/errors.h"
#include "fitbench/io/card.h"
#include "fitbench/io/units.h"
#include "fitbench/models/effect.h"
#include "fitbench/models/registry.h"

#include "../support/shipped_fit.h"

namespace fitbench::sim {

// gtest prints a scenario (a test parameter) by its stem, not as bytes.
void PrintTo(const Scenario& s, std::ostream* os) { *os << s.stem; }

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kDatasets = fs::path(FITBENCH_SOURCE_DIR) / "datasets";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

const models::Model& model_of(const Scenario& s) { return *models::Registry::instance().find(s.model); }

core::FitResult fit_shipped(const Scenario& s) {
  const std::string base = (kDatasets / s.stem).string();
  const io::Card card = io::read_card(base + ".json", base + ".csv");
  const auto& model = *models::Registry::instance().find(card.model);
  core::Dataset ds = core::load_dataset(card, model);
  return core::fit(model, ds, core::make_parameter_table(model, ds));
}

// RMSE in units of the noise: √(χ²/n), which is rmse/σ when every row has the same σ and weighs the
// Bode family's channels (ln-magnitude and phase, of different σ) each by its own.
double rmse_over_sigma(const core::FitResult& r) { return std::sqrt(r.metrics.chi2 / static_cast<double>(r.metrics.n)); }

core::FitResult fit_in_memory(const Simulated& sim, const models::Model& model) {
  core::Dataset ds = in_memory_dataset(sim);
  return core::fit(model, ds, core::make_parameter_table(model, ds));
}

double truth_value(const json& truth, const std::string& group, const std::string& name) {
  return truth.at(group).at(name).at("value").get<double>();
}

// Lower-case alphanumeric words ("second_mode" -> "second", "mode").
// The lower-cased words of `text`; an identifier with underscores is one word ("kappa_e", the ipmc
// model's own parameter, is not the quadratic-damping effect's "kappa").
std::set<std::string> words(const std::string& text) {
  std::set<std::string> out;
  std::string w;
  for (const char c : text + " ") {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '_') {
      w += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    } else if (!w.empty()) {
      out.insert(w);
      w.clear();
    }
  }
  return out;
}

std::string comment_lines(const std::string& csv) {
  std::istringstream in(csv);
  std::string line, out;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '#') out += line + "\n";
  }
  return out;
}

class SimScenario : public testing::TestWithParam<Scenario> {};

std::string scenario_name(const testing::TestParamInfo<Scenario>& info) { return info.param.stem; }

TEST(SimScenarioTable, HasTheStemsWithDistinctSeeds) {
  std::set<std::string> stems;
  std::set<std::uint64_t> seeds;
  for (const auto& s : scenarios()) {
    stems.insert(s.stem);
    seeds.insert(s.seed);
    EXPECT_EQ(find_scenario(s.stem), &s);
  }
  EXPECT_EQ(stems, (std::set<std::string>{"drag_100", "drag_101", "drag_102", "decay_100", "decay_101", "decay_102",
                                           "decay_103", "decay_104", "decay_105", "decay_106", "decay_107",
                                           "decay_108", "decay_109", "decay_110", "decay_111", "decay_112",
                                           "decay_113", "decay_114", "decay_115", "tail_100", "tail_101", "tail_102", "links_100",
                                           "links_101", "ipmc_000_alone", "ipmc_000_tail1", "ipmc_000_tail2",
                                           "ipmc_000_tail3", "ipmc_000_tail4", "ipmc_001_strip1", "ipmc_001_strip2",
                                           "ipmc_100", "ipmc_101", "ipmc_102"}));
  EXPECT_EQ(seeds.size(), scenarios().size());
  EXPECT_EQ(find_scenario("decay_999"), nullptr);
  EXPECT_EQ(scenario_stems(),
            "drag_100, drag_101, drag_102, decay_100, decay_101, decay_102, decay_103, decay_104, decay_105, decay_106, "
            "decay_107, decay_108, decay_109, decay_110, decay_111, decay_112, decay_113, decay_114, decay_115, "
            "tail_100, tail_101, tail_102, links_100, links_101, ipmc_000_alone, ipmc_000_tail1, ipmc_000_tail2, ipmc_000_tail3, "
            "ipmc_000_tail4, ipmc_001_strip1, ipmc_001_strip2, ipmc_100, ipmc_101, ipmc_102");
}

TEST_P(SimScenario, SameSeedSameBytesOtherSeedOtherNoise) {
  const Scenario& s = GetParam();
  const Simulated a = simulate(s, s.seed), b = simulate(s, s.seed), c = simulate(s, s.seed + 1);
  EXPECT_EQ(a.csv, b.csv);
  EXPECT_EQ(card_text(a), card_text(b));
  EXPECT_EQ(truth_text(a), truth_text(b));
  EXPECT_NE(a.csv, c.csv);
  EXPECT_EQ(a.observations.size(), s.points * a.channels);
  EXPECT_EQ(simulate(s, s.seed, 40).observations.size(), 40u * a.channels);
  EXPECT_EQ(a.channels, model_of(s).spec.channels.empty() ? 1u : model_of(s).spec.channels.size());
  EXPECT_THROW(simulate(s, s.seed, 1), InputError);
}

TEST_P(SimScenario, ShippedFilesAreWhatTheScenarioGeneratesByteForByte) {
  const Scenario& s = GetParam();
  const Simulated sim = simulate(s, s.seed);
  const fs::path base = kDatasets / s.stem;
  ASSERT_TRUE(fs::exists(base.string() + ".csv")) << "regenerate: " << generator_command(s, s.seed);
  EXPECT_EQ(slurp(base.string() + ".csv"), sim.csv) << generator_command(s, s.seed);
  EXPECT_EQ(slurp(base.string() + ".json"), card_text(sim)) << generator_command(s, s.seed);
  EXPECT_EQ(slurp(kDatasets / "truth" / (s.stem + ".truth.json")), truth_text(sim)) << generator_command(s, s.seed);
  EXPECT_EQ(sim.card["provenance"]["seed"], s.seed);
  EXPECT_EQ(sim.card["provenance"]["truth"], "truth/" + s.stem + ".truth.json");
  EXPECT_EQ(sim.truth["generator"], "fitbench simulate " + s.stem + " --seed " + std::to_string(s.seed) +
                                        " -o datasets/" + s.stem + ".csv");
}

// The in-memory rows (what the fits of the tests below use) are the shipped file as the loader reads
// it: the same rows in the same order (a multi-output model's channels stacked channel after
// channel), equal to the file's 10 significant digits.
TEST_P(SimScenario, ShippedFileLoadsAsTheInMemoryRows) {
  const Scenario& s = GetParam();
  const Simulated sim = simulate(s, s.seed);
  const std::string base = (kDatasets / s.stem).string();
  const io::Card card = io::read_card(base + ".json", base + ".csv");
  const core::Dataset ds = core::load_dataset(card, model_of(s));
  const core::Dataset memory = in_memory_dataset(sim);
  EXPECT_EQ(ds.channels, memory.channels);
  EXPECT_EQ(ds.rows_in_file, memory.rows_in_file);
  if (memory.row_sigma.empty()) {
    ASSERT_TRUE(ds.output_sigma.has_value());
    EXPECT_NEAR(*ds.output_sigma, *memory.output_sigma, 5e-12 * s.sigma);
    EXPECT_TRUE(ds.row_sigma.empty());
  } else {  // the Bode family: a level channel and a phase channel, weighted row by row
    EXPECT_FALSE(ds.output_sigma.has_value());
    EXPECT_FALSE(memory.output_sigma.has_value());
    ASSERT_EQ(ds.row_sigma.size(), memory.row_sigma.size());
    for (std::size_t i = 0; i < ds.row_sigma.size(); ++i) {
      EXPECT_NEAR(ds.row_sigma[i], memory.row_sigma[i], 5e-12 * memory.row_sigma[i]) << "row " << i;
    }
  }
  EXPECT_EQ(ds.data.constants.size(), memory.data.constants.size());
  for (const auto& [name, value] : memory.data.constants) {
    EXPECT_NEAR(ds.data.constants.at(name), value, 1e-12 * value) << name;
  }
  ASSERT_EQ(ds.data.variables.size(), memory.data.variables.size());
  // The scale of a value is the largest of its variable within its channel (a Bode magnitude of 1e-3
  // m/V is not compared at the scale of a phase of 3 rad).
  const auto& spec = model_of(s).spec;
  const std::vector<double>* channel =
      spec.channel_variable.empty() ? nullptr : &memory.data.variable(spec.channel_variable);
  for (const auto& [name, column] : memory.data.variables) {
    const auto& loaded = ds.data.variable(name);
    ASSERT_EQ(loaded.size(), column.size()) << name;
    EXPECT_EQ(ds.data.units.at(name), memory.data.units.at(name)) << name;
    std::map<double, double> scale;  // channel number (0 without channels) -> largest |value|
    for (std::size_t i = 0; i < column.size(); ++i) {
      double& m = scale[channel ? (*channel)[i] : 0.0];
      m = std::max(m, std::fabs(column[i]));
    }
    for (std::size_t i = 0; i < column.size(); ++i) {
      ASSERT_NEAR(loaded[i], column[i], 1e-9 * scale[channel ? (*channel)[i] : 0.0])
          << s.stem << " " << name << " row " << i;
    }
  }
}

TEST_P(SimScenario, CardAndCsvCommentsDoNotGiveTheEffectAway) {
  const Scenario& s = GetParam();
  const Simulated sim = simulate(s, s.seed);
  const std::string text = card_text(sim) + comment_lines(sim.csv);
  const std::set<std::string> found = words(text);
  for (const char* w : {"offset", "friction", "quadratic", "mode", "modes", "hardening", "drift", "linear", "coulomb",
                        "damping", "damped", "spring", "stick", "sticking", "second", "nonlinear", "laminar", "kappa",
                        "beta", "delta", "effect", "clean", "control", "gauge", "harmonic", "bias",
                        "saturation", "saturates", "saturated", "clip", "clipped", "cam", "cams", "law", "arctan",
                        "atan", "stop", "stops", "limit", "flat", "clamp", "clamped", "lambda", "delay", "delayed",
                        "latency", "relaxation", "relaxes", "relaxing", "push", "pushed", "pushing", "forced",
                        "forcing", "ambient", "shaking", "shaken", "machine", "stiffness", "softening",
                        "stiff", "soft", "autoregressive", "coloured", "colored", "correlated", "overdamped",
                        "critical", "critically", "periodic", "resonance", "hum"}) {
    EXPECT_EQ(found.count(w), 0u) << "the card or CSV comments of " << s.stem << " say \"" << w << "\"";
  }
  for (const auto& other : scenarios()) {
    if (!other.effect.empty()) EXPECT_EQ(text.find(other.effect), std::string::npos) << other.effect;
  }
  // What the card does say: the sensor's noise, in the column's unit, on the output (every channel).
  const auto& spec = model_of(s).spec;
  std::vector<models::VariableSpec> responses = spec.channels;
  if (responses.empty()) responses = {spec.output};
  ASSERT_EQ(sim.channel_sigma.size(), responses.size());
  for (std::size_t k = 0; k < responses.size(); ++k) {
    const auto& r = responses[k];
    const json& column = sim.card["columns"].at(r.name);
    ASSERT_TRUE(column.contains("sigma")) << r.name;
    const io::Units& units = io::Units::instance();
    const std::string unit = column["unit"].get<std::string>();
    double sigma_si = 0.0;
    if (unit.rfind("dB(", 0) == 0) {  // a level: its sigma in dB is the ln-magnitude residual's, × ln(10)/20
      ASSERT_TRUE(r.logarithmic) << r.name;
      sigma_si = std::log(10.0) / 20.0 * column["sigma"].get<double>();
    } else {
      const std::string si = !r.si_unit.empty() ? r.si_unit : units.si_unit_for(unit, r.name);  // decay's y: any unit
      sigma_si = units.to_si(unit, si, r.name).difference(column["sigma"].get<double>());
    }
    // 12 significant digits on the card (2e-6 m is 0.002 mm, not 0.0019999999999999996).
    EXPECT_NEAR(sigma_si, sim.channel_sigma[k], 5e-12 * sim.channel_sigma[k]) << r.name;
  }
  // s.sigma is every channel's sigma, or (Bode) the rms of the channels' residual sigmas.
  double mean_square = 0.0;
  for (const double c : sim.channel_sigma) mean_square += c * c / static_cast<double>(sim.channel_sigma.size());
  EXPECT_NEAR(std::sqrt(mean_square), s.sigma, 1e-12 * s.sigma);
}

TEST_P(SimScenario, TruthFileGivesEveryNumberWithItsUnit) {
  const Scenario& s = GetParam();
  const json truth = simulate(s, s.seed).truth;
  EXPECT_EQ(truth["seed"], s.seed);
  EXPECT_TRUE(truth["noise_sigma"].contains("unit"));
  EXPECT_EQ(truth["effect"].is_null(), s.effect.empty());
  EXPECT_EQ(truth["effect_truth"].is_null(), s.effect.empty());
  for (const char* group : {"base_truth", "effect_truth", "settings"}) {
    if (truth[group].is_null()) continue;
    for (const auto& [name, q] : truth[group].items()) {
      if (!q.is_object()) continue;
      EXPECT_TRUE(q.contains("value") && q.contains("unit")) << group << "." << name;
    }
  }
  const auto& parameters = model_of(s).spec.parameters;
  EXPECT_EQ(truth["base_truth"].size(), parameters.size());
  for (const auto& p : parameters) EXPECT_TRUE(truth["base_truth"].contains(p.name)) << p.name;
}

// The clean controls: the base model is the physics, so its 95% intervals cover the base truth.
TEST(SimScenarioFit, CleanControlsFitCoverTheBaseTruthWithinTheirIntervals) {
  for (const auto& s : scenarios()) {
    if (!s.effect.empty()) continue;
    const core::FitResult r = fit_shipped(s);
    ASSERT_TRUE(r.converged()) << s.stem << ": " << r.solver_message;
    ASSERT_TRUE(r.covariance_available) << s.stem << ": " << r.covariance_message;
    const json truth = simulate(s, s.seed).truth;
    for (const auto& e : r.parameters) {
      const double t = truth_value(truth, "base_truth", e.parameter.name);
      if (e.parameter.fixed) {  // tail_sine's gamma0, held at its truth
        EXPECT_EQ(e.parameter.value, t) << s.stem << " " << e.parameter.name;
        continue;
      }
      if (e.identified == false) {  // no interval (core/identifiability.h): the band it would have been
        EXPECT_TRUE(testing_support::unidentified_band_covers(e, t, r.identifiability->quantile))
            << s.stem << " " << e.parameter.name << " = " << e.parameter.value;
        continue;
      }
      EXPECT_LE(*e.ci95_low, t) << s.stem << " " << e.parameter.name << " = " << e.parameter.value;
      EXPECT_GE(*e.ci95_high, t) << s.stem << " " << e.parameter.name << " = " << e.parameter.value;
    }
    EXPECT_NEAR(r.metrics.reduced_chi2, 1.0, 4.0 * std::sqrt(2.0 / static_cast<double>(r.metrics.dof))) << s.stem;
  }
}

// Over 100 seeds the intervals of the clean controls cover the base truth about 95% of the time:
// the base truth (y0 = X/cos ψ, φ = −ψ) is what the model means, and the simulator is unbiased.
TEST(SimScenarioFit, CleanControlIntervalsCoverTheBaseTruthAbout95PercentOfSeeds) {
  for (const char* stem : {"drag_100", "decay_100", "tail_100", "links_100", "ipmc_100"}) {
    const Scenario& s = *find_scenario(stem);
    const auto& model = model_of(s);
    const json truth = simulate(s, s.seed).truth;
    std::vector<int> covered(model.num_parameters(), 0);
    constexpr int kSeeds = 100;
    for (int k = 0; k < kSeeds; ++k) {
      const core::FitResult r = fit_in_memory(simulate(s, 1000 + static_cast<std::uint64_t>(k)), model);
      ASSERT_TRUE(r.converged() && r.covariance_available) << stem << " seed " << 1000 + k;
      for (std::size_t j = 0; j < r.parameters.size(); ++j) {
        const auto& e = r.parameters[j];
        if (e.parameter.fixed) {
          ++covered[j];  // held at its truth
          continue;
        }
        const double t = truth_value(truth, "base_truth", e.parameter.name);
        covered[j] += *e.ci95_low <= t && t <= *e.ci95_high;
      }
    }
    for (std::size_t j = 0; j < covered.size(); ++j) {
      // Binomial(100, 0.95): standard deviation 2.2 points; 4 of them below 95.
      EXPECT_GE(covered[j], 86) << stem << " " << model.spec.parameters[j].name;
      std::printf("[ coverage ] %s %s: %d/100\n", stem, model.spec.parameters[j].name.c_str(), covered[j]);
    }
  }
}

// Every effect dataset: the base model's best fit leaves an RMSE clearly above the noise.
TEST(SimScenarioFit, EffectDatasetsLeaveTheBaseModelWellAboveTheNoise) {
  for (const auto& s : scenarios()) {
    if (s.effect.empty()) continue;
    const core::FitResult r = fit_shipped(s);
    ASSERT_TRUE(r.converged()) << s.stem << ": " << r.solver_message;
    const double ratio = rmse_over_sigma(r);
    std::printf("[ rmse/sigma ] %s (%s): %.3f\n", s.stem.c_str(), s.effect.c_str(), ratio);
    EXPECT_GT(ratio, 1.4) << s.stem;
    EXPECT_LT(ratio, 5.0) << s.stem;
    // Not a lucky seed: the excess is there for other noise too.
    double lowest = 1e300;
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      const core::FitResult other = fit_in_memory(simulate(s, seed), model_of(s));
      lowest = std::min(lowest, rmse_over_sigma(other));
    }
    EXPECT_GT(lowest, 1.25) << s.stem;
  }
}

// The largest |prediction − physics| over the rows (ln(prediction/physics) on logarithmic rows) of the
// base model extended by the scenario's effect, at base_truth followed by effect_truth, against the
// noise-free simulation `clean` of the same scenario. Sets *name to the composed model's name.
double truth_error(const Scenario& s, const json& truth, const Simulated& clean, std::string* name) {
  const models::Model& base = model_of(s);
  std::vector<const models::Effect*> effects;
  std::vector<double> p;
  for (const auto& ps : base.spec.parameters) p.push_back(truth_value(truth, "base_truth", ps.name));
  if (!s.effect.empty()) {
    const models::Effect* e = models::Registry::instance().find_effect(s.model, s.effect);
    if (!e) {
      ADD_FAILURE() << s.stem << ": effect " << s.effect << " of " << s.model << " is not registered";
      return INFINITY;
    }
    effects.push_back(e);
    for (const auto& ps : e->spec.parameters) p.push_back(truth_value(truth, "effect_truth", ps.name));
    EXPECT_EQ(truth["effect_truth"].size(), e->spec.parameters.size()) << s.stem;
  }
  const models::Model composed = models::compose(base, effects);
  *name = composed.spec.name;
  const auto& obs = clean.observations;
  const auto& y = obs.variable(base.spec.output.name);
  double worst = 0.0;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    const double prediction = composed.predict(obs, i, p);
    const double error = composed.logarithmic_row(obs, i) ? std::log(prediction / y[i]) : prediction - y[i];
    worst = std::max(worst, std::fabs(error));
  }
  return worst;
}

// The kinematics scenarios' truth is exact: the base model extended by the scenario's effect,
// evaluated at base_truth followed by effect_truth, is the noise-free simulation (for links_101: the
// small-angle phasors A_j e^{iDelta_j} = sum lambda_i e^{i delta_i} with c_cam = 1 give the exact cam
// chain), to rounding.
TEST(SimScenarioTruth, KinematicsTruthWithItsEffectIsTheNoiseFreePhysics) {
  int checked = 0;
  for (Scenario s : scenarios()) {
    if (s.model != "tail_sine" && s.model != "link_harmonics") continue;
    const json truth = simulate(s, s.seed).truth;
    s.sigma = 0.0;
    std::string name;
    const double worst = truth_error(s, truth, simulate(s, s.seed), &name);
    EXPECT_LT(worst, 1e-12) << s.stem << " (" << name << "): max |prediction - physics| = " << worst;
    std::printf("[ truth ] %s %s: max |prediction - physics| = %.3g rad\n", s.stem.c_str(), name.c_str(), worst);
    ++checked;
  }
  EXPECT_EQ(checked, 5);
}

// The Bode scenarios' truth is exact too: the base model (ipmc, ipmc_fin), with the scenario's effect
// (delay, back_relaxation) when it has one, at base_truth followed by effect_truth, is the noise-free
// simulation, to rounding: ln(prediction/physics) on the magnitude rows, prediction − physics on the
// phase rows. The effect stems need the effects registered (models/effects/bode_*.h).
TEST(SimScenarioTruth, BodeTruthWithItsEffectIsTheNoiseFreePhysics) {
  int checked = 0;
  for (Scenario s : scenarios()) {
    if (s.model != "ipmc" && s.model != "ipmc_fin") continue;
    ++checked;
    const json truth = simulate(s, s.seed).truth;
    s.bode.level_sigma_dB = 0.0;
    s.bode.phase_sigma = 0.0;
    std::string name;
    const double worst = truth_error(s, truth, simulate(s, s.seed), &name);
    EXPECT_LT(worst, 1e-12) << s.stem << " (" << name << "): max |prediction - physics| = " << worst;
    std::printf("[ truth ] %s %s: max |prediction - physics| = %.3g (Np or rad)\n", s.stem.c_str(), name.c_str(),
                worst);
  }
  EXPECT_EQ(checked, 10);
}

// The numbers in the header table of scenarios.h: RMSE/sigma of the base fit at the shipped seed and
// its mean over the seeds 1..50. Slow; run with --gtest_also_run_disabled_tests.
TEST(SimScenarioFit, DISABLED_PrintRmseOverSigmaForTheHeaderTable) {
  for (const auto& s : scenarios()) {
    const double shipped = rmse_over_sigma(fit_shipped(s));
    double sum = 0.0;
    constexpr int kSeeds = 50;
    for (int k = 1; k <= kSeeds; ++k) {
      sum += rmse_over_sigma(fit_in_memory(simulate(s, static_cast<std::uint64_t>(k)), model_of(s)));
    }
    std::printf("[ rmse/sigma ] %-14s %-34s shipped %.3f, mean over seeds 1..%d %.3f\n", s.stem.c_str(),
                s.effect.empty() ? "(control)" : s.effect.c_str(), shipped, kSeeds, sum / kSeeds);
  }
}

// --- The ring-downs of real records (issues 13 and 14), decay_105..115 ---

// The lag-k sample autocorrelation of x (mean removed).
double sample_autocorrelation(const std::vector<double>& x, std::size_t k) {
  double mean = 0.0;
  for (const double v : x) mean += v / static_cast<double>(x.size());
  double c0 = 0.0, ck = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    c0 += (x[i] - mean) * (x[i] - mean);
    if (i >= k) ck += (x[i] - mean) * (x[i - k] - mean);
  }
  return ck / c0;
}

// Least-squares AR(p) fit of x (the normal equations, solved by Gaussian elimination): the
// coefficients and the residual (innovation) std. dev.
std::pair<std::vector<double>, double> least_squares_ar(const std::vector<double>& x, std::size_t p) {
  std::vector<std::vector<double>> a(p, std::vector<double>(p + 1, 0.0));
  for (std::size_t i = p; i < x.size(); ++i) {
    for (std::size_t r = 0; r < p; ++r) {
      for (std::size_t c = 0; c < p; ++c) a[r][c] += x[i - 1 - r] * x[i - 1 - c];
      a[r][p] += x[i - 1 - r] * x[i];
    }
  }
  for (std::size_t c = 0; c < p; ++c) {
    for (std::size_t r = 0; r < p; ++r) {
      if (r == c) continue;
      const double f = a[r][c] / a[c][c];
      for (std::size_t k = c; k <= p; ++k) a[r][k] -= f * a[c][k];
    }
  }
  std::vector<double> phi(p);
  for (std::size_t r = 0; r < p; ++r) phi[r] = a[r][p] / a[r][r];
  double ss = 0.0;
  for (std::size_t i = p; i < x.size(); ++i) {
    double e = x[i];
    for (std::size_t k = 0; k < p; ++k) e -= phi[k] * x[i - 1 - k];
    ss += e * e;
  }
  return {phi, std::sqrt(ss / static_cast<double>(x.size() - p))};
}

// The AR measurement noise of decay_105..108 has the properties their truth files state: from a long
// record (200000 samples) of the same noise, the lag-1 autocorrelation is the stated one within 4
// standard errors (Bartlett's formula from the exact autocorrelation), the stated one is about −0.5,
// the least-squares AR(p) fit recovers the coefficients and the innovation std. dev. within 4 standard
// errors (σ_e/√(2N) for the std. dev.), and the first recorded sample is already stationary (over 2000
// seeds its variance is γ0 within 4 standard errors, √(2/2000) γ0).
TEST(SimRealRecords, ArNoiseHasTheStatedAutocorrelationAndInnovationSigma) {
  for (const char* stem : {"decay_105", "decay_106", "decay_107", "decay_108"}) {
    const Scenario& s = *find_scenario(stem);
    ASSERT_FALSE(s.ar.coefficients.empty()) << stem;
    const json truth = simulate(s, s.seed).truth;
    const json& noise = truth.at("noise");
    EXPECT_EQ(noise.at("model"), "ar");
    EXPECT_EQ(noise.at("coefficients").get<std::vector<double>>(), s.ar.coefficients);
    EXPECT_EQ(noise.at("innovation_sigma").at("value").get<double>(), s.ar.innovation_sigma);
    EXPECT_EQ(noise.at("innovation_sigma").at("unit"), "m");
    EXPECT_NEAR(noise.at("stationary_sigma").at("value").get<double>(), s.sigma, 1e-12 * s.sigma);
    const double stated_rho1 = noise.at("autocorrelation_lag1").get<double>();
    EXPECT_NEAR(stated_rho1, -0.5, 0.02) << stem;

    const std::vector<double> gamma = ar_autocovariance(s.ar, 400);
    const double rho1 = gamma[1] / gamma[0];
    EXPECT_NEAR(stated_rho1, rho1, 1e-12);
    constexpr std::size_t kN = 200000;
    core::NormalSource source(s.seed);
    const std::vector<double> x = ar_noise(s.ar, kN, source);
    // Bartlett: var r1 = (1/N) Σ_{k>=1} (ρ_{k+1} + ρ_{k−1} − 2 ρ1 ρ_k)².
    double bartlett = 0.0;
    for (std::size_t k = 1; k < 399; ++k) {
      const double v = gamma[k + 1] / gamma[0] + gamma[k - 1] / gamma[0] - 2.0 * rho1 * gamma[k] / gamma[0];
      bartlett += v * v;
    }
    const double se_rho1 = std::sqrt(bartlett / kN);
    const double r1 = sample_autocorrelation(x, 1);
    EXPECT_NEAR(r1, rho1, 4.0 * se_rho1) << stem;
    const auto [phi, innovation] = least_squares_ar(x, s.ar.coefficients.size());
    EXPECT_NEAR(innovation, s.ar.innovation_sigma, 4.0 * s.ar.innovation_sigma / std::sqrt(2.0 * kN)) << stem;
    for (std::size_t k = 0; k < phi.size(); ++k) {
      // The coefficients' standard errors are at most about 1/√N each (σ_e² (XᵀX)⁻¹ ≤ 1/N for these
      // polynomials): 4/√N = 0.009.
      EXPECT_NEAR(phi[k], s.ar.coefficients[k], 4.0 / std::sqrt(static_cast<double>(kN))) << stem << " phi" << k + 1;
    }
    std::printf("[ ar noise ] %s: lag-1 %.4f (theory %.4f, se %.4f), innovation sigma %.4g m (truth %.4g m), "
                "AR fit", stem, r1, rho1, se_rho1, innovation, s.ar.innovation_sigma);
    for (const double c : phi) std::printf(" %.4f", c);
    std::printf("\n");
    constexpr int kSeeds = 2000;
    double first = 0.0;
    for (int k = 0; k < kSeeds; ++k) {
      core::NormalSource one(static_cast<std::uint64_t>(k) + 1);
      const double v = ar_noise(s.ar, 1, one)[0];
      first += v * v / kSeeds;
    }
    EXPECT_NEAR(first, gamma[0], 4.0 * std::sqrt(2.0 / kSeeds) * gamma[0]) << stem;
  }
}

// The shipped AR-noise records: the noise in them (the record minus the noise-free physics of the same
// scenario) is the scenario's AR recursion for the shipped seed, and for the controls the noise of the
// last 0.4 s (400 samples) has about the stated std. dev. and a clearly negative lag-1 autocorrelation.
TEST(SimRealRecords, ShippedArRecordsCarryTheirAutoregressiveNoise) {
  for (const char* stem : {"decay_105", "decay_106", "decay_107", "decay_108"}) {
    const Scenario& s = *find_scenario(stem);
    const Simulated sim = simulate(s, s.seed);
    const auto& t = sim.observations.variable("t");
    const auto& y = sim.observations.variable("y");
    Scenario quiet = s;
    quiet.ar.innovation_sigma = 0.0;
    const Simulated clean_sim = simulate(quiet, s.seed);
    const auto& clean = clean_sim.observations.variable("y");
    core::NormalSource source(s.seed);
    const std::vector<double> n = ar_noise(s.ar, t.size(), source);
    std::vector<double> rest;
    for (std::size_t i = 0; i < t.size(); ++i) {
      ASSERT_NEAR(y[i] - clean[i], n[i], 1e-15) << stem << " row " << i;
      if (t[i] >= 0.6) rest.push_back(y[i] - clean[i]);
    }
    if (!s.effect.empty()) continue;
    double ss = 0.0;
    for (const double v : rest) ss += v * v / static_cast<double>(rest.size());
    EXPECT_NEAR(std::sqrt(ss) / s.sigma, 1.0, 0.2) << stem;  // 400 correlated samples
    EXPECT_LT(sample_autocorrelation(rest, 1), -0.3) << stem;
  }
}

// The ambient-forced record: the strip never comes to rest. Over the 1.4 s after the ring-down (t >=
// 0.6 s) the record's std. dev. is several times the sensor noise, as the stationary forced swing
// sqrt(q/(4 zeta omega^3)) = 3 sigma says (the variance theory itself: physics_test.cc, a 200 s record).
TEST(SimRealRecords, AmbientForcedRecordKeepsSwingingAfterTheRingDown) {
  const Scenario& s = *find_scenario("decay_109");
  const Simulated sim = simulate(s, s.seed);
  const json truth = sim.truth;
  const double q = truth_value(truth, "effect_truth", "q");
  EXPECT_EQ(truth["effect_truth"]["q"]["unit"], "m^2/s^3");
  const double stationary = std::sqrt(q / (4.0 * s.ring.zeta * std::pow(s.ring.omega, 3)));
  EXPECT_NEAR(truth_value(truth, "settings", "stationary_std_of_x"), stationary, 1e-15);
  EXPECT_GT(stationary, 2.5 * s.sigma);
  const auto& t = sim.observations.variable("t");
  const auto& y = sim.observations.variable("y");
  double ss = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < 0.6) continue;
    ss += y[i] * y[i];
    ++n;
  }
  const double tail = std::sqrt(ss / static_cast<double>(n));
  std::printf("[ ambient ] decay_109 std. dev. after 0.6 s: %.3g m = %.2f sigma (stationary theory with the noise "
              "%.2f sigma)\n", tail, tail / s.sigma, std::sqrt(stationary * stationary + s.sigma * s.sigma) / s.sigma);
  EXPECT_GT(tail, 2.0 * s.sigma);
}

// The forced start: the noise-free swing grows during the push (the largest |x| of each half drive
// period is larger than the one before, up to the release) and decays after it (each half damped period
// after the release smaller than the one before); the shipped record shows the growth too (the
// largest |y| of the second drive period is above the first's by many sigma).
TEST(SimRealRecords, ForcedStartEnvelopeGrowsDuringThePushAndDecaysAfterIt) {
  const Scenario& s = *find_scenario("decay_110");
  const json truth = simulate(s, s.seed).truth;
  const double t_release = truth_value(truth, "effect_truth", "t_release");
  EXPECT_EQ(t_release, s.ring.force_end);
  const double half_drive = kPi / s.ring.force_omega;
  std::vector<double> t;
  for (std::size_t i = 0; i < s.points; ++i) t.push_back(static_cast<double>(i) / s.sample_rate);
  const RingDownTrajectory r = integrate_ring_down(s.ring, t);
  const auto peak = [&](double a, double b, const std::vector<double>& x) {
    double m = 0.0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t[i] >= a && t[i] < b) m = std::max(m, std::fabs(x[i]));
    }
    return m;
  };
  double previous = 0.0;
  for (double a = 0.0; a + half_drive <= t_release + 1e-9; a += half_drive) {
    const double m = peak(a, a + half_drive, r.x1);
    EXPECT_GT(m, previous * 1.05) << "half drive period from " << a << " s";
    previous = m;
  }
  const double half_damped = kPi / (s.ring.omega * std::sqrt(1.0 - s.ring.zeta * s.ring.zeta));
  previous = peak(t_release, t_release + half_damped, r.x1);
  for (double a = t_release + half_damped; a + half_damped <= t.back(); a += half_damped) {
    const double m = peak(a, a + half_damped, r.x1);
    EXPECT_LT(m, previous) << "half period after the release from " << a << " s";
    previous = m;
  }
  const Simulated shipped = simulate(s, s.seed);
  const auto& y = shipped.observations.variable("y");
  const double first = peak(0.0, 2.0 * half_drive, y), second = peak(2.0 * half_drive, 4.0 * half_drive, y);
  std::printf("[ forced start ] decay_110: largest |y| in the first drive period %.3g m, in the second %.3g m\n", first,
              second);
  EXPECT_GT(second - first, 3.0 * s.sigma);
}

// Where the base model describes the physics exactly, the base truth IS it: the over- and critically
// damped releases (decay_111, 112) everywhere, the forced start (decay_110) from its release on, and the
// periodic forcing (decay_115) once the steady forced response of its truth is taken off; noise-free,
// to 1e-9 of the swing.
TEST(SimRealRecords, BaseTruthIsTheNoiseFreePhysicsWhereTheBaseModelHoldsIt) {
  const models::Model& decay = *models::Registry::instance().find("decay");
  for (const char* stem : {"decay_110", "decay_111", "decay_112", "decay_115"}) {
    Scenario s = *find_scenario(stem);
    const json truth = simulate(s, s.seed).truth;
    std::vector<double> p;
    for (const auto& ps : decay.spec.parameters) p.push_back(truth_value(truth, "base_truth", ps.name));
    s.sigma = 0.0;
    const Simulated clean = simulate(s, s.seed);
    const auto& t = clean.observations.variable("t");
    const auto& y = clean.observations.variable("y");
    double worst = 0.0, scale = 0.0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (s.effect == "forced_start" && t[i] < s.ring.force_end) continue;
      double physics = y[i];
      if (s.effect == "outside_library:periodic_forcing") {
        const double A = truth_value(truth, "effect_truth", "response_amplitude");
        const double w = s.ring.omega, wf = s.ring.force_omega;
        const double lag = std::atan2(2.0 * s.ring.zeta * w * wf, w * w - wf * wf);
        physics -= A * std::sin(wf * t[i] + s.ring.force_phase - lag);
      }
      worst = std::max(worst, std::fabs(decay.predict(clean.observations, i, p) - physics));
      scale = std::max(scale, std::fabs(physics));
    }
    std::printf("[ truth ] %s decay: max |prediction - physics| = %.3g m of %.3g m\n", stem, worst, scale);
    EXPECT_LT(worst, 1e-9 * scale) << stem;
  }
}

// The base fit of the new effect stems leaves the RMSE the header table states, in the 1.5-4 band of a
// visible lab artefact (the controls: within the chi-square spread, tested above).
TEST(SimRealRecords, BaseFitOfTheNewEffectStemsLeavesRmseOneAndAHalfToFourTimesTheNoise) {
  for (const char* stem : {"decay_107", "decay_108", "decay_109", "decay_110", "decay_113", "decay_114", "decay_115"}) {
    const Scenario& s = *find_scenario(stem);
    const core::FitResult r = fit_shipped(s);
    ASSERT_TRUE(r.converged()) << stem << ": " << r.solver_message;
    const double ratio = rmse_over_sigma(r);
    std::printf("[ rmse/sigma ] %s (%s): %.3f\n", stem, s.effect.c_str(), ratio);
    EXPECT_GE(ratio, 1.5) << stem;
    EXPECT_LE(ratio, 4.0) << stem;
  }
}

INSTANTIATE_TEST_SUITE_P(SimScenarios, SimScenario, testing::ValuesIn(scenarios()), scenario_name);

}  // namespace
}  // namespace fitbench::sim
