#pragma once
// One card's fit, as `fitbench fit`, `fitbench run` and the Python module's fitbench.fit run it:
//   - the card's model from the registry (InputError "card <path>: model: unknown model ..." if none),
//   - its dataset in SI (from `table` when not null, else the card's data file; core/dataset.h),
//   - the parameter table (the model's data-driven guess, then the card's overrides),
//   - with `from` (a fit JSON's path, `fitbench fit --from`): the parameters that fit supplies, held
//     fixed (core/take_from.h), recorded in provenance.from,
//   - the global stage first when `global_options` is given (core/global.h), or else when the card has
//     a "global" block (global_options_for(card.global, false): without progress lines), else one local fit,
//   - the provenance (make_provenance), and the fit JSON `document` (FitResult::to_json, plus
//     `global`, `basins` and provenance.global after a global stage).
// Throws InputError for bad input (card, data, --from file); the fit's own outcome is its status.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/core/global.h"
#include "fitbench/io/card.h"
#include "fitbench/io/table.h"
#include "fitbench/models/model.h"

namespace fitbench::core {

struct CardFit {
  const models::Model* model = nullptr;
  Dataset dataset;
  FitResult result;
  std::optional<GlobalResult> global;  // with a global stage
  nlohmann::json document;             // what `fitbench fit -o` writes (dumped with 2 spaces and a newline)
};

// GlobalOptions with the card's global block applied over the defaults; `progress`: progress lines on
// standard error.
GlobalOptions global_options_for(const io::GlobalSpec& spec, bool progress);

CardFit fit_card(const io::Card& card, const FitOptions& options, const GlobalOptions* global_options = nullptr,
                 const std::string& from = "", const io::Table* table = nullptr);

}  // namespace fitbench::core
