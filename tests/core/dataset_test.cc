#include "fitbench/core/dataset.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "fitbench/errors.h"
#include "fitbench/io/card.h"
#include "fitbench/models/registry.h"

namespace fitbench::core {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const models::Model& drag() {
  const models::Model* m = models::Registry::instance().find("drag");
  EXPECT_NE(m, nullptr);
  return *m;
}

const models::Model& decay() {
  const models::Model* m = models::Registry::instance().find("decay");
  EXPECT_NE(m, nullptr);
  return *m;
}

std::string sanitize(std::string name) {
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

// A drag card in lab units: U in cm/s, F in mN, S in cm^2.
json drag_card() {
  return json::parse(R"({
    "model": "drag",
    "columns": {"U": {"column": "speed", "unit": "cm/s"}, "F": {"column": "force", "unit": "mN"}},
    "constants": {"S": {"value": 218, "unit": "cm^2"}, "rho": {"value": 1, "unit": "g/cm^3"}}
  })");
}

// Exact drag data in cm/s and mN for C_D = 0.12, S = 218 cm^2, rho = 1000 kg/m^3; a comment line
// first, so data rows are on file lines 3, 4, 5, 6.
const double kTrueCD = 0.12;
std::string drag_data() {
  std::ostringstream s;
  s.precision(17);
  s << "# drag\nspeed,force\n";
  for (double u_cm_s : {1.0, 2.0, 4.0, 5.0}) {
    const double u = u_cm_s / 100.0;
    s << u_cm_s << "," << 0.5 * 1000.0 * kTrueCD * 0.0218 * u * u * 1000.0 << "\n";
  }
  return s.str();
}

json decay_card(const std::string& y_unit = "mm") {
  json j = json::parse(R"({"model": "decay", "columns": {"t": {"column": "t", "unit": "s"}, "y": {"column": "y"}}})");
  j["columns"]["y"]["unit"] = y_unit;
  return j;
}

// A noise-free decay y0 e^{-zeta omega t} cos(omega_d t + phi) + offset, sampled uniformly, in `scale`
// units per SI unit (1000: mm).
std::string decay_data(std::size_t n, double scale = 1000.0, double y0 = 1e-3, double zeta = 0.1,
                       double omega = 50.0, double phi = 0.3, double offset = 2e-4) {
  std::ostringstream s;
  s.precision(17);
  s << "t,y\n";
  const double wd = omega * std::sqrt(1 - zeta * zeta);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = 0.001 * static_cast<double>(i);
    s << t << "," << scale * (y0 * std::exp(-zeta * omega * t) * std::cos(wd * t + phi) + offset) << "\n";
  }
  return s.str();
}

class DatasetTest : public testing::Test {
 protected:
  void SetUp() override {
    const auto* info = testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(testing::TempDir()) / ("fitbench_dataset_test_" + std::to_string(::getpid()) + "_" +
                                           sanitize(info->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    card_path_ = (dir_ / "d.json").string();
    data_path_ = (dir_ / "d.csv").string();
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  void write(const std::string& path, const std::string& content) {
    std::ofstream out(path, std::ios::binary);
    out << content;
    out.close();
    ASSERT_TRUE(out) << "cannot write " << path;
  }

  // Writes the card and data files, reads the card.
  io::Card card(const json& j, const std::string& data) {
    write(card_path_, j.dump(2));
    write(data_path_, data);
    return io::read_card(card_path_, data_path_);
  }

  std::string where(const std::string& field) const { return "card " + card_path_ + ": " + field; }

  // load_dataset (and make_parameter_table) must throw InputError(where, problem).
  void expect_error(const json& j, const std::string& data, const models::Model& model, const std::string& where,
                    const std::string& problem) {
    const io::Card c = card(j, data);
    try {
      Dataset ds = load_dataset(c, model);
      make_parameter_table(model, ds);
      ADD_FAILURE() << "no exception; expected " << where << ": " << problem;
    } catch (const InputError& e) {
      EXPECT_EQ(e.where(), where);
      EXPECT_EQ(e.problem(), problem);
      EXPECT_EQ(std::string(e.what()), where + ": " + problem);
    }
  }

  fs::path dir_;
  std::string card_path_, data_path_;
};

// --- SI conversion ------------------------------------------------------------------------------

TEST_F(DatasetTest, ColumnsAndConstantsAreConvertedToSI) {
  const Dataset ds = load_dataset(card(drag_card(), "speed,force\n5,0.5\n10,2\n25,12.5\n"), drag());
  ASSERT_EQ(ds.size(), 3u);
  EXPECT_EQ(ds.rows_in_file, 3u);
  const auto& U = ds.data.variable("U");
  const auto& F = ds.data.variable("F");
  EXPECT_DOUBLE_EQ(U[0], 0.05);
  EXPECT_DOUBLE_EQ(U[1], 0.10);
  EXPECT_DOUBLE_EQ(U[2], 0.25);
  EXPECT_DOUBLE_EQ(F[0], 5e-4);
  EXPECT_DOUBLE_EQ(F[1], 2e-3);
  EXPECT_DOUBLE_EQ(F[2], 12.5e-3);
  EXPECT_DOUBLE_EQ(ds.data.constant("S"), 0.0218);
  EXPECT_DOUBLE_EQ(ds.data.constant("rho"), 1000.0);
  EXPECT_EQ(ds.data.units.at("U"), "m/s");
  EXPECT_EQ(ds.data.units.at("F"), "N");
  EXPECT_EQ(ds.output_unit(drag()), "N");
  EXPECT_EQ(ds.line_numbers, (std::vector<int>{2, 3, 4}));
  EXPECT_FALSE(ds.output_sigma.has_value());
  EXPECT_TRUE(ds.warnings.empty());
  EXPECT_EQ(ds.card.path, card_path_);
}

TEST_F(DatasetTest, OutputSigmaIsConvertedToSI) {
  json j = drag_card();
  j["columns"]["F"]["sigma"] = 0.1;  // mN
  const Dataset ds = load_dataset(card(j, drag_data()), drag());
  ASSERT_TRUE(ds.output_sigma.has_value());
  EXPECT_DOUBLE_EQ(*ds.output_sigma, 1e-4);
  EXPECT_TRUE(ds.warnings.empty());
}

TEST_F(DatasetTest, SigmaOfAnAffineUnitIsADifference) {
  // y in degC: values get the offset (20 degC = 293.15 K), the sigma does not (0.5 degC = 0.5 K).
  json j = decay_card("degC");
  j["columns"]["y"]["sigma"] = 0.5;
  const Dataset ds = load_dataset(card(j, "t,y\n0,20\n0.1,21\n0.2,19.5\n"), decay());
  EXPECT_EQ(ds.data.units.at("y"), "K");
  EXPECT_NEAR(ds.data.variable("y")[0], 293.15, 1e-9);
  EXPECT_NEAR(ds.data.variable("y")[2], 292.65, 1e-9);
  ASSERT_TRUE(ds.output_sigma.has_value());
  EXPECT_NEAR(*ds.output_sigma, 0.5, 1e-12);
}

TEST_F(DatasetTest, SigmaOfAnInputIsRecordedWithAWarning) {
  json j = drag_card();
  j["columns"]["U"]["sigma"] = 0.1;
  const Dataset ds = load_dataset(card(j, drag_data()), drag());
  EXPECT_FALSE(ds.output_sigma.has_value());
  ASSERT_EQ(ds.warnings.size(), 1u);
  EXPECT_EQ(ds.warnings[0],
            "columns.U.sigma is recorded but not used: only the output's sigma (F) weights the fit; errors in the "
            "inputs are not modelled");
}

TEST_F(DatasetTest, FreeDimensionOutputGetsItsCoherentSIUnit) {
  {
    const Dataset ds = load_dataset(card(decay_card("mm"), "t,y\n0,1.5\n1,-2\n"), decay());
    EXPECT_EQ(ds.data.units.at("y"), "m");
    EXPECT_EQ(ds.data.units.at("t"), "s");
    EXPECT_DOUBLE_EQ(ds.data.variable("y")[0], 1.5e-3);
    EXPECT_DOUBLE_EQ(ds.data.variable("y")[1], -2e-3);
  }
  {
    const Dataset ds = load_dataset(card(decay_card("mV"), "t,y\n0,1.5\n1,-2\n"), decay());
    EXPECT_EQ(ds.data.units.at("y"), "V");
    EXPECT_DOUBLE_EQ(ds.data.variable("y")[0], 1.5e-3);
  }
  {
    json j = decay_card("1");
    j["columns"]["t"]["unit"] = "ms";
    const Dataset ds = load_dataset(card(j, "t,y\n0,1.5\n250,-2\n"), decay());
    EXPECT_EQ(ds.data.units.at("y"), "1");
    EXPECT_DOUBLE_EQ(ds.data.variable("t")[1], 0.25);
    EXPECT_DOUBLE_EQ(ds.data.variable("y")[1], -2.0);
  }
}

TEST_F(DatasetTest, OptionalConstantsMayBeOmittedOrGivenInAnyUnit) {
  {
    const Dataset ds = load_dataset(card(decay_card(), "t,y\n0,1\n1,2\n"), decay());
    EXPECT_TRUE(ds.data.constants.empty());
  }
  {
    json j = decay_card();
    j["constants"] = {{"L", {{"value", 23}, {"unit", "mm"}}}, {"h", {{"value", 115}, {"unit", "um"}}}};
    const Dataset ds = load_dataset(card(j, "t,y\n0,1\n1,2\n"), decay());
    EXPECT_EQ(ds.data.constants.size(), 2u);
    EXPECT_DOUBLE_EQ(ds.data.constant("L"), 0.023);
    EXPECT_DOUBLE_EQ(ds.data.constant("h"), 115e-6);
  }
}

// --- range -------------------------------------------------------------------------------------

TEST_F(DatasetTest, RangeWindowIsInTheColumnsUnit) {
  json j = drag_card();
  j["range"] = {{"U", {2, 4}}};  // cm/s, inclusive: rows with U = 2 and 4 cm/s
  const Dataset ds = load_dataset(card(j, drag_data()), drag());
  EXPECT_EQ(ds.rows_in_file, 4u);
  ASSERT_EQ(ds.size(), 2u);
  EXPECT_DOUBLE_EQ(ds.data.variable("U")[0], 0.02);
  EXPECT_DOUBLE_EQ(ds.data.variable("U")[1], 0.04);
  EXPECT_EQ(ds.data.variable("F").size(), 2u);
  EXPECT_EQ(ds.line_numbers, (std::vector<int>{4, 5}));
}

TEST_F(DatasetTest, RangeWithOpenEnds) {
  {
    json j = drag_card();
    j["range"] = {{"U", {3, nullptr}}};
    const Dataset ds = load_dataset(card(j, drag_data()), drag());
    EXPECT_EQ(ds.line_numbers, (std::vector<int>{5, 6}));
  }
  {
    json j = drag_card();
    j["range"] = {{"U", {nullptr, 2}}};
    const Dataset ds = load_dataset(card(j, drag_data()), drag());
    EXPECT_EQ(ds.line_numbers, (std::vector<int>{3, 4}));
    EXPECT_DOUBLE_EQ(ds.data.variable("U")[1], 0.02);
  }
}

TEST_F(DatasetTest, RangeOnTheOutputAndOnSeveralVariables) {
  // F in mN: the rows are 0.1308, 0.5232, 2.0928, 3.27 mN.
  json j = drag_card();
  j["range"] = {{"F", {0.2, nullptr}}, {"U", {nullptr, 4.5}}};
  const Dataset ds = load_dataset(card(j, drag_data()), drag());
  EXPECT_EQ(ds.line_numbers, (std::vector<int>{4, 5}));
}

TEST_F(DatasetTest, RangeLeavingNoRows) {
  json j = drag_card();
  j["range"] = {{"U", {6, 10}}};
  expect_error(j, drag_data(), drag(), where("range"),
               "no rows of " + data_path_ + " (4 rows) fall inside the window: widen it");
}

TEST_F(DatasetTest, RangeOnAnUnknownVariable) {
  json j = drag_card();
  j["range"] = {{"V", {0, 1}}};
  expect_error(j, drag_data(), drag(), where("range.V"),
               "the model drag has no variable 'V' (its variables: U, F)");
}

// --- columns and units ------------------------------------------------------------------------

TEST_F(DatasetTest, ColumnForAnUnknownVariable) {
  json j = drag_card();
  j["columns"]["V"] = {{"column", "speed"}, {"unit", "m/s"}};
  expect_error(j, drag_data(), drag(), where("columns.V"),
               "the model drag has no variable 'V' (its variables: U, F)");
}

TEST_F(DatasetTest, ModelVariableNotMapped) {
  json j = drag_card();
  j["columns"].erase("U");
  expect_error(j, drag_data(), drag(), where("columns.U"),
               "missing: map the model variable U (towing speed, [m/s]) to a column of the data file");
  json k = decay_card();
  k["columns"].erase("y");
  expect_error(k, "t,y\n0,1\n", decay(), where("columns.y"),
               "missing: map the model variable y (displacement or sensor signal (any unit)) to a column of the "
               "data file");
}

TEST_F(DatasetTest, ColumnNotInTheFile) {
  json j = drag_card();
  j["columns"]["F"]["column"] = "drag";
  expect_error(j, drag_data(), drag(), where("columns.F.column"),
               "column 'drag' not found in " + data_path_ + " (its columns: 'speed', 'force')");
}

TEST_F(DatasetTest, UnknownUnit) {
  json j = drag_card();
  j["columns"]["U"]["unit"] = "knotz";
  expect_error(j, drag_data(), drag(), where("columns.U.unit"),
               "unknown unit 'knotz' (udunits2 syntax: m, mm, m/s, m.s-1, kg/m^3, cm2, degC)");
  json k = decay_card("wibble");
  expect_error(k, "t,y\n0,1\n", decay(), where("columns.y.unit"),
               "unknown unit 'wibble' (udunits2 syntax: m, mm, m/s, m.s-1, kg/m^3, cm2, degC)");
}

TEST_F(DatasetTest, UnitOfTheWrongDimension) {
  json j = drag_card();
  j["columns"]["F"]["unit"] = "mm";
  expect_error(j, drag_data(), drag(), where("columns.F.unit"),
               "unit 'mm' has the wrong dimension: expected a unit convertible to 'N'");
  json k = drag_card();
  k["columns"]["U"]["unit"] = "s";
  expect_error(k, drag_data(), drag(), where("columns.U.unit"),
               "unit 's' has the wrong dimension: expected a unit convertible to 'm/s'");
}

TEST_F(DatasetTest, DataFileErrorsPropagate) {
  expect_error(drag_card(), "speed,force\n1,2\n3,x\n", drag(), data_path_ + ":3",
               "non-numeric cell 'x' in column 'force' (column 2)");
}

TEST_F(DatasetTest, CsvOptionsOfTheCardAreUsed) {
  json j = drag_card();
  j["csv"] = {{"delimiter", ";"}, {"skip_rows", 2}};
  const Dataset ds = load_dataset(card(j, "Logger v2, ChA\nRun #2\nspeed;force\n5;0.5\n10;2\n"), drag());
  ASSERT_EQ(ds.size(), 2u);
  EXPECT_DOUBLE_EQ(ds.data.variable("U")[1], 0.1);
  EXPECT_EQ(ds.line_numbers, (std::vector<int>{4, 5}));
}

// --- constants --------------------------------------------------------------------------------

TEST_F(DatasetTest, MissingRequiredConstant) {
  json j = drag_card();
  j["constants"].erase("S");
  expect_error(j, drag_data(), drag(), where("constants.S"),
               "missing: the model drag needs S (wetted surface area) in m^2 or a compatible unit");
}

TEST_F(DatasetTest, UnknownConstant) {
  json j = drag_card();
  j["constants"]["g"] = {{"value", 9.81}, {"unit", "m/s^2"}};
  expect_error(j, drag_data(), drag(), where("constants.g"),
               "the model drag uses no constant 'g' (it uses: S [m^2], rho [kg/m^3])");
}

TEST_F(DatasetTest, ConstantOfTheWrongDimension) {
  json j = drag_card();
  j["constants"]["S"]["unit"] = "cm";
  expect_error(j, drag_data(), drag(), where("constants.S.unit"),
               "unit 'cm' has the wrong dimension: expected a unit convertible to 'm^2'");
}

// --- the parameter table -----------------------------------------------------------------------

TEST_F(DatasetTest, DragUsesTheDataDrivenGuess) {
  Dataset ds = load_dataset(card(drag_card(), drag_data()), drag());
  const ParameterTable t = make_parameter_table(drag(), ds);
  ASSERT_EQ(t.size(), 1u);
  const Parameter& p = t[0];
  EXPECT_EQ(p.name, "C_D");
  EXPECT_EQ(p.unit, "1");
  EXPECT_EQ(p.initial_source, "data");
  // Linear least squares on exact data: the truth.
  EXPECT_NEAR(p.initial, kTrueCD, 1e-12);
  EXPECT_EQ(p.value, p.initial);
  EXPECT_EQ(p.lower, 0.0);
  EXPECT_EQ(p.upper, models::kInf);
  EXPECT_FALSE(p.fixed);
  EXPECT_EQ(t.num_free(), 1u);
  EXPECT_TRUE(ds.warnings.empty());
}

TEST_F(DatasetTest, DragGuessIsTheLinearLeastSquaresSolution) {
  // Noisy data: the guess is sum(F q) / sum(q^2), q = rho S U^2 / 2, in SI.
  const std::vector<double> u_cm = {1, 2, 3, 4}, f_mn = {0.02, 0.05, 0.1, 0.2};
  std::ostringstream data;
  data << "speed,force\n";
  double num = 0, den = 0;
  for (std::size_t i = 0; i < u_cm.size(); ++i) {
    data << u_cm[i] << "," << f_mn[i] << "\n";
    const double q = 0.5 * 1000.0 * 0.0218 * (u_cm[i] / 100) * (u_cm[i] / 100);
    num += f_mn[i] / 1000 * q;
    den += q * q;
  }
  Dataset ds = load_dataset(card(drag_card(), data.str()), drag());
  const ParameterTable t = make_parameter_table(drag(), ds);
  EXPECT_NEAR(t[0].initial, num / den, 1e-12 * num / den);
  EXPECT_EQ(t[0].initial_source, "data");
}

TEST_F(DatasetTest, CardInitialReplacesTheGuess) {
  json j = drag_card();
  j["parameters"] = {{"C_D", {{"initial", 0.3}}}};
  Dataset ds = load_dataset(card(j, drag_data()), drag());
  const ParameterTable t = make_parameter_table(drag(), ds);
  EXPECT_EQ(t[0].initial, 0.3);
  EXPECT_EQ(t[0].value, 0.3);
  EXPECT_EQ(t[0].initial_source, "card");
  EXPECT_EQ(t[0].lower, 0.0);
  EXPECT_EQ(t[0].upper, models::kInf);
}

TEST_F(DatasetTest, OverrideWithAUnit) {
  // C_D in percent.
  json j = drag_card();
  j["parameters"] = {{"C_D", {{"initial", 30}, {"min", 10}, {"max", 50}, {"unit", "%"}}}};
  Dataset ds = load_dataset(card(j, drag_data()), drag());
  const ParameterTable t = make_parameter_table(drag(), ds);
  EXPECT_DOUBLE_EQ(t[0].initial, 0.3);
  EXPECT_DOUBLE_EQ(t[0].lower, 0.1);
  EXPECT_DOUBLE_EQ(t[0].upper, 0.5);
  EXPECT_EQ(t[0].initial_source, "card");
}

TEST_F(DatasetTest, OverrideWithAUnitOnAFreeDimensionParameter) {
  // y in mm: x0 and offset are in m (SI of y); the card gives them in mm and um.
  json j = decay_card("mm");
  j["parameters"] = {{"x0", {{"initial", 2}, {"min", 1}, {"max", 5}, {"unit", "mm"}}},
                     {"offset", {{"initial", -50}, {"unit", "um"}}}};
  Dataset ds = load_dataset(card(j, decay_data(300)), decay());
  const ParameterTable t = make_parameter_table(decay(), ds);
  const Parameter* y0 = t.find("x0");
  ASSERT_NE(y0, nullptr);
  EXPECT_EQ(y0->unit, "m");
  EXPECT_DOUBLE_EQ(y0->initial, 0.002);
  EXPECT_DOUBLE_EQ(y0->lower, 0.001);
  EXPECT_DOUBLE_EQ(y0->upper, 0.005);
  EXPECT_EQ(y0->initial_source, "card");
  const Parameter* offset = t.find("offset");
  ASSERT_NE(offset, nullptr);
  EXPECT_EQ(offset->unit, "m");
  EXPECT_DOUBLE_EQ(offset->initial, -50e-6);
  EXPECT_EQ(offset->initial_source, "card");
  EXPECT_EQ(t.find("omega")->initial_source, "data");
}

TEST_F(DatasetTest, OverrideUnitOfTheWrongDimension) {
  json j = drag_card();
  j["parameters"] = {{"C_D", {{"initial", 1}, {"unit", "m"}}}};
  expect_error(j, drag_data(), drag(), where("parameters.C_D.unit"),
               "unit 'm' has the wrong dimension: expected a unit convertible to '1'");
}

TEST_F(DatasetTest, OverrideOutsideThePhysicalBoundsIsRejected) {
  json j = drag_card();
  j["parameters"] = {{"C_D", {{"min", -1}}}};
  expect_error(j, drag_data(), drag(), where("parameters.C_D.min"),
               "= -1 1 is outside the model's physical range [0, inf] 1");
  json k = decay_card();
  k["parameters"] = {{"zeta", {{"max", 60}}}};
  expect_error(k, decay_data(300), decay(), where("parameters.zeta.max"),
               "= 60 1 is outside the model's physical range [0, 50] 1");
  json l = decay_card();
  l["parameters"] = {{"omega", {{"min", -10}, {"max", 100}}}};
  expect_error(l, decay_data(300), decay(), where("parameters.omega.min"),
               "= -10 rad/s is outside the model's physical range [0, inf] rad/s");
  json m = decay_card();  // in rad/min, converted: -60 rad/min = -1 rad/s
  m["parameters"] = {{"omega", {{"min", -60}, {"unit", "rad/min"}}}};
  expect_error(m, decay_data(300), decay(), where("parameters.omega.min"),
               "= -1 rad/s is outside the model's physical range [0, inf] rad/s");
}

TEST_F(DatasetTest, InitialOutsideThePhysicalBoundsIsRejected) {
  json j = drag_card();
  j["parameters"] = {{"C_D", {{"initial", -0.5}}}};
  expect_error(j, drag_data(), drag(), where("parameters.C_D.initial"), "= -0.5 1 is outside the bounds [0, inf]");
  json k = decay_card();
  k["parameters"] = {{"zeta", {{"initial", 60}}}};
  expect_error(k, decay_data(300), decay(), where("parameters.zeta.initial"),
               "= 60 1 is outside the bounds [0, 50]");
}

TEST_F(DatasetTest, CardBoundsNarrowTheModelsAndClampTheGuess) {
  {
    json j = drag_card();
    j["parameters"] = {{"C_D", {{"min", 0.05}, {"max", 0.5}}}};
    Dataset ds = load_dataset(card(j, drag_data()), drag());
    const ParameterTable t = make_parameter_table(drag(), ds);
    EXPECT_EQ(t[0].lower, 0.05);
    EXPECT_EQ(t[0].upper, 0.5);
    EXPECT_NEAR(t[0].initial, kTrueCD, 1e-12);  // inside: unchanged
    EXPECT_EQ(t[0].initial_source, "data");
  }
  {
    // The guess (0.12) lies below the card's min: it starts at the bound.
    json j = drag_card();
    j["parameters"] = {{"C_D", {{"min", 0.2}, {"max", 0.5}}}};
    Dataset ds = load_dataset(card(j, drag_data()), drag());
    const ParameterTable t = make_parameter_table(drag(), ds);
    EXPECT_EQ(t[0].initial, 0.2);
    EXPECT_EQ(t[0].value, 0.2);
  }
  {
    json j = drag_card();
    j["parameters"] = {{"C_D", {{"max", 0.1}}}};
    Dataset ds = load_dataset(card(j, drag_data()), drag());
    const ParameterTable t = make_parameter_table(drag(), ds);
    EXPECT_EQ(t[0].lower, 0.0);
    EXPECT_EQ(t[0].upper, 0.1);
    EXPECT_EQ(t[0].initial, 0.1);
  }
}

TEST_F(DatasetTest, FixedParameter) {
  json j = decay_card();
  j["parameters"] = {{"zeta", {{"initial", 0.14}, {"fixed", true}}}, {"offset", {{"fixed", false}}}};
  Dataset ds = load_dataset(card(j, decay_data(300)), decay());
  const ParameterTable t = make_parameter_table(decay(), ds);
  ASSERT_EQ(t.size(), 5u);
  EXPECT_TRUE(t.find("zeta")->fixed);
  EXPECT_EQ(t.find("zeta")->initial, 0.14);
  EXPECT_EQ(t.find("zeta")->value, 0.14);
  EXPECT_FALSE(t.find("offset")->fixed);
  EXPECT_FALSE(t.find("omega")->fixed);
  EXPECT_EQ(t.num_free(), 4u);
}

TEST_F(DatasetTest, FixingEveryParameterIsRejected) {
  json j = drag_card();
  j["parameters"] = {{"C_D", {{"initial", 0.1}, {"fixed", true}}}};
  expect_error(j, drag_data(), drag(), where("parameters"), "every parameter is fixed: nothing to fit (free at least one)");
}

TEST_F(DatasetTest, UnknownParameterOverride) {
  json j = decay_card();
  j["parameters"] = {{"omega_d", {{"initial", 50}}}};
  expect_error(j, decay_data(300), decay(), where("parameters.omega_d"),
               "the model decay has no parameter 'omega_d' (its parameters: x0, zeta, omega, v0, offset)");
}

TEST_F(DatasetTest, FewerRowsThanFreeParameters) {
  expect_error(decay_card(), "t,y\n0,1\n0.001,0.5\n0.002,-0.3\n", decay(), data_path_,
               "only 3 rows for 5 free parameters: add data or fix parameters");
}

TEST_F(DatasetTest, FewerRowsInsideTheRangeThanFreeParameters) {
  json j = decay_card();
  j["range"] = {{"t", {nullptr, 0.0035}}};
  expect_error(j, decay_data(300), decay(), data_path_,
               "only 4 rows inside the range window for 5 free parameters: add data or fix parameters");
}

TEST_F(DatasetTest, FixingParametersAllowsFewerRows) {
  json j = decay_card();
  j["parameters"] = {{"zeta", {{"initial", 0.1}, {"fixed", true}}}, {"v0", {{"initial", 0}, {"fixed", true}}}};
  Dataset ds = load_dataset(card(j, "t,y\n0,1\n0.001,0.5\n0.002,-0.3\n"), decay());
  const ParameterTable t = make_parameter_table(decay(), ds);
  EXPECT_EQ(t.num_free(), 3u);
}

TEST_F(DatasetTest, DecayUsesTheDataDrivenGuess) {
  Dataset ds = load_dataset(card(decay_card("mm"), decay_data(400)), decay());
  const ParameterTable t = make_parameter_table(decay(), ds);
  ASSERT_EQ(t.size(), 5u);
  const std::vector<std::string> names = {"x0", "zeta", "omega", "v0", "offset"};
  const std::vector<std::string> units = {"m", "1", "rad/s", "m/s", "m"};
  for (std::size_t k = 0; k < names.size(); ++k) {
    EXPECT_EQ(t[k].name, names[k]);
    EXPECT_EQ(t[k].unit, units[k]);
    EXPECT_EQ(t[k].initial_source, "data") << names[k];
    EXPECT_EQ(t[k].value, t[k].initial) << names[k];
  }
  // Close to the truth (y0 = 1 mm, zeta = 0.1, omega = 50 rad/s, phi = 0.3, offset = 0.2 mm:
  // x0 = y0 cos phi = 0.955 mm, v0 = -y0 (zeta omega cos phi + omega_d sin phi) = -19.5 mm/s).
  EXPECT_NEAR(t[2].initial, 50.0, 2.5);
  EXPECT_NEAR(t[1].initial, 0.1, 0.03);
  EXPECT_NEAR(t[0].initial, 1e-3 * std::cos(0.3), 2e-4);
  EXPECT_NEAR(t[3].initial, -1e-3 * (0.1 * 50 * std::cos(0.3) + 50 * std::sqrt(0.99) * std::sin(0.3)), 2e-4 * 50);
  EXPECT_NEAR(t[4].initial, 2e-4, 1e-4);
  EXPECT_TRUE(ds.warnings.empty());
}

TEST_F(DatasetTest, DecayWithoutOscillationFallsBackToTheDefaultsWithAWarning) {
  // Non-uniform sampling of a monotonic signal: one mean crossing, no frequency to start from.
  Dataset ds = load_dataset(card(decay_card("mm"), "t,y\n0,0\n0.1,0.1\n0.3,0.3\n0.6,0.6\n1,1\n1.5,1.5\n"), decay());
  const ParameterTable t = make_parameter_table(decay(), ds);
  const auto& spec = decay().spec;
  for (std::size_t k = 0; k < spec.parameters.size(); ++k) {
    EXPECT_EQ(t[k].initial_source, "default") << spec.parameters[k].name;
    EXPECT_EQ(t[k].initial, spec.parameters[k].default_initial) << spec.parameters[k].name;
  }
  ASSERT_EQ(ds.warnings.size(), 1u);
  EXPECT_EQ(ds.warnings[0],
            "the data-driven initial guess of decay found nothing to start from; the fit starts from the model's "
            "defaults");
}

TEST_F(DatasetTest, ResolveUnit) {
  models::Observations d;
  d.units["y"] = "V";
  EXPECT_EQ(resolve_unit("{y}", d), "V");
  EXPECT_EQ(resolve_unit("{z}", d), "{z}");
  EXPECT_EQ(resolve_unit("rad/s", d), "rad/s");
  EXPECT_EQ(resolve_unit("{}", d), "{}");
  EXPECT_EQ(resolve_unit("{y}/s", d), "V/s");
  EXPECT_EQ(resolve_unit("1/{y}", d), "1/V");
  d.units["x"] = "kg.m";
  EXPECT_EQ(resolve_unit("1/{x}", d), "1/(kg.m)");
  EXPECT_EQ(resolve_unit("{x}", d), "kg.m");
  EXPECT_EQ(resolve_unit("{y}.{x}", d), "V.(kg.m)");
}

}  // namespace
}  // namespace fitbench::core
