#include "fitbench/models/registry.h"

#include <stdexcept>
#include <string>

#include "fitbench/errors.h"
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
#include "fitbench/models/swimmer.h"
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
    r.add<Swimmer>();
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
