#include "fitbench/core/model_catalogue.h"

#include "fitbench/core/noise.h"
#include "fitbench/json_number.h"
#include "fitbench/models/registry.h"

namespace fitbench::core {

nlohmann::json model_catalogue() {
  using nlohmann::json;
  const auto& registry = models::Registry::instance();
  json catalogue = json::array();
  for (const auto& m : registry.all()) {
    const auto& s = m.spec;
    json mj = {{"name", s.name}, {"title", s.title}, {"equation", s.equation}, {"reference", s.reference}};
    for (const auto& v : s.inputs) {
      mj["variables"].push_back({{"name", v.name}, {"unit", v.si_unit}, {"role", "input"}, {"description", v.description}});
    }
    mj["variables"].push_back({{"name", s.output.name}, {"unit", s.output.si_unit.empty() ? "any" : s.output.si_unit},
                               {"role", "output"}, {"description", s.output.description}});
    for (const auto& c : s.channels) {
      mj["channels"].push_back({{"name", c.name}, {"unit", c.si_unit}, {"description", c.description}});
    }
    for (const auto& p : s.parameters) {
      const std::string unit = p.unit == "{" + s.output.name + "}" ? "unit of " + s.output.name : p.unit;
      mj["parameters"].push_back({{"name", p.name}, {"unit", unit}, {"description", p.description},
                                  {"min", number_or_null(p.lower)}, {"max", number_or_null(p.upper)},
                                  {"output_level", p.output_level}});
    }
    for (const auto& c : s.constants) {
      mj["constants"].push_back({{"name", c.name}, {"unit", c.si_unit}, {"required", c.required}, {"description", c.description}});
    }
    mj["effects"] = json::array();
    for (const auto* e : registry.effects_for(s.name)) {
      const auto& es = e->spec;
      json ej = {{"name", es.name},         {"title", es.title},           {"equation", es.equation},
                 {"physics", es.physics},   {"multimodal", es.multimodal}, {"physical_limit", static_cast<bool>(e->implausible)},
                 {"parameters", json::array()}};
      for (const auto& p : es.parameters) {
        ej["parameters"].push_back({{"name", p.name}, {"unit", p.unit}, {"description", p.description},
                                    {"null", p.default_initial}, {"min", number_or_null(p.lower)},
                                    {"max", number_or_null(p.upper)}, {"periodic", p.periodic}});
      }
      mj["effects"].push_back(ej);
    }
    // Noise models (noise.h): the card's "noise" block; AR noise needs a sampled record.
    const bool ar_possible = s.time_series && s.channels.empty();
    const bool oscillator = ar_possible && oscillator_indices(m).first >= 0;
    mj["noise_models"] = oscillator ? json{"white", "ar", "ambient_forcing"} : ar_possible ? json{"white", "ar"} : json{"white"};
    catalogue.push_back(mj);
  }
  return catalogue;
}

}  // namespace fitbench::core
