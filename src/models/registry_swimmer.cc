// The multi-link swimmer (registry_parts.h); it has no effects yet.
#include "fitbench/models/registry.h"
#include "fitbench/models/swimmer.h"
#include "registry_parts.h"

namespace fitbench::models::registry_parts {

void swimmer(Registry& r, Phase phase) {
  if (phase == Phase::kModels) r.add<Swimmer>();
}

}  // namespace fitbench::models::registry_parts
