#pragma once
// Effects: named, physically meaningful extensions of a model, which `fitbench refine` tries when a
// fit leaves structure in its residual.
//
// An effect is written as ONE header under include/fitbench/models/effects/ holding a plain struct:
//     using Base = Drag;                       // the model it extends (its observation struct)
//     static constexpr int kNumParameters = 1; // the effect's own parameters
//     static EffectSpec spec();                // name, equation, parameters with their NULL values
//     template <typename T>
//     static bool residual(const Base& row, const T* base, const T* effect, T* r);
//         // r = prediction of the EXTENDED model − observation, for one row; `base` holds the base
//         // model's parameters (its spec order), `effect` the effect's
// and optionally
//     static void canonicalize(std::vector<double>& effect);  // e.g. wrap a phase of the effect
//     static std::string implausible(const std::vector<double>& base, const std::vector<double>& effect,
//                                    const Observations& data);
//         // empty when the fitted effect's size is physically possible given the data, else the
//         // reason in a sentence with its numbers (a Coulomb dead band as wide as the whole swing, a
//         // second mode larger than the first): refine then does not add it (refine.h, guards)
//     template <typename T>
//     static bool residuals(const std::vector<Base>& rows, const T* base, const T* effect, T* r);
//         // all rows at once, replacing `residual`: for effects whose prediction at one row depends
//         // on the others' times (an equation of motion integrated through the record); `residual`
//         // is then not used and may be omitted
//     template <typename T>
//     static bool change(const Base& row, const T* base, const T* effect, T* dr);
//         // for an ADDITIVE effect (a drift, a second mode): dr = extended − base residual of the
//         // row, computed without evaluating the base model; `residual` must then be the base
//         // model's residual plus exactly this change (additive_residual<E> below). The composite model adds the change to the
//         // base residual (one evaluation of the base model per row instead of two), and refine's
//         // score test takes the effect's columns from it alone (EffectRows::change)
// One line in its model's src/models/registry_<family>.cc registers it (`registry.add_effect<DragOffset>()`); the
// conformance test then covers it (nesting, Jacobian, recovery) with no further code.
//
// Nesting (checked by the conformance test): with the effect's parameters at their null values,
// `residual` equals the base model's residual for every row and every base parameter value. The null
// value of effect parameter k is spec().parameters[k].default_initial, and the parameters' bounds
// encode the physics (signs, frequency bands): an effect flexible enough to imitate anything would
// "explain" everything (notes/models.md §7).
//
// Physics only, like models: no weights, sigmas or solver here.
//
// Several effects combine by adding their deviations from the base model:
//     f(θ_b, θ_1..θ_k) = f_b(θ_b) + Σ_e [ f_e(θ_b, θ_e) − f_b(θ_b) ]
// which is exact for additive effects (an offset, a drift, a second mode) and first order in the
// effects for effects that interact (two corrections of the same envelope). compose() builds that
// model; its parameters are the base model's followed by each effect's, in order. An effect with a
// `change` contributes f_b + dr_e directly (the same value to rounding, without the subtraction).
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "fitbench/models/model.h"
#include "fitbench/models/residual_rows.h"

namespace fitbench::models {

struct EffectSpec {
  std::string name;        // e.g. "offset"; unique among the effects of one model
  std::string model;       // the base model's registry name, e.g. "drag"
  std::string title;       // one line
  std::string equation;    // plain text, in terms of the base model's prediction f
  std::string physics;     // what it is in the experiment, and the reason for its bounds
  // The effect's parameters. default_initial is the NULL value (the extended model equals the base
  // model there); bounds encode the physics. Units may use "{y}" like model parameters. Names must
  // differ from the base model's and from every other effect's of the same model.
  std::vector<ParameterSpec> parameters;
  // Parameters at a typical, clearly visible strength on the base model's example (SI), used by the
  // conformance tests and `fitbench synth`-style checks.
  std::vector<double> example;
  // True when the extended model's cost has several minima (a frequency to find): refine then adds a
  // global stage to the fit of this effect.
  bool multimodal = false;
};

// One directional derivative: a single column of a Jacobian (refine's score tests take the columns
// of an effect's parameters one at a time, at a fraction of the cost of the DiffJet's eight).
using ColumnJet = ceres::Jet<double, 1>;

// An effect's extended residuals over the rows of one dataset (values, DiffJets and ColumnJets).
class EffectRows {
 public:
  virtual ~EffectRows() = default;
  virtual bool evaluate(const double* base, const double* effect, double* r) const = 0;
  virtual bool evaluate(const DiffJet* base, const DiffJet* effect, DiffJet* r) const = 0;
  virtual bool evaluate(const ColumnJet* base, const ColumnJet* effect, ColumnJet* r) const = 0;
  // Additive effects (the struct's `change`, see above): dr = extended − base residuals of every row,
  // computed without the base model. has_change() is false for the others, whose change() returns
  // false and writes nothing.
  virtual bool has_change() const { return false; }
  virtual bool change(const double*, const double*, double*) const { return false; }
  virtual bool change(const DiffJet*, const DiffJet*, DiffJet*) const { return false; }
  virtual bool change(const ColumnJet*, const ColumnJet*, ColumnJet*) const { return false; }
};

// The type-erased effect the registry holds. Built from an effect struct by make_effect<E>().
struct Effect {
  EffectSpec spec;
  std::function<std::unique_ptr<EffectRows>(const Observations&)> make_rows;
  // Maps the effect's parameters to their canonical representative; empty when there is none.
  std::function<void(std::vector<double>&)> canonicalize;
  // Why a fitted size is physically impossible given the data ("" when it is possible); empty
  // function when the effect states no such limit beyond its bounds.
  std::function<std::string(const std::vector<double>& base, const std::vector<double>& effect, const Observations& data)>
      implausible;
  std::size_t num_parameters() const { return spec.parameters.size(); }
  std::vector<double> null_values() const;
};

namespace detail {
template <typename E, typename = void>
struct effect_has_canonicalize : std::false_type {};
template <typename E>
struct effect_has_canonicalize<E, std::void_t<decltype(E::canonicalize(std::declval<std::vector<double>&>()))>>
    : std::true_type {};

template <typename E, typename = void>
struct effect_has_implausible : std::false_type {};
template <typename E>
struct effect_has_implausible<E, std::void_t<decltype(E::implausible(std::declval<const std::vector<double>&>(),
                                                                      std::declval<const std::vector<double>&>(),
                                                                      std::declval<const Observations&>()))>>
    : std::true_type {};

template <typename E, typename = void>
struct effect_has_batch : std::false_type {};
template <typename E>
struct effect_has_batch<E, std::void_t<decltype(E::residuals(std::declval<const std::vector<typename E::Base>&>(),
                                                             std::declval<const double*>(), std::declval<const double*>(),
                                                             std::declval<double*>()))>> : std::true_type {};

template <typename E, typename = void>
struct effect_has_change : std::false_type {};
template <typename E>
struct effect_has_change<E, std::void_t<decltype(E::change(std::declval<const typename E::Base&>(),
                                                           std::declval<const double*>(), std::declval<const double*>(),
                                                           std::declval<double*>()))>> : std::true_type {};

template <typename E>
class EffectRowsOf final : public EffectRows {
 public:
  explicit EffectRowsOf(const Observations& data) {
    rows_.reserve(data.size());
    for (std::size_t i = 0; i < data.size(); ++i) rows_.push_back(E::Base::observation(data, i));
  }
  bool evaluate(const double* b, const double* e, double* r) const override { return run(b, e, r); }
  bool evaluate(const DiffJet* b, const DiffJet* e, DiffJet* r) const override { return run(b, e, r); }
  bool evaluate(const ColumnJet* b, const ColumnJet* e, ColumnJet* r) const override { return run(b, e, r); }
  bool has_change() const override { return effect_has_change<E>::value; }
  bool change(const double* b, const double* e, double* dr) const override { return run_change(b, e, dr); }
  bool change(const DiffJet* b, const DiffJet* e, DiffJet* dr) const override { return run_change(b, e, dr); }
  bool change(const ColumnJet* b, const ColumnJet* e, ColumnJet* dr) const override { return run_change(b, e, dr); }

 private:
  template <typename T>
  bool run_change(const T* b, const T* e, T* dr) const {
    if constexpr (effect_has_change<E>::value) {
      for (std::size_t i = 0; i < rows_.size(); ++i) {
        if (!E::change(rows_[i], b, e, &dr[i])) return false;
      }
      return true;
    } else {
      return false;
    }
  }
  template <typename T>
  bool run(const T* b, const T* e, T* r) const {
    if constexpr (effect_has_batch<E>::value) {
      return E::residuals(rows_, b, e, r);
    } else {
      for (std::size_t i = 0; i < rows_.size(); ++i) {
        if (!E::residual(rows_[i], b, e, &r[i])) return false;
      }
      return true;
    }
  }
  std::vector<typename E::Base> rows_;
};
}  // namespace detail

// The residual of one row of an additive effect E (one with a `change`): the base model's residual
// plus E's change; E::residual returns this.
template <typename E, typename T>
bool additive_residual(const typename E::Base& row, const T* base, const T* effect, T* r) {
  T dr;
  if (!row(base, r) || !E::change(row, base, effect, &dr)) return false;
  r[0] += dr;
  return true;
}

// E must declare kNumParameters equal to spec().parameters.size() (checked at registration).
template <typename E>
Effect make_effect() {
  Effect effect;
  effect.spec = E::spec();
  effect.make_rows = [](const Observations& data) -> std::unique_ptr<EffectRows> {
    return std::make_unique<detail::EffectRowsOf<E>>(data);
  };
  if constexpr (detail::effect_has_canonicalize<E>::value) {
    effect.canonicalize = [](std::vector<double>& p) { E::canonicalize(p); };
  }
  if constexpr (detail::effect_has_implausible<E>::value) {
    effect.implausible = [](const std::vector<double>& base, const std::vector<double>& e, const Observations& data) {
      return E::implausible(base, e, data);
    };
  }
  return effect;
}

// The base model extended by `effects` (in order; none: a model equal to `base`). Its name is
// "<base>+<effect>+...", its parameters the base's then each effect's, its example the base example
// with each effect at its example strength. make_cost / make_batch_cost evaluate the combination
// rule above with autodiff (ceres::DynamicAutoDiffCostFunction, stride kCompositeStride);
// initial_guess is the base model's guess with the effects at their null values; derived and
// canonicalize act on the base (and each effect's) part. The effects must belong to `base`.
Model compose(const Model& base, const std::vector<const Effect*>& effects);

}  // namespace fitbench::models
