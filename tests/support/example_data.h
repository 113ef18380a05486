#pragma once
// Test support: in-memory datasets on a model's example grid, file helpers, a scratch-folder fixture.
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <cctype>
#include <cstdint>
#include <set>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fitbench/core/dataset.h"
#include "fitbench/core/synth.h"
#include "fitbench/models/registry.h"

namespace fitbench::testing_support {

inline const models::Model& model(const std::string& name) { return *models::Registry::instance().find(name); }

// The spec of a model defined in a test: dimensionless input x, output y, and `parameters`.
inline models::ModelSpec xy_spec(const std::string& name, const std::vector<models::ParameterSpec>& parameters) {
  models::ModelSpec s;
  s.name = name;
  s.inputs = {{"x", "1", "input"}};
  s.output = {"y", "1", "output"};
  s.parameters = parameters;
  return s;
}

// A dataset of one dimensionless input x and output y given row by row (a model defined in a test
// reads "x" and "y"), with the output's sigma when given.
inline core::Dataset xy_dataset(const std::vector<double>& x, const std::vector<double>& y,
                                std::optional<double> sigma = std::nullopt) {
  core::Dataset ds;
  ds.data.variables = {{"x", x}, {"y", y}};
  ds.data.units = {{"x", "1"}, {"y", "1"}};
  ds.output_sigma = sigma;
  ds.card.path = ds.card.data_path = "(memory)";
  return ds;
}

// The parameter table of a model's own defaults: each parameter free (unless its spec holds it) at its
// default initial value within its bounds, for models defined in a test.
inline core::ParameterTable default_table(const models::Model& m) {
  core::ParameterTable t;
  for (const auto& p : m.spec.parameters) {
    t.rows().push_back({p.name, p.unit, p.description, p.default_initial, p.default_initial, p.lower, p.upper, p.fixed, "default"});
  }
  return t;
}

// The model's example grid with seeded Gaussian noise of `sigma` on the output, generated at
// `truth` (default: the example parameters). With `tell_sigma` the dataset carries the sigma, as a
// card giving it would.
inline core::Dataset example_dataset(const models::Model& m, double sigma, std::uint64_t seed, bool tell_sigma,
                                     const std::vector<double>& truth = {}) {
  core::SynthOptions o;
  o.noise_sigma = sigma;
  o.seed = seed;
  for (std::size_t k = 0; k < truth.size(); ++k) o.parameters[m.spec.parameters[k].name] = truth[k];
  core::Dataset ds;
  ds.data = core::synthesize_observations(m, o);
  if (tell_sigma) ds.output_sigma = sigma;
  ds.card.path = "(memory)";
  ds.card.data_path = "(memory)";
  return ds;
}

inline std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline void write_bytes(const std::filesystem::path& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << content;
  out.close();
  ASSERT_TRUE(out) << "cannot write " << path;
}

// Makes a character device node at `path` like /dev/null (1, 3) or /dev/full (1, 7), for tests that
// write to a device: a broken fitbench can then only replace this node, never the system's. False
// when the process may not make device nodes (not root, or no CAP_MKNOD).
inline bool make_character_device(const std::filesystem::path& path, unsigned major, unsigned minor) {
  return ::mknod(path.c_str(), S_IFCHR | 0666, makedev(major, minor)) == 0;
}

// Names of the entries of `dir` (not recursive).
inline std::set<std::string> entries(const std::filesystem::path& dir) {
  std::set<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

// A fixture giving each test a fresh folder `dir_` under the test temp directory, removed afterwards.
class ScratchFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "_" + info->name();
    for (char& c : name) {
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    }
    dir_ = std::filesystem::path(::testing::TempDir()) / ("fitbench_" + std::to_string(::getpid()) + "_" + name);
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    if (!dir_.empty()) std::filesystem::remove_all(dir_, ec);
  }
  std::filesystem::path dir_;
};

}  // namespace fitbench::testing_support
