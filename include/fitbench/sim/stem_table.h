#pragma once
// What the tables of simulated datasets (sim/scenarios.h, sim/speed_datasets.h, sim/swim_datasets.h)
// share: entries named by a `stem` (the file name in datasets/ without extension), found by it and
// listed, and the command line that regenerates one (recorded in its card and truth file).
#include <cstdint>
#include <string>
#include <vector>

namespace fitbench::sim {

// The entry of `table` with this stem; nullptr when there is none.
template <typename Entry>
const Entry* find_by_stem(const std::vector<Entry>& table, const std::string& stem) {
  for (const auto& e : table) {
    if (e.stem == stem) return &e;
  }
  return nullptr;
}

// "a, b, c": the stems of `table` in its order.
template <typename Entry>
std::string list_stems(const std::vector<Entry>& table) {
  std::string list;
  for (const auto& e : table) list += (list.empty() ? "" : ", ") + e.stem;
  return list;
}

// "fitbench simulate STEM --seed SEED -o datasets/STEM.csv".
inline std::string simulate_command(const std::string& stem, std::uint64_t seed) {
  return "fitbench simulate " + stem + " --seed " + std::to_string(seed) + " -o datasets/" + stem + ".csv";
}

}  // namespace fitbench::sim
