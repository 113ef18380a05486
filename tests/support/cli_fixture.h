#pragma once
// Test support: the fixture of the end-to-end CLI tests. Each test runs the real `fitbench` binary in a
// fresh temporary folder (never in the repository) and checks its exit code, stdout, stderr and files.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common.h"
#include "example_data.h"
#include "run_fitbench.h"

namespace fitbench::cli_testing {

namespace fs = std::filesystem;
using nlohmann::json;

inline const fs::path kSourceDir = FITBENCH_SOURCE_DIR;
inline const fs::path kExecutable = FITBENCH_EXECUTABLE;

using fitbench::testing_support::read_bytes;

using fitbench::testing_support::write_bytes;

// Single-quotes `s` for /bin/sh.
inline std::string shell_quote(const std::string& s) { return testing_support::shell_word(s); }

using fitbench::testing_support::contains;

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

inline std::ostream& operator<<(std::ostream& os, const RunResult& r) {
  return os << "exit " << r.exit_code << "\n--- stdout:\n" << r.out << "--- stderr:\n" << r.err;
}

inline std::string sanitize(std::string name) {
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

inline bool is_hex64(const std::string& s) {
  return s.size() == 64 &&
         std::all_of(s.begin(), s.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)) || (c >= 'a' && c <= 'f'); });
}

// Each test works in its own folder `work_` (the fitbench's current directory); the captured
// stdout/stderr go to a sibling folder so that they never count as files fitbench wrote.
class CliTest : public testing::Test {
 protected:
  void SetUp() override {
    const auto* info = testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::path(testing::TempDir()) /
            ("fitbench_cli_test_" + std::to_string(::getpid()) + "_" + sanitize(info->test_suite_name()) + "_" +
             sanitize(info->name()));
    fs::remove_all(root_);
    work_ = root_ / "work";
    io_ = root_ / "io";
    fs::create_directories(work_);
    fs::create_directories(io_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }

  // Runs `fitbench args...` in work_, capturing stdout, stderr and the exit code.
  RunResult run(const std::vector<std::string>& args) {
    const fs::path out = io_ / "stdout", err = io_ / "stderr";
    // A hang (a FIFO read, say) fails the test after ten minutes instead of stopping the suite (exit 124).
    std::string command =
        "cd " + shell_quote(work_.string()) + " && exec timeout -k 10 600 " + shell_quote(kExecutable.string());
    for (const auto& a : args) command += " " + shell_quote(a);
    command += " >" + shell_quote(out.string()) + " 2>" + shell_quote(err.string()) + " </dev/null";
    const int status = std::system(command.c_str());
    RunResult r;
    if (status != -1 && WIFEXITED(status)) {
      r.exit_code = WEXITSTATUS(status);
    } else if (status != -1 && WIFSIGNALED(status)) {
      r.exit_code = 128 + WTERMSIG(status);
    }
    r.out = read_bytes(out);
    r.err = read_bytes(err);
    return r;
  }

  // Copies datasets/<name>.csv and .json into `to` (default: work_).
  void copy_dataset(const std::string& name, const fs::path& to = {}) {
    const fs::path dest = to.empty() ? work_ : to;
    fs::create_directories(dest);
    for (const char* ext : {".csv", ".json"}) {
      fs::copy_file(kSourceDir / "datasets" / (name + ext), dest / (name + ext), fs::copy_options::overwrite_existing);
    }
  }

  static json shipped_card(const std::string& name) {
    return json::parse(read_bytes(kSourceDir / "datasets" / (name + ".json")));
  }

  fs::path path(const std::string& name) const { return work_ / name; }
  void write(const std::string& name, const std::string& content) { write_bytes(work_ / name, content); }
  void write_json(const std::string& name, const json& j) { write(name, j.dump(2) + "\n"); }
  json read_json(const std::string& name) const { return json::parse(read_bytes(work_ / name)); }

  // Every file under work_ (relative paths).
  std::set<std::string> files() const {
    std::set<std::string> names;
    for (const auto& e : fs::recursive_directory_iterator(work_)) names.insert(fs::relative(e.path(), work_).string());
    return names;
  }

  // Runs `fitbench fit d.csv -o out.json` (plus `extra`) and expects exit 2, the message
  // "fitbench: error: <message>..." on stderr, and no file written or changed (no out.json, no
  // temporary).
  void expect_bad_input(const std::string& message, const std::vector<std::string>& extra = {},
                        const std::string& data = "d.csv") {
    const std::set<std::string> before = files();
    const bool had_output = fs::exists(path("out.json"));
    std::vector<std::string> args = {"fit", data, "-o", "out.json"};
    args.insert(args.end(), extra.begin(), extra.end());
    const RunResult r = run(args);
    EXPECT_EQ(r.exit_code, 2) << r;
    EXPECT_CONTAINS(r.err, "fitbench: error: " + message);
    if (!had_output) {
      EXPECT_FALSE(fs::exists(path("out.json"))) << "out.json was written for bad input";
    }
    EXPECT_EQ(files(), before) << "bad input changed the folder";
    EXPECT_FALSE(contains(r.out, "wrote")) << r;
  }

  // A drag card (the shipped one: U in cm/s, F in mN with sigma 0.1, S and rho) with `edit` applied,
  // written as d.json, and `data` as d.csv.
  template <typename Edit>
  void drag_case(const std::string& data, Edit edit) {
    json card = shipped_card("drag_000_table1");
    edit(card);
    write_json("d.json", card);
    write("d.csv", data);
  }
  void drag_case(const std::string& data) {
    drag_case(data, [](json&) {});
  }

  fs::path root_, work_, io_;
};

}  // namespace fitbench::cli_testing
