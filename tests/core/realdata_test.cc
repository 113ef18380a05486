// Fits of real measurements kept outside the repository (../shared/realdata), through the cards
// shipped in datasets/external. Skipped, visibly, when the data are absent.
#include <filesystem>

#include <gtest/gtest.h>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/io/card.h"
#include "fitbench/models/registry.h"

namespace fitbench::core {
namespace {

class Seismometer : public testing::TestWithParam<std::string> {};

TEST_P(Seismometer, RingDownFitsWithAPeriodNearNineSeconds) {
  const std::string card_path = std::string(FITBENCH_SOURCE_DIR) + "/datasets/external/seismometer_" + GetParam() + ".json";
  const io::Card card = io::read_card(card_path, "");
  if (!std::filesystem::exists(card.data_path)) {
    GTEST_SKIP() << "real data absent: " << card.data_path << " (../shared/realdata is not on this machine)";
  }
  const auto& model = *models::Registry::instance().find(card.model);
  Dataset ds = load_dataset(card, model);
  const FitResult r = fit(model, ds, make_parameter_table(model, ds));
  ASSERT_TRUE(r.converged()) << r.solver_message;
  ASSERT_TRUE(r.covariance_available) << r.covariance_message;
  const DerivedEstimate* period = nullptr;
  for (const auto& d : r.derived) if (d.name == "T_d") period = &d;
  ASSERT_NE(period, nullptr);
  // SOURCE.md: "The damped period is about 9 s."
  EXPECT_GT(period->value, 8.5);
  EXPECT_LT(period->value, 9.5);
  EXPECT_LT(*period->stderr_value, 0.1);
  EXPECT_GT(r.metrics.r2, 0.7);
  EXPECT_EQ(r.output_unit, "V");
  for (const auto& e : r.parameters) EXPECT_FALSE(e.at_bound) << e.parameter.name;
}

INSTANTIATE_TEST_SUITE_P(RealData, Seismometer, testing::Values("Q2_20", "Q4_5"));

}  // namespace
}  // namespace fitbench::core
