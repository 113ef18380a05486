// The drag and decay models and their effects (registry_parts.h).
#include "fitbench/models/decay.h"
#include "fitbench/models/drag.h"
#include "fitbench/models/effects/decay_amplitude_stiffness.h"
#include "fitbench/models/effects/decay_coulomb_friction.h"
#include "fitbench/models/effects/decay_drift.h"
#include "fitbench/models/effects/decay_quadratic_damping.h"
#include "fitbench/models/effects/decay_second_mode.h"
#include "fitbench/models/effects/drag_laminar.h"
#include "fitbench/models/effects/drag_linear.h"
#include "fitbench/models/effects/drag_offset.h"
#include "fitbench/models/registry.h"
#include "registry_parts.h"

namespace fitbench::models::registry_parts {

void drag_and_decay(Registry& r, Phase phase) {
  if (phase == Phase::kModels) {
    r.add<Drag>();
    r.add<Decay>();
    return;
  }
  r.add_effect<DragOffset>();
  r.add_effect<DragLinear>();
  r.add_effect<DragLaminar>();
  r.add_effect<DecayDrift>();
  r.add_effect<DecayQuadraticDamping>();
  r.add_effect<DecayCoulombFriction>();
  r.add_effect<DecaySecondMode>();
  r.add_effect<DecayAmplitudeStiffness>();
}

}  // namespace fitbench::models::registry_parts
