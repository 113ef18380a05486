// `fitbench predict` end to end: the real binary on a fit JSON that `fitbench synth` + `fitbench fit`
// wrote, and on fit documents built here (tests/support/example_fit_json.h); exit codes, messages naming the
// file and the field, nothing written on bad input, the same bytes for the same input.
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../support/example_fit_json.h"
#include "../support/run_fitbench.h"
#include "fitbench/errors.h"
#include "fitbench/models/bode.h"
#include "fitbench/models/ipmc.h"
#include "fitbench/models/ipmc_fin.h"
#include "fitbench/sim/forward.h"
#include "../support/common.h"

namespace fitbench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing_support::CliOutcome;
using testing_support::read_bytes;

using testing_support::contains;

using testing_support::example_fit_json;

json drag_fit_json() {
  return testing_support::fit_document("drag", {{"C_D", 0.12, "1", std::nullopt}},
                                       {{"S", 218e-4, "m^2", std::nullopt}, {"rho", 1000.0, "kg/m^3", std::nullopt}});
}

// The CSV as rows of numbers (the header line returned separately).
std::vector<std::vector<double>> parse_csv(const std::string& text, std::string* header) {
  std::istringstream in(text);
  std::string line;
  std::getline(in, *header);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

class PredictCli : public testing_support::ScratchFolderTest {
 protected:
  void SetUp() override {
    ScratchFolderTest::SetUp();
    work_ = dir_ / "work";
    fs::create_directories(work_);
  }
  CliOutcome run(std::vector<std::string> args) const { return testing_support::run_fitbench(args, work_, dir_); }
  CliOutcome predict(std::vector<std::string> args) const {
    args.insert(args.begin(), "predict");
    return run(args);
  }
  void write_json(const std::string& name, const json& j) const {
    testing_support::write_bytes(work_ / name, j.dump(2) + "\n");
  }
  // Expects exit 2, every `parts` in stderr, nothing on stdout, and the folder unchanged.
  void expect_bad_input(const std::vector<std::string>& args, const std::vector<std::string>& parts) const {
    const auto before = testing_support::entries(work_);
    const CliOutcome o = predict(args);
    EXPECT_EQ(o.exit_code, kExitBadInput) << o.err;
    for (const auto& p : parts) EXPECT_TRUE(contains(o.err, p)) << "expected [" << p << "] in [" << o.err << "]";
    EXPECT_TRUE(o.out.empty()) << o.out;
    EXPECT_EQ(testing_support::entries(work_), before) << "bad input wrote a file";
    EXPECT_FALSE(fs::exists(work_ / "out.csv"));
  }
  fs::path work_;
};

TEST_F(PredictCli, BodeOfAFittedIpmcIsTheModelResponseAtTheFittedParameters) {
  ASSERT_EQ(run({"synth", "ipmc", "-o", "x.csv"}).exit_code, kExitSuccess);
  const CliOutcome fit = run({"fit", "x.csv", "-o", "fit.json", "-q"});
  ASSERT_EQ(fit.exit_code, kExitSuccess) << fit.err;
  const CliOutcome o = predict({"fit.json", "--frequency", "0.1,1,5.5", "-o", "out.csv"});
  ASSERT_EQ(o.exit_code, kExitSuccess) << o.err;
  EXPECT_TRUE(contains(o.out, "wrote out.csv")) << o.out;
  EXPECT_EQ(testing_support::entries(work_), (std::set<std::string>{"fit.json", "out.csv", "x.csv", "x.json"}));

  std::string header;
  const auto rows = parse_csv(read_bytes(work_ / "out.csv"), &header);
  EXPECT_EQ(header, "f_Hz,mag_m_per_V,mag_dB_re_1m_per_V,phase_deg,slope_mag_rad_per_V,slope_phase_deg");
  ASSERT_EQ(rows.size(), 3u);

  // The model at the fit's parameters, computed here directly.
  const json j = json::parse(read_bytes(work_ / "fit.json"));
  std::vector<double> p;
  for (const auto& ps : models::Ipmc::spec().parameters) p.push_back(j["parameters"][ps.name]["value"].get<double>());
  models::Observations obs;
  for (const auto& [name, c] : j["constants"].items()) obs.constants[name] = c["value"].get<double>();
  const models::Ipmc row{0.0, models::bode::kMagnitude, 1.0, models::ipmc_detail::BeamConstants::from(obs)};
  const double f[] = {0.1, 1.0, 5.5};
  for (std::size_t k = 0; k < 3; ++k) {
    const auto r = row.response(p.data(), f[k]);
    EXPECT_EQ(rows[k][0], f[k]);
    EXPECT_NEAR(rows[k][1], abs(r.w_per_V), 1e-11 * abs(r.w_per_V)) << "f " << f[k];
    EXPECT_NEAR(rows[k][4], abs(r.slope_per_V), 1e-11 * abs(r.slope_per_V)) << "f " << f[k];
  }
}

TEST_F(PredictCli, SpeedAndEfficiencyWithADragFit) {
  write_json("fin.json", example_fit_json<models::IpmcFin>());
  write_json("drag.json", drag_fit_json());
  const CliOutcome s = predict({"fin.json", "--quantity", "speed", "--wave", "square", "--drag", "drag.json", "--range",
                                "0.1", "3", "--points", "30"});
  ASSERT_EQ(s.exit_code, kExitSuccess) << s.err;
  std::string header;
  const auto rows = parse_csv(s.out, &header);
  EXPECT_EQ(header, "f_Hz,U_m_per_s");
  ASSERT_EQ(rows.size(), 30u);
  EXPECT_EQ(rows.front()[0], 0.1);
  EXPECT_EQ(rows.back()[0], 3.0);
  for (const auto& r : rows) EXPECT_GT(r[1], 0.0);

  // The same drag given as numbers (with a unit) gives the same bytes.
  const CliOutcome s2 = predict({"fin.json", "--quantity", "speed", "--wave", "square", "--C_D", "0.12", "--S",
                                 "218 cm^2", "--rho", "1000", "--range", "0.1", "3", "--points", "30"});
  ASSERT_EQ(s2.exit_code, kExitSuccess) << s2.err;
  EXPECT_EQ(s2.out, s.out);

  const CliOutcome e = predict({"fin.json", "--quantity", "efficiency", "--wave", "square", "--drag", "drag.json",
                                "--frequency", "0.5,1,2"});
  ASSERT_EQ(e.exit_code, kExitSuccess) << e.err;
  const auto eff = parse_csv(e.out, &header);
  EXPECT_EQ(header, "f_Hz,U_m_per_s,thrust_N,power_W,efficiency_1");
  ASSERT_EQ(eff.size(), 3u);
  for (const auto& r : eff) {
    // Thrust = drag at the self-propelled speed (to the CSV's 12 digits), 0 < η ≤ 1, P = T U / η.
    const double drag = 0.5 * 0.12 * 1000.0 * 218e-4 * r[1] * r[1];
    EXPECT_NEAR(r[2], drag, 1e-10 * drag);
    EXPECT_GT(r[4], 0.0);
    EXPECT_LE(r[4], 1.0);
    EXPECT_NEAR(r[3], r[2] * r[1] / r[4], 1e-10 * r[3]);
  }
}

// --quantity model (the default for models other than ipmc and ipmc_fin): the fitted model at --at,
// with --sigma the delta method through the fit's covariance. For the drag law F = ½ ρ C_D S U² both
// are known in closed form: F at the fitted C_D, and σ_F = (F / C_D) σ_CD.
TEST_F(PredictCli, AnyModelIsPredictedWithItsDeltaMethodBand) {
  for (const char* ext : {".csv", ".json"}) {
    fs::copy_file(fs::path(FITBENCH_SOURCE_DIR) / "datasets" / (std::string("drag_000_table1") + ext),
                  work_ / (std::string("drag_000_table1") + ext));
  }
  ASSERT_EQ(run({"fit", "drag_000_table1.csv", "-q", "-o", "fit.json"}).exit_code, kExitSuccess);
  const json fit = json::parse(read_bytes(work_ / "fit.json"));
  const double C_D = fit.at("parameters").at("C_D").at("value"), se = fit.at("parameters").at("C_D").at("stderr");
  const double rho = fit.at("constants").at("rho").at("value"), S = fit.at("constants").at("S").at("value");
  const CliOutcome o = predict({"fit.json", "--at", "0.01,0.05,0.2", "--sigma"});
  ASSERT_EQ(o.exit_code, kExitSuccess) << o.err;
  std::string header;
  const auto rows = parse_csv(o.out, &header);
  EXPECT_EQ(header, "U [m/s],F [N],F_sigma [N]");
  ASSERT_EQ(rows.size(), 3u);
  for (const auto& r : rows) {
    const double F = 0.5 * rho * C_D * S * r[0] * r[0];
    EXPECT_NEAR(r[1], F, 1e-11 * F) << "U = " << r[0];
    EXPECT_NEAR(r[2], F / C_D * se, 1e-11 * F / C_D * se) << "U = " << r[0];
  }
  // A grid, and the IPMC options refused with the model quantity.
  const CliOutcome grid = predict({"fit.json", "--range", "0", "0.1", "--points", "5", "-o", "grid.csv"});
  ASSERT_EQ(grid.exit_code, kExitSuccess) << grid.err;
  EXPECT_EQ(read_bytes(work_ / "grid.csv").substr(0, 24), "U [m/s],F [N]\n0,0\n0.025,");
  expect_bad_input({"fit.json", "--at", "0.1", "--wave", "square"},
                   {"fitbench: error: predict --wave: not used by --quantity model (give the input with --at or --range)"});
  expect_bad_input({"fit.json"}, {"fitbench: error: predict --at: missing: give --at X1,X2,... or --range LO HI"});
}

// --sigma: each quantity followed by its standard deviation from the fit's covariance (forward.h),
// the same numbers as forward::predict_sigma of the same fit JSON.
TEST_F(PredictCli, SigmaAddsTheStandardDeviationFromTheFitsCovariance) {
  ASSERT_EQ(run({"synth", "ipmc", "-o", "x.csv"}).exit_code, kExitSuccess);
  ASSERT_EQ(run({"fit", "x.csv", "-o", "fit.json", "-q"}).exit_code, kExitSuccess);
  const CliOutcome o = predict({"fit.json", "--frequency", "0.5,2", "--sigma", "-o", "out.csv"});
  ASSERT_EQ(o.exit_code, kExitSuccess) << o.err;
  std::string header;
  const auto rows = parse_csv(read_bytes(work_ / "out.csv"), &header);
  EXPECT_EQ(header,
            "f_Hz,mag_m_per_V,mag_m_per_V_sigma,mag_dB_re_1m_per_V,mag_dB_re_1m_per_V_sigma,phase_deg,"
            "phase_deg_sigma,slope_mag_rad_per_V,slope_mag_rad_per_V_sigma,slope_phase_deg,slope_phase_deg_sigma");
  ASSERT_EQ(rows.size(), 2u);
  const sim::forward::TailModel tail = sim::forward::TailModel::read((work_ / "fit.json").string(), false);
  const auto sigma = sim::forward::predict_sigma(tail, {0.5, 2.0}, sim::forward::PredictOptions{});
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_GT(rows[k][2], 0.0);
    EXPECT_NEAR(rows[k][2], sigma[k][1], 1e-11 * sigma[k][1]);  // the CSV's 12 digits
    EXPECT_NEAR(rows[k][6], sigma[k][3], 1e-11 * sigma[k][3]);
  }
}

TEST_F(PredictCli, SameInputSameBytes) {
  write_json("fin.json", example_fit_json<models::IpmcFin>());
  for (const char* out : {"a.csv", "b.csv"}) {
    ASSERT_EQ(predict({"fin.json", "--range", "0.05", "20", "--points", "40", "--log", "-o", out}).exit_code, kExitSuccess);
  }
  EXPECT_EQ(read_bytes(work_ / "a.csv"), read_bytes(work_ / "b.csv"));
  const CliOutcome o = predict({"fin.json", "--range", "0.05", "20", "--points", "40", "--log"});
  EXPECT_EQ(o.out, read_bytes(work_ / "a.csv"));  // stdout carries the same CSV
}

TEST_F(PredictCli, BadJsonPathExitsAsBadInputAndWritesNothing) {
  expect_bad_input({"missing.json", "--frequency", "1", "-o", "out.csv"}, {"fitbench: error: missing.json", "cannot open the fit JSON: No such file or directory"});
  testing_support::write_bytes(work_ / "broken.json", "{\"model\": ");
  expect_bad_input({"broken.json", "--frequency", "1", "-o", "out.csv"}, {"broken.json", "not valid JSON"});
}

// The IPMC quantities of a fit of another model (whose default quantity is the model itself).
TEST_F(PredictCli, UnsupportedModelExitsAsBadInputNamingTheField) {
  write_json("drag.json", drag_fit_json());
  expect_bad_input({"drag.json", "--quantity", "bode", "--frequency", "1", "-o", "out.csv"},
                   {"drag.json: model", "ipmc, ipmc_fin"});
  expect_bad_input({"drag.json", "--frequency", "1", "-o", "out.csv"},
                   {"fitbench: error: predict --frequency: not used by --quantity model (give the input with --at or --range)"});
}

TEST_F(PredictCli, MissingConstantExitsAsBadInputNamingTheField) {
  json j = example_fit_json<models::IpmcFin>();
  j["constants"].erase("b1");
  write_json("fin.json", j);
  expect_bad_input({"fin.json", "--frequency", "1", "-o", "out.csv"}, {"fin.json: constants.b1", "missing"});
  // A missing constant of the drag fit too.
  write_json("fin.json", example_fit_json<models::IpmcFin>());
  json d = drag_fit_json();
  d["constants"].erase("rho");
  write_json("drag.json", d);
  expect_bad_input({"fin.json", "--quantity", "speed", "--drag", "drag.json", "--frequency", "1", "-o", "out.csv"},
                   {"drag.json: constants.rho"});
}

TEST_F(PredictCli, UnconvergedFitNeedsTheFlag) {
  json j = example_fit_json<models::Ipmc>();
  j["status"] = "not_converged";
  write_json("ipmc.json", j);
  expect_bad_input({"ipmc.json", "--frequency", "1", "-o", "out.csv"}, {"ipmc.json: status", "--allow-unconverged"});
  const CliOutcome o = predict({"ipmc.json", "--frequency", "1", "--allow-unconverged", "-o", "out.csv"});
  EXPECT_EQ(o.exit_code, kExitSuccess) << o.err;
  EXPECT_TRUE(fs::exists(work_ / "out.csv"));
}

TEST_F(PredictCli, OptionErrors) {
  write_json("fin.json", example_fit_json<models::IpmcFin>());
  expect_bad_input({"fin.json", "-o", "out.csv"}, {"--frequency"});                               // no frequencies
  expect_bad_input({"fin.json", "--frequency", "2,1", "-o", "out.csv"}, {"strictly increasing"});  // not increasing
  expect_bad_input({"fin.json", "--quantity", "speed", "--frequency", "1", "-o", "out.csv"}, {"--drag"});  // no drag
  expect_bad_input({"fin.json", "--quantity", "speed", "--C_D", "0.12", "--frequency", "1", "-o", "out.csv"}, {"--S"});
  expect_bad_input({"fin.json", "--frequency", "1", "--amplitude", "2", "-o", "out.csv"}, {"not used by --quantity bode"});
  expect_bad_input({"fin.json", "--quantity", "speed", "--C_D", "0.12", "--S", "0.02", "--rho", "1000", "--harmonics", "5",
                    "--frequency", "1", "-o", "out.csv"},
                   {"--harmonics", "square"});
  // ρ of the drag against the tail's fitted fluid.
  expect_bad_input({"fin.json", "--quantity", "speed", "--C_D", "0.12", "--S", "0.02", "--rho", "998", "--frequency", "1",
                    "-o", "out.csv"},
                   {"fin.json: constants.rho"});
  // CLI11 usage errors exit 2 as well.
  write_json("drag.json", drag_fit_json());
  expect_bad_input({"fin.json", "--quantity", "speed", "--drag", "drag.json", "--C_D", "0.1", "--frequency", "1", "-o",
                    "out.csv"},
                   {});
  expect_bad_input({"fin.json", "--frequency", "1", "--range", "1", "2", "-o", "out.csv"}, {});
}

}  // namespace
}  // namespace fitbench
