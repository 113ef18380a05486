// Fits a dataset with fitbench's C++ API, as `fitbench fit` does:
//   fit_dataset CARD.json [OUT.json]
// The card names its model and data file (or the data file is the card's name with .csv). Prints the
// report; writes the JSON parameter set to OUT.json when given. Exit 0: converged; 1: the fit failed
// or did not converge; 2: bad input (the message names the file and field).
#include <filesystem>
#include <iostream>
#include <string>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/errors.h"
#include "fitbench/io/card.h"
#include "fitbench/io/files.h"
#include "fitbench/models/registry.h"

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::cerr << "usage: fit_dataset CARD.json [OUT.json]\n";
    return fitbench::kExitBadInput;
  }
  try {
    const std::string card_path = argv[1];
    // The data file: the card's name with extension .csv if there is one, else the card's "data" field.
    std::string data_path = std::filesystem::path(card_path).replace_extension(".csv").string();
    if (!std::filesystem::exists(data_path)) data_path.clear();
    const fitbench::io::Card card = fitbench::io::read_card(card_path, data_path);

    const fitbench::models::Model* model = fitbench::models::Registry::instance().find(card.model);
    if (model == nullptr) throw fitbench::InputError(card_path + ": model", "unknown model '" + card.model + "'");

    // The data in SI, the parameter table (values, bounds, fixed or free) from the card and the data.
    fitbench::core::Dataset dataset = fitbench::core::load_dataset(card, *model);
    const fitbench::core::ParameterTable table = fitbench::core::make_parameter_table(*model, dataset);

    const fitbench::core::FitOptions options;
    fitbench::core::FitResult result = fitbench::core::fit(*model, dataset, table, options);
    result.provenance = fitbench::core::make_provenance(dataset, options);

    std::cout << result.report();
    for (const auto& estimate : result.parameters) {
      if (estimate.parameter.fixed) continue;
      std::cout << estimate.parameter.name << " = " << estimate.parameter.value << " " << estimate.parameter.unit;
      if (estimate.stderr_value) std::cout << " +- " << *estimate.stderr_value;
      std::cout << "\n";
    }
    if (argc == 3) fitbench::io::write_output(argv[2], result.to_json().dump(2) + "\n");
    return result.converged() ? fitbench::kExitSuccess : fitbench::kExitFitFailed;
  } catch (const fitbench::InputError& e) {
    std::cerr << "fit_dataset: error: " << e.what() << "\n";
    return fitbench::kExitBadInput;
  }
}
