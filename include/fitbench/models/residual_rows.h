#pragma once
// All rows of a dataset as one evaluable object, for double values and for the forward-mode
// autodiff type DiffJet. This is how models and effects are combined at run time (effect.h):
// a composite residual asks each part for its residuals over all rows, in values or in Jets.
#include <cstddef>
#include <memory>
#include <vector>

#include <ceres/jet.h>

#include "fitbench/models/model.h"
#include "fitbench/models/row_threads.h"

namespace fitbench::models {

// Number of parameters differentiated per pass by composite residuals (Ceres'
// DynamicAutoDiffCostFunction stride): a model with an effect of up to 8 parameters in all needs one
// pass, up to 16 two.
inline constexpr int kCompositeStride = 8;
using DiffJet = ceres::Jet<double, kCompositeStride>;

// A model's residuals over the rows of one dataset: r[i] = prediction_i(p) − observation_i.
// `p` holds the model's parameters in its spec order. Returns false where the model's functor does.
class ResidualRows {
 public:
  virtual ~ResidualRows() = default;
  virtual std::size_t size() const = 0;
  virtual bool evaluate(const double* p, double* r) const = 0;
  virtual bool evaluate(const DiffJet* p, DiffJet* r) const = 0;
};

// The rows of model struct M (see model.h).
template <typename M>
class ModelRows final : public ResidualRows {
 public:
  explicit ModelRows(const Observations& data) {
    rows_.reserve(data.size());
    for (std::size_t i = 0; i < data.size(); ++i) rows_.push_back(M::observation(data, i));
  }
  std::size_t size() const override { return rows_.size(); }
  bool evaluate(const double* p, double* r) const override { return run(p, r); }
  bool evaluate(const DiffJet* p, DiffJet* r) const override { return run(p, r); }

 private:
  template <typename T>
  bool run(const T* p, T* r) const {  // rows split over threads (row_threads.h), values unchanged
    return for_row_chunks(rows_.size(), [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) {
        if (!rows_[i](p, &r[i])) return false;
      }
      return true;
    }, min_rows_per_thread<M>());
  }
  std::vector<M> rows_;
};

}  // namespace fitbench::models
