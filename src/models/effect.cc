#include "fitbench/models/effect.h"

#include <cassert>

#include <ceres/dynamic_autodiff_cost_function.h>

namespace fitbench::models {

std::vector<double> Effect::null_values() const {
  std::vector<double> v;
  for (const auto& p : spec.parameters) v.push_back(p.default_initial);
  return v;
}

namespace {

// r = r_base + Σ_e (r_e − r_base) over all rows, for one parameter block [base | effect 1 | ...].
class CompositeResidual {
 public:
  CompositeResidual(const Model& base, const std::vector<const Effect*>& effects, const Observations& data)
      : n_(data.size()), base_(base.make_rows(data)) {
    std::size_t offset = base.num_parameters();
    for (const Effect* e : effects) {
      effects_.push_back(e->make_rows(data));
      offsets_.push_back(offset);
      offset += e->num_parameters();
    }
  }

  template <typename T>
  bool operator()(T const* const* parameters, T* residuals) const {
    const T* p = parameters[0];
    if (!base_->evaluate(p, residuals)) return false;
    if (effects_.empty()) return true;
    const std::vector<T> base(residuals, residuals + n_);  // for effects without a change of their own
    std::vector<T> extended(n_);
    for (std::size_t e = 0; e < effects_.size(); ++e) {
      if (effects_[e]->has_change()) {
        if (!effects_[e]->change(p, p + offsets_[e], extended.data())) return false;
        for (std::size_t i = 0; i < n_; ++i) residuals[i] += extended[i];
        continue;
      }
      if (!effects_[e]->evaluate(p, p + offsets_[e], extended.data())) return false;
      for (std::size_t i = 0; i < n_; ++i) residuals[i] += extended[i] - base[i];
    }
    return true;
  }

 private:
  std::size_t n_;
  std::unique_ptr<ResidualRows> base_;
  std::vector<std::unique_ptr<EffectRows>> effects_;
  std::vector<std::size_t> offsets_;
};

ceres::CostFunction* make_composite_cost(const Model& base, const std::vector<const Effect*>& effects,
                                         const Observations& data, std::size_t num_parameters) {
  auto* cost = new ceres::DynamicAutoDiffCostFunction<CompositeResidual, kCompositeStride>(
      new CompositeResidual(base, effects, data));
  cost->AddParameterBlock(static_cast<int>(num_parameters));
  cost->SetNumResiduals(static_cast<int>(data.size()));
  return cost;
}

Observations single_row(const Observations& data, std::size_t i) {
  Observations row;
  row.constants = data.constants;
  row.units = data.units;
  for (const auto& [name, values] : data.variables) row.variables[name] = {values.at(i)};
  return row;
}

}  // namespace

Model compose(const Model& base, const std::vector<const Effect*>& effects) {
  Model m;
  m.spec = base.spec;
  std::string with;
  std::size_t num_parameters = base.num_parameters();
  for (const Effect* e : effects) {
    assert(e->spec.model == base.spec.name && "an effect composed with a model it does not belong to");
    m.spec.name += "+" + e->spec.name;
    with += (with.empty() ? "" : ", ") + e->spec.name;
    m.spec.equation += "; " + e->spec.name + ": " + e->spec.equation;
    for (const auto& p : e->spec.parameters) m.spec.parameters.push_back(p);
    for (double v : e->spec.example) m.spec.example.parameters.push_back(v);
    num_parameters += e->num_parameters();
  }
  if (!with.empty()) m.spec.title += " with " + with;

  // The composite's functions own copies of the base model and of the effect pointers (effects live in
  // the registry, or outlive the model by the caller's contract).
  const auto base_copy = std::make_shared<const Model>(base);
  const std::vector<const Effect*> list = effects;
  m.closed_form_jacobian = false;  // the batch block below differentiates with Jets
  m.rows_independent = false;      // and its rows are evaluated together
  m.make_batch_cost = [base_copy, list, num_parameters](const Observations& data) {
    return make_composite_cost(*base_copy, list, data, num_parameters);
  };
  m.make_cost = [base_copy, list, num_parameters](const Observations& data, std::size_t i) {
    return make_composite_cost(*base_copy, list, single_row(data, i), num_parameters);
  };
  if (base.initial_guess) {
    m.initial_guess = [base_copy, list](const Observations& data) {
      std::vector<double> p = base_copy->initial_guess(data);
      if (p.empty()) return p;
      for (const Effect* e : list) {
        for (double v : e->null_values()) p.push_back(v);
      }
      return p;
    };
  }
  if (base.derived) {
    m.derived = [base_copy](const std::vector<double>& p, const Observations& data) {
      return base_copy->derived(std::vector<double>(p.begin(), p.begin() + base_copy->num_parameters()), data);
    };
  }
  bool any_canonical = static_cast<bool>(base.canonicalize);
  for (const Effect* e : effects) any_canonical = any_canonical || static_cast<bool>(e->canonicalize);
  if (any_canonical) {
    m.canonicalize = [base_copy, list](std::vector<double>& p) {
      const std::size_t nb = base_copy->num_parameters();
      std::vector<double> part(p.begin(), p.begin() + nb);
      if (base_copy->canonicalize) base_copy->canonicalize(part);
      std::copy(part.begin(), part.end(), p.begin());
      std::size_t offset = nb;
      for (const Effect* e : list) {
        if (e->canonicalize) {
          std::vector<double> ep(p.begin() + offset, p.begin() + offset + e->num_parameters());
          e->canonicalize(ep);
          std::copy(ep.begin(), ep.end(), p.begin() + offset);
        }
        offset += e->num_parameters();
      }
    };
  }
  m.make_rows = nullptr;  // composites are not composed further: compose the base with all effects
  return m;
}

}  // namespace fitbench::models
