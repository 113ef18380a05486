#pragma once
// The lmfit-style parameter table: one row per model parameter with its value, unit, bounds,
// initial guess and whether it is free. The local fit (Ceres bounds and constant coordinates) and
// the global stage (NLopt bounds) both read their bounds from here and write their values back.
#include <string>
#include <vector>

namespace fitbench::core {

struct Parameter {
  std::string name;
  std::string unit;         // SI (placeholders resolved)
  std::string description;
  double initial = 0.0;     // where the fit starts
  double value = 0.0;       // current value (after a fit: the best value)
  double lower = 0.0;       // -inf for none
  double upper = 0.0;       // +inf for none
  bool fixed = false;
  std::string initial_source;  // "card", "data" (data-driven guess), "default" (the model's) or
                               // "global" (a point of the global stage, polished from there)
};

class ParameterTable {
 public:
  std::vector<Parameter>& rows() { return rows_; }
  const std::vector<Parameter>& rows() const { return rows_; }
  std::size_t size() const { return rows_.size(); }
  Parameter& operator[](std::size_t k) { return rows_[k]; }
  const Parameter& operator[](std::size_t k) const { return rows_[k]; }

  // nullptr if absent.
  const Parameter* find(const std::string& name) const;
  std::size_t num_free() const;
  std::vector<double> values() const;
  std::vector<double> initial_values() const;
  // The free parameters start at `values` (one per parameter, in the table's order): their value and
  // initial guess are set, their initial_source becomes `source` (e.g. "global": refine and the
  // polish starting from a point of the global stage). Fixed parameters keep theirs.
  void start_at(const std::vector<double>& values, const std::string& source);

 private:
  std::vector<Parameter> rows_;
};

}  // namespace fitbench::core
