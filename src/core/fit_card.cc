#include "fitbench/core/fit_card.h"

#include "fitbench/core/take_from.h"
#include "fitbench/io/files.h"
#include "fitbench/models/registry.h"

namespace fitbench::core {

GlobalOptions global_options_for(const io::GlobalSpec& spec, bool progress) {
  GlobalOptions base;
  base.progress = progress;
  if (spec.method) base.method = *spec.method;
  if (spec.seed) base.seed = *spec.seed;
  if (spec.max_evaluations) base.max_evaluations = *spec.max_evaluations;
  if (spec.basin_hits) base.basin_hits = *spec.basin_hits;
  return base;
}

CardFit fit_card(const io::Card& card, const FitOptions& options, const GlobalOptions* global_options,
                 const std::string& from, const io::Table* table) {
  const models::Model& model = models::Registry::instance().require(card.model, "card " + card.path + ": model");
  CardFit out;
  out.model = &model;
  out.dataset = load_dataset(card, model, table);
  ParameterTable parameters = make_parameter_table(model, out.dataset);
  nlohmann::json taken = nullptr;
  if (!from.empty()) {
    // Parameters another fit supplies, read and checked by core/take_from.h.
    const auto file = io::read_input_file(from, "fit JSON (given with --from)", io::kMaxJsonFileBytes);
    taken = take_from_fit(model, parameters, io::parse_json(file.bytes, from), from, file.sha256);
  }
  std::optional<GlobalOptions> from_card;
  if (!global_options && card.global) {
    from_card = global_options_for(*card.global, false);
    global_options = &*from_card;
  }
  if (global_options) {
    out.global = fit_global(model, out.dataset, parameters, *global_options, options);
    out.result = out.global->best;
  } else {
    out.result = fit(model, out.dataset, parameters, options);
  }
  out.result.provenance = make_provenance(out.dataset, options);
  if (!taken.is_null()) out.result.provenance["from"] = taken;
  out.document = out.result.to_json();
  if (out.global) add_global_members(out.document, *out.global, *global_options);
  return out;
}

}  // namespace fitbench::core
