#include "fitbench/models/registry.h"

#include <cassert>

#include "fitbench/models/cam_joint.h"
#include "fitbench/models/decay.h"
#include "fitbench/models/drag.h"
#include "fitbench/models/effects/bode_back_relaxation.h"
#include "fitbench/models/effects/bode_delay.h"
#include "fitbench/models/effects/bode_extra_pole.h"
#include "fitbench/models/effects/bode_second_mode.h"
#include "fitbench/models/effects/decay_amplitude_stiffness.h"
#include "fitbench/models/effects/decay_coulomb_friction.h"
#include "fitbench/models/effects/decay_drift.h"
#include "fitbench/models/effects/decay_quadratic_damping.h"
#include "fitbench/models/effects/decay_second_mode.h"
#include "fitbench/models/effects/drag_laminar.h"
#include "fitbench/models/effects/drag_linear.h"
#include "fitbench/models/effects/drag_offset.h"
#include "fitbench/models/effects/link_bias.h"
#include "fitbench/models/effects/link_cam_law.h"
#include "fitbench/models/effects/link_harmonic.h"
#include "fitbench/models/effects/link_saturation.h"
#include "fitbench/models/effects/tail_bias.h"
#include "fitbench/models/effects/tail_cam_law.h"
#include "fitbench/models/effects/tail_harmonic.h"
#include "fitbench/models/effects/tail_saturation.h"
#include "fitbench/models/ipmc.h"
#include "fitbench/models/ipmc_fin.h"
#include "fitbench/models/link_harmonics.h"
#include "fitbench/models/tail_sine.h"

namespace fitbench::models {

const Registry& Registry::instance() {
  static const Registry registry = [] {
    Registry r;
    // One line per model.
    r.add<Drag>();
    r.add<Decay>();
    r.add<TailSine>();
    r.add<LinkHarmonics>();
    r.add<CamJoint>();
    r.add<Ipmc>();
    r.add<IpmcFin>();
    // One line per effect.
    r.add_effect<DragOffset>();
    r.add_effect<DragLinear>();
    r.add_effect<DragLaminar>();
    r.add_effect<DecayDrift>();
    r.add_effect<DecayQuadraticDamping>();
    r.add_effect<DecayCoulombFriction>();
    r.add_effect<DecaySecondMode>();
    r.add_effect<DecayAmplitudeStiffness>();
    r.add_effect<TailBias>();
    r.add_effect<TailHarmonic<2>>();
    r.add_effect<TailHarmonic<3>>();
    r.add_effect<TailCamLaw>();
    r.add_effect<TailSaturation>();
    r.add_effect<LinkBias>();
    r.add_effect<LinkHarmonic<2>>();
    r.add_effect<LinkHarmonic<3>>();
    r.add_effect<LinkCamLaw>();
    r.add_effect<LinkSaturation>();
    r.add_effect<BodeDelay<Ipmc>>();
    r.add_effect<BodeDelay<IpmcFin>>();
    r.add_effect<BodeExtraPole<Ipmc>>();
    r.add_effect<BodeExtraPole<IpmcFin>>();
    r.add_effect<BodeBackRelaxation<Ipmc>>();
    r.add_effect<BodeBackRelaxation<IpmcFin>>();
    r.add_effect<BodeSecondMode<Ipmc>>();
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

void Registry::add_effect(Effect effect, int declared_parameters) {
  const Model* base = find(effect.spec.model);
  assert(base != nullptr && "an effect of a model that is not registered (register the model first)");
  assert(declared_parameters == static_cast<int>(effect.num_parameters()) && "kNumParameters != spec().parameters.size()");
  assert(effect.spec.example.size() == effect.num_parameters() && "the effect's example needs one value per parameter");
  assert(find_effect(effect.spec.model, effect.spec.name) == nullptr && "two effects of one model with the same name");
  for ([[maybe_unused]] const auto& p : effect.spec.parameters) {
    assert(base->parameter_index(p.name) < 0 && "an effect parameter named like a base parameter");
    for ([[maybe_unused]] const Effect& other : effects_) {
      if (other.spec.model != effect.spec.model) continue;
      for ([[maybe_unused]] const auto& q : other.spec.parameters) {
        assert(q.name != p.name && "two effects of one model share a parameter name");
      }
    }
  }
  (void)base;
  (void)declared_parameters;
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
