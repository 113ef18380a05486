// fitbench profile FIT.json PARAM: re-loads the fit's data and card from its provenance, writes the
// profile document and plot, and refuses bad requests with exit code 2, writing nothing.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../support/cli_fixture.h"

namespace fitbench::cli_testing {
namespace {

class ProfileCommand : public CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    copy_dataset("drag_000_table1");
    const RunResult r = run({"fit", "drag_000_table1.csv", "-q", "-o", "fit.json"});
    ASSERT_EQ(r.exit_code, 0) << r;
  }
  // `args` exit 2 with "fitbench: error: <message>..." and leave the folder as it was.
  void expect_refused(const std::vector<std::string>& args, const std::string& message) {
    const std::set<std::string> before = files();
    const RunResult r = run(args);
    EXPECT_EQ(r.exit_code, 2) << r;
    EXPECT_CONTAINS(r.err, "fitbench: error: " + message);
    EXPECT_EQ(files(), before) << "bad input changed the folder";
  }
};

// drag is linear in C_D: its profile is the parabola of the Wald interval, which it reproduces.
TEST_F(ProfileCommand, WritesTheProfileOfADragFitWhoseIntervalIsTheFits) {
  const RunResult r = run({"profile", "fit.json", "C_D", "--out", "profiles"});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_CONTAINS(r.out, "fitbench profile: C_D of model drag");
  EXPECT_CONTAINS(r.out, "95% profile interval of C_D");
  EXPECT_CONTAINS(r.out, "wrote profiles/fit.profile_C_D.json");
  const json p = read_json("profiles/fit.profile_C_D.json");
  const json f = read_json("fit.json");
  EXPECT_EQ(p["schema"], "profile");
  EXPECT_EQ(p["parameter"], "C_D");
  EXPECT_EQ(p["provenance"]["fit"], "fit.json");
  EXPECT_EQ(p["provenance"]["card_sha256"], f["provenance"]["card_sha256"]);
  EXPECT_EQ(p["interval"]["shape"], "closed");
  const double se = f["parameters"]["C_D"]["stderr"].get<double>();
  EXPECT_NEAR(p["interval"]["low"].get<double>(), f["parameters"]["C_D"]["ci95"][0].get<double>(), 1e-6 * se);
  EXPECT_NEAR(p["interval"]["high"].get<double>(), f["parameters"]["C_D"]["ci95"][1].get<double>(), 1e-6 * se);
  EXPECT_EQ(p["points"].size(), 21u);
  if (fs::exists("/usr/bin/gnuplot")) EXPECT_TRUE(fs::exists(path("profiles/fit.profile_C_D.svg")));
  // The same request writes the same bytes.
  const std::string first = read_bytes(path("profiles/fit.profile_C_D.json"));
  ASSERT_EQ(run({"profile", "fit.json", "C_D", "--out", "profiles", "-q"}).exit_code, 0);
  EXPECT_EQ(read_bytes(path("profiles/fit.profile_C_D.json")), first);
}

TEST_F(ProfileCommand, AnUnknownParameterIsNamedExitsTwoAndWritesNothing) {
  expect_refused({"profile", "fit.json", "S"},
                 "profile.parameter: 'S' is not a parameter of model drag (its parameters: C_D)");
}

TEST_F(ProfileCommand, ADataFileChangedSinceTheFitIsRefused) {
  write("drag_000_table1.csv", read_bytes(path("drag_000_table1.csv")) + "\n# changed\n");
  expect_refused({"profile", "fit.json", "C_D"}, "drag_000_table1.csv: changed since the fit");
}

}  // namespace
}  // namespace fitbench::cli_testing
