// End-to-end tests of the `fitbench` command line: each test runs the real binary in a fresh
// temporary folder (never in the repository) and checks its exit code, stdout, stderr and files.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fitbench/models/registry.h"

#include "../support/cli_fixture.h"
#include "../support/common.h"
#include "../support/example_data.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using fitbench::cli_testing::CliTest;
using fitbench::cli_testing::RunResult;
using fitbench::cli_testing::is_hex64;
using fitbench::cli_testing::kSourceDir;
using fitbench::cli_testing::shell_quote;
using fitbench::testing_support::contains;
using fitbench::testing_support::read_bytes;
using fitbench::testing_support::write_bytes;

const char* const kGoodDragData = "U,F\n0.5,0.1\n1,0.27\n1.5,0.13\n2,0.4\n";

// ---------------------------------------------------------------------------------------------
// fit

TEST_F(CliTest, FitDragWritesCompleteJsonAndRecoversTheTruth) {
  copy_dataset("drag_000_table1");
  const RunResult r = run({"fit", "drag_000_table1.csv", "-o", "out.json"});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_CONTAINS(r.out, "fitbench fit: model drag");
  EXPECT_CONTAINS(r.out, "wrote out.json\n");
  ASSERT_TRUE(fs::exists(path("out.json")));
  const json j = read_json("out.json");

  EXPECT_EQ(j.at("status"), "converged");
  EXPECT_EQ(j.at("model"), "drag");
  const json& c = j.at("parameters").at("C_D");
  ASSERT_TRUE(c.at("value").is_number());
  ASSERT_TRUE(c.at("stderr").is_number());
  EXPECT_GT(c.at("stderr").get<double>(), 0.0);
  ASSERT_TRUE(c.at("ci95").is_array());
  ASSERT_EQ(c.at("ci95").size(), 2u);
  EXPECT_EQ(c.at("unit"), "1");
  EXPECT_EQ(c.at("fixed"), false);
  EXPECT_EQ(c.at("at_bound"), false);
  const double lo = c.at("ci95")[0].get<double>(), hi = c.at("ci95")[1].get<double>();
  const double value = c.at("value").get<double>();
  EXPECT_LT(lo, value);
  EXPECT_LT(value, hi);

  const double truth = shipped_card("drag_000_table1")["provenance"]["true_parameters"]["C_D"]["value"].get<double>();
  EXPECT_DOUBLE_EQ(truth, 0.12);
  EXPECT_LE(lo, truth);
  EXPECT_GE(hi, truth);

  const json& m = j.at("metrics");
  EXPECT_EQ(m.at("n"), 12);
  EXPECT_EQ(m.at("dof"), 11);
  for (const char* key : {"rmse", "r2", "aicc", "bic", "reduced_chi2"}) {
    ASSERT_TRUE(m.contains(key)) << key;
    EXPECT_TRUE(m.at(key).is_number()) << key << " = " << m.at(key);
  }
  EXPECT_GT(m.at("rmse").get<double>(), 0.0);
  EXPECT_GT(m.at("r2").get<double>(), 0.99);
  EXPECT_LE(m.at("r2").get<double>(), 1.0);
  EXPECT_EQ(m.at("weighted"), true);

  ASSERT_TRUE(j.contains("derived"));
  EXPECT_TRUE(j.at("derived").is_object());

  const json& p = j.at("provenance");
  EXPECT_EQ(p.at("dataset"), "drag_000_table1.csv");
  const std::string sha = p.at("dataset_sha256").get<std::string>();
  EXPECT_TRUE(is_hex64(sha)) << sha;
  // Independently of fitbench's own hashing: the sha256 of the bytes of the copy.
  std::string expected_sha;
  {
    const fs::path sum = io_ / "sha";
    const std::string cmd = "sha256sum " + shell_quote(path("drag_000_table1.csv").string()) + " >" +
                            shell_quote(sum.string());
    if (std::system(cmd.c_str()) == 0) expected_sha = read_bytes(sum).substr(0, 64);
  }
  if (!expected_sha.empty()) {
    EXPECT_EQ(sha, expected_sha);
  }
}

TEST_F(CliTest, FitDecayRecoversAllFiveParametersWithinTheirIntervals) {
  copy_dataset("decay_000_ipmc_water");
  const RunResult r = run({"fit", "decay_000_ipmc_water.csv", "-o", "out.json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_EQ(r.out, "");  // --quiet
  const json j = read_json("out.json");
  EXPECT_EQ(j.at("status"), "converged");
  EXPECT_EQ(j.at("metrics").at("n"), 600);
  EXPECT_EQ(j.at("metrics").at("dof"), 595);
  EXPECT_TRUE(is_hex64(j.at("provenance").at("dataset_sha256").get<std::string>()));
  EXPECT_EQ(j.at("provenance").at("dataset"), "decay_000_ipmc_water.csv");

  json truth = shipped_card("decay_000_ipmc_water")["provenance"]["true_parameters"];
  ASSERT_EQ(truth.size(), 5u);
  if (!truth.contains("x0")) {
    // A card written with the former (y0, phi) parameters: x0 = y0 cos phi, v0 = −y0 (ζω cos phi + ω_d sin phi).
    const double y0 = truth.at("y0").at("value"), phi = truth.at("phi").at("value");
    const double z = truth.at("zeta").at("value"), w = truth.at("omega").at("value"), wd = w * std::sqrt(1 - z * z);
    truth["x0"] = {{"value", y0 * std::cos(phi)}, {"unit", "m"}};
    truth["v0"] = {{"value", -y0 * (z * w * std::cos(phi) + wd * std::sin(phi))}, {"unit", "m/s"}};
  }
  const std::map<std::string, std::string> units = {
      {"x0", "m"}, {"zeta", "1"}, {"omega", "rad/s"}, {"v0", "m/s"}, {"offset", "m"}};
  for (const auto& [name, unit] : units) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(j.at("parameters").contains(name));
    const json& e = j.at("parameters").at(name);
    EXPECT_EQ(e.at("unit"), unit);
    EXPECT_EQ(e.at("fixed"), false);
    ASSERT_TRUE(e.at("ci95")[0].is_number()) << e;
    const double t = truth.at(name).at("value").get<double>();
    EXPECT_LE(e.at("ci95")[0].get<double>(), t);
    EXPECT_GE(e.at("ci95")[1].get<double>(), t);
  }
  // Derived quantities of the decay model.
  EXPECT_TRUE(j.at("derived").contains("f_n"));
  EXPECT_TRUE(j.at("derived").contains("T_d"));
  EXPECT_TRUE(j.at("derived").contains("Q"));
}

TEST_F(CliTest, SameFitTwiceGivesByteIdenticalJson) {
  copy_dataset("decay_000_ipmc_water");
  copy_dataset("drag_000_table1");
  for (const std::string name : {"drag_000_table1", "decay_000_ipmc_water"}) {
    SCOPED_TRACE(name);
    ASSERT_EQ(run({"fit", name + ".csv", "-q", "-o", name + ".1.out"}).exit_code, 0);
    ASSERT_EQ(run({"fit", name + ".csv", "-q", "-o", name + ".2.out"}).exit_code, 0);
    const std::string a = read_bytes(path(name + ".1.out")), b = read_bytes(path(name + ".2.out"));
    EXPECT_FALSE(a.empty());
    EXPECT_EQ(a, b);
  }
}

TEST_F(CliTest, FitACardThatNamesItsDataFile) {
  copy_dataset("drag_000_table1", work_ / "data");
  json card = shipped_card("drag_000_table1");
  card["data"] = "data/drag_000_table1.csv";
  write_json("card.json", card);
  const RunResult r = run({"fit", "card.json", "-q", "-o", "out.json"});
  ASSERT_EQ(r.exit_code, 0) << r;
  const json j = read_json("out.json");
  EXPECT_EQ(j.at("status"), "converged");
  EXPECT_EQ(j.at("provenance").at("dataset"), "data/drag_000_table1.csv");
  EXPECT_EQ(j.at("metrics").at("n"), 12);
}

// ---------------------------------------------------------------------------------------------
// models

TEST_F(CliTest, ModelsListsDragAndDecayWithParametersAndUnits) {
  const RunResult r = run({"models"});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_EQ(r.err, "");
  EXPECT_CONTAINS(r.out, "drag: Drag curve of a towed body\n");
  EXPECT_CONTAINS(r.out, "  F = 1/2 rho C_D S U^2");
  EXPECT_CONTAINS(r.out, "  variables: U [m/s] (input, towing speed); F [N] (output, drag force)\n");
  EXPECT_CONTAINS(r.out, "    C_D [1] drag coefficient, bounds [0, inf]\n");
  EXPECT_CONTAINS(r.out, "    S [m^2] wetted surface area (required)\n");
  EXPECT_CONTAINS(r.out, "    rho [kg/m^3] fluid density (required)\n");
  EXPECT_CONTAINS(r.out, "decay: Free-vibration decay (damped first mode: under-, critically or overdamped)\n");
  EXPECT_CONTAINS(r.out, "  variables: t [s] (input, time); y [any] (output,");
  EXPECT_CONTAINS(r.out, "    x0 [unit of y] displacement at t = 0 relative to the offset, y(0) - offset, bounds [-inf, inf]\n");
  EXPECT_CONTAINS(r.out, "    zeta [1] damping ratio, bounds [0, 50]\n");
  EXPECT_CONTAINS(r.out, "    omega [rad/s] undamped natural angular frequency, bounds [0, inf]\n");
  EXPECT_CONTAINS(r.out, "    v0 [{y}/s] velocity dy/dt at t = 0, bounds [-inf, inf]\n");
  EXPECT_CONTAINS(r.out, "    offset [unit of y] sensor offset (rest level), bounds [-inf, inf], a rest level (refine keeps it "
                         "within the data's range)\n");
  EXPECT_CONTAINS(r.out, "      phi2 [rad] second-mode phase at t = 0, null 0, bounds [-3.1416, 3.1416] (one turn: periodic)\n");
  // A parameter the model holds by default says so (swimmer's tail frictions).
  EXPECT_CONTAINS(r.out, "    c_f_g2 [1] axial friction coefficient of group 2 (default L1-L3), bounds [0.001, 1], held at its "
                         "start unless the card frees it (\"fixed\": false)\n");
  EXPECT_CONTAINS(r.out, "    c_f_g1 [1] axial friction coefficient of group 1 (default L0, the head), bounds [0.001, 1]\n");
  EXPECT_CONTAINS(r.out, "    second_mode: Second bending mode");
  EXPECT_CONTAINS(r.out, "    ambient_forcing: the oscillator shaken by white force noise plus white measurement noise;\n");
  // Every registered effect, under its model, with its parameters' units, null values and bounds.
  EXPECT_CONTAINS(r.out, "  effects (fitbench refine; {F} is the unit of F):\n    offset: Force-gauge zero offset   F = f + F0\n");
  EXPECT_CONTAINS(r.out, "      F0 [N] gauge zero offset, null 0, bounds [-inf, inf]\n");
  EXPECT_CONTAINS(r.out, "      b [N.s/m] linear drag coefficient, null 0, bounds [0, inf]\n");
  EXPECT_CONTAINS(r.out, "      d [{y}/s] drift rate, null 0, bounds [-inf, inf]\n");
  for (const auto& e : fitbench::models::Registry::instance().all_effects()) {
    EXPECT_CONTAINS(r.out, "    " + e.spec.name + ": " + e.spec.title);
  }
}

TEST_F(CliTest, ModelsJsonIsValidAndDescribesTheModels) {
  const RunResult r = run({"models", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r;
  json j;
  ASSERT_NO_THROW(j = json::parse(r.out)) << r.out;
  ASSERT_TRUE(j.is_array());
  const json* drag = nullptr;
  const json* decay = nullptr;
  for (const auto& m : j) {
    if (m.at("name") == "drag") drag = &m;
    if (m.at("name") == "decay") decay = &m;
  }
  ASSERT_NE(drag, nullptr);
  ASSERT_NE(decay, nullptr);

  ASSERT_EQ(drag->at("effects").size(), 3u);
  EXPECT_EQ(drag->at("effects")[0].at("name"), "offset");
  EXPECT_EQ(drag->at("effects")[0].at("parameters")[0].at("name"), "F0");
  EXPECT_EQ(drag->at("effects")[0].at("parameters")[0].at("null"), 0.0);
  EXPECT_TRUE(drag->at("effects")[0].at("parameters")[0].at("min").is_null());
  ASSERT_EQ(decay->at("effects").size(), 5u);
  EXPECT_EQ(decay->at("effects")[3].at("name"), "second_mode");
  EXPECT_EQ(decay->at("effects")[3].at("multimodal"), true);
  EXPECT_EQ(decay->at("effects")[4].at("name"), "amplitude_stiffness");
  EXPECT_EQ(decay->at("effects")[4].at("multimodal"), false);
  // refine's attribution guards: the rest level, the periodic phase, the effects with a physical limit.
  EXPECT_EQ(decay->at("parameters")[4].at("name"), "offset");
  EXPECT_EQ(decay->at("parameters")[4].at("output_level"), true);
  EXPECT_EQ(decay->at("parameters")[1].at("output_level"), false);
  EXPECT_EQ(decay->at("effects")[3].at("parameters")[3].at("periodic"), true);
  EXPECT_EQ(decay->at("effects")[3].at("physical_limit"), true);
  EXPECT_EQ(decay->at("effects")[2].at("name"), "coulomb_friction");
  EXPECT_EQ(decay->at("effects")[2].at("physical_limit"), true);
  EXPECT_EQ(decay->at("effects")[0].at("physical_limit"), false);
  EXPECT_EQ(decay->at("noise_models"), json({"white", "ar", "ambient_forcing"}));
  EXPECT_EQ(drag->at("noise_models"), json({"white"}));

  ASSERT_EQ(drag->at("parameters").size(), 1u);
  const json& cd = drag->at("parameters")[0];
  EXPECT_EQ(cd.at("name"), "C_D");
  EXPECT_EQ(cd.at("unit"), "1");
  EXPECT_EQ(cd.at("min"), 0.0);
  EXPECT_TRUE(cd.at("max").is_null());
  ASSERT_EQ(drag->at("variables").size(), 2u);
  EXPECT_EQ(drag->at("variables")[0].at("name"), "U");
  EXPECT_EQ(drag->at("variables")[0].at("unit"), "m/s");
  EXPECT_EQ(drag->at("variables")[0].at("role"), "input");
  EXPECT_EQ(drag->at("variables")[1].at("name"), "F");
  EXPECT_EQ(drag->at("variables")[1].at("unit"), "N");
  EXPECT_EQ(drag->at("variables")[1].at("role"), "output");
  ASSERT_EQ(drag->at("constants").size(), 2u);
  EXPECT_EQ(drag->at("constants")[0].at("name"), "S");
  EXPECT_EQ(drag->at("constants")[0].at("unit"), "m^2");
  EXPECT_EQ(drag->at("constants")[0].at("required"), true);
  EXPECT_EQ(drag->at("constants")[1].at("name"), "rho");
  EXPECT_EQ(drag->at("constants")[1].at("unit"), "kg/m^3");

  const std::vector<std::pair<std::string, std::string>> expected = {
      {"x0", "unit of y"}, {"zeta", "1"}, {"omega", "rad/s"}, {"v0", "{y}/s"}, {"offset", "unit of y"}};
  ASSERT_EQ(decay->at("parameters").size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(decay->at("parameters")[k].at("name"), expected[k].first);
    EXPECT_EQ(decay->at("parameters")[k].at("unit"), expected[k].second);
  }
  EXPECT_EQ(decay->at("parameters")[1].at("max"), 50.0);
  EXPECT_TRUE(decay->at("parameters")[3].at("min").is_null());
  EXPECT_EQ(decay->at("variables")[1].at("unit"), "any");
}

// ---------------------------------------------------------------------------------------------
// synth

TEST_F(CliTest, SynthIsReproducibleAndSeedDependentAndItsOutputFits) {
  fs::create_directories(work_ / "a");
  fs::create_directories(work_ / "b");
  fs::create_directories(work_ / "c");
  const std::vector<std::string> args = {"synth", "drag", "-o", "d.csv", "--seed", "7", "--noise", "1e-4"};
  std::vector<std::string> in_a = args, in_b = args, in_c = args;
  in_a[3] = "a/d.csv";
  in_b[3] = "b/d.csv";
  in_c[3] = "c/d.csv";
  in_c[5] = "8";
  const RunResult ra = run(in_a);
  ASSERT_EQ(ra.exit_code, 0) << ra;
  EXPECT_EQ(ra.out, "wrote a/d.csv and a/d.json\n");
  ASSERT_EQ(run(in_b).exit_code, 0);
  ASSERT_EQ(run(in_c).exit_code, 0);

  // The card records the command, which names the output path; write the same path twice to
  // compare the card bytes as well.
  const std::string csv_a = read_bytes(path("a/d.csv")), csv_b = read_bytes(path("b/d.csv"));
  const std::string csv_c = read_bytes(path("c/d.csv"));
  ASSERT_FALSE(csv_a.empty());
  EXPECT_EQ(csv_a, csv_b);
  const std::string card_first = read_bytes(path("a/d.json"));
  ASSERT_EQ(run(in_a).exit_code, 0);
  EXPECT_EQ(read_bytes(path("a/d.json")), card_first);
  EXPECT_EQ(read_bytes(path("a/d.csv")), csv_a);

  // A different seed gives different data rows (not just a different comment line).
  auto rows = [](const std::string& csv) {
    std::string out;
    std::istringstream in(csv);
    for (std::string line; std::getline(in, line);) {
      if (!line.empty() && line[0] != '#') out += line + "\n";
    }
    return out;
  };
  EXPECT_NE(rows(csv_a), rows(csv_c));
  EXPECT_EQ(rows(csv_a).substr(0, 4), "U,F\n");

  const json card = json::parse(card_first);
  EXPECT_EQ(card.at("model"), "drag");
  EXPECT_EQ(card.at("provenance").at("kind"), "synthetic");
  EXPECT_EQ(card.at("provenance").at("seed"), 7);

  const RunResult fit = run({"fit", "a/d.csv", "-q", "-o", "a/fit.json"});
  ASSERT_EQ(fit.exit_code, 0) << fit;
  const json j = read_json("a/fit.json");
  EXPECT_EQ(j.at("status"), "converged");
  const json& cd = j.at("parameters").at("C_D");
  EXPECT_LE(cd.at("ci95")[0].get<double>(), 0.12);
  EXPECT_GE(cd.at("ci95")[1].get<double>(), 0.12);
}

// ---------------------------------------------------------------------------------------------
// run

TEST_F(CliTest, RunFitsEveryCardOfAFolderAndPrintsASummary) {
  copy_dataset("drag_000_table1", work_ / "in");
  copy_dataset("decay_000_ipmc_water", work_ / "in");
  const RunResult r = run({"run", "in", "-o", "out"});
  ASSERT_EQ(r.exit_code, 0) << r;
  for (const std::string name : {"drag_000_table1", "decay_000_ipmc_water"}) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(fs::exists(path("out/" + name + ".json")));
    const json j = read_json("out/" + name + ".json");
    EXPECT_EQ(j.at("status"), "converged");
    EXPECT_EQ(j.at("provenance").at("dataset"), "in/" + name + ".csv");
    EXPECT_TRUE(fs::exists(path("out/" + name + ".txt")));
  }
  EXPECT_EQ(read_json("out/drag_000_table1.json").at("model"), "drag");
  EXPECT_EQ(read_json("out/decay_000_ipmc_water.json").at("model"), "decay");
  EXPECT_TRUE(fs::exists(path("out/summary.txt")));

  // The summary table: a header, then one row per dataset (sorted by name) with its model and status.
  EXPECT_EQ(r.out.rfind("dataset ", 0), 0u) << r.out;
  EXPECT_CONTAINS(r.out, "status");
  auto row = [&](const std::string& name) {
    const auto at = r.out.find("\n" + name + " ");
    if (at == std::string::npos) return std::string();
    return r.out.substr(at + 1, r.out.find('\n', at + 1) - at - 1);
  };
  const std::string decay_row = row("decay_000_ipmc_water"), drag_row = row("drag_000_table1");
  EXPECT_CONTAINS(decay_row, " decay ");
  EXPECT_CONTAINS(decay_row, " converged ");
  EXPECT_CONTAINS(decay_row, "omega = 53.995");
  EXPECT_CONTAINS(drag_row, " drag ");
  EXPECT_CONTAINS(drag_row, " converged ");
  EXPECT_CONTAINS(drag_row, "C_D = 0.11734");
  EXPECT_LT(r.out.find(decay_row), r.out.find(drag_row));
  // summary.txt holds the table as printed.
  const std::string summary = read_bytes(path("out/summary.txt"));
  EXPECT_FALSE(summary.empty());
  EXPECT_EQ(r.out.substr(0, summary.size()), summary);
  EXPECT_CONTAINS(r.out, "\nwrote out/");

  // The same fit as `fitbench fit` would write.
  ASSERT_EQ(run({"fit", "in/drag_000_table1.csv", "-q", "-o", "single.json"}).exit_code, 0);
  EXPECT_EQ(read_bytes(path("single.json")), read_bytes(path("out/drag_000_table1.json")));
}

// ---------------------------------------------------------------------------------------------
// Bad input: exit 2, a message naming the problem, nothing written.

TEST_F(CliTest, BadInputEmptyDataFile) {
  drag_case("");
  expect_bad_input("d.csv: file is empty");
}

TEST_F(CliTest, BadInputHeaderOnly) {
  drag_case("U,F\n");
  expect_bad_input("d.csv:1: no data rows after the header");
}

TEST_F(CliTest, BadInputNonNumericCellNamesTheLine) {
  drag_case("U,F\n0.5,0.1\n1,0.27\n1.5,abc\n2,0.4\n");
  expect_bad_input("d.csv:4: non-numeric cell 'abc' in column 'F' (column 2)");
}

TEST_F(CliTest, BadInputNaNCell) {
  drag_case("U,F\n0.5,0.1\nNaN,0.27\n");
  expect_bad_input("d.csv:3: NaN or Inf cell 'NaN' in column 'U' (column 1): remove the row or give a number");
}

TEST_F(CliTest, BadInputInfCell) {
  drag_case("# comment\nU,F\n0.5,0.1\n1,-inf\n");
  expect_bad_input("d.csv:4: NaN or Inf cell '-inf' in column 'F' (column 2): remove the row or give a number");
}

TEST_F(CliTest, BadInputRaggedRow) {
  drag_case("U,F\n0.5,0.1\n1,0.27,3\n");
  expect_bad_input("d.csv:3: ragged row: 3 cells, the header has 2");
}

TEST_F(CliTest, BadInputColumnOfTheCardMissingInTheFile) {
  drag_case("U,Force\n0.5,0.1\n1,0.27\n");
  expect_bad_input("card d.json: columns.F.column: column 'F' not found in d.csv (its columns: 'U', 'Force')");
}

TEST_F(CliTest, BadInputDuplicateHeaderNames) {
  drag_case("U,F,U\n0.5,0.1,1\n");
  expect_bad_input("d.csv:1: duplicate column name 'U' (columns 1 and 3)");
}

TEST_F(CliTest, BadInputNoCardNextToTheData) {
  write("d.csv", kGoodDragData);
  expect_bad_input("d.csv: no card found: expected d.json next to the data file (or give one with --card CARD.json)");
}

TEST_F(CliTest, BadInputCardIsNotJson) {
  write("d.csv", kGoodDragData);
  write("d.json", "{\"model\": \"drag\",");
  expect_bad_input("card d.json: not valid JSON: parse error at line 1, column 18: ");
}

TEST_F(CliTest, BadInputUnknownModel) {
  drag_case(kGoodDragData, [](json& c) { c["model"] = "wibble"; });
  expect_bad_input("card d.json: model: unknown model 'wibble' (known models: drag, decay");
}

TEST_F(CliTest, BadInputMissingModel) {
  drag_case(kGoodDragData, [](json& c) { c.erase("model"); });
  expect_bad_input("card d.json: model: missing: name the model to fit (see `fitbench models`)");
}

TEST_F(CliTest, BadInputUnknownUnit) {
  drag_case(kGoodDragData, [](json& c) { c["columns"]["U"]["unit"] = "furlongs/fortnite"; });
  expect_bad_input("card d.json: columns.U.unit: unknown unit 'furlongs/fortnite' (udunits2 syntax: m, mm, m/s, m.s-1, kg/m^3, cm2, degC)");
}

TEST_F(CliTest, BadInputUnitOfTheWrongDimension) {
  drag_case(kGoodDragData, [](json& c) { c["columns"]["F"]["unit"] = "m"; });
  expect_bad_input("card d.json: columns.F.unit: unit 'm' has the wrong dimension: expected a unit convertible to 'N'");
}

TEST_F(CliTest, BadInputNegativeSigma) {
  drag_case(kGoodDragData, [](json& c) { c["columns"]["F"]["sigma"] = -0.1; });
  expect_bad_input("card d.json: columns.F.sigma: must be > 0 (got -0.1)");
}

TEST_F(CliTest, BadInputMinGreaterThanMax) {
  drag_case(kGoodDragData, [](json& c) { c["parameters"] = {{"C_D", {{"min", 2}, {"max", 1}}}}; });
  expect_bad_input("card d.json: parameters.C_D: min > max (2 > 1)");
}

TEST_F(CliTest, BadInputInitialOutsideBounds) {
  drag_case(kGoodDragData, [](json& c) { c["parameters"] = {{"C_D", {{"initial", 3}, {"min", 0}, {"max", 2}}}}; });
  expect_bad_input("card d.json: parameters.C_D.initial: outside the bounds: 3 > max 2");
}

TEST_F(CliTest, BadInputInitialOutsideThePhysicalBounds) {
  drag_case(kGoodDragData, [](json& c) { c["parameters"] = {{"C_D", {{"initial", -0.5}}}}; });
  expect_bad_input("card d.json: parameters.C_D.initial: = -0.5 1 is outside the bounds [0, inf]");
}

TEST_F(CliTest, BadInputFewerRowsThanFreeParameters) {
  json card = shipped_card("decay_000_ipmc_water");
  write_json("d.json", card);
  write("d.csv", "t,y\n0,1\n0.001,0.99\n0.002,0.98\n");
  expect_bad_input("d.csv: only 3 rows for 5 free parameters: add data or fix parameters");
}

TEST_F(CliTest, BadInputUnknownCardField) {
  drag_case(kGoodDragData, [](json& c) { c["colums"] = json::object(); });
  expect_bad_input("card d.json: colums: unknown field (allowed here: columns, constants, csv, data, global, model, noise, "
                   "notes, parameters, provenance, range, refine, title)");
}

TEST_F(CliTest, BadInputUnknownParameterInOverrides) {
  drag_case(kGoodDragData, [](json& c) { c["parameters"] = {{"C_L", {{"initial", 0.1}}}}; });
  expect_bad_input("card d.json: parameters.C_L: the model drag has no parameter 'C_L' (its parameters: C_D)");
}

TEST_F(CliTest, BadInputRangeLeavingNoRows) {
  drag_case(kGoodDragData, [](json& c) { c["range"] = {{"U", {100, nullptr}}}; });
  expect_bad_input("card d.json: range: no rows of d.csv (4 rows) fall inside the window: widen it");
}

TEST_F(CliTest, BadInputMissingRequiredConstant) {
  drag_case(kGoodDragData, [](json& c) { c["constants"].erase("rho"); });
  expect_bad_input("card d.json: constants.rho: missing: the model drag needs rho (fluid density) in kg/m^3 or a "
                   "compatible unit");
}

TEST_F(CliTest, BadInputEveryParameterFixed) {
  drag_case(kGoodDragData, [](json& c) { c["parameters"] = {{"C_D", {{"initial", 0.1}, {"fixed", true}}}}; });
  expect_bad_input("card d.json: parameters: every parameter is fixed: nothing to fit (free at least one)");
}

TEST_F(CliTest, BadInputNumberTooLargeForADoubleInTheCard) {
  // nlohmann::json rejects 1e400 with an out_of_range exception, not a parse_error: it must still be
  // reported as bad input (exit 2) naming the card, not as an internal error (exit 3).
  write("d.csv", kGoodDragData);
  write("d.json",
        "{\"model\": \"drag\", \"columns\": {\"U\": {\"column\": \"U\", \"unit\": \"cm/s\"}, "
        "\"F\": {\"column\": \"F\", \"unit\": \"mN\", \"sigma\": 1e400}}, "
        "\"constants\": {\"S\": {\"value\": 1, \"unit\": \"m^2\"}, \"rho\": {\"value\": 1000, \"unit\": \"kg/m^3\"}}}\n");
  expect_bad_input("card d.json");
}

TEST_F(CliTest, BadInputSkipRowsTooLargeForAnInt) {
  // 4294967296 does not fit the int skip_rows; it must not silently become 0 (and fit).
  drag_case(kGoodDragData, [](json& c) { c["csv"] = {{"skip_rows", 4294967296LL}}; });
  expect_bad_input("card d.json: csv.skip_rows: ");
}

TEST_F(CliTest, BadInputNegativeIterationBudgetIsAUsageError) {
  // A negative --max-iterations is a usage error (exit 2, nothing written), not a failed fit.
  copy_dataset("drag_000_table1");
  const std::set<std::string> before = files();
  const RunResult r = run({"fit", "drag_000_table1.csv", "--max-iterations", "-1", "-o", "out.json"});
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_CONTAINS(r.err, "max-iterations");
  EXPECT_FALSE(fs::exists(path("out.json")));
  EXPECT_EQ(files(), before);
}

TEST_F(CliTest, BadInputUnknownLinearSolverOrThreadCountIsAUsageError) {
  copy_dataset("drag_000_table1");
  const std::set<std::string> before = files();
  for (const std::vector<std::string>& extra :
       {std::vector<std::string>{"--linear-solver", "lu"}, {"--threads", "0"}, {"--threads", "two"}}) {
    std::vector<std::string> args = {"fit", "drag_000_table1.csv", "-o", "out.json"};
    args.insert(args.end(), extra.begin(), extra.end());
    const RunResult r = run(args);
    EXPECT_EQ(r.exit_code, 2) << r;
    EXPECT_CONTAINS(r.err, extra[0]);
    EXPECT_EQ(files(), before);
  }
}

TEST_F(CliTest, ThreadCountAndLinearSolverReachTheFit) {
  // The same bytes on one thread and on three (a record long enough to be split: 3 × 16384 rows at
  // least, models/row_threads.h); the JSON records the linear solver used.
  ASSERT_EQ(run({"synth", "decay", "-o", "long.csv", "--points", "60000", "--noise", "5e-6", "--seed", "2"}).exit_code, 0);
  ASSERT_EQ(run({"fit", "long.csv", "-q", "--threads", "1", "-o", "one.json"}).exit_code, 0);
  ASSERT_EQ(run({"fit", "long.csv", "-q", "--threads", "3", "-o", "two.json"}).exit_code, 0);
  EXPECT_EQ(read_bytes(path("one.json")), read_bytes(path("two.json")));
  ASSERT_EQ(run({"fit", "long.csv", "-q", "--linear-solver", "cholesky", "-o", "chol.json"}).exit_code, 0);
  const json one = json::parse(read_bytes(path("one.json")));
  const json chol = json::parse(read_bytes(path("chol.json")));
  // Requested (provenance.solver) and run (solver.settings): auto is QR on 60000 rows.
  EXPECT_EQ(one["provenance"]["solver"]["linear_solver"], "auto");
  EXPECT_EQ(one["solver"]["settings"]["linear_solver"], "qr");
  EXPECT_EQ(chol["provenance"]["solver"]["linear_solver"], "cholesky");
  EXPECT_EQ(chol["solver"]["settings"]["linear_solver"], "cholesky");
}

TEST_F(CliTest, BadInputMissingCardGivenWithCardOption) {
  // The card was given explicitly: the message names it and does not claim it was expected next to
  // the data file nor suggest the --card option that was used.
  write("d.csv", kGoodDragData);
  const std::set<std::string> before = files();
  const RunResult r = run({"fit", "d.csv", "--card", "nowhere.json", "-o", "out.json"});
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_CONTAINS(r.err, "nowhere.json");
  EXPECT_FALSE(contains(r.err, "next to the data file")) << r.err;
  EXPECT_FALSE(contains(r.err, "give one with --card")) << r.err;
  EXPECT_FALSE(fs::exists(path("out.json")));
  EXPECT_EQ(files(), before);
}

TEST_F(CliTest, BadInputLeavesAnExistingOutputUnchanged) {
  const std::string previous = "{\"previous\": \"result\"}\n";
  write("out.json", previous);
  drag_case("U,F\n0.5,0.1\n1,0.27\n1.5,abc\n");
  expect_bad_input("d.csv:4: non-numeric cell 'abc' in column 'F' (column 2)");
  ASSERT_TRUE(fs::exists(path("out.json")));
  EXPECT_EQ(read_bytes(path("out.json")), previous);
  // A bad card too.
  drag_case(kGoodDragData, [](json& c) { c["columns"]["F"]["sigma"] = 0; });
  const RunResult r = run({"fit", "d.csv", "-o", "out.json"});
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_CONTAINS(r.err, "fitbench: error: card d.json: columns.F.sigma: must be > 0 (got 0)\n");
  EXPECT_EQ(read_bytes(path("out.json")), previous);
}

// ---------------------------------------------------------------------------------------------
// Usage errors

TEST_F(CliTest, UsageErrorsExitTwo) {
  {
    const RunResult r = run({"frobnicate"});
    EXPECT_EQ(r.exit_code, 2) << r;
    EXPECT_FALSE(r.err.empty());
  }
  {
    const RunResult r = run({});
    EXPECT_EQ(r.exit_code, 2) << r;
    EXPECT_CONTAINS(r.err, "A subcommand is required");
  }
  {
    const RunResult r = run({"fit"});
    EXPECT_EQ(r.exit_code, 2) << r;
    EXPECT_CONTAINS(r.err, "DATA is required");
  }
  {
    const RunResult r = run({"synth", "drag"});
    EXPECT_EQ(r.exit_code, 2) << r;
    EXPECT_CONTAINS(r.err, "--output is required");
  }
  {
    const RunResult r = run({"fit", "d.csv", "--max-iterations", "lots"});
    EXPECT_EQ(r.exit_code, 2) << r;
    EXPECT_CONTAINS(r.err, "--max-iterations");
  }
  {
    const RunResult r = run({"fit", "d.csv", "--no-such-option"});
    EXPECT_EQ(r.exit_code, 2) << r;
  }
  {
    const RunResult r = run({"synth", "wibble", "-o", "w.csv"});
    EXPECT_EQ(r.exit_code, 2) << r;
    EXPECT_CONTAINS(r.err, "fitbench: error: synth MODEL: unknown model 'wibble' (known models: drag, decay");
  }
  {
    const RunResult r = run({"run", "no_such_folder"});
    EXPECT_EQ(r.exit_code, 2) << r;
    EXPECT_CONTAINS(r.err, "fitbench: error: no_such_folder: not a folder of datasets\n");
  }
  EXPECT_TRUE(files().empty());
}

TEST_F(CliTest, HelpAndVersionExitZero) {
  EXPECT_EQ(run({"--help"}).exit_code, 0);
  const RunResult v = run({"--version"});
  EXPECT_EQ(v.exit_code, 0) << v;
  EXPECT_FALSE(v.out.empty());
}

// ---------------------------------------------------------------------------------------------
// A fit that does not converge: exit 1, status "not_converged" in the JSON.

TEST_F(CliTest, FitThatDoesNotConvergeExitsOne) {
  copy_dataset("decay_000_ipmc_water");
  json card = shipped_card("decay_000_ipmc_water");
  // Start omega far from the truth (54 rad/s) instead of the data-driven guess; one iteration.
  card["parameters"] = {{"omega", {{"initial", 40}}}};
  write_json("decay_000_ipmc_water.json", card);
  const RunResult r = run({"fit", "decay_000_ipmc_water.csv", "--max-iterations", "1", "-o", "out.json"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_CONTAINS(r.err, "fitbench: the fit did not converge: Maximum number of iterations reached");
  ASSERT_TRUE(fs::exists(path("out.json")));
  const json j = read_json("out.json");
  EXPECT_EQ(j.at("status"), "not_converged");
  EXPECT_EQ(j.at("solver").at("iterations"), 1);
  EXPECT_EQ(j.at("solver").at("settings").at("max_iterations"), 1);
  EXPECT_EQ(j.at("parameters").at("omega").at("initial"), 40.0);
  EXPECT_EQ(j.at("parameters").at("omega").at("initial_source"), "card");
  EXPECT_EQ(j.at("parameters").at("zeta").at("initial_source"), "data");
}

// ---------------------------------------------------------------------------------------------
// Plots and the run summary's truth column.

namespace plots {
bool have_gnuplot() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }
}  // namespace plots

TEST_F(CliTest, FitPlotWritesAnSvgWithUnitsOnTheAxes) {
  if (!plots::have_gnuplot()) GTEST_SKIP() << "gnuplot absent: plot not testable here";
  copy_dataset("drag_000_table1");
  const RunResult r = run({"fit", "drag_000_table1.csv", "-q", "--plot", "plots/drag.svg"});
  ASSERT_EQ(r.exit_code, 0) << r;
  const std::string svg = read_bytes(path("plots/drag.svg"));
  EXPECT_CONTAINS(svg, "<svg");
  EXPECT_CONTAINS(svg, "U [m/s]");
  EXPECT_CONTAINS(svg, "F [N]");
  EXPECT_CONTAINS(svg, "residual [N]");
  EXPECT_CONTAINS(svg, "fit (converged)");
  EXPECT_EQ(files(), (std::set<std::string>{"drag_000_table1.csv", "drag_000_table1.json", "plots", "plots/drag.svg"}));
  // The same fit gives the same plot bytes.
  ASSERT_EQ(run({"fit", "drag_000_table1.csv", "-q", "--plot", "again.svg"}).exit_code, 0);
  EXPECT_EQ(read_bytes(path("again.svg")), svg);
}

TEST_F(CliTest, BadInputWithPlotWritesNoPlot) {
  drag_case("U,F\n0.5,0.1\n1,abc\n");
  expect_bad_input("d.csv:3: non-numeric cell 'abc'", {"--plot", "p.svg"});
  EXPECT_FALSE(fs::exists(path("p.svg")));
}

TEST_F(CliTest, RunSummarySaysWhetherTheTruthIsCovered) {
  copy_dataset("drag_000_table1", work_ / "in");
  // A second copy whose card claims a truth far outside the interval.
  copy_dataset("drag_000_table1", work_ / "in" / "wrong");
  json card = read_json("in/wrong/drag_000_table1.json");
  card["provenance"]["true_parameters"]["C_D"]["value"] = 0.5;
  write_json("in/wrong/drag_000_table1.json", card);
  const RunResult r = run({"run", "in", "-o", "out"});
  ASSERT_EQ(r.exit_code, 0) << r;
  auto row = [&](const std::string& name) {
    const auto at = r.out.find("\n" + name + " ");
    return at == std::string::npos ? std::string() : r.out.substr(at + 1, r.out.find('\n', at + 1) - at - 1);
  };
  EXPECT_CONTAINS(row("drag_000_table1"), " covered ");
  EXPECT_CONTAINS(row("wrong/drag_000_table1"), " MISSED C_D ");
  EXPECT_CONTAINS(r.err, "[1/2] drag_000_table1");
  EXPECT_CONTAINS(r.err, "[2/2] wrong/drag_000_table1");
  if (plots::have_gnuplot()) EXPECT_TRUE(fs::exists(path("out/drag_000_table1.svg")));
}

TEST_F(CliTest, BadInputDataFileDoesNotExist) {
  const RunResult r = run({"fit", "missing.csv", "-o", "out.json"});
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_EQ(r.err, "fitbench: error: missing.csv: no such file\n");
  EXPECT_TRUE(files().empty());
}

// ---------------------------------------------------------------------------------------------
// The global stage from the command line.

TEST_F(CliTest, GlobalFitIsReproducibleAndReportsBasins) {
  copy_dataset("decay_000_ipmc_water");
  json card = read_json("decay_000_ipmc_water.json");
  card["parameters"] = {{"x0", {{"min", -0.01}, {"max", 0.01}}},
                        {"zeta", {{"min", 0}, {"max", 0.9}}},
                        {"omega", {{"min", 1}, {"max", 500}, {"initial", 20}}},
                        {"v0", {{"min", -5}, {"max", 5}}},
                        {"offset", {{"min", -1e-4}, {"max", 1e-4}}}};
  write_json("decay_000_ipmc_water.json", card);
  const RunResult a = run({"fit", "decay_000_ipmc_water.csv", "--global", "--max-evaluations", "4000", "-o", "a.json"});
  ASSERT_EQ(a.exit_code, 0) << a;
  EXPECT_CONTAINS(a.err, " evaluations, best cost ");
  EXPECT_CONTAINS(a.out, "Basins (distinct local minima after polishing, by cost)");
  EXPECT_CONTAINS(a.out, "(budget 4000), converged\n");
  const RunResult b = run({"fit", "decay_000_ipmc_water.csv", "--global", "--max-evaluations", "4000", "-q", "-o", "b.json"});
  ASSERT_EQ(b.exit_code, 0) << b;
  EXPECT_TRUE(b.err.empty()) << b.err;  // -q: no progress
  EXPECT_EQ(read_bytes(path("a.json")), read_bytes(path("b.json")));
  const json j = read_json("a.json");
  EXPECT_EQ(j.at("global").at("seed"), 20261213);
  EXPECT_EQ(j.at("global").at("method"), "multistart");
  EXPECT_EQ(j.at("global").at("converged"), true);
  EXPECT_LE(j.at("global").at("evaluations").get<int>(), 4000 + 2000);  // the last polish may run past the budget
  EXPECT_EQ(j.at("global").at("settings").at("basin_hits"), 3);
  ASSERT_FALSE(j.at("basins").empty());
  EXPECT_GE(j.at("basins").at(0).at("hits").get<int>(), 3);
  EXPECT_NEAR(j.at("parameters").at("omega").at("value").get<double>(), 54.0, 0.05);
}

TEST_F(CliTest, BenchGlobalFitsItsProblemsFromTheirFarStarts) {
  // One seed of multistart on the far-start decay and NIST Eckerle4 (whose local fit from NIST start 1
  // misses the certified minimum): the JSON tools/global_benchmark.py reads.
  const fs::path nist = fs::path(FITBENCH_SOURCE_DIR) / ".." / "shared" / "nist";
  if (!fs::exists(nist / "Eckerle4.dat")) GTEST_SKIP() << "../shared/nist is absent: NIST Eckerle4 not testable here";
  const std::string datasets = (fs::path(FITBENCH_SOURCE_DIR) / "datasets").string();
  const RunResult r = run({"bench-global", "--seeds", "1", "--methods", "multistart", "--nist-problems", "Eckerle4",
                           "--datasets", datasets, "--nist", nist.string()});
  ASSERT_EQ(r.exit_code, 0) << r;
  const json j = json::parse(r.out);
  ASSERT_EQ(j.at("problems").size(), 3u);
  for (const auto& p : j.at("problems")) {
    const std::string name = p.at("name");
    const double reference = p.at("reference").at("cost");
    const auto& run = p.at("methods").at(0).at("runs").at(0);
    EXPECT_LE(reference, p.at("local").at("cost").get<double>()) << name;
    EXPECT_NEAR(run.at("cost").get<double>(), reference, 1e-8 * reference) << name;
    EXPECT_EQ(run.at("converged"), true) << name;
    EXPECT_EQ(p.at("start").size(), p.at("lower").size()) << name;
  }
  // The far starts really are far: the local fits of the decay and of Eckerle4 end in another basin.
  for (std::size_t i : {0u, 2u}) {
    const auto& p = j.at("problems").at(i);
    EXPECT_GT(p.at("local").at("cost").get<double>(), 10 * p.at("reference").at("cost").get<double>()) << p.at("name");
  }
  EXPECT_EQ(j.at("problems").at(2).at("name"), "NIST Eckerle4");
  const RunResult bad = run({"bench-global", "--methods", "simplex", "--datasets", datasets});
  EXPECT_EQ(bad.exit_code, 2) << bad;
  EXPECT_EQ(bad.err,
            "fitbench: error: bench-global --methods: unknown global method 'simplex' (use multistart, crs2, isres or "
            "mlsl)\n");
}

TEST_F(CliTest, GlobalFitWithoutFiniteBoundsNamesTheParameter) {
  copy_dataset("decay_000_ipmc_water");
  const RunResult r = run({"fit", "decay_000_ipmc_water.csv", "--global", "-o", "out.json"});
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_CONTAINS(r.err, "fitbench: error: parameters.x0: the global stage needs finite bounds");
  EXPECT_FALSE(fs::exists(path("out.json")));
}

// ---------------------------------------------------------------------------------------------
// refine

TEST_F(CliTest, RefineNamesTheUndeclaredEffectAndWritesJsonReportAndPlots) {
  copy_dataset("drag_101");
  const RunResult r = run({"refine", "drag_101.csv", "-o", "r.json", "--report", "r.md", "--plots", "plots"});
  ASSERT_EQ(r.exit_code, 0) << r;
  const json j = read_json("r.json");
  EXPECT_EQ(j["verdict"], "explained");
  EXPECT_EQ(j["effects_added"], json::array({"offset"}));
  EXPECT_EQ(j["baseline"]["model"], "drag");
  EXPECT_EQ(j["final"]["model"], "drag+offset");
  EXPECT_LT(j["after"]["rmse"].get<double>(), 1.2 * 2e-5);  // the noise of the simulation, 2e-5 N
  EXPECT_GT(j["before"]["rmse"].get<double>(), 2 * 2e-5);
  EXPECT_EQ(j["before"]["unit"], "N");
  EXPECT_TRUE(j["provenance"].contains("dataset_sha256"));
  const std::string md = read_bytes(path("r.md"));
  EXPECT_CONTAINS(md, "explained");
  EXPECT_CONTAINS(md, "offset");
  for (const char* plot : {"plots/drag_101_refine_fit.svg", "plots/drag_101_refine_residuals.svg", "plots/drag_101_refine_acf.svg"}) {
    if (!fs::exists(path(plot))) {
      ADD_FAILURE() << plot << " missing";
      continue;
    }
    EXPECT_CONTAINS(read_bytes(path(plot)), "<svg");
    EXPECT_CONTAINS(md, std::string(plot));  // the report embeds it, relative to its own folder
  }
  EXPECT_CONTAINS(r.out, "verdict  explained");
  EXPECT_CONTAINS(r.err, "refine: round 1:");  // progress on stderr
  const RunResult again = run({"refine", "drag_101.csv", "-q", "-o", "r2.json"});
  ASSERT_EQ(again.exit_code, 0) << again;
  EXPECT_EQ(read_bytes(path("r2.json")), read_bytes(path("r.json"))) << "the same input must give the same bytes";
  EXPECT_EQ(again.out, "");
  EXPECT_EQ(again.err, "");
}

TEST_F(CliTest, RefineBadInputWritesNothing) {
  copy_dataset("drag_101");
  write("plots", "a file, not a folder");
  const std::set<std::string> before = files();
  const RunResult r = run({"refine", "drag_101.csv", "-o", "r.json", "--report", "r.md", "--plots", "plots"});
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_CONTAINS(r.err, "fitbench: error: plots: --plots must name a folder (it is a file)");
  EXPECT_EQ(files(), before);
  const RunResult missing = run({"refine", "nope.csv", "-o", "r.json"});
  EXPECT_EQ(missing.exit_code, 2) << missing;
  EXPECT_CONTAINS(missing.err, "fitbench: error: nope.csv: no such file");
  EXPECT_EQ(files(), before);
  const RunResult bad_k = run({"refine", "drag_101.csv", "--max-effects", "-1"});
  EXPECT_EQ(bad_k.exit_code, 2) << bad_k;
  EXPECT_EQ(files(), before);
}

TEST_F(CliTest, FitReportShowsTheResidualDiagnostics) {
  copy_dataset("decay_101");
  const RunResult r = run({"fit", "decay_101.csv", "-o", "f.json"});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_CONTAINS(r.out, "Residual diagnostics");
  const json j = read_json("f.json");
  EXPECT_FALSE(j["diagnostics"]["white"].get<bool>()) << "the ring-down with quadratic damping leaves structure";
  EXPECT_LT(j["diagnostics"]["tests"]["ljung_box"]["p_value"].get<double>(), 1e-6);
}

}  // namespace
