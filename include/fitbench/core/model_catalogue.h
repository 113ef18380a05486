#pragma once
// The catalogue of the registered models, as `fitbench models --json` prints it and the Python
// module's fitbench.models() returns it: one object per model, in registration order, with
//   name, title, equation, reference;
//   variables: [{name, unit (SI; "any" for a free-dimension output), role ("input" | "output"), description}];
//   channels (multi-output models only): [{name, unit, description}];
//   parameters: [{name, unit ("unit of y" for {y}), description, min, max (null: unbounded), output_level}];
//   constants (when the model has any): [{name, unit, required, description}];
//   effects: [{name, title, equation, physics, multimodal, physical_limit,
//              parameters: [{name, unit, description, null, min, max, periodic}]}];
//   noise_models: ["white"] plus "ar" for a time series and "ambient_forcing" for an oscillator.
#include <nlohmann/json.hpp>

namespace fitbench::core {

nlohmann::json model_catalogue();

}  // namespace fitbench::core
