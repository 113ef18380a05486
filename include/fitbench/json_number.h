#pragma once
// A number in the JSON that fitbench writes: a finite double as itself, NaN and ±inf (which JSON has
// no literal for) as null, and an absent optional as null too. Readers take null as "not a number
// here" (README.md, "The parameter JSON").
#include <cmath>
#include <optional>

#include <nlohmann/json.hpp>

namespace fitbench {

inline nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

inline nlohmann::json optional_number(const std::optional<double>& v) {
  return v ? number_or_null(*v) : nlohmann::json(nullptr);
}

}  // namespace fitbench
