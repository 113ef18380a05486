// Joint fits of several experiments (src/core/joint.cc, src/cli/joint_command.cc): recovery and
// precision against single fits, the exact errors, subsets of rows, and the command line.
#include "fitbench/core/joint.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include <ceres/cost_function.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "fitbench/core/synth.h"
#include "fitbench/errors.h"
#include "fitbench/io/card.h"
#include "fitbench/io/files.h"
#include "fitbench/models/registry.h"
#include "fitbench/models/residual_rows.h"

#include "../support/example_data.h"
#include "../support/run_fitbench.h"
#include "../support/common.h"

namespace fitbench::core {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing_support::write_bytes;

constexpr double kNoise_m = 5e-6;
using testing_support::kPi;

// The `decay` model with the tap's initial displacement x0 and velocity v0 per experiment: two taps of
// one beam share its damping ratio, frequency and the sensor offset.
models::Model decay_with_per_tap_parameters() {
  models::Model m = testing_support::model("decay");
  m.spec.parameters[0].per_experiment = true;  // x0
  m.spec.parameters[3].per_experiment = true;  // v0
  return m;
}

struct Tap {
  std::string stem;
  double x0_m, v0_m_s;
  std::uint64_t seed;
};
const double kZeta = 0.14, kOmega_rad_s = 54.0, kOffset_m = 0.0;
// A tap ringing as y0 e^{−ζωt} cos(ω_d t + φ): x0 = y0 cos φ, v0 = −y0 (ζω cos φ + ω_d sin φ).
Tap tap(const std::string& stem, double y0_m, double phi_rad, std::uint64_t seed) {
  const double wd = kOmega_rad_s * std::sqrt(1 - kZeta * kZeta);
  return {stem, y0_m * std::cos(phi_rad), -y0_m * (kZeta * kOmega_rad_s * std::cos(phi_rad) + wd * std::sin(phi_rad)),
          seed};
}
const Tap kTapA = tap("tap_a", 1.0e-3, 0.3, 11), kTapB = tap("tap_b", 2.0e-3, 1.0, 12);

// Writes <dir>/<stem>.csv and its card (a decay ring-down with noise kNoise_m, the card giving
// that sigma unless `edit` changes it); returns the card path.
std::string write_tap(const fs::path& dir, const Tap& tap, const std::function<void(json&)>& edit = {}) {
  SynthOptions o;
  o.parameters = {{"x0", tap.x0_m}, {"zeta", kZeta}, {"omega", kOmega_rad_s}, {"v0", tap.v0_m_s}, {"offset", kOffset_m}};
  o.noise_sigma = kNoise_m;
  o.seed = tap.seed;
  o.output_unit = "m";
  SynthData data = synthesize(testing_support::model("decay"), o, tap.stem + ".csv");
  if (edit) edit(data.card);
  fs::create_directories(dir);
  write_bytes(dir / (tap.stem + ".csv"), data.csv);
  write_bytes(dir / (tap.stem + ".json"), data.card.dump(2));
  return (dir / (tap.stem + ".json")).string();
}

// Writes a drag curve <dir>/<stem>.csv with its card naming it (S in cm^2); returns the card path.
std::string write_drag(const fs::path& dir, const std::string& stem, double S_cm2, std::uint64_t seed) {
  SynthOptions o;
  o.parameters = {{"C_D", 0.12}};
  o.constants = {{"S", S_cm2 * 1e-4}, {"rho", 1000.0}};
  o.noise_sigma = 1e-5;
  o.seed = seed;
  SynthData data = synthesize(testing_support::model("drag"), o, stem + ".csv");
  data.card["data"] = stem + ".csv";  // so that the card alone may be given
  fs::create_directories(dir);
  write_bytes(dir / (stem + ".csv"), data.csv);
  write_bytes(dir / (stem + ".json"), data.card.dump(2));
  return (dir / (stem + ".json")).string();
}

io::Card read_tap_card(const std::string& card_path) {
  return io::read_card(card_path, fs::path(card_path).replace_extension(".csv").string());
}

Experiment load_with(const models::Model& m, const std::string& card_path) {
  Experiment x;
  x.model = m;
  x.dataset = load_dataset(read_tap_card(card_path), m);
  x.table = make_parameter_table(m, x.dataset);
  return x;
}

const ParameterEstimate& estimate(const FitResult& r, const std::string& name) {
  for (const auto& e : r.parameters) {
    if (e.parameter.name == name) return e;
  }
  ADD_FAILURE() << "no parameter " << name;
  return r.parameters.front();
}

// The message of the InputError `f` throws.
std::string input_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError thrown)";
}

class JointFit : public testing_support::ScratchFolderTest {
 protected:
  JointProblem two_taps() {
    const models::Model m = decay_with_per_tap_parameters();
    std::vector<Experiment> xs;
    xs.push_back(load_with(m, write_tap(dir_, kTapA)));
    xs.push_back(load_with(m, write_tap(dir_, kTapB)));
    return make_joint_problem(std::move(xs));
  }
};

TEST_F(JointFit, NamesAndOrdersTheGlobalParameters) {
  const JointProblem p = two_taps();
  std::vector<std::string> names;
  for (const auto& row : p.table.rows()) names.push_back(row.name);
  EXPECT_EQ(names, (std::vector<std::string>{"zeta", "omega", "offset", "x0[tap_a]", "v0[tap_a]", "x0[tap_b]", "v0[tap_b]"}));
  EXPECT_EQ(p.model.spec.name, "joint(decay, decay)");
  ASSERT_EQ(p.model.spec.parameters.size(), names.size());
  for (std::size_t k = 0; k < names.size(); ++k) {
    EXPECT_EQ(p.model.spec.parameters[k].name, names[k]);
    EXPECT_EQ(p.model.spec.parameters[k].per_experiment, k >= 3) << names[k];
  }
  EXPECT_EQ(p.table[3].unit, "m");  // "{y}" resolved
  EXPECT_EQ(p.global_index[1], (std::vector<std::size_t>{5, 0, 1, 6, 2}));
  EXPECT_EQ(p.dataset.size(), 1200u);
  EXPECT_EQ(p.dataset.data.variable("experiment")[599], 1.0);
  EXPECT_EQ(p.dataset.data.variable("experiment")[600], 2.0);
  EXPECT_TRUE(p.dataset.data.constants.empty());
  ASSERT_EQ(p.dataset.row_sigma.size(), 1200u);  // both cards give sigma: per-row weights
  EXPECT_DOUBLE_EQ(p.dataset.row_sigma[1199], kNoise_m);
}

TEST_F(JointFit, RecoversTheTruthMorePreciselyAndAgreesWithSeparateFits) {
  const JointProblem p = two_taps();
  const FitResult joint = fit_joint(p);
  ASSERT_TRUE(joint.converged()) << joint.solver_message;
  ASSERT_TRUE(joint.covariance_available) << joint.covariance_message;

  const std::vector<std::pair<std::string, double>> truth = {
      {"zeta", kZeta}, {"omega", kOmega_rad_s}, {"offset", kOffset_m},
      {"x0[tap_a]", kTapA.x0_m}, {"v0[tap_a]", kTapA.v0_m_s}, {"x0[tap_b]", kTapB.x0_m}, {"v0[tap_b]", kTapB.v0_m_s}};
  for (const auto& [name, value] : truth) {
    const auto& e = estimate(joint, name);
    ASSERT_TRUE(e.stderr_value) << name;
    EXPECT_LT(std::abs(e.parameter.value - value), 2.5 * *e.stderr_value) << name << " = " << e.parameter.value;
  }

  // A shared parameter is determined by both taps: better than by either alone.
  for (std::size_t x = 0; x < 2; ++x) {
    const FitResult single = fit(p.experiments[x].model, p.experiments[x].dataset, p.experiments[x].table);
    ASSERT_TRUE(single.converged() && single.covariance_available) << p.labels[x];
    for (const char* name : {"zeta", "omega", "offset"}) {
      EXPECT_LT(*estimate(joint, name).stderr_value, *estimate(single, name).stderr_value) << name << ", " << p.labels[x];
    }
  }

  // With the shared parameters fixed at the joint values, each tap alone gives the joint fit's own
  // values: the joint minimum is each experiment's minimum given the shared values.
  for (std::size_t x = 0; x < 2; ++x) {
    ParameterTable table = p.experiments[x].table;
    for (auto& row : table.rows()) {
      if (row.name == "x0" || row.name == "v0") continue;
      row.initial = row.value = estimate(joint, row.name).parameter.value;
      row.fixed = true;
    }
    const FitResult separate = fit(p.experiments[x].model, p.experiments[x].dataset, table);
    ASSERT_TRUE(separate.converged()) << separate.solver_message;
    for (const char* name : {"x0", "v0"}) {
      const double j = estimate(joint, std::string(name) + "[" + p.labels[x] + "]").parameter.value;
      EXPECT_NEAR(estimate(separate, name).parameter.value, j, 1e-6 * std::abs(j)) << name << ", " << p.labels[x];
    }
  }

  // Derived values per experiment, with errors through the joint covariance.
  bool found = false;
  for (const auto& d : joint.derived) {
    if (d.name != "f_n[tap_b]") continue;
    found = true;
    EXPECT_NEAR(d.value, estimate(joint, "omega").parameter.value / (2 * kPi), 1e-12);
    EXPECT_TRUE(d.stderr_value.has_value());
  }
  EXPECT_TRUE(found);

  const json j = joint.to_json();
  const json& prov = j.at("provenance");
  EXPECT_EQ(prov.at("joint").at("shared"), json({"zeta", "omega", "offset"}));
  EXPECT_EQ(prov.at("joint").at("per_experiment"),
            json({{"x0", {"x0[tap_a]", "x0[tap_b]"}}, {"v0", {"v0[tap_a]", "v0[tap_b]"}}}));
  const json& experiments = prov.at("joint").at("experiments");
  ASSERT_EQ(experiments.size(), 2u);
  EXPECT_EQ(experiments[1].at("label"), "tap_b");
  EXPECT_EQ(experiments[1].at("model"), "decay");
  EXPECT_EQ(experiments[1].at("rows"), 600);
  EXPECT_EQ(experiments[1].at("card"), (dir_ / "tap_b.json").string());
  EXPECT_EQ(experiments[1].at("dataset_sha256"), io::sha256_hex(testing_support::read_bytes(dir_ / "tap_b.csv")));
  EXPECT_EQ(prov.at("solver"), FitOptions{}.to_json());
  EXPECT_EQ(prov.at("rows_used"), 1200);
  EXPECT_EQ(j.at("model"), "joint(decay, decay)");
}

TEST_F(JointFit, SharedParametersTakeEachCardsOverrides) {
  const models::Model m = decay_with_per_tap_parameters();
  std::vector<Experiment> xs;
  xs.push_back(load_with(m, write_tap(dir_, kTapA)));
  xs.push_back(load_with(m, write_tap(dir_, kTapB, [](json& c) {
    c["parameters"] = {{"zeta", {{"initial", 0.15}, {"max", 0.5}}}, {"x0", {{"initial", 0.0025}}}};
  })));
  const JointProblem p = make_joint_problem(std::move(xs));
  const Parameter* zeta = p.table.find("zeta");
  ASSERT_NE(zeta, nullptr);
  EXPECT_EQ(zeta->initial, 0.15);  // the second card's, not the first experiment's guess
  EXPECT_EQ(zeta->initial_source, "card");
  EXPECT_EQ(zeta->upper, 0.5);
  EXPECT_EQ(p.table.find("omega")->initial, p.experiments[0].table.find("omega")->initial);  // the first's guess
  EXPECT_EQ(p.table.find("x0[tap_b]")->initial, 0.0025);
  EXPECT_EQ(p.table.find("x0[tap_a]")->initial_source, "data");
}

// The case joint fits are for: a bare IPMC beam (`ipmc`) and two tails (`ipmc_fin`) with different
// fins share the actuator's parameters; each fin keeps its own Γ2 (per_experiment in ipmc_fin).
TEST_F(JointFit, IpmcBeamAndFinTailsShareTheActuatorAndKeepEachFinsGamma2) {
  const auto write = [&](const std::string& model, const std::string& stem, std::uint64_t seed,
                         const std::map<std::string, double>& parameters, const std::map<std::string, double>& constants) {
    SynthOptions o;
    o.parameters = parameters;
    o.constants = constants;
    o.noise_sigma = 1e-7;  // m/V on the magnitude, rad on the phase
    o.seed = seed;
    const SynthData data = synthesize(testing_support::model(model), o, stem + ".csv");
    write_bytes(dir_ / (stem + ".csv"), data.csv);
    write_bytes(dir_ / (stem + ".json"), data.card.dump(2));
    return read_tap_card((dir_ / (stem + ".json")).string());
  };
  const std::vector<io::Card> cards = {
      write("ipmc", "beam", 3, {}, {}),
      write("ipmc_fin", "tail_1", 4, {{"Gamma2_re", 1.0}, {"Gamma2_im", 0.1}}, {}),
      write("ipmc_fin", "tail_2", 5, {{"Gamma2_re", 1.6}, {"Gamma2_im", 0.3}}, {{"L1", 0.068}})};
  const JointProblem p = make_joint_problem(cards);
  EXPECT_EQ(p.model.spec.name, "joint(ipmc, ipmc_fin, ipmc_fin)");
  EXPECT_EQ(p.per_experiment.at("Gamma2_re"), (std::vector<std::string>{"Gamma2_re[tail_1]", "Gamma2_re[tail_2]"}));
  EXPECT_EQ(p.shared.size(), testing_support::model("ipmc").num_parameters());
  EXPECT_EQ(p.table.size(), p.shared.size() + 4);

  const FitResult r = fit_joint(p);
  ASSERT_TRUE(r.converged()) << r.solver_message;
  ASSERT_TRUE(r.covariance_available) << r.covariance_message;
  const std::vector<std::pair<std::string, double>> truth = {
      {"Gamma2_re[tail_1]", 1.0}, {"Gamma2_im[tail_1]", 0.1}, {"Gamma2_re[tail_2]", 1.6}, {"Gamma2_im[tail_2]", 0.3}};
  for (const auto& [name, value] : truth) {
    const auto& e = estimate(r, name);
    ASSERT_TRUE(e.stderr_value) << name;
    EXPECT_LT(std::abs(e.parameter.value - value), 2.5 * *e.stderr_value) << name << " = " << e.parameter.value;
  }
}

// Subsets of rows in any order (cross-validation, plots) give the full evaluation's residuals and
// Jacobian rows, through make_batch_cost, make_cost and make_rows (values and DiffJets).
TEST_F(JointFit, SubsetsOfRowsInAnyOrderMatchTheFullEvaluation) {
  const JointProblem p = two_taps();
  const models::Model& m = p.model;
  const std::size_t n = p.dataset.size(), G = p.table.size();
  std::vector<double> theta = p.table.initial_values();
  theta[p.table.size() - 1] += 0.2;  // experiment 2's phase away from experiment 1's
  const double* blocks[] = {theta.data()};

  std::vector<double> r_full(n), J_full(n * G);
  double* J_full_blocks[] = {J_full.data()};
  std::unique_ptr<ceres::CostFunction> full(m.make_batch_cost(p.dataset.data));
  ASSERT_TRUE(full->Evaluate(blocks, r_full.data(), J_full_blocks));

  const std::vector<std::size_t> rows = {1100, 3, 600, 599, 17, 842, 0, 1199, 250};
  models::Observations subset;
  subset.units = p.dataset.data.units;
  for (const auto& [name, values] : p.dataset.data.variables) {
    for (std::size_t i : rows) subset.variables[name].push_back(values[i]);
  }
  std::vector<double> r(rows.size()), J(rows.size() * G);
  double* J_blocks[] = {J.data()};
  std::unique_ptr<ceres::CostFunction> part(m.make_batch_cost(subset));
  ASSERT_EQ(part->num_residuals(), static_cast<int>(rows.size()));
  ASSERT_TRUE(part->Evaluate(blocks, r.data(), J_blocks));

  ASSERT_TRUE(m.make_rows);
  const auto evaluator = m.make_rows(subset);
  std::vector<double> r_rows(rows.size());
  ASSERT_TRUE(evaluator->evaluate(theta.data(), r_rows.data()));
  ASSERT_LE(G, static_cast<std::size_t>(models::kCompositeStride));
  std::vector<models::DiffJet> theta_jets(G), r_jets(rows.size());
  for (std::size_t k = 0; k < G; ++k) theta_jets[k] = models::DiffJet(theta[k], static_cast<int>(k));
  ASSERT_TRUE(evaluator->evaluate(theta_jets.data(), r_jets.data()));

  for (std::size_t j = 0; j < rows.size(); ++j) {
    const std::size_t i = rows[j];
    EXPECT_EQ(r[j], r_full[i]) << "row " << i;
    EXPECT_EQ(r_rows[j], r_full[i]) << "row " << i;
    EXPECT_DOUBLE_EQ(r_jets[j].a, r_full[i]) << "row " << i;
    double r_one = 0.0;
    std::unique_ptr<ceres::CostFunction> one(m.make_cost(subset, j));
    ASSERT_TRUE(one->Evaluate(blocks, &r_one, nullptr));
    EXPECT_EQ(r_one, r_full[i]) << "row " << i;
    for (std::size_t k = 0; k < G; ++k) {
      EXPECT_EQ(J[j * G + k], J_full[i * G + k]) << "row " << i << ", " << p.table[k].name;
      EXPECT_NEAR(r_jets[j].v[static_cast<Eigen::Index>(k)], J_full[i * G + k], 1e-12 * (1.0 + std::abs(J_full[i * G + k])))
          << "row " << i << ", " << p.table[k].name;
    }
  }
  // The other experiment's parameters do not act on a row: tap_a's amplitude column is 0 on tap_b's rows.
  EXPECT_EQ(J[0 * G + 3], 0.0);
  EXPECT_NE(J[0 * G + 5], 0.0);
}

TEST_F(JointFit, RejectsDifferentLayouts) {
  const std::string a = write_drag(dir_, "towed", 218, 1);
  const std::string b = write_tap(dir_, kTapB);
  const std::vector<io::Card> cards = {io::read_card(a, (dir_ / "towed.csv").string()), read_tap_card(b)};
  EXPECT_EQ(input_error([&] { make_joint_problem(cards); }),
            "card " + b + ": the data layout differs from card " + a +
                "'s: inputs t [s] (model decay) vs U [m/s] (model drag); the experiments of a joint fit need the same "
                "inputs, output, channels and channel variable");
}

TEST_F(JointFit, RejectsConflictingOverridesOfASharedParameter) {
  const std::string a = write_tap(dir_, kTapA, [](json& c) { c["parameters"] = {{"omega", {{"max", 100}}}}; });
  const std::string b = write_tap(dir_, kTapB, [](json& c) { c["parameters"] = {{"omega", {{"max", 200}}}}; });
  EXPECT_EQ(input_error([&] { make_joint_problem({read_tap_card(a), read_tap_card(b)}); }),
            "card " + b + ": parameters.omega.max: = 200 rad/s conflicts with card " + a +
                "'s 100 rad/s: omega is shared by the experiments of a joint fit, so the cards that set it must agree");

  const std::string c = write_tap(dir_, kTapA, [](json& card) { card["parameters"] = {{"zeta", {{"fixed", true}, {"initial", 0.1}}}}; });
  const std::string d = write_tap(dir_, kTapB, [](json& card) { card["parameters"] = {{"zeta", {{"fixed", false}}}}; });
  EXPECT_EQ(input_error([&] { make_joint_problem({read_tap_card(c), read_tap_card(d)}); }),
            "card " + d + ": parameters.zeta.fixed: = false conflicts with card " + c +
                "'s true: zeta is shared by the experiments of a joint fit, so the cards that set it must agree");

  // Per-experiment parameters may differ from card to card.
  const models::Model m = decay_with_per_tap_parameters();
  std::vector<Experiment> xs;
  xs.push_back(load_with(m, write_tap(dir_, kTapA, [](json& card) { card["parameters"] = {{"x0", {{"max", 1}}}}; })));
  xs.push_back(load_with(m, write_tap(dir_, kTapB, [](json& card) { card["parameters"] = {{"x0", {{"max", 2}}}}; })));
  EXPECT_EQ(make_joint_problem(std::move(xs)).table.find("x0[tap_b]")->upper, 2.0);
}

TEST_F(JointFit, RejectsAMixOfCardsWithAndWithoutSigma) {
  const std::string a = write_tap(dir_, kTapA);
  const std::string b = write_tap(dir_, kTapB, [](json& c) { c["columns"]["y"].erase("sigma"); });
  EXPECT_EQ(input_error([&] { make_joint_problem({read_tap_card(a), read_tap_card(b)}); }),
            "card " + b + ": columns.y.sigma: missing while card " + a +
                " gives its sigma: give every experiment of a joint fit a sigma (a weighted fit), or none");

  // None: unweighted.
  const std::string c = write_tap(dir_, kTapA, [](json& card) { card["columns"]["y"].erase("sigma"); });
  const JointProblem p = make_joint_problem({read_tap_card(c), read_tap_card(b)});
  EXPECT_FALSE(p.dataset.weighted());
}

TEST_F(JointFit, RejectsDuplicateLabels) {
  const std::string a = write_tap(dir_ / "one", kTapA);
  Tap same_stem = kTapB;
  same_stem.stem = kTapA.stem;
  const std::string b = write_tap(dir_ / "two", same_stem);
  EXPECT_EQ(input_error([&] { make_joint_problem({read_tap_card(a), read_tap_card(b)}); }),
            "card " + b + ": its label 'tap_a' (the stem of its data file " + (dir_ / "two" / "tap_a.csv").string() +
                ") is also that of card " + a + " (data file " + (dir_ / "one" / "tap_a.csv").string() +
                "): labels name the per-experiment parameters, so give the data files distinct names");
}

TEST_F(JointFit, RejectsAParameterPerExperimentInOneModelAndSharedInAnother) {
  std::vector<Experiment> xs;
  xs.push_back(load_with(testing_support::model("decay"), write_tap(dir_, kTapA)));
  const std::string b = write_tap(dir_, kTapB);
  xs.push_back(load_with(decay_with_per_tap_parameters(), b));
  EXPECT_EQ(input_error([&] { make_joint_problem(std::move(xs)); }),
            "card " + b + ": parameters.x0: x0 is per experiment in model decay but shared in model decay (card " +
                (dir_ / "tap_a.json").string() + "): a parameter matched by name must be one or the other in every model");
}

// fit --joint --global: the global stage over the joint parameters, then the polish. On this one-
// minimum problem it ends where the plain joint fit does; the JSON gets the stage's members and the
// joint provenance; a card's own global block is named in a warning (a joint fit does not use it).
TEST_F(JointFit, CommandLineRunsTheGlobalStageOverTheJointParameters) {
  const fs::path work = dir_ / "work", io_dir = dir_ / "io";
  fs::create_directories(io_dir);
  for (const auto& [stem, S, seed] : {std::tuple{"body_small", 218.0, 1}, std::tuple{"body_large", 400.0, 2}}) {
    write_drag(work, stem, S, seed);
    json card = json::parse(testing_support::read_bytes(work / (std::string(stem) + ".json")));
    card["parameters"]["C_D"] = {{"min", 0.01}, {"max", 2.0}};  // the global stage searches within bounds
    if (std::string(stem) == "body_large") card["global"] = {{"max_evaluations", 50}};
    write_bytes(work / (std::string(stem) + ".json"), card.dump(2));
  }
  const auto plain = testing_support::run_fitbench({"fit", "--joint", "body_small.csv", "body_large.csv", "-q", "-o", "plain.json"},
                                                   work, io_dir);
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const auto r = testing_support::run_fitbench(
      {"fit", "--joint", "body_small.csv", "body_large.csv", "--global", "--max-evaluations", "200", "--seed", "7", "-o", "g.json"},
      work, io_dir);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("fitbench fit: model joint(drag, drag)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Global stage"), std::string::npos) << r.out;
  const json g = json::parse(testing_support::read_bytes(work / "g.json"));
  const json p = json::parse(testing_support::read_bytes(work / "plain.json"));
  ASSERT_TRUE(g.contains("global")) << g.dump(2);
  EXPECT_EQ(g.at("global").at("seed"), 7);
  EXPECT_EQ(g.at("global").at("settings").at("max_evaluations"), 200);
  EXPECT_EQ(g.at("provenance").at("global"), g.at("global").at("settings"));
  EXPECT_EQ(g.at("basins"), g.at("global").at("basins"));
  EXPECT_EQ(g.at("provenance").at("joint").at("shared"), json({"C_D"}));
  const double cd = g.at("parameters").at("C_D").at("value").get<double>();
  const double cd_plain = p.at("parameters").at("C_D").at("value").get<double>();
  EXPECT_NEAR(cd, cd_plain, 1e-9 * cd_plain);
  const std::string warning = "card body_large.json: global: not used by a joint fit (give fit --joint --global for a "
                              "global stage over all the experiments' parameters)";
  EXPECT_EQ(std::count(g.at("warnings").begin(), g.at("warnings").end(), warning), 1) << g.at("warnings").dump(2);
  EXPECT_EQ(std::count(p.at("warnings").begin(), p.at("warnings").end(), warning), 1);
  // The document reads back (global and basins kept as members of the fit document).
  EXPECT_EQ(FitResult::from_json(g, "g.json").to_json().dump(2), g.dump(2));
}

TEST_F(JointFit, CommandLineWritesTheJointFitAndNothingOnBadInput) {
  const fs::path work = dir_ / "work", io_dir = dir_ / "io";
  fs::create_directories(io_dir);
  write_drag(work, "body_small", 218, 1);
  write_drag(work, "body_large", 400, 2);
  {
    const auto r = testing_support::run_fitbench({"fit", "--joint", "body_small.csv", "body_large.json", "-o", "out.json"},
                                                 work, io_dir);
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("  [2] body_large  model drag, 12 rows  (card body_large.json)\n"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("  shared: C_D; per experiment: none\n"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("fitbench fit: model joint(drag, drag)"), std::string::npos) << r.out;
    const json j = json::parse(testing_support::read_bytes(work / "out.json"));
    EXPECT_EQ(j.at("provenance").at("joint").at("shared"), json({"C_D"}));
    EXPECT_EQ(j.at("provenance").at("joint").at("per_experiment"), json::object());
    EXPECT_EQ(j.at("provenance").at("joint").at("experiments")[0].at("label"), "body_small");
    EXPECT_EQ(j.at("metrics").at("n"), 24);
    EXPECT_NEAR(j.at("parameters").at("C_D").at("value").get<double>(), 0.12, 0.01);
  }
  // Usage: one experiment, DATA with --joint, --plot.
  const std::vector<std::vector<std::string>> usage = {
      {"fit", "--joint", "body_small.csv", "-o", "bad.json"},
      {"fit", "body_small.csv", "--joint", "body_small.csv", "body_large.csv", "-o", "bad.json"},
      {"fit", "--joint", "body_small.csv", "body_large.csv", "--plot", "p.svg", "-o", "bad.json"}};
  for (const auto& args : usage) {
    const auto r = testing_support::run_fitbench(args, work, io_dir);
    EXPECT_EQ(r.exit_code, 2) << args[2] << "\n" << r.out << r.err;
    EXPECT_FALSE(fs::exists(work / "bad.json"));
    EXPECT_FALSE(fs::exists(work / "p.svg"));
  }
  EXPECT_NE(testing_support::read_bytes(io_dir / "stderr").find("fit --plot p.svg: not available with --joint yet"),
            std::string::npos);
  // A bad card (a column the file lacks): exit 2, no output file.
  json bad = json::parse(testing_support::read_bytes(work / "body_large.json"));
  bad["columns"]["F"]["column"] = "thrust";
  write_bytes(work / "body_large.json", bad.dump(2));
  const auto r = testing_support::run_fitbench({"fit", "--joint", "body_small.csv", "body_large.csv", "-o", "bad.json"},
                                               work, io_dir);
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("card body_large.json: columns.F.column: column 'thrust' not found"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(work / "bad.json"));
}

}  // namespace
}  // namespace fitbench::core
