// fitbench fit --from: a decay fit's omega and zeta enter an ipmc Bode fit as fixed omega1, zeta1,
// recorded in provenance.from; a wrong source exits 2 and writes nothing.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../support/example_data.h"
#include "../support/example_fit_json.h"
#include "../support/run_fitbench.h"

namespace fitbench {
namespace {

using testing_support::run_fitbench;

class FitFrom : public testing_support::ScratchFolderTest {
 protected:
  void SetUp() override {
    ScratchFolderTest::SetUp();
    const auto synth = run_fitbench({"synth", "ipmc", "-o", "bode.csv", "--points", "12", "--param", "omega1=50",
                                     "--param", "zeta1=0.12"}, dir_, dir_);
    ASSERT_EQ(synth.exit_code, 0) << synth.err;
  }
  void write_decay(const std::string& model, double omega, double zeta) {
    const nlohmann::json j =
        testing_support::fit_document(model, {{"omega", omega, "rad/s", 0.3}, {"zeta", zeta, "1", 0.002}});
    testing_support::write_bytes(dir_ / "decay.json", j.dump(2));
  }
};

TEST_F(FitFrom, TheDecayFitsFrequencyAndDampingAreHeldFixed) {
  write_decay("decay", 50.0, 0.12);
  const auto o = run_fitbench({"fit", "bode.csv", "--from", "decay.json", "-o", "fit.json", "-q"}, dir_, dir_);
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const auto j = nlohmann::json::parse(testing_support::read_bytes(dir_ / "fit.json"));
  EXPECT_EQ(j["parameters"]["omega1"]["value"], 50.0);
  EXPECT_EQ(j["parameters"]["omega1"]["fixed"], true);
  EXPECT_EQ(j["parameters"]["omega1"]["initial_source"], "from decay.json");
  EXPECT_EQ(j["parameters"]["zeta1"]["value"], 0.12);
  EXPECT_EQ(j["provenance"]["from"]["model"], "decay");
  EXPECT_EQ(j["provenance"]["from"]["parameters"]["zeta1"]["stderr"], 0.002);
  // With the generating ω1, ζ1 the noise-free data are fitted exactly.
  EXPECT_LT(j["metrics"]["rmse"].get<double>(), 1e-9);
}

TEST_F(FitFrom, AFitOfAnotherModelExitsTwoAndWritesNothing) {
  write_decay("drag", 50.0, 0.12);
  const auto o = run_fitbench({"fit", "bode.csv", "--from", "decay.json", "-o", "fit.json", "-q"}, dir_, dir_);
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.err.find("decay.json: model: is 'drag': ipmc takes parameters from other fits only as omega1 <- "
                       "decay.omega, zeta1 <- decay.zeta"),
            std::string::npos)
      << o.err;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "fit.json"));
}

}  // namespace
}  // namespace fitbench
