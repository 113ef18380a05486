#pragma once
// Turns a model struct (see model.h for its shape) into the type-erased Model the registry holds:
// an autodiff residual block per row, and the optional data-driven guess and derived quantities.
#include <type_traits>
#include <utility>

#include <ceres/autodiff_cost_function.h>

#include "fitbench/models/model.h"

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
}  // namespace detail

// M must declare `static constexpr int kNumParameters` equal to spec().parameters.size().
template <typename M>
Model make_model() {
  Model model;
  model.spec = M::spec();
  model.make_cost = [](const Observations& data, std::size_t i) -> ceres::CostFunction* {
    return new ceres::AutoDiffCostFunction<M, 1, M::kNumParameters>(new M(M::observation(data, i)));
  };
  if constexpr (detail::has_initial_guess<M>::value) {
    model.initial_guess = [](const Observations& data) { return M::initial_guess(data); };
  }
  if constexpr (detail::has_derived<M>::value) {
    model.derived = [](const std::vector<double>& p, const Observations& data) {
      return M::derived(p, data);
    };
  }
  if constexpr (detail::has_canonicalize<M>::value) {
    model.canonicalize = [](std::vector<double>& p) { M::canonicalize(p); };
  }
  return model;
}

}  // namespace fitbench::models
