// refine_with_provenance() and refine_card() (refine/refine.h).
#include "fitbench/core/fit_card.h"
#include "fitbench/core/global.h"
#include "fitbench/models/registry.h"
#include "fitbench/refine/refine.h"

namespace fitbench::refine {

RefineResult refine_with_provenance(const models::Model& model, const core::Dataset& dataset,
                                    const core::ParameterTable& table, const RefineOptions& options) {
  RefineResult r = refine(model, dataset, table, options);
  r.provenance = core::make_provenance(dataset, options.fit);
  r.baseline.provenance = r.final_fit.provenance = r.provenance;
  return r;
}

core::ParameterTable refine_start(const io::Card& card, const models::Model& model, core::Dataset& dataset,
                                  const core::FitOptions& options, bool progress) {
  core::ParameterTable parameters = core::make_parameter_table(model, dataset);
  if (card.global) {
    const core::GlobalOptions global = core::global_options_for(*card.global, progress);
    core::FitOptions discarded = options;
    discarded.rank_experiments = false;  // only the best point's values are used
    parameters.start_at(core::fit_global(model, dataset, parameters, global, discarded).best.values(), "global");
  }
  return parameters;
}

RefineResult refine_card(const io::Card& card, const RefineOptions& options, const io::Table* table) {
  const models::Model& model = models::Registry::instance().require(card.model, "card " + card.path + ": model");
  core::Dataset dataset = core::load_dataset(card, model, table);
  return refine_with_provenance(model, dataset, refine_start(card, model, dataset, options.fit, false), options);
}

}  // namespace fitbench::refine
