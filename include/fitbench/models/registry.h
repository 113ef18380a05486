#pragma once
// The registry of models: name -> Model. Every model registers with one line in its family's
// src/models/registry_<family>.cc (src/models/registry_parts.h); cards name a model by its registry name.
#include <string>
#include <vector>

#include "fitbench/models/effect.h"
#include "fitbench/models/make_model.h"
#include "fitbench/models/model.h"

namespace fitbench::models {

class Registry {
 public:
  // The registry with every built-in model.
  static const Registry& instance();

  // Registration: a broken rule is a programmer's bug, checked in every build: std::logic_error
  // "fitbench registry: <what>, (<remedy>)". A model's name must be new.
  template <typename M>
  void add() { add_model(make_model<M>()); }
  // Registers an effect of an already registered model: the model exists, the effect's name and
  // its parameter names are new for that model (also against the model's own parameters),
  // kNumParameters matches the spec and the example has one value per parameter.
  template <typename E>
  void add_effect() {
    static_assert(E::kNumParameters >= 1);
    add_effect(make_effect<E>(), E::kNumParameters);
  }

  // nullptr if there is no model called `name`.
  const Model* find(const std::string& name) const;
  // The model called `name`; throws InputError(where, "unknown model '<name>' (known models: ...)")
  // when there is none (a card naming a model this build does not have).
  const Model& require(const std::string& name, const std::string& where) const;
  const std::vector<Model>& all() const { return models_; }
  // "drag, decay" — for messages.
  std::string names() const;

  // The effects of model `model`, in registration order (empty when it has none).
  std::vector<const Effect*> effects_for(const std::string& model) const;
  // nullptr if `model` has no effect called `name`.
  const Effect* find_effect(const std::string& model, const std::string& name) const;
  const std::vector<Effect>& all_effects() const { return effects_; }

 private:
  void add_model(Model model);
  void add_effect(Effect effect, int declared_parameters);
  std::vector<Model> models_;
  std::vector<Effect> effects_;
};

}  // namespace fitbench::models
