#pragma once
// The data file that sits next to a card: the card's path with extension .csv, .tsv, .txt or .dat,
// the first that exists; empty when none does (the card must then name its data with "data").
// What `fitbench run` and the Python module's fitbench.fit/refine look for when given a card alone.
#include <filesystem>
#include <string>

namespace fitbench::io {

inline std::string data_next_to_card(const std::string& card_path) {
  for (const char* ext : {".csv", ".tsv", ".txt", ".dat"}) {
    const std::filesystem::path candidate = std::filesystem::path(card_path).replace_extension(ext);
    if (std::filesystem::exists(candidate)) return candidate.string();
  }
  return "";
}

}  // namespace fitbench::io
