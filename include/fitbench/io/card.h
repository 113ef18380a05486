#pragma once
// The dataset card: a JSON file describing a data file — which model to fit, which column is which
// model variable and in what unit, the constants the model needs, and where the data came from.
//
// By default the card of `data/run1.csv` is `data/run1.json`. A card may also name its data file
// itself with "data" (a path relative to the card), so `fitbench fit card.json` works for data kept
// elsewhere (for example measurements that may not be copied into this repository).
//
//   {
//     "model": "drag",                                   required: a registered model name
//     "title": "Drag of the 000 fish body",              optional, one line
//     "data": "../elsewhere/run1.csv",                   optional, see above
//     "columns": {                                       required: model variable -> column
//       "U": {"column": "speed", "unit": "m/s"},
//       "F": {"column": "force", "unit": "mN", "sigma": 0.5}   sigma: std. dev., in that unit, > 0
//     },
//     "constants": {"S": {"value": 218, "unit": "cm^2"}, "rho": {"value": 1000, "unit": "kg/m^3"}},
//     "parameters": {"C_D": {"initial": 0.1, "min": 0, "max": 2, "fixed": false, "unit": "1"}},
//     "csv": {"delimiter": ",", "skip_rows": 0},         optional (delimiter: ",", ";", "\t", " ")
//     "range": {"U": [0.01, null]},                      optional window, in the column's unit
//     "provenance": {"kind": "synthetic", "source": "...", "generator": "fitbench synth ...", "seed": 1},
//     "noise": {"model": "ar", "order": "bic"}           optional measurement-noise model (core/noise.h)
//     "refine": {"free_decay_check": false}              optional: refine keeps every row (refine/refine.h)
//     "global": {"max_evaluations": 4000, "seed": 7}     optional: fit (and run, refine's baseline) with the
//                                                        global stage (core/global.h); also "method", "basin_hits"
//     "notes": "..." or ["...", ...]                     optional, free text
//   }
//
// The noise block (time-series models only; default: white):
//   {"model": "white"}                                 independent errors (the default)
//   {"model": "ar", "order": 3}                        AR(3) noise, coefficients fitted with the model
//   {"model": "ar", "order": "bic", "max_order": 8}    the order chosen by BIC from 1..max_order (default 8)
//   {"model": "ar", "rest": [0, 3.3]}                  order (BIC over 0..max_order, or "order": p), coefficients
//                                                      and innovation sigma estimated from the samples with t in
//                                                      [t0, t1] (the time column's unit; the record at rest, may
//                                                      lie outside "range"), then held in the fit
//   {"model": "ar", "coefficients": [-0.5, 0.2], "sigma": 0.004}   a fixed AR model; sigma (optional,
//                                                      the output column's unit) is the innovation std. dev.
//   {"model": "ambient_forcing", "lambda": 1}          (oscillators: decay) random ambient forcing plus white
//                                                      measurement noise, its intensity lambda = q/(sigma^2 omega^3)
//                                                      fitted from "lambda" (default 1; core/ambient.h)
//
// Synthetic data record their generator and seed; or, when the card must not give away what the data
// contain (datasets for `fitbench refine` with an undeclared effect), "truth": "truth/x.truth.json"
// names the file (relative to the card) that records generator, seed and true values. No fit opens it.
//
// Parameter overrides are in the parameter's SI unit unless they give "unit".
// read_card() checks the card's own rules (types, known fields, sigma > 0, min <= max, provenance);
// rules that need the model or the data file (variable names, units' dimensions, columns present)
// are checked where the card meets them (fitbench/core/dataset.h).
// Every error is a fitbench::InputError whose where() is "card <path>: <field>", e.g.
// "card d.json: columns.F.sigma" with problem "must be > 0 (got -1)".
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "fitbench/io/table.h"

namespace fitbench::io {

struct ColumnMapping {
  std::string column;           // header name in the data file
  std::string unit;             // unit string of the column ("" or "1": dimensionless)
  std::optional<double> sigma;  // measurement std. dev. in `unit`
};

struct ConstantValue {
  double value = 0.0;
  std::string unit;
};

struct ParameterOverride {
  std::optional<double> initial, min, max;
  std::optional<bool> fixed;
  std::string unit;  // empty: the parameter's SI unit
};

// The card's noise block as written (units not yet converted: core/dataset.cc does that).
struct NoiseSpec {
  std::string model = "white";          // "white", "ar" or "ambient_forcing"
  std::optional<std::size_t> order;     // a fixed order
  bool order_by_bic = false;            // "order": "bic" (the default for "ar" without order or coefficients)
  std::size_t max_order = 8;
  std::optional<std::pair<double, double>> rest;  // in the unit of the time column
  std::vector<double> coefficients;     // a fixed model
  std::optional<double> sigma;          // innovation std. dev. of a fixed model, in the output column's unit
  std::optional<double> lambda;         // ambient_forcing: where the intensity starts (default 1)
};

// The card's global block: `fitbench fit` and `run` search globally first, as `fit --global` does
// (the command line's --global options replace it). Unset members take GlobalOptions' defaults.
struct GlobalSpec {
  std::optional<std::string> method;        // "multistart", "crs2", "isres", "mlsl"
  std::optional<std::uint64_t> seed;
  std::optional<int> max_evaluations;       // >= 0 (0: the default budget)
  std::optional<std::size_t> basin_hits;    // >= 1
};

struct Card {
  std::string path;       // the card file
  std::string data_path;  // the data file it describes
  std::string model;
  std::string title;
  std::map<std::string, ColumnMapping> columns;
  std::map<std::string, ConstantValue> constants;
  std::map<std::string, ParameterOverride> parameters;
  CsvOptions csv;
  // variable -> [min, max] in the column's unit; nullopt for an open end.
  std::map<std::string, std::pair<std::optional<double>, std::optional<double>>> range;
  nlohmann::json provenance = nlohmann::json::object();
  std::optional<NoiseSpec> noise;
  // "refine": {"free_decay_check": false} turns off refine's search for where a free decay begins
  // (refine/refine.h); absent: on.
  std::optional<bool> refine_free_decay_check;
  std::optional<GlobalSpec> global;
  nlohmann::json raw;     // the card exactly as read
  std::string sha256;     // of the bytes parsed into `raw` (io/files.h: read once, hashed as read)
};

// "dir/run1.csv" -> "dir/run1.json".
std::string default_card_path(const std::string& data_path);

// Reads and checks the card at `card_path`. `data_path` is the data file given on the command line;
// when empty, the card's "data" field (relative to the card's folder) is used, and its absence is
// an error. Throws InputError: a missing card names the expected path and the --card option.
Card read_card(const std::string& card_path, const std::string& data_path);

// Parses and checks the card text `text` as the file `card_path` (named in messages; the "data" field is
// resolved against its folder); `sha256` is left empty. What read_card does after reading, and what
// the fuzzer (tests/fuzz) calls.
Card parse_card(const std::string& text, const std::string& card_path, const std::string& data_path);

}  // namespace fitbench::io
