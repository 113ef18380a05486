// Every synthetic dataset shipped in datasets/: the fit recovers the generating parameters within
// their 95% intervals, and the recorded generator command regenerates the data file byte for byte.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/io/card.h"
#include "fitbench/models/registry.h"

namespace fitbench::core {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> synthetic_cards() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(std::string(FITBENCH_SOURCE_DIR) + "/datasets")) {
    if (e.path().extension() != ".json") continue;
    std::ifstream in(e.path());
    const auto j = nlohmann::json::parse(in);
    // Cards whose truth is kept in a separate file (the undeclared-effect datasets) are checked by
    // tests/sim/scenarios_test.cc and tests/refine/refine_datasets_test.cc.
    if (j.contains("provenance") && j["provenance"].value("kind", "") == "synthetic" && !j["provenance"].contains("truth")) {
      names.push_back(e.path().stem().string());
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class ShippedDataset : public testing::TestWithParam<std::string> {
 protected:
  fs::path base() const { return fs::path(FITBENCH_SOURCE_DIR) / "datasets" / GetParam(); }
};

TEST_P(ShippedDataset, FitRecoversTheGeneratingParametersWithinTheirIntervals) {
  const io::Card card = io::read_card(base().string() + ".json", base().string() + ".csv");
  const auto& model = *models::Registry::instance().find(card.model);
  Dataset ds = load_dataset(card, model);
  const FitResult r = fit(model, ds, make_parameter_table(model, ds));
  ASSERT_TRUE(r.converged()) << r.solver_message;
  ASSERT_TRUE(r.covariance_available) << r.covariance_message;
  const auto& truth = card.provenance.at("true_parameters");
  for (const auto& e : r.parameters) {
    const double t = truth.at(e.parameter.name).at("value").get<double>();
    if (e.parameter.fixed) {  // held by the model or the card: it must be the generating value
      EXPECT_EQ(e.parameter.value, t) << e.parameter.name;
      continue;
    }
    ASSERT_TRUE(e.ci95_low && e.ci95_high) << e.parameter.name;
    EXPECT_LE(*e.ci95_low, t) << e.parameter.name << " = " << e.parameter.value << " ± " << *e.stderr_value;
    EXPECT_GE(*e.ci95_high, t) << e.parameter.name << " = " << e.parameter.value << " ± " << *e.stderr_value;
  }
  // With the right sigma in the card, the reduced chi-square is near 1.
  EXPECT_NEAR(r.metrics.reduced_chi2, 1.0, 4.0 * std::sqrt(2.0 / static_cast<double>(r.metrics.dof)));
}

TEST_P(ShippedDataset, GeneratorCommandRegeneratesTheFile) {
  const io::Card card = io::read_card(base().string() + ".json", base().string() + ".csv");
  std::string command = card.provenance.at("generator").get<std::string>();
  const std::string shipped_output = "-o datasets/" + GetParam() + ".csv";
  const auto at = command.find(shipped_output);
  ASSERT_NE(at, std::string::npos) << command;
  ASSERT_EQ(command.rfind("fitbench ", 0), 0u) << command;
  const fs::path dir = fs::path(testing::TempDir()) / ("regen_" + GetParam());
  fs::create_directories(dir);
  command.replace(at, shipped_output.size(), "-o '" + (dir / (GetParam() + ".csv")).string() + "'");
  command.replace(0, 8, std::string("'") + FITBENCH_EXECUTABLE + "'");
  ASSERT_EQ(std::system((command + " > /dev/null").c_str()), 0) << command;
  EXPECT_EQ(slurp(dir / (GetParam() + ".csv")), slurp(base().string() + ".csv"));
}

INSTANTIATE_TEST_SUITE_P(Datasets, ShippedDataset, testing::ValuesIn(synthetic_cards()));

}  // namespace
}  // namespace fitbench::core
