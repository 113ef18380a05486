// The JSON Schemas of schema/ (include/fitbench/schema.h) against what fitbench writes, checked by an
// independent validator: tools/validate_schemas.py with Debian's python3-jsonschema (tools/deps.sh
// installs it). Every shipped output in fits/ validates, so does a fresh document of every kind, and
// a document with a field removed, misspelt or of the wrong type does not.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../support/cli_fixture.h"
#include "../support/common.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using fitbench::cli_testing::CliTest;
using fitbench::cli_testing::kSourceDir;
using fitbench::cli_testing::RunResult;
using fitbench::cli_testing::shell_quote;
using fitbench::testing_support::contains;
using fitbench::testing_support::read_bytes;

class SchemaTest : public CliTest {
 protected:
  // Runs the validator on `paths` (in work_); its exit code and standard output.
  RunResult validate(const std::vector<std::string>& paths) {
    const fs::path out = io_ / "validator.out";
    std::string command = "cd " + shell_quote(work_.string()) + " && /usr/bin/python3 " +
                          shell_quote((kSourceDir / "tools" / "validate_schemas.py").string());
    for (const auto& p : paths) command += " " + shell_quote(p);
    command += " >" + shell_quote(out.string()) + " 2>&1";
    const int status = std::system(command.c_str());
    RunResult r;
    r.exit_code = status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = read_bytes(out);
    return r;
  }
};

TEST_F(SchemaTest, EveryShippedOutputValidates) {
  const RunResult r = validate({(kSourceDir / "fits").string()});
  ASSERT_NE(r.exit_code, 2) << "the validator could not run (tools/deps.sh installs python3-jsonschema):\n" << r.out;
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_CONTAINS(r.out, " 0 failed");
  EXPECT_FALSE(contains(r.out, "FAIL ")) << r.out;
}

TEST_F(SchemaTest, AFreshDocumentOfEveryKindValidates) {
  copy_dataset("decay_000_ipmc_water", work_ / "in");
  copy_dataset("drag_000_table1", work_ / "in");
  ASSERT_EQ(run({"run", "in", "-o", "run"}).exit_code, 0);
  ASSERT_EQ(run({"run", "in", "-o", "shard", "--shard", "1/2", "--no-refine"}).exit_code, 0);
  ASSERT_EQ(run({"profile", "run/drag_000_table1.json", "C_D", "--out", "profiles", "-q"}).exit_code, 0);
  ASSERT_EQ(run({"tables", "-o", "tables.json"}).exit_code, 0);
  ASSERT_EQ(run({"fit", "--joint", (kSourceDir / "datasets/ipmc_000_alone.csv").string(),
                 (kSourceDir / "datasets/ipmc_000_tail1.csv").string(), "-q", "-o", "joint.json"})
                .exit_code,
            0);
  // The global stage adds `global` and `basins`.
  copy_dataset("decay_000_ipmc_water");
  json card = read_json("decay_000_ipmc_water.json");
  card["parameters"] = {{"x0", {{"min", -0.01}, {"max", 0.01}}},
                        {"zeta", {{"min", 0}, {"max", 0.9}}},
                        {"omega", {{"min", 1}, {"max", 500}, {"initial", 20}}},
                        {"v0", {{"min", -5}, {"max", 5}}},
                        {"offset", {{"min", -1e-4}, {"max", 1e-4}}}};
  write_json("decay_000_ipmc_water.json", card);
  ASSERT_EQ(run({"fit", "decay_000_ipmc_water.csv", "--global", "--max-evaluations", "1000", "-q", "-o", "global.json"})
                .exit_code,
            0);
  std::vector<std::string> documents = {"run", "shard", "tables.json", "joint.json", "global.json", "profiles"};
  const fs::path nist = kSourceDir.parent_path() / "shared" / "nist";
  if (fs::exists(nist / "Misra1a.dat")) {
    fs::create_directories(path("nist"));
    fs::copy_file(nist / "Misra1a.dat", path("nist/Misra1a.dat"));
    ASSERT_EQ(run({"nist", "nist", "-o", "nist.json"}).exit_code, 0);
    documents.push_back("nist.json");
  } else {
    std::cout << "[  NOTE    ] " << nist.string() << " is absent: the nist document is not checked here\n";
  }
  const RunResult r = validate(documents);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  for (const std::string kind : {"run/decay_000_ipmc_water.json", "run/decay_000_ipmc_water.refine.json",
                                 "shard/shard-1-of-2.json", "tables.json", "joint.json", "global.json",
                                 "profiles/drag_000_table1.profile_C_D.json"}) {
    EXPECT_CONTAINS(r.out, "ok  " + kind + "\n");
  }
}

TEST_F(SchemaTest, ADocumentThatBreaksItsSchemaFails) {
  copy_dataset("drag_000_table1");
  ASSERT_EQ(run({"fit", "drag_000_table1.csv", "-q", "-o", "fit.json"}).exit_code, 0);
  const json good = read_json("fit.json");
  json missing = good, misspelt = good, wrong_type = good, newer = good;
  missing.erase("status");
  misspelt["metrics"]["rmse_"] = misspelt["metrics"]["rmse"];
  misspelt["metrics"].erase("rmse");
  wrong_type["parameters"]["C_D"]["value"] = "0.117";
  newer["schema_version"] = 2;
  write_json("missing.json", missing);
  write_json("misspelt.json", misspelt);
  write_json("wrong_type.json", wrong_type);
  write_json("newer.json", newer);
  const RunResult r = validate({"fit.json", "missing.json", "misspelt.json", "wrong_type.json", "newer.json"});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_CONTAINS(r.out, "ok  fit.json\n");
  EXPECT_CONTAINS(r.out, "FAIL missing.json: (root): 'status' is a required property");
  EXPECT_CONTAINS(r.out, "FAIL misspelt.json: /metrics: ");
  EXPECT_CONTAINS(r.out, "'rmse_' was unexpected");
  EXPECT_CONTAINS(r.out, "FAIL wrong_type.json: /parameters/C_D/value: '0.117' is not of type");
  EXPECT_CONTAINS(r.out, "FAIL newer.json: /schema_version: 1 was expected");
}

}  // namespace
