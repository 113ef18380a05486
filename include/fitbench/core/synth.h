#pragma once
// Synthetic datasets from any registered model: the model's prediction on an evenly spaced input
// grid plus seeded Gaussian noise on the output, written as a CSV file and its card.
// The same options give the same bytes on every machine: the noise comes from std::mt19937_64
// (fully specified by the C++ standard) through our own Box–Muller transform, and numbers are
// printed with a fixed format.
#include <cstdint>
#include <map>
#include <optional>
#include <utility>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fitbench/models/model.h"

namespace fitbench::core {

struct SynthOptions {
  std::map<std::string, double> parameters;  // SI; missing ones take the model's example values
  std::map<std::string, double> constants;   // SI; missing ones take the model's example values
  std::optional<std::pair<double, double>> input_range;  // SI [min, max], min < max; none: the model's example range
  std::size_t points = 0;                    // 0: the model's example count; else 2 to kMaxSynthPoints
  double noise_sigma = 0.0;                  // SI std. dev. of the output noise
  std::uint64_t seed = 1;
  std::map<std::string, std::string> units;  // variable -> unit written in the file (default SI)
  std::string output_unit;                   // SI unit of the output for free-dimension models
  std::string title;
  std::string source;                        // what the synthetic data imitates
  std::string command_line;                  // recorded as the generator
};

struct SynthData {
  std::string csv;    // file contents
  nlohmann::json card;
};

inline constexpr std::size_t kMaxSynthPoints = 100000000;  // 10^8 rows: a file of a few GB

// Throws InputError for unknown parameter/constant/variable names, units of the wrong dimension,
// points given but < 2 or > kMaxSynthPoints, a range that is not finite with min < max, a noise sigma
// that is not finite and >= 0, a parameter that is not finite or outside the model's bounds, a constant
// that is not finite (or not > 0 where the model needs it positive, as a card's would be refused).
SynthData synthesize(const models::Model& model, const SynthOptions& options, const std::string& csv_file_name);

// The same data in memory, in SI (variables, constants and units set): what synthesize() writes.
models::Observations synthesize_observations(const models::Model& model, const SynthOptions& options);

// The parameters synthesis uses: the model's example values overridden by options.parameters.
std::vector<double> synthesis_parameters(const models::Model& model, const SynthOptions& options);

// Standard normal deviates from a seeded mt19937_64 (Box–Muller), identical on every platform.
class NormalSource {
 public:
  explicit NormalSource(std::uint64_t seed) : engine_(seed) {}
  double next();

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace fitbench::core
