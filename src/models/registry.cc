#include "fitbench/models/registry.h"

#include "fitbench/models/decay.h"
#include "fitbench/models/drag.h"

namespace fitbench::models {

const Registry& Registry::instance() {
  static const Registry registry = [] {
    Registry r;
    // One line per model.
    r.add<Drag>();
    r.add<Decay>();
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

std::string Registry::names() const {
  std::string out;
  for (const Model& m : models_) out += (out.empty() ? "" : ", ") + m.spec.name;
  return out;
}

}  // namespace fitbench::models
