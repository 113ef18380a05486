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
//   - at least as many rows as free parameters;
//   - multi-output models: every channel mapped, and either every channel has a sigma or none; a
//     logarithmic channel's values must be > 0 (the message names the file line). Its column may be
//     a level "dB(<unit>)", i.e. 20 lg(x / 1 <unit>), e.g. "dB(m/V)"; its sigma is then in dB.
//     Channels with different sigmas, or a logarithmic channel, give per-row weights (row_sigma).
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fitbench/core/noise.h"
#include "fitbench/core/parameter_table.h"
#include "fitbench/io/card.h"
#include "fitbench/io/table.h"
#include "fitbench/models/model.h"

namespace fitbench::core {

struct Dataset {
  io::Card card;
  models::Observations data;          // SI; only the rows inside the card's range
  std::optional<double> output_sigma;  // SI std. dev. of the output, if the card gives one (every row alike)
  // Per-row std. dev. of the RESIDUAL (SI residual units), set instead of output_sigma when the
  // rows are not weighted alike: channels with different sigmas, or a logarithmic channel
  // (models::VariableSpec::logarithmic), whose residual ln(prediction/observation) has the std. dev.
  // σ/|y_i| for a column sigma σ. Empty otherwise. Same length as the rows; subsets keep it aligned.
  std::vector<double> row_sigma;
  std::size_t rows_in_file = 0;
  std::string data_sha256;             // of the data file's bytes as read and parsed (io/files.h)
  std::size_t channels = 1;            // responses per file row (ModelSpec::channels); rows = kept file rows × channels
  std::vector<int> line_numbers;       // file line of each row used
  // The measurement-noise model (noise.h): white unless the card's `noise` block (or refine) says
  // otherwise. When it is not white, output_sigma is the std. dev. of the INNOVATIONS if known, else
  // empty (estimated by the fit), and card_sigma keeps the column's own sigma for the report.
  NoiseModel noise;
  std::optional<double> card_sigma;    // the card's output sigma (SI) when a noise model replaced it as weight
  std::vector<std::string> warnings;

  std::size_t size() const { return data.size(); }
  // True when the card gave sigmas: the fit is then a χ² fit with known variances.
  bool weighted() const { return output_sigma.has_value() || !row_sigma.empty(); }
  // √w_i = 1/σ_i of row i: from row_sigma, else output_sigma, else 1 (unweighted).
  double sqrt_weight(std::size_t i) const {
    if (!row_sigma.empty()) return 1.0 / row_sigma[i];
    return output_sigma ? std::sqrt(uniform_weight()) : 1.0;
  }
  // w = 1/σ² of every row when the rows are weighted alike (output_sigma), else 1.
  double uniform_weight() const { return output_sigma ? 1.0 / (*output_sigma * *output_sigma) : 1.0; }
  const std::string& output_unit(const models::Model& model) const {
    return data.units.at(model.spec.output.name);
  }
};

// Reads the data file the card describes and converts it to SI for `model`.
Dataset load_dataset(const io::Card& card, const models::Model& model);
// The same with the data already in a table (columns by header, in the units the card names), e.g.
// arrays handed over by the Python module; `table.path` and `table.sha256` stand for the file's.
Dataset load_dataset(const io::Card& card, const models::Model& model, const io::Table& table);
// Either: `table` when not null, else the card's data file.
Dataset load_dataset(const io::Card& card, const models::Model& model, const io::Table* table);

// The model's parameters with the data-driven guess (if any), then the card's overrides.
// Adds a warning to `dataset` when the model has a guess but it found nothing to start from.
ParameterTable make_parameter_table(const models::Model& model, Dataset& dataset);

// Resolves "{y}"-style placeholders in a parameter unit with the dataset's SI units, also inside a
// compound unit: "{y}/s" -> "m/s"; a compound SI unit is parenthesised there ("1/{y}" with y in
// kg.m: "1/(kg.m)"). Unknown placeholders stay as they are.
std::string resolve_unit(const std::string& unit, const models::Observations& data);

}  // namespace fitbench::core
