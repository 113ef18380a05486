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

RefineResult refine_card(const io::Card& card, const RefineOptions& options, const io::Table* table) {
  const models::Model& model = models::Registry::instance().require(card.model, "card " + card.path + ": model");
  core::Dataset dataset = core::load_dataset(card, model, table);
  core::ParameterTable parameters = core::make_parameter_table(model, dataset);
  if (card.global) {
    // The card asks for a global search (io/card.h): refine starts from its best point, as fit does.
    core::GlobalOptions global = core::global_options_for(*card.global);
    global.progress = false;
    const core::GlobalResult g = core::fit_global(model, dataset, parameters, global, options.fit);
    for (std::size_t k = 0; k < parameters.size() && k < g.best.parameters.size(); ++k) {
      if (parameters[k].fixed) continue;
      parameters[k].initial = parameters[k].value = g.best.parameters[k].parameter.value;
      parameters[k].initial_source = "global";
    }
  }
  return refine_with_provenance(model, dataset, parameters, options);
}

}  // namespace fitbench::refine
