#include "models_command.h"

#include <iostream>
#include <sstream>

#include "fitbench/core/model_catalogue.h"
#include "fitbench/core/noise.h"
#include "fitbench/errors.h"
#include "fitbench/models/registry.h"
#include "command_support.h"

namespace fitbench::cli {
namespace {

int cmd_models(bool as_json) {
  if (as_json) {
    std::cout << fitbench::core::model_catalogue().dump(2) << "\n";
    return fitbench::kExitSuccess;
  }
  const auto& registry = fitbench::models::Registry::instance();
  std::ostringstream o;
  for (const auto& m : registry.all()) {
    const auto& s = m.spec;
    o << s.name << ": " << s.title << "\n  " << s.equation << "   (" << s.reference << ")\n";
    o << "  variables:";
    for (const auto& v : s.inputs) o << " " << v.name << " [" << v.si_unit << "] (input, " << v.description << ");";
    o << " " << s.output.name << " [" << (s.output.si_unit.empty() ? "any" : s.output.si_unit) << "] (output, "
      << s.output.description << ")";
    if (!s.channels.empty()) {
      // A multi-output model: the card maps each channel, not the output.
      std::string names;
      for (const auto& c : s.channels) names += (names.empty() ? "" : ", ") + c.name;
      o << "\n  channels: " << names << " (one column each in the card's columns; stacked as " << s.output.name
        << ", with " << s.channel_variable << " = 1.." << s.channels.size() << ")";
    }
    o << "\n";
    o << "  parameters:\n";
    for (const auto& p : s.parameters) {
      const std::string unit = p.unit == "{" + s.output.name + "}" ? "unit of " + s.output.name : p.unit;
      o << "    " << p.name << " [" << unit << "] " << p.description << ", bounds [" << fmt(p.lower) << ", "
        << fmt(p.upper) << "]" << (p.output_level ? ", a rest level (refine keeps it within the data's range)" : "")
        << (p.fixed ? ", held at its start unless the card frees it (\"fixed\": false)" : "") << "\n";
    }
    if (!s.constants.empty()) {
      o << "  constants:\n";
      for (const auto& c : s.constants) {
        o << "    " << c.name << " [" << c.si_unit << "] " << c.description << (c.required ? " (required)" : " (optional)")
          << "\n";
      }
    }
    const auto effects = registry.effects_for(s.name);
    if (!effects.empty()) o << "  effects (fitbench refine; {" << s.output.name << "} is the unit of " << s.output.name << "):\n";
    for (const auto* e : effects) {
      const auto& es = e->spec;
      o << "    " << es.name << ": " << es.title << "   " << es.equation << "\n";
      const bool limit = static_cast<bool>(e->implausible);
      if (limit) o << "      (refine also checks the fitted size against the data: a physical limit beyond the bounds)\n";
      for (const auto& p : es.parameters) {
        const std::string& unit = p.unit;
        o << "      " << p.name << " [" << unit << "] " << p.description << ", null " << fmt(p.default_initial)
          << ", bounds [" << fmt(p.lower) << ", " << fmt(p.upper) << "]" << (p.periodic ? " (one turn: periodic)" : "") << "\n";
      }
    }
    // Noise models (core/noise.h): the card's "noise" block; AR noise needs a sampled record.
    const bool ar_possible = s.time_series && s.channels.empty();
    const bool oscillator = ar_possible && fitbench::core::oscillator_indices(m).first >= 0;
    if (ar_possible) {
      o << "  noise models (card \"noise\"; refine tries them when the card has none):\n"
        << "    white: independent errors (default)\n"
        << "    ar: n_t = sum_j a_j n_(t-j) + e_t; {\"model\": \"ar\", \"order\": p | \"bic\", \"max_order\": 8} fitted with the\n"
        << "        model, {\"model\": \"ar\", \"rest\": [t0, t1]} estimated from the record at rest (time column's unit),\n"
        << "        {\"model\": \"ar\", \"coefficients\": [a1, ...], \"sigma\": s} fixed (sigma: innovation std. dev.)\n";
    }
    if (oscillator) {
      o << "    ambient_forcing: the oscillator shaken by white force noise plus white measurement noise;\n"
        << "        {\"model\": \"ambient_forcing\", \"lambda\": 1} (intensity fitted from lambda)\n";
    }
    o << "\n";
  }
  std::cout << o.str();
  return fitbench::kExitSuccess;
}

bool& as_json() {
  static bool json = false;
  return json;
}

}  // namespace

CLI::App* add_models_command(CLI::App& app) {
  auto* models = app.add_subcommand("models", "list the models: variables, parameters, constants and units");
  models->add_flag("--json", as_json(), "as JSON");
  return models;
}

int run_models_command() { return cmd_models(as_json()); }

}  // namespace fitbench::cli
