#pragma once
// Simulated data know the parameters they were generated with. This checks a fit against them the
// way its report makes claims: whether the 95 % intervals of what the data identify cover the truth.
//   - An identified parameter (FitResult::ParameterEstimate::identified, ci95 present): its ci95
//     contains the true value.
//   - An identified combination (core/identifiability.h): c_i = Σ_k v_ik φ_k is the linearisation, at
//     the optimum θ̂, of a quantity the data determine. Where the data leave directions free, the
//     parameters that predict the data as the truth does form a curved valley, and the truth itself
//     may lie far along it from θ̂, where the linearisation at θ̂ says nothing (its linear value at
//     the truth can be far outside the interval although the truth predicts the data perfectly). So
//     the combination's true value is taken through the predictions, which is what the data measure:
//       c_i(truth) = c_i(θ̂) + v_iᵀ B⁺ W^½ (f(θ_true) − f(θ̂)) = c_i(θ̂) + v_iᵀ Bᵀ W^½ Δf / s_i²,
//     B = W^½ J D the scaled weighted Jacobian at θ̂ with the eliminated parameters' span projected
//     out (the analysis' own B), Δf the difference of the rows' residuals at the truth and at θ̂
//     (prediction − observation, or the log ratio on a logarithmic channel). At an interior optimum
//     c_i(truth) − c_i(θ̂) = −u_iᵀ W^½ ε / s_i to first order in the noise ε, so it is inside ±h_i in
//     95 % of experiments wherever the truth lies along the valley. A parameter at a bound breaks the
//     interior condition, and its combinations can miss (the fit warns about such a parameter).
//     Covered when |c_i(truth) − c_i(θ̂)| ≤ h_i, the 95 % half-width. Combinations are checked only
//     when a scaled parameter is not identified; otherwise the parameters' own intervals say it all. A fit under a noise model
//     (whose combinations are of the innovations) is not checked for combinations.
// Used by `fitbench run`'s truth column and the swimmer's coverage test over seeds.
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/models/model.h"

namespace fitbench::core {

struct TruthCheck {
  std::size_t parameters_checked = 0, combinations_checked = 0;  // identified ones with an interval
  std::vector<std::string> parameters_missed;
  std::vector<std::size_t> combinations_missed;  // 1-based positions in identifiability.combinations
  // Each combination checked: c_i(truth) − c_i(θ̂) in its half-widths h_i, and the part of it that is
  // −v_iᵀ Bᵀ W^½ r(θ̂) / (s_i² h_i), the fit's own scaled gradient: zero at an interior optimum, so
  // non-zero only through parameters at bounds (or a polish that stopped short). The rest,
  // v_iᵀ Bᵀ W^½ r(truth) / (s_i² h_i) = −u_iᵀ W^½ ε / (s_i h_i), is the noise's, within ±1 in 95 %.
  struct Shift {
    std::size_t combination = 0;  // 1-based, as in combinations_missed
    double half_widths = 0.0, from_gradient = 0.0;
  };
  std::vector<Shift> shifts;
  bool covered() const { return parameters_missed.empty() && combinations_missed.empty(); }
  // "covered", or "MISSED c_d,combination 2 (1.31 h)": a missed combination with its distance in
  // half-widths, and, when the gradient's part is at least 0.1 h, "(1.31 h, 1.2 h of it the gradient's)".
  std::string verdict() const;
};

// `truth`: name → SI value of the free parameters the data were generated with (the fixed ones hold
// the fit's values); `fitted` a fit of `model` to `dataset`. A free parameter missing from `truth`,
// or a fit with no identifiability analysis, is not checked (counts stay 0). Truth values where the
// model cannot be evaluated on these rows count as missing every identified combination.
TruthCheck check_truth(const models::Model& model, const Dataset& dataset, const FitResult& fitted,
                       const std::map<std::string, double>& truth);

}  // namespace fitbench::core
