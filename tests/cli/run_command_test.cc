// `fitbench run --jobs`, `--shard I/N` and `fitbench merge` (src/cli/run_command.h): the batch on
// several threads, and split over a job array then joined, writes the bytes one sequential run writes.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../support/cli_fixture.h"
#include "../support/common.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using fitbench::cli_testing::CliTest;
using fitbench::cli_testing::RunResult;
using fitbench::testing_support::contains;
using fitbench::testing_support::read_bytes;

class RunCommandTest : public CliTest {
 protected:
  // Five cards under in/ (one in a subfolder, one whose card is bad), sorted positions:
  // 0 bad, 1 decay_000_ipmc_water, 2 drag_000_table1, 3 sub/drag_100, 4 tail_100.
  void SetUp() override {
    CliTest::SetUp();
    copy_dataset("decay_000_ipmc_water", work_ / "in");
    copy_dataset("drag_000_table1", work_ / "in");
    copy_dataset("drag_100", work_ / "in" / "sub");
    copy_dataset("tail_100", work_ / "in");
    write("in/bad.csv", "U,F\n0.5,0.1\n1,0.2\n");
    write("in/bad.json", "{\"model\": \"no_such_model\", \"columns\": {\"U\": \"U [m/s]\", \"F\": \"F [N]\"}}\n");
  }

  // Every file under `folder` (relative path -> bytes).
  std::map<std::string, std::string> tree(const std::string& folder) const {
    std::map<std::string, std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(path(folder))) {
      if (e.is_regular_file()) files[fs::relative(e.path(), path(folder)).generic_string()] = read_bytes(e.path());
    }
    return files;
  }

  static std::vector<std::string> names(const std::map<std::string, std::string>& t) {
    std::vector<std::string> n;
    for (const auto& [k, v] : t) n.push_back(k);
    return n;
  }
};

TEST_F(RunCommandTest, ThreadsAndShardsWriteTheBytesOfOneSequentialRun) {
  const RunResult single = run({"run", "in", "-o", "single", "--jobs", "1"});
  // The bad card is reported on its row and makes the run's exit code 2; the others are fitted and refined.
  ASSERT_EQ(single.exit_code, 2) << single;
  const auto expected = tree("single");
  ASSERT_TRUE(expected.count("summary.txt"));
  ASSERT_TRUE(expected.count("sub/drag_100.refine.json"));
  ASSERT_TRUE(expected.count("tail_100.refine.json"));
  EXPECT_CONTAINS(expected.at("summary.txt"), "bad input");

  const RunResult threaded = run({"run", "in", "-o", "threaded", "--jobs", "3"});
  EXPECT_EQ(threaded.exit_code, 2) << threaded;
  // The same table; only the folder named in the last line differs.
  const auto table = [](const std::string& out) { return out.substr(0, out.rfind("\nwrote ")); };
  EXPECT_EQ(table(threaded.out), table(single.out));
  const auto with_threads = tree("threaded");
  EXPECT_EQ(names(with_threads), names(expected));
  for (const auto& [name, bytes] : expected) EXPECT_EQ(with_threads.at(name), bytes) << name;

  // Three shards: positions k with k mod 3 = I. Shard 0 holds the bad card (0) and sub/drag_100 (3).
  std::vector<int> shard_codes;
  for (int i = 0; i < 3; ++i) {
    const RunResult r = run({"run", "in", "-o", "shard" + std::to_string(i), "--shard", std::to_string(i) + "/3", "--jobs", "2"});
    shard_codes.push_back(r.exit_code);
    EXPECT_CONTAINS(r.out, "shard " + std::to_string(i) + "/3: ");
    EXPECT_FALSE(fs::exists(path("shard" + std::to_string(i) + "/summary.txt")));
  }
  EXPECT_EQ(shard_codes, (std::vector<int>{2, 0, 0}));
  const json manifest = read_json("shard0/shard-0-of-3.json");
  EXPECT_EQ(manifest.at("schema"), "run-shard");
  EXPECT_EQ(manifest.at("schema_version"), 1);
  EXPECT_EQ(manifest.at("datasets"), json({"bad", "decay_000_ipmc_water", "drag_000_table1", "sub/drag_100", "tail_100"}));
  ASSERT_EQ(manifest.at("rows").size(), 2u);
  EXPECT_EQ(manifest.at("rows")[0].at("position"), 0);
  EXPECT_EQ(manifest.at("rows")[0].at("status"), "bad input");
  EXPECT_EQ(manifest.at("rows")[0].at("exit_code"), 2);
  EXPECT_EQ(manifest.at("rows")[1].at("position"), 3);
  EXPECT_EQ(manifest.at("rows")[1].at("name"), "sub/drag_100");
  EXPECT_TRUE(fs::exists(path("shard0/sub/drag_100.json")));
  EXPECT_FALSE(fs::exists(path("shard0/tail_100.json")));

  // Given in any order, the shards merge into what the single run wrote, with its exit code.
  const RunResult merged = run({"merge", "shard2", "shard0", "shard1", "-o", "merged"});
  EXPECT_EQ(merged.exit_code, 2) << merged;
  EXPECT_EQ(table(merged.out), table(single.out));
  EXPECT_CONTAINS(merged.out, "\nwrote merged/");
  const auto joined = tree("merged");
  EXPECT_EQ(names(joined), names(expected));
  for (const auto& [name, bytes] : expected) EXPECT_EQ(joined.count(name) ? joined.at(name) : "", bytes) << name;
}

TEST_F(RunCommandTest, AShardIsINOfNWithIBelowN) {
  for (const std::string bad : {"3/3", "1", "a/3", "-1/3", "0/0", "1/2/3", "/3", "0/"}) {
    SCOPED_TRACE(bad);
    const RunResult r = run({"run", "in", "-o", "out", "--shard", bad});
    EXPECT_EQ(r.exit_code, 2) << r;
    EXPECT_CONTAINS(r.err, "fitbench: error: --shard " + bad +
                               ": expected I/N with whole numbers 0 <= I < N, e.g. 0/3 (a Slurm array task: --shard "
                               "\"$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT\" with --array=0-(N-1))");
    EXPECT_FALSE(fs::exists(path("out")));
  }
}

TEST_F(RunCommandTest, MergeRefusesAnIncompleteOrMixedSetOfShards) {
  for (int i = 0; i < 2; ++i) {
    run({"run", "in", "-o", "s" + std::to_string(i), "--shard", std::to_string(i) + "/2", "--no-refine"});
  }
  ASSERT_TRUE(fs::exists(path("s1/shard-1-of-2.json")));
  const auto expect_refused = [&](const std::vector<std::string>& args, const std::string& message) {
    SCOPED_TRACE(message);
    const RunResult r = run(args);
    EXPECT_EQ(r.exit_code, 2) << r;
    EXPECT_CONTAINS(r.err, "fitbench: error: " + message);
    EXPECT_FALSE(fs::exists(path("merged")));
  };
  expect_refused({"merge", "s0", "-o", "merged"},
                 "merge: shard 1 (of 2) is not among the folders given: give every shard's folder once");
  expect_refused({"merge", "s0", "s0", "s1", "-o", "merged"}, "s0: shard 0 is given twice");
  expect_refused({"merge", "s0", "s1", "-o", "s1/merged"},
                 "s1/merged: -o and the shard folder s1 overlap: merge into a folder of its own");
  expect_refused({"merge", "in", "-o", "merged"},
                 "in: no shard manifest (shard-I-of-N.json): not the output of fitbench run --shard");
  // A shard of another run: a different dataset list.
  fs::remove(path("in/tail_100.json"));
  run({"run", "in", "-o", "other1", "--shard", "1/2", "--no-refine"});
  expect_refused({"merge", "s0", "other1", "-o", "merged"},
                 "other1: shard 1/2 is not of the same run as s0 (shard count, dataset list or settings differ)");
  // A file two shards both hold.
  fs::copy_file(path("s1/decay_000_ipmc_water.txt"), path("s0/decay_000_ipmc_water.txt"));
  expect_refused({"merge", "s0", "s1", "-o", "merged"},
                 "s1/decay_000_ipmc_water.txt: also in s0/decay_000_ipmc_water.txt: two shards wrote one file");
}

}  // namespace
