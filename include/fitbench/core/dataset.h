#pragma once
// Where a card meets its model and its data file: columns mapped to model variables, everything
// converted to SI, the `range` window applied, and the parameter table assembled.
//
// Rules checked here (each a fitbench::InputError naming the card field or file line):
//   - every model variable is mapped in `columns`; no mapping names a variable the model lacks;
//   - each mapped column exists in the file (the message lists the columns that do);
//   - units parse and have the dimension the model needs (`fitbench models` lists them);
//   - every required constant is given, no unknown constant is given;
//   - `range` names model variables only; at least one row remains in the window;
//   - parameter overrides name model parameters, stay inside the model's physical bounds,
//     and keep the initial value inside the bounds;
//   - at least as many rows as free parameters.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fitbench/core/parameter_table.h"
#include "fitbench/io/card.h"
#include "fitbench/models/model.h"

namespace fitbench::core {

struct Dataset {
  io::Card card;
  models::Observations data;          // SI; only the rows inside the card's range
  std::optional<double> output_sigma;  // SI std. dev. of the output, if the card gives one
  std::size_t rows_in_file = 0;
  std::size_t channels = 1;            // responses per file row (ModelSpec::channels); rows = kept file rows × channels
  std::vector<int> line_numbers;       // file line of each row used
  std::vector<std::string> warnings;

  std::size_t size() const { return data.size(); }
  const std::string& output_unit(const models::Model& model) const {
    return data.units.at(model.spec.output.name);
  }
};

// Reads the data file the card describes and converts it to SI for `model`.
Dataset load_dataset(const io::Card& card, const models::Model& model);

// The model's parameters with the data-driven guess (if any), then the card's overrides.
// Adds a warning to `dataset` when the model has a guess but it found nothing to start from.
ParameterTable make_parameter_table(const models::Model& model, Dataset& dataset);

// Resolves "{y}"-style placeholders in a parameter unit with the dataset's SI units, also inside a
// compound unit: "{y}/s" -> "m/s"; a compound SI unit is parenthesised there ("1/{y}" with y in
// kg.m: "1/(kg.m)"). Unknown placeholders stay as they are.
std::string resolve_unit(const std::string& unit, const models::Observations& data);

}  // namespace fitbench::core
