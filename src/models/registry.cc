#include "fitbench/models/registry.h"

#include <stdexcept>
#include <string>

#include "fitbench/errors.h"
#include "registry_parts.h"

namespace fitbench::models {

const Registry& Registry::instance() {
  static const Registry registry = [] {
    Registry r;
    // The models first, then their effects (an effect needs its model), part by part: the order of
    // both lists (fitbench models) is the parts' order below.
    for (const auto phase : {registry_parts::Phase::kModels, registry_parts::Phase::kEffects}) {
      registry_parts::drag_and_decay(r, phase);
      registry_parts::tail_and_links(r, phase);
      registry_parts::ipmc(r, phase);
      registry_parts::swimmer(r, phase);
    }
    return r;
  }();
  return registry;
}

const Model* Registry::find(const std::string& name) const {
  for (const Model& m : models_) {
    if (m.spec.name == name) return &m;
  }
  return nullptr;
}

const Model& Registry::require(const std::string& name, const std::string& where) const {
  const Model* model = find(name);
  if (!model) throw InputError(where, "unknown model '" + name + "' (known models: " + names() + ")");
  return *model;
}

namespace {

// A broken registration is a programmer's bug found when the registry is built (the first use of
// Registry::instance()): always checked, in every build, not an assert that Release compiles out.
void registration_rule(bool holds, const std::string& what) {
  if (!holds) throw std::logic_error("fitbench registry: " + what);
}

}  // namespace

void Registry::add_model(Model model) {
  registration_rule(find(model.spec.name) == nullptr,
          "model " + model.spec.name + " is registered twice (give each model its own name)");
  models_.push_back(std::move(model));
}

void Registry::add_effect(Effect effect, int declared_parameters) {
  const std::string name = effect.spec.model + "." + effect.spec.name;
  const Model* base = find(effect.spec.model);
  registration_rule(base != nullptr, "effect " + name + ": its model " + effect.spec.model +
                               " is not registered (register the model before its effects)");
  registration_rule(declared_parameters == static_cast<int>(effect.num_parameters()),
          "effect " + name + ": kNumParameters = " + std::to_string(declared_parameters) + " but spec() lists " +
              std::to_string(effect.num_parameters()) + " parameters (make them agree)");
  registration_rule(effect.spec.example.size() == effect.num_parameters(),
          "effect " + name + ": its example has " + std::to_string(effect.spec.example.size()) + " values for " +
              std::to_string(effect.num_parameters()) + " parameters (give one value per parameter)");
  registration_rule(find_effect(effect.spec.model, effect.spec.name) == nullptr,
          "effect " + name + " is registered twice (give each effect of a model its own name)");
  for (const auto& p : effect.spec.parameters) {
    registration_rule(base->parameter_index(p.name) < 0, "effect " + name + ": its parameter " + p.name +
                                                    " is named like a parameter of " + base->spec.name +
                                                    " (a composed model needs distinct names: rename it)");
    for (const Effect& other : effects_) {
      if (other.spec.model != effect.spec.model) continue;
      for (const auto& q : other.spec.parameters) {
        registration_rule(q.name != p.name, "effects " + name + " and " + other.spec.model + "." + other.spec.name +
                                      " share the parameter name " + p.name +
                                      " (they may be composed together: rename one)");
      }
    }
  }
  effects_.push_back(std::move(effect));
}

std::vector<const Effect*> Registry::effects_for(const std::string& model) const {
  std::vector<const Effect*> out;
  for (const Effect& e : effects_) {
    if (e.spec.model == model) out.push_back(&e);
  }
  return out;
}

const Effect* Registry::find_effect(const std::string& model, const std::string& name) const {
  for (const Effect& e : effects_) {
    if (e.spec.model == model && e.spec.name == name) return &e;
  }
  return nullptr;
}

std::string Registry::names() const {
  std::string out;
  for (const Model& m : models_) out += (out.empty() ? "" : ", ") + m.spec.name;
  return out;
}

}  // namespace fitbench::models
