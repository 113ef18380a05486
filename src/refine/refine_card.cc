// refine_with_provenance() and refine_card() (refine/refine.h).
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
  const core::ParameterTable parameters = core::make_parameter_table(model, dataset);
  return refine_with_provenance(model, dataset, parameters, options);
}

}  // namespace fitbench::refine
