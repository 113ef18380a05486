// `fitbench tables`: the regenerated numbers against the checked values of notes/models.md (§1, §2,
// §3, §5) to their printed digits, the status rule and the statuses it gives, selection by id and
// prefix, the JSON layout and its determinism, the text report, and the command line end to end.
#include "fitbench/constants.h"
#include "fitbench/tables/tables.h"

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fitbench/models/ipmc.h"

#include "fitbench/errors.h"
#include "fitbench/version.h"

#include "../support/example_data.h"
#include "../support/run_fitbench.h"
#include "../support/common.h"

namespace fitbench::tables {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kRequiredIds = {
    "004.table3.lambda1",       "004.table3.lambda2",         "004.table3.lambda3",
    "004.table3.delta1",        "004.table3.delta2",          "004.table3.delta3",
    "004.eq17.heave_amplitude", "004.eq17.heave_phase",       "004.pitch_heave_phase",
    "004.eq14.lambda2",         "004.eq14.delta2",            "002.table2.theta_max_small",
    "002.table2.theta_max_large", "002.table4.c_m_0",         "002.table4.c_m_1_3",
    "002.table4.c_m_4_6",       "002.table4.c_m_7_9",         "002.table4.c_m_10",
    "002.table4.c_d_0",         "002.table4.c_d_1_3",         "002.table4.c_d_4_6",
    "002.table4.c_d_7_9",       "002.table4.c_d_10",          "002.table4.c_f_0",
    "002.table4.c_f_1_3",       "002.table4.c_f_4_6",         "002.table4.c_f_7_9",
    "002.table4.c_f_10",        "002.sec4_3.mae",             "002.sec4_3.rmse",
    "000.table2.xi1",           "000.table2.omega1_from_Y",
    "000.table2.Gamma1_re",     "000.table2.Gamma1_im",       "000.cutoff_frequency",
    "000.fig9a.H1_cutoff",      "001.thrust_drag_balance"};

const TableEntry& entry(const std::string& id) {
  static const std::vector<TableEntry> all = regenerate_tables();
  for (const TableEntry& e : all) {
    if (e.id == id) return e;
  }
  ADD_FAILURE() << "no entry " << id;
  static const TableEntry none;
  return none;
}

using testing_support::contains;

// `value` agrees with `checked` to the checked value's printed digits: |value − checked| ≤ half a unit.
void expect_to_printed_digits(const std::string& id, double checked, double half_unit) {
  EXPECT_NEAR(entry(id).regenerated, checked, half_unit) << id;
}

TEST(TablesRegenerate, HasTheRequiredIdsInOrder) {
  std::vector<std::string> ids;
  for (const TableEntry& e : regenerate_tables()) ids.push_back(e.id);
  EXPECT_EQ(ids, kRequiredIds);
}

TEST(TablesRegenerate, CamChainMatchesTheCheckedValues) {
  // notes §3(b): phasor subtraction gives λ2 = 0.455, δ2 = −0.567, λ3 = 0.454, δ3 = −2.348.
  expect_to_printed_digits("004.table3.lambda1", 0.074, 5e-4);
  expect_to_printed_digits("004.table3.lambda2", 0.455, 5e-4);
  expect_to_printed_digits("004.table3.lambda3", 0.454, 5e-4);
  expect_to_printed_digits("004.table3.delta1", 0.0, 1e-12);
  expect_to_printed_digits("004.table3.delta2", -0.567, 5e-4);
  expect_to_printed_digits("004.table3.delta3", -2.348, 5e-4);
  EXPECT_NEAR(entry("004.table3.lambda2").published, 11.8 / 26.0, 1e-12);
  EXPECT_NEAR(entry("004.table3.lambda2").published_interval.lower, 11.75 / 26.5, 1e-12);
  EXPECT_NEAR(entry("004.table3.lambda2").published_interval.upper, 11.85 / 25.5, 1e-12);
}

TEST(TablesRegenerate, HeaveAndPitchHeavePhaseMatchTheCheckedValues) {
  // notes §3(b): amplitude 56.8 mm, phase −0.429, pitch–heave phase 51.6°.
  expect_to_printed_digits("004.eq17.heave_amplitude", 0.0568, 5e-5);
  expect_to_printed_digits("004.eq17.heave_phase", -0.429, 5e-4);
  expect_to_printed_digits("004.pitch_heave_phase", 51.6, 5e-2);
  EXPECT_EQ(entry("004.eq17.heave_amplitude").unit, "m");
  EXPECT_EQ(entry("004.pitch_heave_phase").unit, "deg");
}

TEST(TablesRegenerate, PrintedClosedFormsOfEq14ContradictTable3) {
  // notes §3(b): the printed closed forms give λ2 = 0.558, δ2 = +0.963.
  expect_to_printed_digits("004.eq14.lambda2", 0.558, 5e-4);
  expect_to_printed_digits("004.eq14.delta2", 0.963, 5e-4);
  EXPECT_TRUE(contains(entry("004.eq14.lambda2").note, "λ2² ≈ A2² + λ1² − 2 A2 λ1 sin Δ2"));
  EXPECT_TRUE(contains(entry("004.eq14.delta2").note, "tan δ2 ≈ A2 cos Δ2 / (λ1 − A2 sin Δ2)"));
}

TEST(TablesRegenerate, WireTailAmplitudesMatchTheCheckedValues) {
  // notes §3(a): a1 ⇒ k = 0.507 rad (29.0°), a2 ⇒ k = 0.894 rad (51.2°).
  expect_to_printed_digits("002.table2.theta_max_small", 29.0, 5e-2);
  expect_to_printed_digits("002.table2.theta_max_large", 51.2, 5e-2);
}

TEST(TablesRegenerate, IpmcBeamMatchesTheCheckedValues) {
  // notes §2: ξ = 0.147; eq. 18 gives ω1 ≈ 31 rad/s; ω1 = 54 needs Y ≈ 8.7e8 Pa; cutoff ω1/2π.
  expect_to_printed_digits("000.table2.xi1", 0.147, 5e-4);
  expect_to_printed_digits("000.table2.omega1_from_Y", 31.0, 0.5);
  expect_to_printed_digits("000.cutoff_frequency", 54.0 / (2.0 * kPi), 1e-12);
  EXPECT_TRUE(contains(entry("000.table2.omega1_from_Y").note, "Y ≈ 8.7e8 Pa"));
}

TEST(TablesRegenerate, Gamma1IsSadersFunctionAtTheIdentifiedFrequency) {
  // notes §2: Sader's Γ at Re = ρW²ω/(4η) ≈ 3040 is 1.072 + 0.061j; 000 Table II prints 1.07 + 0.04j.
  expect_to_printed_digits("000.table2.Gamma1_re", 1.072, 5e-4);
  expect_to_printed_digits("000.table2.Gamma1_im", 0.061, 5e-4);
  EXPECT_NEAR(entry("000.table2.Gamma1_re").published, 1.07, 1e-12);
  EXPECT_NEAR(entry("000.table2.Gamma1_im").published, 0.04, 1e-12);
  EXPECT_TRUE(contains(entry("000.table2.Gamma1_re").note, "Re = W² ω1/(4ν) = 3038")) << entry("000.table2.Gamma1_re").note;
  // ν = 10^-6 m²/s is water's conventional value, taken as exact: Im Γ1 is then 52% above the
  // printed 0.04, beyond the deviation threshold, and the note says where 0.04 would be reached.
  const TableEntry& im = entry("000.table2.Gamma1_im");
  EXPECT_EQ(to_string(im.status), std::string("inconsistent"));
  EXPECT_NEAR(*im.deviation, 0.5208, 0.0005);
  EXPECT_TRUE(contains(im.note, "Im Γ = 0.04 needs Re ≈ 7.7e3")) << im.note;
  EXPECT_FALSE(contains(im.note, "rests on")) << im.note;
  EXPECT_FALSE(contains(entry("000.table2.Gamma1_re").note, "rests on")) << entry("000.table2.Gamma1_re").note;
}

TEST(TablesRegenerate, H1CutoffIsTheIpmcModelsOwnAndFarBelowThePublished) {
  // The entry's formula and the ipmc model's derived f_cutoff are two paths to one number.
  models::Observations c;
  c.constants = models::Ipmc::spec().example.constants;
  const auto derived = models::Ipmc::derived(models::Ipmc::spec().example.parameters, c);
  double model_cutoff = std::nan("");
  for (const auto& d : derived) {
    if (d.name == "f_cutoff") model_cutoff = d.value;
  }
  const TableEntry& e = entry("000.fig9a.H1_cutoff");
  EXPECT_NEAR(e.regenerated, model_cutoff, 1e-9 * model_cutoff);
  EXPECT_LT(e.regenerated_interval.upper, 1.0);  // the electrical roll-off, well below ω1/2π
  EXPECT_EQ(e.regenerated_interval.lower <= e.regenerated && e.regenerated <= e.regenerated_interval.upper, true);
  EXPECT_TRUE(contains(e.note, "1/(1 + r2 θ)")) << e.note;
}

TEST(TablesRegenerate, ThrustDragBalanceIsOverAHundredTimesApart) {
  // notes §1: Table 4 gives C_D·S = 7.96e-4 m²; 0.0253 N at about 0.02 m/s needs about 0.1 m².
  const TableEntry& e = entry("001.thrust_drag_balance");
  EXPECT_NEAR(e.regenerated, 0.5 * 1000.0 * 0.046 * 0.0173 * 0.021 * 0.021, 1e-12);
  EXPECT_GT(e.published / e.regenerated_interval.upper, 100.0);
  EXPECT_TRUE(contains(e.note, "7.96e-4 m²") || contains(e.note, "0.000796 m²")) << e.note;
}

TEST(TablesRegenerate, StatusesFollowTheRule) {
  const std::map<std::string, Status> expected = {
      {"004.table3.lambda1", Status::kMatch},          {"004.table3.lambda2", Status::kMatch},
      {"004.table3.lambda3", Status::kMatch},          {"004.table3.delta1", Status::kMatch},
      {"004.table3.delta2", Status::kMatch},           {"004.table3.delta3", Status::kMatch},
      {"004.eq17.heave_amplitude", Status::kMatch},    {"004.eq17.heave_phase", Status::kMatch},
      {"004.pitch_heave_phase", Status::kMatch},       {"004.eq14.lambda2", Status::kInconsistent},
      {"004.eq14.delta2", Status::kInconsistent},      {"002.table2.theta_max_small", Status::kDeviates},
      {"002.table2.theta_max_large", Status::kDeviates},  {"000.table2.xi1", Status::kMatch},
      {"000.table2.omega1_from_Y", Status::kInconsistent}, {"000.table2.Gamma1_re", Status::kMatch},
      {"000.table2.Gamma1_im", Status::kInconsistent},        {"000.cutoff_frequency", Status::kMatch},
      {"000.fig9a.H1_cutoff", Status::kInconsistent},     {"001.thrust_drag_balance", Status::kInconsistent}};
  for (const auto& [id, status] : expected) EXPECT_EQ(to_string(entry(id).status), std::string(to_string(status))) << id;
}

TEST(TablesRegenerate, MatchesCarriedByOneCoarseInputSayWhatTheyRestOn) {
  // ξ1 agrees only through μv (printed 0.2 kg/m); with it exact the rule would give `deviates`, and
  // the note must say so. (002's d1, d2 are design dimensions, exact: θmax deviates by about 3%.)
  EXPECT_TRUE(contains(entry("000.table2.xi1").note, "the status would be deviates")) << entry("000.table2.xi1").note;
  EXPECT_EQ(entry("000.table2.xi1").dominant_input, "μv");
  EXPECT_FALSE(contains(entry("002.table2.theta_max_small").note, "rests on"));
  EXPECT_NEAR(*entry("002.table2.theta_max_small").deviation, -0.0319, 0.0005);
  EXPECT_NEAR(*entry("002.table2.theta_max_large").deviation, -0.0341, 0.0005);
  EXPECT_FALSE(contains(entry("004.table3.lambda2").note, "rests on"));
}

TEST(TablesRegenerate, IntervalsContainTheNominalValuesAndNotesAreGiven) {
  for (const TableEntry& e : regenerate_tables()) {
    if (e.status == Status::kUnreproducible) continue;  // nothing regenerated: the next test
    EXPECT_LE(e.regenerated_interval.lower, e.regenerated) << e.id;
    EXPECT_GE(e.regenerated_interval.upper, e.regenerated) << e.id;
    EXPECT_LE(e.published_interval.lower, e.published) << e.id;
    EXPECT_GE(e.published_interval.upper, e.published) << e.id;
    EXPECT_FALSE(e.note.empty()) << e.id;
    EXPECT_FALSE(e.inputs.empty()) << e.id;
    EXPECT_EQ(e.deviation.has_value(), e.published != 0.0) << e.id;
    if (e.status != Status::kMatch) EXPECT_TRUE(contains(e.note, "%")) << e.id << " must say by how much";
  }
}

// 002 Table 4 and §4.3 rest on data and formulas 002 does not print: nothing is regenerated, and the
// note says what is missing; the MAE's note gives the swimmer model's speed at the printed λ*.
TEST(TablesRegenerate, Paper002Table4IsUnreproducibleAndSaysWhy) {
  int unreproducible = 0;
  for (const TableEntry& e : regenerate_tables()) {
    const bool table4 = e.id.rfind("002.table4.", 0) == 0 || e.id.rfind("002.sec4_3.", 0) == 0;
    EXPECT_EQ(e.status == Status::kUnreproducible, table4) << e.id;
    if (!table4) continue;
    ++unreproducible;
    EXPECT_TRUE(std::isnan(e.regenerated)) << e.id;
    EXPECT_TRUE(contains(e.note, "22 measured speeds")) << e.id;
    EXPECT_LE(e.published_interval.lower, e.published) << e.id;
    EXPECT_GE(e.published_interval.upper, e.published) << e.id;
  }
  EXPECT_EQ(unreproducible, 17);
  EXPECT_NEAR(entry("002.table4.c_d_10").published, 4.76729, 1e-12);
  EXPECT_EQ(entry("002.table4.c_d_10").published_as_printed, "4.76729");
  EXPECT_TRUE(contains(entry("002.sec4_3.mae").note, "w = 3.6 rad/s (Fig. 9a): 0.")) << entry("002.sec4_3.mae").note;
  const auto j = to_json(select_entries(regenerate_tables(), "002.table4"), "002.table4");
  EXPECT_TRUE(j["entries"][0]["regenerated"].is_null());
  EXPECT_TRUE(j["entries"][0]["regenerated_interval"][0].is_null());
  EXPECT_EQ(j["entries"][0]["status"], "unreproducible");
  EXPECT_EQ(j["summary"]["unreproducible"], 15);
}

TEST(TablesClassify, OverlapMatchesThenTheThresholdSplitsDeviatesFromInconsistent) {
  EXPECT_EQ(classify(1.0, {0.95, 1.05}, 1.08, {1.04, 1.12}), Status::kMatch);
  EXPECT_EQ(classify(1.0, {0.95, 1.05}, 1.08, {1.06, 1.10}), Status::kDeviates);
  EXPECT_EQ(classify(1.0, {0.95, 1.05}, 1.0 - kDeviatesThreshold, {0.85, 0.89}), Status::kDeviates);
  EXPECT_EQ(classify(1.0, {0.95, 1.05}, 1.2, {1.19, 1.21}), Status::kInconsistent);
  EXPECT_EQ(classify(-2.0, {-2.05, -1.95}, -2.1, {-2.11, -2.09}), Status::kDeviates);
  EXPECT_EQ(classify(0.0, {0.0, 0.0}, 0.0, {0.0, 0.0}), Status::kMatch);
  EXPECT_EQ(classify(0.0, {-0.005, 0.005}, 0.01, {0.009, 0.011}), Status::kInconsistent);
  EXPECT_STREQ(to_string(Status::kDeviates), "deviates");
}

TEST(TablesSelect, ByExactIdOrPrefixEndingAtADot) {
  const auto all = regenerate_tables();
  EXPECT_EQ(select_entries(all, "").size(), all.size());
  EXPECT_EQ(select_entries(all, "004").size(), 11u);
  EXPECT_EQ(select_entries(all, "004.table3").size(), 6u);
  EXPECT_EQ(select_entries(all, "004.eq17").size(), 2u);
  EXPECT_EQ(select_entries(all, "002").size(), 19u);  // Table 2 (2), Table 4 (15), §4.3 (2)
  EXPECT_EQ(select_entries(all, "002.table4").size(), 15u);
  EXPECT_EQ(select_entries(all, "000.table2").size(), 4u);
  const auto one = select_entries(all, "004.table3.lambda2");
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].id, "004.table3.lambda2");
}

TEST(TablesSelect, UnknownIdIsAnInputErrorListingTheKnownIds) {
  const auto all = regenerate_tables();
  for (const char* bad : {"005", "004.tab", "004.table3.lambda4", "00"}) {
    try {
      select_entries(all, bad);
      ADD_FAILURE() << bad << " selected something";
    } catch (const InputError& e) {
      EXPECT_EQ(e.where(), "tables ID");
      EXPECT_TRUE(contains(e.what(), std::string("unknown id '") + bad + "'")) << e.what();
      for (const std::string& id : kRequiredIds) EXPECT_TRUE(contains(e.what(), id)) << e.what();
    }
  }
}

TEST(TablesJson, LayoutStatusesAndProvenance) {
  const auto j = to_json(regenerate_tables(), "");
  ASSERT_TRUE(j.contains("entries"));
  ASSERT_EQ(j["entries"].size(), kRequiredIds.size());
  const std::vector<std::string> keys = {"id",          "quantity",   "unit",   "published",      "published_as_printed",
                                         "published_interval", "regenerated", "regenerated_interval", "deviation",
                                         "status",      "dominant_input", "note", "inputs"};
  for (const auto& ej : j["entries"]) {
    std::vector<std::string> got;
    for (const auto& item : ej.items()) got.push_back(item.key());
    EXPECT_EQ(got, keys);
    EXPECT_TRUE(ej["status"] == "match" || ej["status"] == "deviates" || ej["status"] == "inconsistent" ||
                ej["status"] == "unreproducible");
    EXPECT_EQ(ej["published_interval"].size(), 2u);
    for (const auto& in : ej["inputs"]) {
      for (const char* k : {"name", "value", "half_unit", "unit", "printed", "source"}) EXPECT_TRUE(in.contains(k)) << k;
    }
  }
  EXPECT_EQ(j["entries"][1]["id"], "004.table3.lambda2");
  EXPECT_EQ(j["entries"][1]["status"], "match");
  EXPECT_TRUE(j["entries"][3]["deviation"].is_null());  // δ1: published 0
  EXPECT_NEAR(j["entries"][1]["regenerated"].get<double>(), 0.455, 5e-4);
  EXPECT_EQ(j["summary"]["total"], 37);
  EXPECT_EQ(j["summary"]["match"], 12);
  EXPECT_EQ(j["summary"]["deviates"], 2);
  EXPECT_EQ(j["summary"]["inconsistent"], 6);
  EXPECT_EQ(j["summary"]["unreproducible"], 17);
  EXPECT_EQ(j["provenance"]["version"], std::string(kVersion));
  EXPECT_EQ(j["provenance"]["selection"], "all");
  EXPECT_EQ(j["provenance"]["deviates_threshold"].get<double>(), kDeviatesThreshold);
  EXPECT_TRUE(contains(j["provenance"]["status_rule"].get<std::string>(), "half a unit of their last printed digit"));
  EXPECT_EQ(to_json(select_entries(regenerate_tables(), "004"), "004")["provenance"]["selection"], "004");
}

TEST(TablesJson, SameInputSameBytes) {
  EXPECT_EQ(to_json(regenerate_tables(), "").dump(2), to_json(regenerate_tables(), "").dump(2));
  EXPECT_EQ(to_text(regenerate_tables()), to_text(regenerate_tables()));
}

// Display width in code points.
std::size_t columns(const std::string& s, std::size_t bytes) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < bytes && i < s.size(); ++i) n += (static_cast<unsigned char>(s[i]) & 0xC0) != 0x80;
  return n;
}

TEST(TablesText, OneAlignedLinePerEntryUnitsAndASummaryLast) {
  const std::string text = to_text(regenerate_tables());
  std::istringstream lines(text);
  std::string line, last;
  std::size_t rows = 0, published_column = 0, regenerated_column = 0;
  while (std::getline(lines, line)) {
    if (!line.empty()) last = line;
    const auto p = line.find("published "), r = line.find("regenerated ");
    if (line.rfind("0", 0) != 0 || p == std::string::npos || r == std::string::npos) continue;
    ++rows;
    if (rows == 1) {
      published_column = columns(line, p);
      regenerated_column = columns(line, r);
    }
    EXPECT_EQ(columns(line, p), published_column) << line;
    EXPECT_EQ(columns(line, r), regenerated_column) << line;
  }
  EXPECT_EQ(rows, kRequiredIds.size());
  EXPECT_TRUE(contains(text, "[rad/s]"));
  EXPECT_TRUE(contains(text, "kDeviatesThreshold = 10%"));
  EXPECT_EQ(last, "37 entries: 12 match, 2 deviates, 6 inconsistent, 17 unreproducible");
}

// ---- the command line ---------------------------------------------------------------------------

const fs::path kSourceDir = FITBENCH_SOURCE_DIR;
using Outcome = testing_support::CliOutcome;

class TablesCli : public testing_support::ScratchFolderTest {
 protected:
  void SetUp() override {
    ScratchFolderTest::SetUp();
    work_ = dir_ / "work";
    fs::create_directories(work_);
  }
  // Runs `fitbench tables args...` in work_; stdout and stderr are captured outside work_.
  Outcome tables(std::vector<std::string> args) const {
    args.insert(args.begin(), "tables");
    return testing_support::run_fitbench(args, work_, dir_);
  }
  fs::path work_;
};

TEST_F(TablesCli, WritesTheJsonAndPrintsTheReport) {
  const Outcome o = tables({"-o", "out/tables.json"});
  ASSERT_EQ(o.exit_code, kExitSuccess) << o.err;
  EXPECT_TRUE(contains(o.out, "004.table3.lambda2"));
  EXPECT_TRUE(contains(o.out, "37 entries: 12 match, 2 deviates, 6 inconsistent, 17 unreproducible"));
  EXPECT_TRUE(contains(o.out, "wrote out/tables.json"));
  const auto j = nlohmann::json::parse(testing_support::read_bytes(work_ / "out" / "tables.json"));
  EXPECT_EQ(j["entries"].size(), kRequiredIds.size());
  EXPECT_EQ(testing_support::entries(work_ / "out"), std::set<std::string>{"tables.json"});  // no temporary left
}

TEST_F(TablesCli, SameInputSameBytes) {
  ASSERT_EQ(tables({"-o", "a.json"}).exit_code, kExitSuccess);
  ASSERT_EQ(tables({"-o", "b.json"}).exit_code, kExitSuccess);
  EXPECT_EQ(testing_support::read_bytes(work_ / "a.json"), testing_support::read_bytes(work_ / "b.json"));
}

TEST_F(TablesCli, PrefixSelectsAGroup) {
  const Outcome o = tables({"004.table3", "-o", "t.json"});
  ASSERT_EQ(o.exit_code, kExitSuccess) << o.err;
  const auto j = nlohmann::json::parse(testing_support::read_bytes(work_ / "t.json"));
  ASSERT_EQ(j["entries"].size(), 6u);
  EXPECT_EQ(j["provenance"]["selection"], "004.table3");
  EXPECT_TRUE(contains(o.out, "6 entries: 6 match, 0 deviates, 0 inconsistent"));
}

TEST_F(TablesCli, UnknownIdExitsAsBadInputAndWritesNothing) {
  const Outcome o = tables({"005.table1", "-o", "t.json"});
  EXPECT_EQ(o.exit_code, kExitBadInput);
  EXPECT_TRUE(contains(o.err, "unknown id '005.table1'")) << o.err;
  EXPECT_TRUE(contains(o.err, "001.thrust_drag_balance")) << o.err;
  EXPECT_TRUE(o.out.empty()) << o.out;
  EXPECT_TRUE(testing_support::entries(work_).empty());
}

TEST_F(TablesCli, ShippedFilesAreWhatTheToolWrites) {
  const Outcome o = tables({"-o", "tables.json"});
  ASSERT_EQ(o.exit_code, kExitSuccess) << o.err;
  EXPECT_EQ(testing_support::read_bytes(work_ / "tables.json"),
            testing_support::read_bytes(kSourceDir / "fits" / "tables" / "tables.json"))
      << "regenerate with: build/fitbench tables -o fits/tables/tables.json";
  const Outcome text = tables({});
  ASSERT_EQ(text.exit_code, kExitSuccess) << text.err;
  EXPECT_EQ(text.out, testing_support::read_bytes(kSourceDir / "fits" / "tables" / "tables.txt"))
      << "regenerate with: build/fitbench tables > fits/tables/tables.txt";
}

}  // namespace
}  // namespace fitbench::tables
