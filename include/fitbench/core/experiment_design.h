#pragma once
// Which experiment would identify what a fit leaves free: candidate experiments ranked by a
// D-optimal criterion at the current estimate (issue 15, item 4). A fit whose identifiability
// analysis (core/identifiability.h) has a free direction, a parameter it does not identify, or a
// scaled parameter whose 95% half-width exceeds kWeakHalfWidth gets them (core::fit, when
// FitOptions::diagnose_and_derive and rank_experiments; attach_experiments below): Identifiability::experiments, the JSON's
// identifiability.experiments, and the report's "measure X at Y to identify Z" lines.
//
// Candidates: the model's own (models::Model::candidate_experiments(data): its other channels and
// operating points) when it has them; otherwise generic ones, from the dataset:
//   repeats   per group of rows (rows that share every variable but the first input: a channel of a
//             multi-output model, an experiment of a joint fit), the group's measurements again at its
//             own inputs;
//   grid      for a model whose rows are independent (models::Model::rows_independent), per group,
//             kGridCandidates values of the first input over its observed range [a, b] widened ×2 at
//             both ends without changing sign (a → a/2 if a > 0, else 2a; b → 2b if b > 0, else b/2),
//             spaced logarithmically when that range is positive and spans a factor 10 or more, linearly
//             otherwise; each candidate measures the group at one value as many times as the group has
//             rows, so that every generic candidate costs one repeat's measurements. The other variables
//             of a row are those of the group.
// Each candidate row's residual Jacobian comes from models::Model::predict(rows, p, &jacobian) at the
// fit's values (∂prediction/∂p, divided by the prediction on a logarithmic channel, whose residual is
// ln prediction − ln observation), weighted by the row's sigma σ_r: CandidateExperiment::sigma (SI of
// its channel; divided by |prediction| on a logarithmic channel), else that of the dataset row of the
// same group nearest in the first input when the dataset is weighted, else the dataset's output sigma,
// else σ̂ — each candidate's measurements taken as independent. Its information is added to the fit's:
// the square root [R; σ̂ J_c / σ_r] is reduced by QR and the analysis run again, so that the scaled
// information F̃ = BᵀB/σ̂² after the elimination of the parameters without a natural size is compared
// before and after, by
//     gain = log det(F̃' + λI) − log det(F̃ + λI),   λ = q²,
// λ the information of a combination at the identification threshold (h = 1): a prior precision that
// keeps a rank-deficient F̃ finite and makes a direction already known far beyond the threshold gain
// little. Reported per candidate: `identifies` (parameters identified after and not before), the
// identified combinations and parameters before and after, and the worst scaled half-width before and
// after. Ranked by gain (ties by name); the best kReportedExperiments are kept. Candidates whose
// prediction or Jacobian is not finite are skipped. Deterministic: the same fit gives the same list.
#include <cstddef>
#include <vector>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/models/model.h"

namespace fitbench::core {

inline constexpr std::size_t kGridCandidates = 9;
inline constexpr std::size_t kReportedExperiments = 3;

// The generic candidates of `dataset` (see above).
std::vector<models::CandidateExperiment> generic_candidates(const models::Model& model, const Dataset& dataset);

// The candidates ranked for `fit` (a fit of `model` to `dataset` with an identifiability analysis that
// kept its input: Identifiability::root non-empty), best first, at most `keep`. Empty when the fit has
// no analysis.
std::vector<RankedExperiment> rank_experiments(const models::Model& model, const Dataset& dataset, const FitResult& fit,
                                               std::size_t keep = kReportedExperiments);

// Ranks the candidates into fit.identifiability->experiments (experiments_ranked) when `fit` converged and
// its analysis has free or weak directions and has not ranked yet; what core::fit does when
// FitOptions::diagnose_and_derive and rank_experiments allow, and what the global stage and refine do
// for the fits they report.
void attach_experiments(const models::Model& model, const Dataset& dataset, FitResult& fit);

}  // namespace fitbench::core
