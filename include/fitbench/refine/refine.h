#pragma once
// Closing the loop: fit the model, look for structure left in the residual, trace it to a physical
// effect the model lacks (effect.h), add the effect, and report the error before and after — or say
// that the residual is noise, or that no known effect explains what is left.
//
// The loop (refine()), one ROUND per effect added, at most options.max_effects rounds:
//  1. Score (Lagrange-multiplier) test of every candidate not yet added, from the current fit alone:
//     J = ∂r/∂θ of the extended model at θ = (current fit, effect at its null), r the current residual,
//     σ² the card's sigma² or else SSR/(n − k). With Z the effect columns of J made orthogonal to the
//     current model's free columns,
//         LM = (Zᵀr)ᵀ (ZᵀZ)⁺ (Zᵀr) / σ²   ~ χ²(q) under the null, q = effect parameters.
//     A single effect parameter whose null value is at a bound is tested one-sided (the one-step
//     estimate −(ZᵀZ)⁻¹Zᵀr must point into the allowed side; p is half the χ²(1) tail, 1 otherwise).
//     Where effect directions vanish identically at the null (a second mode's damping, frequency and
//     phase at zero amplitude: "nuisance" parameters, which must have finite bounds), the test is the
//     supremum of LM over a grid of nuisance values (score_grid_points per nuisance parameter, evenly
//     spaced between its bounds) with a Bonferroni p-value (p × grid size; conservative, Davies'
//     problem). Where the Jacobian is not finite at the null, the score is undefined and the candidate
//     is fitted directly (method "fallback: fitted"), its LR statistic ranking it instead.
//  2. Candidates are ranked by score p-value. The best-ranked ones with p < screen_alpha (at most
//     max_fitted; fallback candidates always) are fitted for real: from the current values with the
//     effect at the one-step estimate of the score test (clipped into its bounds). Multimodal effects
//     (EffectSpec::multimodal) get a global stage first: local fits from the best distinct grid points of
//     the score statistic (up to global_starts), the lowest cost kept.
//  3. A fitted candidate is ACCEPTED only when all of these hold (each failure is its `reason`):
//       - its fit converged;
//       - likelihood ratio LR = χ²_current − χ²_extended (sigma known) or n ln(SSR_current/SSR_extended)
//         has p < alpha / m, m the number of candidates tried in the round (Bonferroni); p from χ²(q),
//         one-sided halved as above, and for nuisance effects multiplied by the grid size as above;
//       - AICc and BIC both fall;
//       - the held-out RMSE falls: K-fold cross-validation (K = min(folds, n)), contiguous blocks of
//         time for time series (neighbouring samples do not leak), rows dealt round-robin in input order
//         otherwise; every fold fit starts from the full-data fit;
//       - it explains at least min_explained of the EXCESS residual, (SSR_current − SSR_extended) /
//         (SSR_current − (n − k) σ_n²), σ_n the card's sigma or the noise level estimated below
//         (white noise only; see "Noise models"). An effect that is significant but leaves most of the
//         structure is a surrogate for something else, not the explanation (notes/models.md §7).
//     Of the accepted candidates, the one with the lowest BIC is added. The round ends the loop when
//     none is accepted, or when the residual is white afterwards.
//  Candidates are screened even when the residual already looks white: the score tests are targeted
//  and far more powerful than the omnibus whiteness tests on short records (12 points of a drag curve).
//
// Noise models (core/noise.h). A record's noise need not be white: a sensor's is often coloured, and
// a structure in a lab is shaken by its surroundings. When the card has no `noise` block and the
// model is a time series with one sigma for every row, every round whose current residual is not
// white also fits the NOISE CANDIDATES, against the current model under white noise:
//   - "noise AR(p)": AR(p) noise, p chosen by BIC over 1..max_noise_order, the coefficients fitted
//     with the model (prediction error); LR = n ln(SSR_white/SSR_innovations) ~ χ²(p), Bonferroni
//     over the orders;
//   - "noise ambient forcing" (models with zeta and omega: decay and decay with effects): the
//     oscillator shaken by white force noise plus white measurement noise, the exact likelihood of its
//     Kalman-filter innovations (core/ambient.h); its null (intensity 0) is on the boundary, so p is
//     half the χ²(1) tail (the ½χ²₀ + ½χ²₁ mixture).
//   Both likelihoods estimate the variance (the card's sigma is the marginal std. dev. of the noise);
//   a noise candidate is accepted like an effect (LR p < alpha, AICc and BIC fall, the held-out
//   ONE-STEP prediction error falls: the model alone against the model plus the noise model's
//   prediction from the past), and the accepted candidate with the largest BIC fall (effects and
//   noise models alike) is added: a deterministic effect the data carry beats the noise model that
//   would imitate it, because the noise model must then absorb structure it cannot predict. A noise
//   model adopted does not count against max_effects; later rounds run under it: score tests,
//   LR, AICc/BIC and held-out errors on the innovations, every candidate fitted with the noise
//   parameters refitted. The excess-share test (min_explained) then does not apply: the innovations
//   are already at the noise, and the effect has been compared with the noise model directly.
//   A card's `noise` block fixes the noise model instead (an order chosen by BIC stays that order).
// Noise level for the excess test without a card sigma: for a sampled record the innovation variance
// of a least-squares AR fit (order by BIC up to 8) of the residual — narrow-band structure, being
// predictable from the past, is not counted as noise — otherwise the difference-based estimate
// (diagnostics::difference_noise_sigma); RefineResult::noise_level says which.
//
// Verdict: "white" (no effect added, the residual — or the innovations of the adopted noise model — is white), "explained" (effects added and
// the final residual is white), "unexplained" (structure remains: verdict_detail says what, and what
// the candidates could not do). An effect is never added to make structure look explained.
//
// Errors: bad data or configuration are fitbench::InputError before anything runs (as for fit);
// solver outcomes are statuses in the fits, never exceptions.
#include <cstddef>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/core/noise.h"
#include "fitbench/core/parameter_table.h"
#include "fitbench/models/effect.h"
#include "fitbench/models/model.h"

namespace fitbench::refine {

struct RefineOptions {
  // The candidate effects; empty: every registered effect of the model (models::Registry).
  std::vector<const models::Effect*> candidates;
  std::size_t max_effects = 3;
  double alpha = 0.01;             // family level of the acceptance test in one round
  double screen_alpha = 0.05;      // score p-value below which a candidate is fitted
  std::size_t max_fitted = 3;      // candidates fitted per round at most (best-ranked first)
  double min_explained = 0.5;      // share of the excess residual an accepted effect must remove
  std::size_t folds = 5;           // cross-validation folds
  std::size_t score_grid_points = 16;  // grid points per nuisance parameter of the score test
  std::size_t global_starts = 6;   // local fits of the global stage of a multimodal effect
  // Step 0 (time series with one sigma per row and no `noise` block in the card): try AR noise,
  // order by BIC up to max_noise_order, against white noise.
  bool noise_models = true;
  std::size_t max_noise_order = 8;
  core::FitOptions fit;            // every local fit (baseline, candidates, folds)
  std::ostream* progress = nullptr;  // one line per step when set (the CLI: stderr unless -q)
  nlohmann::json to_json() const;
};

struct ScoreTest {
  std::string method;          // "score", "sup-score over a <g>-point grid of <names>", "fallback: fitted"
  double statistic = 0.0;      // LM (or, for the fallback, the fitted LR)
  std::size_t dof = 0;
  double p_value = 1.0;
  std::vector<double> start;   // effect parameters to start the fit from (one-step estimate, best grid point)
};

struct Candidate {
  std::string effect;          // the effect's name, or "noise AR(p)" for the noise model's candidate
  bool noise_model = false;    // the noise model's candidate (see the header comment)
  std::size_t round = 1;
  ScoreTest score;
  bool fitted = false;
  // Present when fitted:
  std::optional<double> lr_statistic, lr_p_value, delta_aicc, delta_bic, heldout_rmse, heldout_rmse_current,
      explained_fraction, rmse;
  std::optional<core::FitResult> fit;  // the extended model's fit (not in the JSON: its values are)
  std::vector<double> parameters;      // the effect's fitted parameters (SI), when fitted
  bool accepted = false;   // passed every test of the round
  bool added = false;      // accepted and chosen (lowest BIC) in its round
  std::string reason;      // why accepted, or which test it failed (with the numbers)
};

struct ErrorSummary {
  double rmse = 0.0, max_abs_error = 0.0, r2 = 0.0, aicc = 0.0, bic = 0.0;
  double heldout_rmse = 0.0;  // K-fold cross-validation as in the acceptance test
  double runs_p = 1.0, ljung_box_p = 1.0, spectral_peak_p = 1.0;  // NaN where not applicable
  bool white = true;
  std::string diagnosis;      // the residual diagnostics' one-line verdict
  std::vector<double> autocorrelation;  // residual autocorrelation at lags 0, 1, ... (input order)
};

// A base parameter before (baseline fit) and after (final fit): how much the missing effect biased it.
struct BiasEntry {
  std::string name, unit;
  double before = 0.0, after = 0.0;
  std::optional<double> before_low, before_high, after_low, after_high;  // 95% intervals
  std::optional<double> shift_in_stderr;  // (before − after) / stderr(after)
};

struct RefineResult {
  std::string model;                       // the base model
  core::FitResult baseline, final_fit;     // final_fit == baseline when nothing was added
  models::Model final_model;               // the base model composed with effects_added
  std::vector<std::string> effects_added;  // in order
  std::vector<Candidate> candidates;       // every candidate of every round, in ranking order per round
  ErrorSummary before, after;
  std::vector<BiasEntry> bias;             // base parameters, in model order
  core::NoiseModel noise;                  // the noise model the verdict rests on (white unless step 0 or the card chose one)
  std::string noise_level;                 // which noise level the excess test used, in words
  std::string verdict;                     // "white", "explained" or "unexplained"
  std::string verdict_detail;              // one or two sentences
  RefineOptions options;
  nlohmann::json provenance = nlohmann::json::object();

  // {model, verdict, verdict_detail, effects_added, before, after, bias, candidates, baseline, final,
  //  settings, provenance}; baseline and final are FitResult::to_json() objects.
  nlohmann::json to_json() const;
  // Plain-text summary for the terminal.
  std::string report() const;
};

// Runs the loop on `dataset` for base model `model` starting from `table` (make_parameter_table).
RefineResult refine(const models::Model& model, const core::Dataset& dataset, const core::ParameterTable& table,
                    const RefineOptions& options = {});

// The fold (0..K−1) of every row for K-fold cross-validation, K = min(max(folds, 2), n): for time
// series contiguous blocks of time (rows ordered by the input, K nearly equal blocks), otherwise rows
// dealt round-robin in input order, so every fold spans the whole input range.
std::vector<std::size_t> cv_folds(const models::Model& model, const models::Observations& data, std::size_t folds);

// K-fold held-out RMSE of `model` on `dataset` (the cross-validation of the acceptance test):
// every fold is fitted from `table`'s values with the rows of the other folds; NaN when a fold fit fails
// or a fold would leave fewer rows than free parameters.
double heldout_rmse(const models::Model& model, const core::Dataset& dataset, const core::ParameterTable& table,
                    std::size_t folds, const core::FitOptions& options);

// The parameter table of `base` extended by `effects`: the base rows of `base_table` (values, bounds,
// fixed flags as they are) followed by each effect's parameters at their null values and spec bounds.
core::ParameterTable extend_table(const core::ParameterTable& base_table, const std::vector<const models::Effect*>& effects,
                                  const models::Observations& data);

}  // namespace fitbench::refine
