#pragma once
// Test support: run the built `fitbench` binary as a user would, capturing its exit code, stdout
// and stderr (through files in a scratch folder, stdin closed).
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "example_data.h"

namespace fitbench::testing_support {

struct CliOutcome {
  int exit_code = -1;
  std::string out, err;
};

// A string as one single-quoted shell word.
inline std::string shell_word(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// `fitbench <args...>` run in `working_dir`; its output is captured in `capture_dir` (which must
// not be `working_dir` when a test checks what the command wrote there).
inline CliOutcome run_fitbench(const std::vector<std::string>& args, const std::filesystem::path& working_dir,
                               const std::filesystem::path& capture_dir) {
  std::string command = "cd " + shell_word(working_dir.string()) + " && " + shell_word(FITBENCH_EXECUTABLE);
  for (const std::string& a : args) command += " " + shell_word(a);
  command += " >" + shell_word((capture_dir / "stdout").string()) + " 2>" + shell_word((capture_dir / "stderr").string()) +
             " </dev/null";
  const int status = std::system(command.c_str());
  CliOutcome o;
  if (status != -1 && WIFEXITED(status)) o.exit_code = WEXITSTATUS(status);
  o.out = read_bytes(capture_dir / "stdout");
  o.err = read_bytes(capture_dir / "stderr");
  return o;
}

}  // namespace fitbench::testing_support
