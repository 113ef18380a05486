#pragma once
// Turns a model struct (see model.h for its shape) into the type-erased Model the registry holds:
// an autodiff residual block per row, and the optional data-driven guess and derived quantities.
#include <type_traits>
#include <utility>

#include <ceres/autodiff_cost_function.h>
#include <ceres/cost_function.h>
#include <ceres/jet.h>

#include "fitbench/models/model.h"
#include "fitbench/models/residual_rows.h"
#include "fitbench/models/row_threads.h"

namespace fitbench::models {

namespace detail {
template <typename M, typename = void>
struct has_initial_guess : std::false_type {};
template <typename M>
struct has_initial_guess<M, std::void_t<decltype(M::initial_guess(std::declval<const Observations&>()))>>
    : std::true_type {};

template <typename M, typename = void>
struct has_derived : std::false_type {};
template <typename M>
struct has_derived<M, std::void_t<decltype(M::derived(std::declval<const std::vector<double>&>(),
                                                      std::declval<const Observations&>()))>>
    : std::true_type {};
template <typename M, typename = void>
struct has_canonicalize : std::false_type {};
template <typename M>
struct has_canonicalize<M, std::void_t<decltype(M::canonicalize(std::declval<std::vector<double>&>()))>>
    : std::true_type {};
template <typename M, typename = void>
struct has_candidate_experiments : std::false_type {};
template <typename M>
struct has_candidate_experiments<
    M, std::void_t<decltype(M::candidate_experiments(std::declval<const Observations&>()))>> : std::true_type {};
template <typename M, typename = void>
struct has_residual_and_jacobian : std::false_type {};
template <typename M>
struct has_residual_and_jacobian<M, std::void_t<decltype(std::declval<const M&>().residual_and_jacobian(
                                         std::declval<const double*>(), std::declval<double*>(), std::declval<double*>()))>>
    : std::true_type {};
template <typename M, typename = void>
struct has_evaluate_rows : std::false_type {};
template <typename M>
struct has_evaluate_rows<M, std::void_t<decltype(M::evaluate_rows(std::declval<const std::vector<M>&>(),
                                                                  std::declval<const double*>(), std::declval<double*>(),
                                                                  std::declval<double*>()))>> : std::true_type {};
}  // namespace detail

// All rows of a dataset as ONE residual block: residual i is row i's functor, its Jacobian row
// comes from the same functor evaluated with ceres::Jet (forward-mode autodiff, as
// AutoDiffCostFunction does per row), or from the model's residual_and_jacobian where it has one
// (model.h). One block instead of one per row saves Ceres' per-block
// bookkeeping and memory: the rows are stored once, as the model's own observation structs.
template <typename M>
class BatchCost final : public ceres::CostFunction {
 public:
  explicit BatchCost(const Observations& data) {
    rows_.reserve(data.size());
    for (std::size_t i = 0; i < data.size(); ++i) rows_.push_back(M::observation(data, i));
    set_num_residuals(static_cast<int>(rows_.size()));
    mutable_parameter_block_sizes()->push_back(M::kNumParameters);
  }

  // Rows are split over models::row_threads() threads (row_threads.h): each row's values are the
  // same whatever the split.
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    constexpr int P = M::kNumParameters;
    const double* p = parameters[0];
    if constexpr (detail::has_evaluate_rows<M>::value) {  // the model evaluates its rows together
      return M::evaluate_rows(rows_, p, residuals, jacobians == nullptr ? nullptr : jacobians[0]);
    }
    if (jacobians == nullptr || jacobians[0] == nullptr) {
      return for_row_chunks(rows_.size(), [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
          if (!rows_[i](p, &residuals[i])) return false;
        }
        return true;
      }, min_rows_per_thread<M>());
    }
    double* J = jacobians[0];  // row-major: num_residuals × P
    if constexpr (detail::has_residual_and_jacobian<M>::value) {  // the model's closed-form row
      return for_row_chunks(rows_.size(), [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
          if (!rows_[i].residual_and_jacobian(p, &residuals[i], &J[i * P])) return false;
        }
        return true;
      }, min_rows_per_thread<M>());
    }
    using Jet = ceres::Jet<double, P>;
    return for_row_chunks(rows_.size(), [&](std::size_t begin, std::size_t end) {
      Jet q[P];
      for (int k = 0; k < P; ++k) q[k] = Jet(p[k], k);
      for (std::size_t i = begin; i < end; ++i) {
        Jet r;
        if (!rows_[i](q, &r)) return false;
        residuals[i] = r.a;
        for (int k = 0; k < P; ++k) J[i * P + k] = r.v[k];
      }
      return true;
    }, min_rows_per_thread<M>());
  }

 private:
  std::vector<M> rows_;
};

// M must declare `static constexpr int kNumParameters` equal to spec().parameters.size().
template <typename M>
Model make_model() {
  Model model;
  model.spec = M::spec();
  model.make_cost = [](const Observations& data, std::size_t i) -> ceres::CostFunction* {
    return new ceres::AutoDiffCostFunction<M, 1, M::kNumParameters>(new M(M::observation(data, i)));
  };
  model.make_batch_cost = [](const Observations& data) -> ceres::CostFunction* { return new BatchCost<M>(data); };
  model.closed_form_jacobian = detail::has_residual_and_jacobian<M>::value;
  model.rows_independent = true;
  model.make_rows = [](const Observations& data) -> std::unique_ptr<ResidualRows> {
    return std::make_unique<ModelRows<M>>(data);
  };
  if constexpr (detail::has_initial_guess<M>::value) {
    model.initial_guess = [](const Observations& data) { return M::initial_guess(data); };
  }
  if constexpr (detail::has_derived<M>::value) {
    model.derived = [](const std::vector<double>& p, const Observations& data) {
      return M::derived(p, data);
    };
  }
  if constexpr (detail::has_candidate_experiments<M>::value) {
    model.candidate_experiments = [](const Observations& data) { return M::candidate_experiments(data); };
  }
  if constexpr (detail::has_canonicalize<M>::value) {
    model.canonicalize = [](std::vector<double>& p) { M::canonicalize(p); };
  }
  return model;
}

}  // namespace fitbench::models
