// take_from_fit: a decay fit's omega and zeta become the ipmc model's fixed omega1 and zeta1, and
// every rule of core/take_from.h gives its exact message.
#include "fitbench/io/files.h"
#include "fitbench/core/take_from.h"

#include <gtest/gtest.h>

#include "../support/example_data.h"
#include "../support/example_fit_json.h"
#include "fitbench/errors.h"

namespace fitbench {
namespace {

class TakeFrom : public testing_support::ScratchFolderTest {
 protected:
  core::ParameterTable ipmc_table() const {
    core::ParameterTable t;
    for (const auto& ps : model().spec.parameters) {
      t.rows().push_back({ps.name, ps.unit, ps.description, ps.default_initial, ps.default_initial, ps.lower, ps.upper,
                          ps.fixed, "default"});
    }
    return t;
  }
  static const models::Model& model() { return testing_support::model("ipmc"); }
  std::string write(const nlohmann::json& j) const {
    const std::string path = (dir_ / "decay.json").string();
    testing_support::write_bytes(path, j.dump());
    return path;
  }
  static nlohmann::json decay_fit(double omega, double zeta) {
    return testing_support::fit_document("decay", {{"omega", omega, "rad/s", 0.2}, {"zeta", zeta, "1", 0.004}});
  }
  std::string error(const nlohmann::json& j) {
    core::ParameterTable t = ipmc_table();
    try {
      core::take_from_fit(model(), t, j, write(j), io::sha256_hex(j.dump()));
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  }
};

TEST_F(TakeFrom, ADecayFitFixesOmega1AndZeta1) {
  core::ParameterTable t = ipmc_table();
  t[6].fixed = false;  // even a parameter the card freed is held at the other fit's value
  const nlohmann::json j = decay_fit(50.5, 0.131);
  const std::string path = write(j);
  const nlohmann::json prov = core::take_from_fit(model(), t, j, path, io::sha256_hex(j.dump()));
  EXPECT_EQ(t[6].name, "omega1");
  EXPECT_EQ(t[6].value, 50.5);
  EXPECT_EQ(t[6].initial, 50.5);
  EXPECT_TRUE(t[6].fixed);
  EXPECT_EQ(t[6].initial_source, "from " + path);
  EXPECT_EQ(t[7].value, 0.131);
  EXPECT_TRUE(t[7].fixed);
  EXPECT_EQ(t[0].value, 2.48e-5);  // nothing else touched
  EXPECT_FALSE(t[0].fixed);
  EXPECT_EQ(prov["model"], "decay");
  EXPECT_EQ(prov["parameters"]["omega1"]["source"], "decay.omega");
  EXPECT_EQ(prov["parameters"]["omega1"]["stderr"], 0.2);
  EXPECT_EQ(prov["parameters"]["zeta1"]["unit"], "1");
  EXPECT_EQ(prov["sha256"].get<std::string>(), io::sha256_hex(testing_support::read_bytes(path)));
}

TEST_F(TakeFrom, AFitOfAnotherModelIsRefused) {
  nlohmann::json j = decay_fit(50.5, 0.131);
  j["model"] = "drag";
  EXPECT_EQ(error(j), (dir_ / "decay.json").string() +
                          ": model: is 'drag': ipmc takes parameters from other fits only as omega1 <- decay.omega, "
                          "zeta1 <- decay.zeta");
}

TEST_F(TakeFrom, AnUnconvergedFitIsRefused) {
  nlohmann::json j = decay_fit(50.5, 0.131);
  j["status"] = "not_converged";
  EXPECT_EQ(error(j), (dir_ / "decay.json").string() + ": status: is 'not_converged': only a converged fit can supply parameters");
}

TEST_F(TakeFrom, AMissingOrOutOfBoundsValueIsNamed) {
  nlohmann::json j = decay_fit(50.5, 0.131);
  j["parameters"].erase("zeta");
  EXPECT_EQ(error(j), (dir_ / "decay.json").string() + ": parameters.zeta.value: missing: a decay fit names zeta");
  EXPECT_EQ(error(decay_fit(-3.0, 0.1)), (dir_ / "decay.json").string() +
                                             ": parameters.omega.value: -3 is outside the bounds of omega1 [0, inf]");
}

}  // namespace
}  // namespace fitbench
