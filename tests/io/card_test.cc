#include "fitbench/io/card.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <string>

#include "fitbench/errors.h"

#include "../support/example_data.h"

namespace fitbench::io {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A minimal valid card: a drag model with both columns mapped.
json minimal_card() {
  return json::parse(R"({
    "model": "drag",
    "columns": {"U": {"column": "U", "unit": "m/s"}, "F": {"column": "F", "unit": "N"}}
  })");
}

// Each test gets a fresh directory for its cards, removed afterwards.
class CardTest : public fitbench::testing_support::ScratchFolderTest {
 protected:
  // Writes `content` byte for byte to `name` in the test directory; returns its path.
  std::string write(const std::string& name, const std::string& content) {
    const fs::path path = dir_ / name;
    fs::create_directories(path.parent_path());
    std::ofstream out(path, std::ios::binary);
    out << content;
    out.close();
    EXPECT_TRUE(out) << "cannot write " << path;
    return path.string();
  }
  std::string write_card(const json& card, const std::string& name = "c.json") { return write(name, card.dump(2)); }

  // read_card of `card` (written as c.json, data file "d.csv") must throw InputError with
  // where() == "card <path>: <field>" (or "card <path>" if field is empty) and exactly `problem`.
  void expect_error_text(const std::string& text, const std::string& field, const std::string& problem,
                         const std::string& data_path = "d.csv") {
    const std::string path = write("c.json", text);
    const std::string where = "card " + path + (field.empty() ? "" : ": " + field);
    try {
      read_card(path, data_path);
      ADD_FAILURE() << "no exception; expected " << where << ": " << problem;
    } catch (const InputError& e) {
      EXPECT_EQ(e.where(), where);
      EXPECT_EQ(e.problem(), problem);
      EXPECT_EQ(std::string(e.what()), where + ": " + problem);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not an InputError: " << e.what() << "; expected " << where << ": " << problem;
    }
  }
  void expect_error(const json& card, const std::string& field, const std::string& problem,
                    const std::string& data_path = "d.csv") {
    expect_error_text(card.dump(2), field, problem, data_path);
  }

  Card read(const json& card, const std::string& data_path = "d.csv") { return read_card(write_card(card), data_path); }
};

// --- default_card_path -------------------------------------------------------------------------

TEST(DefaultCardPathTest, ReplacesTheExtensionWithJson) {
  EXPECT_EQ(default_card_path("dir/run1.csv"), "dir/run1.json");
  EXPECT_EQ(default_card_path("run1.csv"), "run1.json");
  EXPECT_EQ(default_card_path("/abs/path/d.tsv"), "/abs/path/d.json");
  EXPECT_EQ(default_card_path("x.tar.gz"), "x.tar.json");
  EXPECT_EQ(default_card_path("a.b/run"), "a.b/run.json");
  EXPECT_EQ(default_card_path("data/log.txt"), "data/log.json");
}

// --- a complete valid card ---------------------------------------------------------------------

TEST_F(CardTest, ReadsEveryField) {
  const json j = json::parse(R"({
    "model": "drag",
    "title": "Drag of the 000 fish body",
    "columns": {
      "U": {"column": "speed", "unit": "cm/s"},
      "F": {"column": "force", "unit": "mN", "sigma": 0.5}
    },
    "constants": {"S": {"value": 218, "unit": "cm^2", "note": "wetted"}, "rho": {"value": 1000, "unit": "kg/m^3"}},
    "parameters": {"C_D": {"initial": 0.1, "min": 0, "max": 2, "fixed": false, "unit": "1"}},
    "csv": {"delimiter": ";", "skip_rows": 3},
    "range": {"U": [0.01, null], "F": [null, 5]},
    "provenance": {"kind": "synthetic", "source": "test", "generator": "fitbench synth drag", "seed": 1},
    "notes": "free text"
  })");
  const std::string path = write_card(j);
  const Card c = read_card(path, "data/run1.csv");
  EXPECT_EQ(c.path, path);
  EXPECT_EQ(c.data_path, "data/run1.csv");
  EXPECT_EQ(c.model, "drag");
  EXPECT_EQ(c.title, "Drag of the 000 fish body");
  ASSERT_EQ(c.columns.size(), 2u);
  EXPECT_EQ(c.columns.at("U").column, "speed");
  EXPECT_EQ(c.columns.at("U").unit, "cm/s");
  EXPECT_FALSE(c.columns.at("U").sigma.has_value());
  EXPECT_EQ(c.columns.at("F").column, "force");
  EXPECT_EQ(c.columns.at("F").unit, "mN");
  ASSERT_TRUE(c.columns.at("F").sigma.has_value());
  EXPECT_EQ(*c.columns.at("F").sigma, 0.5);
  ASSERT_EQ(c.constants.size(), 2u);
  EXPECT_EQ(c.constants.at("S").value, 218.0);
  EXPECT_EQ(c.constants.at("S").unit, "cm^2");
  EXPECT_EQ(c.constants.at("rho").value, 1000.0);
  EXPECT_EQ(c.constants.at("rho").unit, "kg/m^3");
  ASSERT_EQ(c.parameters.size(), 1u);
  const ParameterOverride& o = c.parameters.at("C_D");
  ASSERT_TRUE(o.initial && o.min && o.max && o.fixed);
  EXPECT_EQ(*o.initial, 0.1);
  EXPECT_EQ(*o.min, 0.0);
  EXPECT_EQ(*o.max, 2.0);
  EXPECT_FALSE(*o.fixed);
  EXPECT_EQ(o.unit, "1");
  EXPECT_EQ(c.csv.delimiter, ';');
  EXPECT_EQ(c.csv.skip_rows, 3);
  ASSERT_EQ(c.range.size(), 2u);
  ASSERT_TRUE(c.range.at("U").first.has_value());
  EXPECT_EQ(*c.range.at("U").first, 0.01);
  EXPECT_FALSE(c.range.at("U").second.has_value());
  EXPECT_FALSE(c.range.at("F").first.has_value());
  ASSERT_TRUE(c.range.at("F").second.has_value());
  EXPECT_EQ(*c.range.at("F").second, 5.0);
  EXPECT_EQ(c.provenance, j.at("provenance"));
  EXPECT_EQ(c.raw, j);
}

TEST_F(CardTest, MinimalCardHasDefaults) {
  const Card c = read(minimal_card());
  EXPECT_EQ(c.model, "drag");
  EXPECT_EQ(c.title, "");
  EXPECT_TRUE(c.constants.empty());
  EXPECT_TRUE(c.parameters.empty());
  EXPECT_TRUE(c.range.empty());
  EXPECT_EQ(c.csv.delimiter, '\0');
  EXPECT_EQ(c.csv.skip_rows, 0);
  EXPECT_TRUE(c.provenance.is_object());
  EXPECT_TRUE(c.provenance.empty());
}

TEST_F(CardTest, ParameterOverrideFieldsAreOptional) {
  json j = minimal_card();
  j["parameters"] = {{"C_D", {{"fixed", true}}}};
  const Card c = read(j);
  const ParameterOverride& o = c.parameters.at("C_D");
  EXPECT_FALSE(o.initial.has_value());
  EXPECT_FALSE(o.min.has_value());
  EXPECT_FALSE(o.max.has_value());
  ASSERT_TRUE(o.fixed.has_value());
  EXPECT_TRUE(*o.fixed);
  EXPECT_EQ(o.unit, "");
}

TEST_F(CardTest, NullMeansAbsent) {
  json j = minimal_card();
  j["columns"]["F"]["sigma"] = nullptr;
  j["parameters"] = {{"C_D", {{"initial", nullptr}, {"min", nullptr}, {"max", 3}}}};
  const Card c = read(j);
  EXPECT_FALSE(c.columns.at("F").sigma.has_value());
  EXPECT_FALSE(c.parameters.at("C_D").initial.has_value());
  EXPECT_FALSE(c.parameters.at("C_D").min.has_value());
  EXPECT_EQ(c.parameters.at("C_D").max, 3.0);
}

// --- the card file -----------------------------------------------------------------------------

TEST_F(CardTest, MissingCardNextToTheDataFile) {
  const std::string card = (dir_ / "run1.json").string();
  try {
    read_card(card, "run1.csv");
    ADD_FAILURE() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "run1.csv");
    EXPECT_EQ(e.problem(), "no card found: expected " + card + " next to the data file (or give one with --card CARD.json)");
  }
}

TEST_F(CardTest, MissingCardWithoutDataFile) {
  const std::string card = (dir_ / "run1.json").string();
  try {
    read_card(card, "");
    ADD_FAILURE() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), card);
    EXPECT_EQ(e.problem(), "card not found");
    EXPECT_EQ(std::string(e.what()), card + ": card not found");
  }
}

TEST_F(CardTest, CardIsADirectory) {
  const std::string card = (dir_ / "folder.json").string();
  fs::create_directories(card);
  try {
    read_card(card, "d.csv");
    ADD_FAILURE() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "card " + card);
    EXPECT_EQ(e.problem(), "is a folder, not a card");
  }
}

TEST_F(CardTest, NotValidJsonNamesLineAndColumn) {
  expect_error_text("{\n  \"model\": \"drag\",\n  \"title\": ,\n}\n", "",
                    "not valid JSON: parse error at line 3, column 12: syntax error while parsing value - "
                    "unexpected ','; expected '[', '{', or a literal");
}

TEST_F(CardTest, EmptyCardIsNotValidJson) {
  const std::string path = write("c.json", "");
  try {
    read_card(path, "d.csv");
    ADD_FAILURE() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "card " + path);
    EXPECT_EQ(e.problem().rfind("not valid JSON: parse error at line 1, column 1: ", 0), 0u) << e.problem();
  }
}

TEST_F(CardTest, NumberTooLargeForADoubleIsAnInputError) {
  // nlohmann::json throws out_of_range (not parse_error) for 1e400: read_card must still report an
  // InputError naming the card, not let a library exception escape.
  const std::string path =
      write("c.json", R"({"model": "drag", "columns": {"U": {"column": "U", "unit": "m/s"},
                          "F": {"column": "F", "unit": "N", "sigma": 1e400}}})");
  try {
    read_card(path, "d.csv");
    ADD_FAILURE() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().rfind("card " + path, 0), 0u) << e.what();
    EXPECT_NE(e.problem().find("1e400"), std::string::npos) << e.problem();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what();
  }
}

TEST_F(CardTest, CardMustBeAnObject) {
  expect_error_text("[1, 2]", "", "must be a JSON object (got array)");
  expect_error_text("\"drag\"", "", "must be a JSON object (got string)");
}

// --- known fields ------------------------------------------------------------------------------

TEST_F(CardTest, UnknownTopLevelField) {
  json j = minimal_card();
  j["colour"] = "red";
  expect_error(j, "colour",
               "unknown field (allowed here: columns, constants, csv, data, global, model, noise, notes, parameters, "
               "provenance, range, refine, title)");
}

// The refine block: the free-decay check on by default, off with false; anything else is an error.
TEST_F(CardTest, RefineBlockSwitchesTheFreeDecayCheck) {
  json j = minimal_card();
  EXPECT_FALSE(read(j).refine_free_decay_check.has_value());
  j["refine"] = {{"free_decay_check", false}};
  ASSERT_TRUE(read(j).refine_free_decay_check.has_value());
  EXPECT_FALSE(*read(j).refine_free_decay_check);
  j["refine"] = {{"free_decay_check", "no"}};
  expect_error(j, "refine.free_decay_check", "must be true or false (got \"no\")");
  j["refine"] = {{"free_decay", false}};
  expect_error(j, "refine.free_decay", "unknown field (allowed here: free_decay_check)");
  j["refine"] = 1;
  expect_error(j, "refine", "must be a JSON object (got number)");
}

// The global block: fit and run search globally first with these settings (core/fit_card.h).
TEST_F(CardTest, GlobalBlockSetsTheGlobalStage) {
  json j = minimal_card();
  EXPECT_FALSE(read(j).global.has_value());
  j["global"] = json::object();
  ASSERT_TRUE(read(j).global.has_value());
  EXPECT_FALSE(read(j).global->max_evaluations.has_value());
  j["global"] = {{"method", "crs2"}, {"seed", 7}, {"max_evaluations", 4000}, {"basin_hits", 2}};
  const auto g = *read(j).global;
  EXPECT_EQ(*g.method, "crs2");
  EXPECT_EQ(*g.seed, 7u);
  EXPECT_EQ(*g.max_evaluations, 4000);
  EXPECT_EQ(*g.basin_hits, 2u);
  j["global"] = {{"basin_hits", 0}};
  expect_error(j, "global.basin_hits", "must be an integer from 1 to 1000 (got 0)");
  j["global"] = {{"max_evaluations", 1.5}};
  expect_error(j, "global.max_evaluations", "must be an integer from 0 to 100000000 (got 1.5)");
  j["global"] = {{"seed", -1}};
  expect_error(j, "global.seed", "must be a non-negative integer (got -1)");
  j["global"] = {{"budget", 10}};
  expect_error(j, "global.budget", "unknown field (allowed here: basin_hits, max_evaluations, method, seed)");
}

TEST_F(CardTest, UnknownColumnField) {
  json j = minimal_card();
  j["columns"]["F"]["sigm"] = 0.1;
  expect_error(j, "columns.F.sigm", "unknown field (allowed here: column, sigma, unit)");
}

TEST_F(CardTest, UnknownConstantField) {
  json j = minimal_card();
  j["constants"] = {{"S", {{"value", 1}, {"unit", "m^2"}, {"units", "m^2"}}}};
  expect_error(j, "constants.S.units", "unknown field (allowed here: note, unit, value)");
}

TEST_F(CardTest, UnknownParameterField) {
  json j = minimal_card();
  j["parameters"] = {{"C_D", {{"start", 0.1}}}};
  expect_error(j, "parameters.C_D.start", "unknown field (allowed here: fixed, initial, max, min, unit)");
}

TEST_F(CardTest, UnknownCsvField) {
  json j = minimal_card();
  j["csv"] = {{"separator", ","}};
  expect_error(j, "csv.separator", "unknown field (allowed here: delimiter, skip_rows)");
}

// --- model, title, data -----------------------------------------------------------------------

TEST_F(CardTest, ModelMissing) {
  json j = minimal_card();
  j.erase("model");
  expect_error(j, "model", "missing: name the model to fit (see `fitbench models`)");
}

TEST_F(CardTest, ModelMustBeAString) {
  json j = minimal_card();
  j["model"] = 5;
  expect_error(j, "model", "must be a string (got number 5)");
  j["model"] = json::array({"drag"});
  expect_error(j, "model", "must be a string (got array [\"drag\"])");
}

TEST_F(CardTest, TitleMustBeAString) {
  json j = minimal_card();
  j["title"] = true;
  expect_error(j, "title", "must be a string (got boolean true)");
}

TEST_F(CardTest, DataMissingWhenNotGivenOnTheCommandLine) {
  expect_error(minimal_card(), "data",
               "missing: give the data file on the command line or name it in the card's \"data\" field", "");
}

TEST_F(CardTest, DataFieldIsRelativeToTheCardFolder) {
  json j = minimal_card();
  j["data"] = "../measurements/run1.csv";
  const std::string path = write_card(j, "cards/sub/c.json");
  const Card c = read_card(path, "");
  EXPECT_EQ(c.data_path, (dir_ / "cards/measurements/run1.csv").string());
}

TEST_F(CardTest, DataFieldNextToTheCard) {
  json j = minimal_card();
  j["data"] = "run1.csv";
  const std::string path = write_card(j, "cards/c.json");
  EXPECT_EQ(read_card(path, "").data_path, (dir_ / "cards/run1.csv").string());
}

TEST_F(CardTest, DataFieldAbsolutePathIsKept) {
  json j = minimal_card();
  j["data"] = "/srv/data/run1.csv";
  const std::string path = write_card(j, "cards/c.json");
  EXPECT_EQ(read_card(path, "").data_path, "/srv/data/run1.csv");
}

TEST_F(CardTest, DataFieldOfACardInTheCurrentFolder) {
  // A card given by a bare file name has no parent folder: the data path is the "data" field itself.
  json j = minimal_card();
  j["data"] = "x/run1.csv";
  write_card(j, "c.json");
  const fs::path cwd = fs::current_path();
  fs::current_path(dir_);
  Card c;
  try {
    c = read_card("c.json", "");
  } catch (...) {
    fs::current_path(cwd);
    throw;
  }
  fs::current_path(cwd);
  EXPECT_EQ(c.path, "c.json");
  EXPECT_EQ(c.data_path, "x/run1.csv");
}

TEST_F(CardTest, DataPathOnTheCommandLineWinsOverTheDataField) {
  json j = minimal_card();
  j["data"] = "elsewhere.csv";
  EXPECT_EQ(read(j, "given.csv").data_path, "given.csv");
}

TEST_F(CardTest, DataFieldMustBeAString) {
  json j = minimal_card();
  j["data"] = 3;
  expect_error(j, "data", "must be a string (got number 3)", "");
}

// --- columns ------------------------------------------------------------------------------------

TEST_F(CardTest, ColumnsMissing) {
  json j = minimal_card();
  j.erase("columns");
  expect_error(j, "columns", "missing: map each model variable to a column of the data file");
}

TEST_F(CardTest, ColumnsMustBeAnObject) {
  json j = minimal_card();
  j["columns"] = json::array();
  expect_error(j, "columns", "must be a JSON object (got array)");
}

TEST_F(CardTest, ColumnMappingMustBeAnObject) {
  json j = minimal_card();
  j["columns"]["F"] = "force";
  expect_error(j, "columns.F", "must be an object {\"column\": ..., \"unit\": ...} (got string)");
}

TEST_F(CardTest, ColumnNameMissing) {
  json j = minimal_card();
  j["columns"]["F"].erase("column");
  expect_error(j, "columns.F.column", "missing: the header name of the column in the data file");
}

TEST_F(CardTest, ColumnNameMustBeAString) {
  json j = minimal_card();
  j["columns"]["F"]["column"] = 2;
  expect_error(j, "columns.F.column", "must be a string (got number 2)");
}

TEST_F(CardTest, ColumnUnitMissing) {
  json j = minimal_card();
  j["columns"]["U"].erase("unit");
  expect_error(j, "columns.U.unit", "missing: give the column's unit (\"1\" for dimensionless)");
}

TEST_F(CardTest, ColumnUnitMustBeAString) {
  json j = minimal_card();
  j["columns"]["U"]["unit"] = 1;
  expect_error(j, "columns.U.unit", "must be a string (got number 1)");
}

TEST_F(CardTest, SigmaMustBePositive) {
  json j = minimal_card();
  j["columns"]["F"]["sigma"] = -1;
  expect_error(j, "columns.F.sigma", "must be > 0 (got -1)");
  j["columns"]["F"]["sigma"] = 0;
  expect_error(j, "columns.F.sigma", "must be > 0 (got 0)");
  j["columns"]["F"]["sigma"] = -0.25;
  expect_error(j, "columns.F.sigma", "must be > 0 (got -0.25)");
}

TEST_F(CardTest, SigmaMustBeANumber) {
  json j = minimal_card();
  j["columns"]["F"]["sigma"] = "0.1";
  expect_error(j, "columns.F.sigma", "must be a number (got string \"0.1\")");
}

TEST_F(CardTest, TinyPositiveSigmaIsAccepted) {
  json j = minimal_card();
  j["columns"]["F"]["sigma"] = 1e-300;
  EXPECT_EQ(*read(j).columns.at("F").sigma, 1e-300);
}

// --- constants ----------------------------------------------------------------------------------

TEST_F(CardTest, ConstantsMustBeAnObject) {
  json j = minimal_card();
  j["constants"] = 3;
  expect_error(j, "constants", "must be a JSON object (got number)");
}

TEST_F(CardTest, ConstantMustBeAnObject) {
  json j = minimal_card();
  j["constants"] = {{"S", 0.02}};
  expect_error(j, "constants.S", "must be an object {\"value\": ..., \"unit\": ...} (got number)");
}

TEST_F(CardTest, ConstantValueMissing) {
  json j = minimal_card();
  j["constants"] = {{"S", {{"unit", "m^2"}}}};
  expect_error(j, "constants.S.value", "missing");
}

TEST_F(CardTest, ConstantUnitMissing) {
  json j = minimal_card();
  j["constants"] = {{"S", {{"value", 0.02}}}};
  expect_error(j, "constants.S.unit", "missing: give the constant's unit (\"1\" for dimensionless)");
}

TEST_F(CardTest, ConstantValueMustBeANumber) {
  json j = minimal_card();
  j["constants"] = {{"S", {{"value", "0.02"}, {"unit", "m^2"}}}};
  expect_error(j, "constants.S.value", "must be a number (got string \"0.02\")");
}

TEST_F(CardTest, ConstantUnitMustBeAString) {
  json j = minimal_card();
  j["constants"] = {{"S", {{"value", 0.02}, {"unit", 2}}}};
  expect_error(j, "constants.S.unit", "must be a string (got number 2)");
}

// --- parameters ---------------------------------------------------------------------------------

TEST_F(CardTest, ParametersMustBeAnObject) {
  json j = minimal_card();
  j["parameters"] = json::array();
  expect_error(j, "parameters", "must be a JSON object (got array)");
}

TEST_F(CardTest, ParameterMustBeAnObject) {
  json j = minimal_card();
  j["parameters"] = {{"C_D", 0.1}};
  expect_error(j, "parameters.C_D", "must be an object (got number)");
}

TEST_F(CardTest, ParameterNumbersMustBeNumbers) {
  json j = minimal_card();
  j["parameters"] = {{"C_D", {{"initial", "0.1"}}}};
  expect_error(j, "parameters.C_D.initial", "must be a number (got string \"0.1\")");
  j["parameters"] = {{"C_D", {{"min", false}}}};
  expect_error(j, "parameters.C_D.min", "must be a number (got boolean false)");
  j["parameters"] = {{"C_D", {{"max", json::object()}}}};
  expect_error(j, "parameters.C_D.max", "must be a number (got object {})");
}

TEST_F(CardTest, FixedMustBeABoolean) {
  json j = minimal_card();
  j["parameters"] = {{"C_D", {{"fixed", "yes"}}}};
  expect_error(j, "parameters.C_D.fixed", "must be true or false (got \"yes\")");
  j["parameters"] = {{"C_D", {{"fixed", 1}}}};
  expect_error(j, "parameters.C_D.fixed", "must be true or false (got 1)");
}

TEST_F(CardTest, ParameterUnitMustBeAString) {
  json j = minimal_card();
  j["parameters"] = {{"C_D", {{"unit", 1}}}};
  expect_error(j, "parameters.C_D.unit", "must be a string (got number 1)");
}

TEST_F(CardTest, MinGreaterThanMax) {
  json j = minimal_card();
  j["parameters"] = {{"C_D", {{"min", 2}, {"max", 1}}}};
  expect_error(j, "parameters.C_D", "min > max (2 > 1)");
  j["parameters"] = {{"C_D", {{"min", 0.5}, {"max", 0.25}}}};
  expect_error(j, "parameters.C_D", "min > max (0.5 > 0.25)");
}

TEST_F(CardTest, MinEqualToMaxIsAccepted) {
  json j = minimal_card();
  j["parameters"] = {{"C_D", {{"initial", 0.5}, {"min", 0.5}, {"max", 0.5}}}};
  const Card c = read(j);
  EXPECT_EQ(*c.parameters.at("C_D").min, 0.5);
  EXPECT_EQ(*c.parameters.at("C_D").max, 0.5);
  EXPECT_EQ(*c.parameters.at("C_D").initial, 0.5);
}

TEST_F(CardTest, InitialBelowMin) {
  json j = minimal_card();
  j["parameters"] = {{"C_D", {{"initial", -1}, {"min", 0}}}};
  expect_error(j, "parameters.C_D.initial", "outside the bounds: -1 < min 0");
}

TEST_F(CardTest, InitialAboveMax) {
  json j = minimal_card();
  j["parameters"] = {{"C_D", {{"initial", 3}, {"min", 0}, {"max", 2}}}};
  expect_error(j, "parameters.C_D.initial", "outside the bounds: 3 > max 2");
  j["parameters"] = {{"C_D", {{"initial", 2.5}, {"max", 2}}}};
  expect_error(j, "parameters.C_D.initial", "outside the bounds: 2.5 > max 2");
}

TEST_F(CardTest, InitialOnABoundIsAccepted) {
  json j = minimal_card();
  j["parameters"] = {{"C_D", {{"initial", 0}, {"min", 0}, {"max", 2}}}};
  EXPECT_EQ(*read(j).parameters.at("C_D").initial, 0.0);
  j["parameters"] = {{"C_D", {{"initial", 2}, {"min", 0}, {"max", 2}}}};
  EXPECT_EQ(*read(j).parameters.at("C_D").initial, 2.0);
}

// --- csv ---------------------------------------------------------------------------------------

TEST_F(CardTest, CsvMustBeAnObject) {
  json j = minimal_card();
  j["csv"] = ",";
  expect_error(j, "csv", "must be a JSON object (got string)");
}

TEST_F(CardTest, CsvDelimiters) {
  const std::pair<const char*, char> cases[] = {{",", ','}, {";", ';'},   {"\t", '\t'},          {"\\t", '\t'},
                                                {"tab", '\t'}, {"TAB", '\t'}, {" ", ' '}, {"whitespace", ' '}};
  for (const auto& [text, expected] : cases) {
    SCOPED_TRACE(text);
    json j = minimal_card();
    j["csv"] = {{"delimiter", text}};
    EXPECT_EQ(read(j).csv.delimiter, expected);
  }
}

TEST_F(CardTest, UnsupportedCsvDelimiter) {
  json j = minimal_card();
  j["csv"] = {{"delimiter", "|"}};
  expect_error(j, "csv.delimiter",
               "unsupported delimiter '|': use \",\", \";\", \"\\t\" (or \"tab\") or \" \" (or \"whitespace\")");
  j["csv"] = {{"delimiter", ",,"}};
  expect_error(j, "csv.delimiter",
               "unsupported delimiter ',,': use \",\", \";\", \"\\t\" (or \"tab\") or \" \" (or \"whitespace\")");
}

TEST_F(CardTest, CsvDelimiterMustBeAString) {
  json j = minimal_card();
  j["csv"] = {{"delimiter", 44}};
  expect_error(j, "csv.delimiter", "must be a string (got number 44)");
}

TEST_F(CardTest, CsvSkipRows) {
  json j = minimal_card();
  j["csv"] = {{"skip_rows", 0}};
  EXPECT_EQ(read(j).csv.skip_rows, 0);
  j["csv"] = {{"skip_rows", 12}};
  EXPECT_EQ(read(j).csv.skip_rows, 12);
  EXPECT_EQ(read(j).csv.delimiter, '\0');
}

TEST_F(CardTest, CsvSkipRowsMustBeANonNegativeInteger) {
  json j = minimal_card();
  j["csv"] = {{"skip_rows", -1}};
  expect_error(j, "csv.skip_rows", "must be an integer from 0 to 1000000000 (got -1)");
  j["csv"] = {{"skip_rows", 1.5}};
  expect_error(j, "csv.skip_rows", "must be an integer from 0 to 1000000000 (got 1.5)");
  j["csv"] = {{"skip_rows", "2"}};
  expect_error(j, "csv.skip_rows", "must be an integer from 0 to 1000000000 (got \"2\")");
  j["csv"] = {{"skip_rows", nullptr}};
  expect_error(j, "csv.skip_rows", "must be an integer from 0 to 1000000000 (got null)");
}

TEST_F(CardTest, CsvSkipRowsTooLargeForAnIntIsRejected) {
  // 2^32 and 3e9 do not fit the int skip_rows: they must be rejected at the card field, not
  // silently wrap (2^32 -> 0 would read the preamble as the header; 3e9 -> a negative count that
  // read_table then blames on the data file).
  for (const long long big : {4294967296LL, 3000000000LL}) {
    SCOPED_TRACE(big);
    json j = minimal_card();
    j["csv"] = {{"skip_rows", big}};
    const std::string path = write_card(j);
    try {
      const Card c = read_card(path, "d.csv");
      ADD_FAILURE() << "accepted; skip_rows became " << c.csv.skip_rows;
    } catch (const InputError& e) {
      EXPECT_EQ(e.where(), "card " + path + ": csv.skip_rows");
    }
  }
}

// --- range -------------------------------------------------------------------------------------

TEST_F(CardTest, RangeMustBeAnObject) {
  json j = minimal_card();
  j["range"] = json::array({0, 1});
  expect_error(j, "range", "must be a JSON object (got array)");
}

TEST_F(CardTest, RangeMustBeAPair) {
  json j = minimal_card();
  j["range"] = {{"U", json::array({1})}};
  expect_error(j, "range.U", "must be [min, max] in the column's unit, null for an open end (got [1])");
  j["range"] = {{"U", json::array({1, 2, 3})}};
  expect_error(j, "range.U", "must be [min, max] in the column's unit, null for an open end (got [1,2,3])");
  j["range"] = {{"U", 1}};
  expect_error(j, "range.U", "must be [min, max] in the column's unit, null for an open end (got 1)");
  j["range"] = {{"U", {{"min", 1}}}};
  expect_error(j, "range.U", "must be [min, max] in the column's unit, null for an open end (got {\"min\":1})");
}

TEST_F(CardTest, RangeEndsMustBeNumbersOrNull) {
  json j = minimal_card();
  j["range"] = {{"U", json::array({"a", 1})}};
  expect_error(j, "range.U[0]", "must be a number (got string \"a\")");
  j["range"] = {{"U", json::array({1, true})}};
  expect_error(j, "range.U[1]", "must be a number (got boolean true)");
}

TEST_F(CardTest, RangeMinGreaterThanMax) {
  json j = minimal_card();
  j["range"] = {{"U", json::array({2, 1})}};
  expect_error(j, "range.U", "min > max ([2,1])");
}

TEST_F(CardTest, RangeOpenEnds) {
  json j = minimal_card();
  j["range"] = {{"U", json::array({nullptr, nullptr})}, {"F", json::array({1, 1})}};
  const Card c = read(j);
  EXPECT_FALSE(c.range.at("U").first.has_value());
  EXPECT_FALSE(c.range.at("U").second.has_value());
  EXPECT_EQ(*c.range.at("F").first, 1.0);
  EXPECT_EQ(*c.range.at("F").second, 1.0);
}

// --- provenance --------------------------------------------------------------------------------

TEST_F(CardTest, ProvenanceMustBeAnObject) {
  json j = minimal_card();
  j["provenance"] = "synthetic";
  expect_error(j, "provenance", "must be a JSON object (got string)");
}

TEST_F(CardTest, ProvenanceKindMissing) {
  json j = minimal_card();
  j["provenance"] = {{"source", "lab"}};
  expect_error(j, "provenance.kind", "missing: \"measured\" or \"synthetic\"");
}

TEST_F(CardTest, ProvenanceKindUnknown) {
  json j = minimal_card();
  j["provenance"] = {{"kind", "simulated"}};
  expect_error(j, "provenance.kind", "must be \"measured\" or \"synthetic\" (got \"simulated\")");
}

TEST_F(CardTest, ProvenanceKindMustBeAString) {
  json j = minimal_card();
  j["provenance"] = {{"kind", 1}};
  expect_error(j, "provenance.kind", "must be a string (got number 1)");
}

TEST_F(CardTest, SyntheticNeedsGenerator) {
  json j = minimal_card();
  j["provenance"] = {{"kind", "synthetic"}, {"seed", 1}};
  expect_error(j, "provenance.generator",
               "missing: synthetic data must say how it was generated (or name the file recording it in \"truth\")");
}

TEST_F(CardTest, SyntheticMayKeepGeneratorAndSeedInATruthFile) {
  json j = minimal_card();
  j["provenance"] = {{"kind", "synthetic"}, {"truth", "truth/x.truth.json"}};
  EXPECT_EQ(read(j).provenance.value("truth", ""), "truth/x.truth.json");
  j["provenance"]["truth"] = "";
  expect_error(j, "provenance.truth", "must name a file (got \"\")");
  j["provenance"]["truth"] = 3;
  expect_error(j, "provenance.truth", "must be a string (got number 3)");
}

TEST_F(CardTest, SyntheticNeedsSeed) {
  json j = minimal_card();
  j["provenance"] = {{"kind", "synthetic"}, {"generator", "fitbench synth drag"}};
  expect_error(j, "provenance.seed", "missing: synthetic data must record its random seed");
}

TEST_F(CardTest, MeasuredNeedsNeitherGeneratorNorSeed) {
  json j = minimal_card();
  j["provenance"] = {{"kind", "measured"}, {"source", "towing tank, 2024-03-01"}, {"operator", "anyone"}};
  const Card c = read(j);
  EXPECT_EQ(c.provenance.at("kind"), "measured");
  EXPECT_EQ(c.provenance.at("operator"), "anyone");  // free-form fields are kept
}

// --- the shipped cards ----------------------------------------------------------------------------

TEST_F(CardTest, ShippedCardsAreValid) {
  for (const std::string name : {"drag_000_table1", "drag_001_table4", "decay_000_ipmc_water"}) {
    SCOPED_TRACE(name);
    const std::string dir = std::string(FITBENCH_SOURCE_DIR) + "/datasets/";
    const Card c = read_card(dir + name + ".json", dir + name + ".csv");
    EXPECT_EQ(c.data_path, dir + name + ".csv");
    EXPECT_EQ(c.provenance.at("kind"), "synthetic");
    EXPECT_EQ(c.model, name.substr(0, name.find('_')));
  }
}

}  // namespace
}  // namespace fitbench::io
