#pragma once
// The registry of models: name -> Model. Every model registers with one line in
// src/models/registry.cc; cards name a model by its registry name.
#include <string>
#include <vector>

#include "fitbench/models/make_model.h"
#include "fitbench/models/model.h"

namespace fitbench::models {

class Registry {
 public:
  // The registry with every built-in model.
  static const Registry& instance();

  template <typename M>
  void add() { models_.push_back(make_model<M>()); }

  // nullptr if there is no model called `name`.
  const Model* find(const std::string& name) const;
  const std::vector<Model>& all() const { return models_; }
  // "drag, decay" — for messages.
  std::string names() const;

 private:
  std::vector<Model> models_;
};

}  // namespace fitbench::models
