// link_harmonics: the shipped 004 reproduction recovers Table 2 within the reported intervals and
// the derived cam parameters and heave match Table 3 / eq. 17 within their propagated errors; the
// loader stacks the channels and rejects cards that break the multi-output rules.
#include "fitbench/constants.h"
#include "fitbench/models/link_harmonics.h"

#include <gtest/gtest.h>

#include "../support/example_data.h"
#include "../support/shipped_fit.h"
#include "fitbench/errors.h"
#include "fitbench/core/fit.h"
#include "fitbench/models/kinematics.h"

namespace fitbench {
namespace {

namespace kinematics = models::kinematics;

using testing_support::covers;
using testing_support::derived;
using testing_support::estimate;

TEST(LinkHarmonics, ShippedTable2ReproductionIsRecoveredWithItsDerivedDesign) {
  const auto f = testing_support::fit_shipped("links_004_table2");
  const auto& r = f.result;
  ASSERT_EQ(r.status, core::FitStatus::kConverged) << r.report();
  EXPECT_EQ(f.dataset.size(), 300u);  // 100 file rows x 3 channels
  EXPECT_EQ(f.dataset.channels, 3u);
  const std::vector<std::pair<std::string, double>> truth = {{"f", 1.0},     {"A1", 0.074}, {"Delta1", 0.0},
                                                             {"A2", 0.519},  {"Delta2", -0.49},
                                                             {"A3", 0.585},  {"Delta3", -1.33}};
  for (const auto& [name, value] : truth) {
    const auto* e = estimate(r, name);
    ASSERT_NE(e, nullptr) << name;
    EXPECT_TRUE(covers(*e, value)) << name << " = " << e->parameter.value << ", truth " << value;
  }
  // Derived: the cam design of the true harmonics (phasor relation) and the fin-joint heave, each
  // within 2.6 of its delta-method standard errors (99%; 9 quantities).
  const std::vector<kinematics::Harmonic> links = {{0.074, 0.0}, {0.519, -0.49}, {0.585, -1.33}};
  const auto cams = kinematics::cam_from_link_harmonics(links);
  const auto heave = kinematics::heave_fundamental(links, 2, 0.1);
  const std::vector<std::pair<std::string, double>> design = {
      {"lambda1", cams[0].amplitude}, {"delta1", cams[0].phase_rad}, {"lambda2", cams[1].amplitude},
      {"delta2", cams[1].phase_rad},  {"lambda3", cams[2].amplitude}, {"delta3", cams[2].phase_rad},
      {"heave_amplitude", heave.amplitude}, {"heave_phase", heave.phase_rad},
      {"pitch_heave_phase", kinematics::wrap_angle(heave.phase_rad + 1.33) * 180.0 / kinematics::kPi}};
  for (const auto& [name, value] : design) {
    const auto* d = derived(r, name);
    ASSERT_NE(d, nullptr) << name;
    ASSERT_TRUE(d->stderr_value.has_value()) << name;
    EXPECT_GT(*d->stderr_value, 0.0) << name;
    EXPECT_LE(std::abs(d->value - value), 2.6 * *d->stderr_value) << name << " = " << d->value << " ± " << *d->stderr_value
                                                                   << ", truth " << value;
  }
  EXPECT_EQ(derived(r, "heave_amplitude")->unit, "m");
  EXPECT_EQ(derived(r, "pitch_heave_phase")->unit, "deg");
}

TEST(LinkHarmonics, DerivedDesignAtTable2IsTheNotesCheckedNumbers) {
  const models::Model& m = testing_support::model("link_harmonics");
  models::Observations d;
  d.constants = {{"d", 0.1}};
  const auto out = m.derived({1.0, 0.074, 0.0, 0.519, -0.49, 0.585, -1.33}, d);
  std::map<std::string, double> v;
  for (const auto& x : out) v[x.name] = x.value;
  EXPECT_NEAR(v["lambda2"], 0.455, 0.0005);
  EXPECT_NEAR(v["delta2"], -0.567, 0.0005);
  EXPECT_NEAR(v["lambda3"], 0.454, 0.0005);
  EXPECT_NEAR(v["delta3"], -2.348, 0.0005);
  EXPECT_NEAR(v["heave_amplitude"], 0.0568, 0.00005);
  EXPECT_NEAR(v["heave_phase"], -0.429, 0.0005);
  EXPECT_NEAR(v["pitch_heave_phase"], 51.6, 0.05);
  // Without the link length there is no heave.
  EXPECT_EQ(m.derived({1.0, 0.074, 0.0, 0.519, -0.49, 0.585, -1.33}, models::Observations{}).size(), 6u);
}

TEST(LinkHarmonics, GuessFindsTheFrequencyOfAnyTimeOrigin) {
  const models::Model& m = testing_support::model("link_harmonics");
  core::Dataset ds = testing_support::example_dataset(m, 0.0, 1, false, {1.7, 0.1, 2.0, 0.4, -3.0, 0.6, 1.0});
  const auto g = m.initial_guess(ds.data);
  ASSERT_EQ(g.size(), 7u);
  EXPECT_NEAR(g[0], 1.7, 0.01);
  const core::FitResult r = core::fit(m, ds, core::make_parameter_table(m, ds));
  EXPECT_NEAR(r.parameters[0].parameter.value, 1.7, 1e-9);
  EXPECT_NEAR(r.parameters[4].parameter.value, -3.0, 1e-9);
}

class LinkCards : public testing_support::ScratchFolderTest {
 protected:
  void write(const std::string& card_json) {
    testing_support::write_bytes(dir_ / "l.csv", "time,a,b,c\n0,1,2,3\n0.1,4,5,6\n0.2,7,8,9\n");
    testing_support::write_bytes(dir_ / "l.json", card_json);
  }
  core::Dataset load() {
    const io::Card card = io::read_card((dir_ / "l.json").string(), (dir_ / "l.csv").string());
    return core::load_dataset(card, testing_support::model("link_harmonics"));
  }
  std::string error() {
    try {
      load();
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  }
  std::string card_path() const { return (dir_ / "l.json").string(); }
};

constexpr const char* kColumns =
    R"("t": {"column": "time", "unit": "s"}, "p1": {"column": "a", "unit": "deg", "sigma": 0.5},
       "p2": {"column": "b", "unit": "deg", "sigma": 0.5}, "p3": {"column": "c", "unit": "deg", "sigma": 0.5})";

TEST_F(LinkCards, ChannelsAreStackedChannelAfterChannel) {
  write(std::string(R"({"model": "link_harmonics", "columns": {)") + kColumns + "}}");
  const core::Dataset ds = load();
  ASSERT_EQ(ds.size(), 9u);
  EXPECT_EQ(ds.channels, 3u);
  EXPECT_EQ(ds.data.variable("link"), (std::vector<double>{1, 1, 1, 2, 2, 2, 3, 3, 3}));
  EXPECT_EQ(ds.data.variable("t"), (std::vector<double>{0, 0.1, 0.2, 0, 0.1, 0.2, 0, 0.1, 0.2}));
  const double deg = kinematics::kPi / 180.0;
  EXPECT_NEAR(ds.data.variable("p")[3], 2 * deg, 1e-15);
  EXPECT_NEAR(ds.data.variable("p")[8], 9 * deg, 1e-15);
  ASSERT_TRUE(ds.output_sigma.has_value());
  EXPECT_NEAR(*ds.output_sigma, 0.5 * deg, 1e-15);
  EXPECT_EQ(ds.data.units.at("p"), "rad");
  EXPECT_EQ(ds.line_numbers.size(), 9u);
  EXPECT_EQ(ds.line_numbers[3], ds.line_numbers[0]);
  EXPECT_EQ(ds.data.variables.count("p1"), 0u);
}

TEST_F(LinkCards, AMissingChannelIsNamed) {
  write(R"({"model": "link_harmonics", "columns": {"t": {"column": "time", "unit": "s"},
           "p1": {"column": "a", "unit": "deg"}, "p2": {"column": "b", "unit": "deg"}}})");
  EXPECT_EQ(error(), "card " + card_path() + ": columns.p3: missing: map the model variable p3 (angle of link 3 (fin), [rad]) to a column of the data file");
}

TEST_F(LinkCards, TheStackedOutputIsNotAColumn) {
  write(std::string(R"({"model": "link_harmonics", "columns": {)") + kColumns + R"(, "p": {"column": "a", "unit": "deg"}}})");
  EXPECT_EQ(error(), "card " + card_path() + ": columns.p: the model link_harmonics has no variable 'p' (its variables: t, p1, p2, p3)");
}

TEST_F(LinkCards, ChannelsWithDifferentSigmasAreWeightedRowByRow) {
  write(R"({"model": "link_harmonics", "columns": {"t": {"column": "time", "unit": "s"},
           "p1": {"column": "a", "unit": "deg", "sigma": 0.5}, "p2": {"column": "b", "unit": "deg", "sigma": 0.6},
           "p3": {"column": "c", "unit": "deg", "sigma": 0.5}}})");
  const core::Dataset ds = load();
  EXPECT_FALSE(ds.output_sigma.has_value());
  EXPECT_TRUE(ds.weighted());
  ASSERT_EQ(ds.row_sigma.size(), ds.size());
  const auto& link = ds.data.variable("link");
  constexpr double kRadPerDeg = kPi / 180.0;
  for (std::size_t i = 0; i < ds.size(); ++i) {
    EXPECT_NEAR(ds.row_sigma[i], (link[i] == 2 ? 0.6 : 0.5) * kRadPerDeg, 1e-15) << "row " << i;
  }
}

TEST_F(LinkCards, EqualChannelSigmasStayOneSigma) {
  write(R"({"model": "link_harmonics", "columns": {"t": {"column": "time", "unit": "s"},
           "p1": {"column": "a", "unit": "deg", "sigma": 0.5}, "p2": {"column": "b", "unit": "deg", "sigma": 0.5},
           "p3": {"column": "c", "unit": "deg", "sigma": 0.5}}})");
  const core::Dataset ds = load();
  ASSERT_TRUE(ds.output_sigma.has_value());
  EXPECT_NEAR(*ds.output_sigma, 0.5 * kPi / 180.0, 1e-15);
  EXPECT_TRUE(ds.row_sigma.empty());
}

TEST_F(LinkCards, ASigmaOnSomeChannelsOnlyIsRefused) {
  write(R"({"model": "link_harmonics", "columns": {"t": {"column": "time", "unit": "s"},
           "p1": {"column": "a", "unit": "deg", "sigma": 0.5}, "p2": {"column": "b", "unit": "deg"},
           "p3": {"column": "c", "unit": "deg", "sigma": 0.5}}})");
  EXPECT_EQ(error(), "card " + card_path() +
                         ": columns.p2.sigma: missing while columns.p1.sigma is given: give every channel of p a "
                         "sigma, or none");
}

TEST_F(LinkCards, AWindowOnAChannelIsRefused) {
  write(std::string(R"({"model": "link_harmonics", "columns": {)") + kColumns + R"(}, "range": {"p2": [0, 10]}})");
  EXPECT_EQ(error(), "card " + card_path() +
                         ": range.p2: a window on one of several measured responses would drop rows of the others: put "
                         "the window on t");
}

TEST_F(LinkCards, AWindowOnTimeKeepsEveryChannelOfTheKeptRows) {
  write(std::string(R"({"model": "link_harmonics", "columns": {)") + kColumns + R"(}, "range": {"t": [0.05, null]}})");
  const core::Dataset ds = load();
  EXPECT_EQ(ds.size(), 6u);
  EXPECT_EQ(ds.data.variable("link"), (std::vector<double>{1, 1, 2, 2, 3, 3}));
}

}  // namespace
}  // namespace fitbench
