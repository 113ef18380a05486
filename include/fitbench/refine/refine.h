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
//       - the held-out RMSE falls: K-fold cross-validation (K = min(folds, n)), for time series
//         blocks of consecutive samples dealt round-robin to the folds (cv_folds), rows dealt
//         round-robin in input order otherwise; every fold fit starts from the full-data fit;
//       - it explains at least min_explained of the EXCESS residual, (SSR_current − SSR_extended) /
//         (SSR_current − (n − k) σ_n²), σ_n the card's sigma or the noise level estimated below
//         (white noise only; see "Noise models"). An effect that is significant but leaves most of the
//         structure is a surrogate for something else, not the explanation (notes/models.md §7).
//       - no ATTRIBUTION GUARD stops it (checked once the tests above pass; each is a `guard: ...` in
//         its reason, the first in Candidate::guard): no free parameter of the extended fit ends at
//         a bound (angles whose bounds are one turn, ParameterSpec::periodic, excepted); no base
//         parameter that is a level of the output (ParameterSpec::output_level: decay's offset)
//         leaves the range of the data; and the effect's own physical limit holds (Effect::
//         implausible: a Coulomb dead band smaller than the response amplitude; a second mode no
//         larger than the first and not decaying within two of its own periods). A change of
//         window (see "Where the free decay begins") or of noise model that explains the same
//         excess competes as described there and under "Noise models".
//     A BETTER OPTIMUM OF THE CURRENT MODEL. The LR, AICc and BIC compare the extended fit with the
//     current fit, which is only a local optimum: an extended fit that moves the current model's own
//     parameters into a lower basin (a Coulomb dead band that the round before fitted too narrow)
//     gains from the move, not from the effect. So a candidate that passes those three tests also
//     has the current model refitted alone, started from the extended fit's values of its
//     parameters; when that lowers the current cost (−2 ln L: χ² with a known sigma, n ln SSR
//     otherwise) by more than kBetterOptimumGain, the LR test is repeated against it, the candidate
//     fails when it no longer passes, and once the round's candidates are fitted the round is run
//     again from the lowest such optimum (every candidate listed, its reason saying so; at most
//     kMaxOptimumRestarts times in a refine, each restart lowering the cost).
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
//   EFFECTS A NOISE MODEL EXPLAINS. An effect can beat a noise model in its round (a quadratic damping
//   that follows the random swings of an oscillator shaken by its surroundings, on a short record) and
//   the noise model be adopted a round later. So when a noise model is adopted, every effect added
//   before it is tested again under it: the current model without the effect is refitted (under the
//   adopted noise model, from the current values) and the effect is kept only when it still passes
//   the tests that added it, LR p < alpha / (effects tested) and a BIC that falls with it. The
//   weakest failing effect is removed, the rest tested again, until every remaining one passes; a
//   removed effect is listed with removed_in_round and may be added again by a later round.
// Noise level for the excess test without a card sigma: for a sampled record the innovation variance
// of a least-squares AR fit (order by BIC up to 8) of the residual — narrow-band structure, being
// predictable from the past, is not counted as noise — otherwise the difference-based estimate
// (diagnostics::difference_noise_sigma); RefineResult::noise_level says which.
//
// Where the free decay begins (oscillator models: those with zeta and omega, decay and decay with
// effects; once, before the first round). A record need not be a free decay from its first sample:
// the experimenter's push may still be in its first seconds. With L the half damped period of the
// baseline fit (for zeta >= 1 its slow time constant) in samples, K = floor(n/2 / L) candidate
// starts s_k = k L (k = 1..K; the free decay keeps at least half of the record) are each fitted,
// the model alone on rows s_k.. n−1, and SEGMENT k, the L rows before s_k, is tested on how well
// that fit predicts it (a Chow-type predictive test): with r the residual of the fit from s_k
// extrapolated back, a_j, σ_e the least-squares AR fit (order by BIC up to 8) of its residual on
// the window, and e_i = r_i − Σ a_j r_(i+j) the BACKWARD innovations (a stationary Gaussian AR
// process reversed in time has the same coefficients, so the segment is predicted from the window
// and never from the rows before it),
//     S_k = ẽ_sᵀ (I + G_s (G_wᵀ G_w)⁻¹ G_sᵀ)⁻¹ ẽ_s / σ_e²  ~ χ²(L)   if the free decay holds on segment k
// (Chow's predictive test: ẽ_s the segment's backward innovations, G the free columns of the
// Jacobian filtered alike, s the segment's rows and w the window's: the noise plus the window fit's
// own uncertainty carried back). A segment fails when P(χ²(L) > S_k) < alpha / K (Bonferroni). The
// free decay begins at s_k*, k* the last segment of the FIRST run of failing segments, a run that
// bridges single passing segments and ends at two passing segments in a row (0: no segment fails, a
// free decay from the first sample; a failure after the run is not a start and is only listed).
// Only the test of the last driven segment uses a fit of the free decay alone: a push from rest is
// small in its first half periods, and the fits from inside the push predict them well enough, so
// the run need not begin at segment 1; but a run that begins after two or more passing segments is
// a start only when the envelope grows (below), otherwise the record is a free decay from its first
// sample whose later failures are left to the effects and noise models. Failing prediction alone is not enough: an effect the model lacks (quadratic damping, a
// second mode) also makes the early rows unpredictable from the late ones, and a poorly determined
// extrapolation (the fast rate of an overdamped release) can fail it too. A start is claimed only
// when the whole-record fit is also worse on the window than the window's own fit: with ẽ the
// backward innovations on the window, D = (Σ ẽ²(whole-record fit) − Σ ẽ²(window fit)) / σ_e²
// ~ χ²(free parameters) (Chow's stability test) must have p < alpha. With P_i the largest
// |y − offset| in each of the segments 1..k*+1 (the excluded ones and the first of the window), the
// envelope GROWS when G = max_i (P_i − min_(j<i) P_j) exceeds z √2 σ_m, σ_m the window fit's rms
// residual and z the standard normal quantile at 1 − alpha/(k*+1): energy was put in, which no
// passive effect in the library can do, and the window is adopted at once. Without growth, the
// misfit of the window fit before the start is first asked whether it is the model's own
// oscillation: per excluded segment it is projected (least squares, row weights) onto v, v̇, τ v and
// τ v̇, v the window fit's prediction minus its offset, v̇ its central difference and τ the time
// within the segment (centred, in segment lengths): a change of amplitude and phase and their drift
// over the half period. With E the misfit's sum of squares over the excluded rows, C the part the
// projections capture and s² the window fit's mean squared weighted residual on the window, the
// OSCILLATION SHARE is (C − 4 k* s²) / (E − k* L s²) (excess over the noise, clamped to [0, 1]). At
// kOscillationShare or more the record is a free decay whose oscillation departs from the model's (a
// frequency or damping that changes along the record: an amplitude-dependent stiffness, say): no
// start is claimed (FreeDecayCheck::departs), and when no effect is added the verdict is
// "unexplained", whatever noise model is adopted, since a stationary noise model is not the
// explanation of a departure located at the start. Otherwise (a burst at the start that the
// oscillator cannot carry, say) the effects of round 1 are tried on the whole record first; the window is
// adopted only when none of them is accepted and none fits the whole record better than dropping
// the start does: dropping is scored as one free value per excluded row, ΔBIC = n ln(SSR_window /
// SSR_whole) + m ln n (χ² difference with a known sigma), against each fitted effect's ΔBIC (no
// guard against it). Round 1 then runs again on the window (a noise model is stationary and is
// never allowed to absorb a start). An adopted window drops rows 0..s_k*−1
// for every later step (effects, noise models, the final fit), is listed in the JSON and the
// report (free_decay: excluded range, segment tests, envelope, rmse of the whole-record fit and of
// the window fit on the same window), and the verdict says so. Nothing is dropped otherwise; the
// check's outcome is reported either way. The parameters of the window fit keep t = 0 as their
// time origin (x0 and v0 are the free decay extrapolated back to the first sample). Off with
// options.free_decay_check = false or the card's "refine": {"free_decay_check": false}. Other
// time-series models (tail-angle sine fits: steady oscillations) do not get the check: a growing
// envelope is not a violation of their physics.
//
// A baseline fit that ends at a bound, or with two parameters correlated at |r| >= 0.999, is said
// first in the verdict's detail (RefineResult::baseline_warning), whatever follows.
//
// Verdict: "white" (no effect added, the residual — or the innovations of the adopted noise model — is white), "explained" (effects added and
// the final residual is white), "unexplained" (structure remains: verdict_detail says what, and what
// the candidates could not do). An effect is never added to make structure look explained.
//
// Errors: bad data or configuration are fitbench::InputError before anything runs (as for fit);
// solver outcomes are statuses in the fits, never exceptions.
#include <cstddef>
#include <iosfwd>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/core/noise.h"
#include "fitbench/core/parameter_table.h"
#include "fitbench/io/card.h"
#include "fitbench/io/table.h"
#include "fitbench/models/effect.h"
#include "fitbench/models/model.h"

namespace fitbench::refine {

// A refit of the current model that lowers its −2 ln L by more than this has found another optimum
// (the same optimum reached twice agrees to far better; a change this small moves no test's p).
inline constexpr double kBetterOptimumGain = 1e-3;
// Restarts of a round from a better optimum of the current model, at most, in one refine.
inline constexpr std::size_t kMaxOptimumRestarts = 3;
// A start without growth of the envelope is not claimed when at least this share of the misfit
// before it is the model's own oscillation with another amplitude or phase: the majority of what
// the later free decay cannot predict is then the oscillation itself (see "Where the free decay
// begins").
inline constexpr double kOscillationShare = 0.5;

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
  // Where the free decay begins (see the header comment); the card's "refine" block can turn it off.
  bool free_decay_check = true;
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
  std::string guard;       // the first attribution guard that stopped it ("" when none did)
  // The current model alone refitted from this fit's values, when that lowers the current model's
  // own cost by more than kBetterOptimumGain: the current fit was a local optimum (see "A better
  // optimum of the current model" above). Not in the JSON; the reason says so.
  std::optional<core::FitResult> current_refit;
  // An effect added in its round and removed in a later one, when a noise model adopted then
  // explains what it carried (see "Effects a noise model explains"); JSON removed_in_round.
  std::optional<std::size_t> removed_in_round;
};

// One segment of the free-decay check: the rows [t_start, t_end] (first and last sample), tested on
// how well the fit from the next segment on predicts them.
struct FreeDecaySegment {
  double t_start = 0.0, t_end = 0.0;  // s
  std::size_t samples = 0;
  double statistic = 0.0;             // S_k, χ²(samples) under the free decay
  double p_value = 1.0;
  double peak = 0.0;                  // largest |y − offset| in the segment, output unit (SI)
  bool failed = false;                // p < alpha / K
  bool fit_failed = false;            // the fit from the next segment on did not converge
};

struct FreeDecayCheck {
  bool checked = false;
  std::string skipped;                // why it was not run (when !checked)
  double half_period_s = 0.0;         // segment length L in seconds (half damped period or slow time constant)
  std::size_t segment_samples = 0;    // L
  double level = 0.0;                 // alpha / K
  std::vector<FreeDecaySegment> segments;  // segment k = 1..K, in time order
  std::size_t leading_failures = 0;   // k*: the last failing segment of the first run of failures (0: none)
  bool grows = false;                 // the envelope grows in segments 1..k*+1 (G > threshold)
  // Parameter stability on the window: D ~ χ²(free parameters) and its p (NaN / 1 when not computed).
  double stability_statistic = std::numeric_limits<double>::quiet_NaN(), stability_p = 1.0;
  // BIC change of dropping the start, one free value per excluded row, against the whole-record fit.
  double window_delta_bic = std::numeric_limits<double>::quiet_NaN();
  double envelope_growth = 0.0, growth_threshold = 0.0;  // G and z √2 σ_m, output unit (SI)
  // Without growth: the share of the excess misfit before the start that is the model's own
  // oscillation with another amplitude or phase (NaN when not computed; see above).
  double oscillation_share = std::numeric_limits<double>::quiet_NaN();
  // The model's oscillation departs from the record before departs_until_s (share >= kOscillationShare):
  // no start is claimed, and without an effect that carries it the verdict is "unexplained".
  bool departs = false;
  double departs_until_s = 0.0;       // last sample of the half periods the later free decay does not predict
  bool adopted = false;
  double start_s = 0.0;               // first sample of the free decay (adopted: of the window)
  std::size_t rows_excluded = 0;
  double excluded_from_s = 0.0, excluded_to_s = 0.0;  // first and last excluded sample
  // On the window: the whole-record fit's rmse and the window fit's (output unit, SI).
  std::optional<double> rmse_window_before, rmse_window_after;
  std::string reason;                 // the outcome in a sentence, with its numbers
  nlohmann::json to_json() const;
};

struct ErrorSummary {
  double rmse = 0.0, max_abs_error = 0.0, r2 = 0.0, aicc = 0.0, bic = 0.0;
  // K-fold cross-validation as in the acceptance test; NaN (JSON null) when refine has nothing to judge
  // with it: the model has no candidate effects and no noise model applies (refine then skips the K refits).
  double heldout_rmse = 0.0;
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
  FreeDecayCheck free_decay;               // where the free decay begins (oscillator models)
  // The baseline fit ends at a bound or has a correlation of |r| >= 0.999 between two parameters
  // (in words; "" when neither). It also opens verdict_detail.
  std::string baseline_warning;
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

// refine() with the provenance of `dataset` (core::make_provenance) attached to the result and to its
// baseline and final fits: what `fitbench refine` writes.
RefineResult refine_with_provenance(const models::Model& model, const core::Dataset& dataset,
                                    const core::ParameterTable& table, const RefineOptions& options = {});

// The table refine starts from for `card`: the model's guess with the card's overrides
// (core::make_parameter_table), then, when the card has a "global" block, the best point of that global
// stage (ParameterTable::start_at, initial_source "global"), as `fitbench fit` starts its polish there.
// `progress`: the global stage's progress lines on standard error.
core::ParameterTable refine_start(const io::Card& card, const models::Model& model, core::Dataset& dataset,
                                  const core::FitOptions& options, bool progress);

// One card's refine, as `fitbench refine` and the Python module's fitbench.refine run it: the card's
// model (InputError when unknown), its dataset (from `table` when not null, else the card's data
// file), refine_start(), refine_with_provenance(). Throws InputError for bad input.
RefineResult refine_card(const io::Card& card, const RefineOptions& options = {}, const io::Table* table = nullptr);

// The fold (0..K−1) of every row for K-fold cross-validation, K = min(max(folds, 2), n): for time
// series B = max(K, min(K kCvBlocksPerFold, n / kCvMinBlockSamples)) blocks of consecutive samples
// (rows ordered by the input, B nearly equal blocks) dealt round-robin to the folds, otherwise rows
// dealt round-robin in input order. Every fold then spans the whole input range, so an effect
// confined to part of a record (a second mode that has died out after the first tenth of a
// ring-down) is in every fold's training rows; a time series' held-out rows still come in blocks, not
// single samples between training neighbours. Blocks of at least kCvMinBlockSamples = 4 × the
// largest AR order tried (core::kDefaultMaxArOrder): an AR filter restarts at every gap a removed
// fold leaves (core::record_segments), and its truncated start is then at most a quarter of a block.
inline constexpr std::size_t kCvBlocksPerFold = 10;
inline constexpr std::size_t kCvMinBlockSamples = 4 * core::kDefaultMaxArOrder;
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
