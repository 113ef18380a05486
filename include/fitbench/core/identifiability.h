#pragma once
// Identifiability of a fit at its optimum: which combinations of the free parameters the data
// determine, how well relative to the parameters' own sizes, and which directions they leave free.
// Every fit that did not fail carries it (FitResult::identifiability; the JSON's `identifiability`,
// and `identified` per free parameter). The numerical rule of fit.h (kMinReciprocalCondition,
// FitResult::not_identifiable, the covariance withheld) is unchanged and comes first; this is the
// statistical question asked after it: is what the data say about a parameter worth an interval?
//
// Scaled coordinates φ_k = θ_k / d_k. Each free parameter gets its own size d_k:
//   "relative"  a sign-definite parameter (lower bound ≥ 0, or upper bound ≤ 0) whose value is not 0:
//               d_k = |θ̂_k|, so dφ_k = d ln|θ_k| at the optimum: a relative change. A combination of such
//               parameters, Σ v_k φ_k, is the logarithm of the power law ∏ |θ_k|^{v_k}.
//   "bounds"    any other parameter with both bounds finite: d_k = (upper − lower) / 2 (a phase in
//               [−π, π] has the size π).
//   "none"      a parameter with neither (sign-free with an infinite bound, like an offset, an initial
//               displacement or velocity; or sign-definite and exactly 0 with an infinite bound): it has
//               no natural size. A relative size would call an offset consistent with zero unknown
//               however tightly the data pin it in absolute terms (its interval always contains 0, and
//               is then wider than |θ̂|), and there are no bounds to compare with. It is judged by the
//               numerical rule alone (identified unless FitResult::not_identifiable names it) and is
//               not a coordinate of the scaled analysis: it is estimated alongside, its information
//               eliminated through the Schur complement I_SS − I_SU I_UU⁻¹ I_US (whose inverse is the
//               scaled parameters' block of the full covariance), so an offset that trades off
//               against an amplitude widens the amplitude's error as it should. One the numerical rule
//               names (I_UU singular) is held at its value instead.
// Nuisance parameters (the noise model's coefficients, fitted with the model: core/noise.h) are
// eliminated the same way and not reported.
//
// Information. I = JᵀWJ / σ̂² over the free parameters: J the Jacobian of the residuals, W the card's
// weights, σ̂² = the reduced χ² when the dataset gives no sigma and 1 when it does (the covariance's
// own scale: I⁻¹ is FitResult::covariance). It is held as a square root R (RᵀR = JᵀWJ, the QR factor
// the fit already made), so nothing is squared. After the elimination, B = R_SS D (D = diag(d_k) of
// the scaled parameters S) is the weighted Jacobian of the scaled coordinates; its singular values
// s_1 ≥ … ≥ s_m are `singular_values`, its right singular vectors v_i the combinations
// c_i = Σ_k v_ik φ_k (unit length, the largest coefficient positive), with
//   value     Σ_k v_ik ln|θ̂_k| (relative) + Σ_k v_ik θ̂_k / d_k (bounds), SI
//   stderr    σ̂ / s_i
//   half-width (95 %)  h_i = q σ̂ / s_i, q the quantile of the fit's own ci95 (Student's t with dof
//             degrees of freedom when σ̂ was estimated from the residuals, the normal 1.96 when the
//             card gave the sigma): with the same q the rule below and the printed intervals agree.
// Numerical rank: the number of s_i ≥ kMinReciprocalCondition · s_1 (fit.h's relative threshold);
// the directions below it are numerically null: no standard error, never identified.
//
// The rule (kIdentifiedHalfWidth = 1): a combination is identified when h_i ≤ 1, known to better than
// ±100 % of the parameters' own sizes (for a power law, to within a factor e either way); free
// otherwise. Why 1: it is where the linearised 95 % interval of a relative parameter reaches zero, or
// that of a bounded one spans its bounds: past it the interval says nothing the parameter's sign or
// bounds did not, and the Gaussian approximation behind it no longer describes the cost. A scaled
// parameter is identified when its own marginal half-width h_k = q σ̂ (Σ_{i ≤ rank} v_ik² / s_i²)^½
// (= q · stderr_k / d_k: its ci95's half-width over its size) is ≤ 1, the numerical rule does not
// name it, and its weight on the numerically null directions, Σ_{i > rank} v_ik², is at most
// kNullDirectionWeight² (the numerical rule's own cut). The fit then writes no 95 % interval for a
// parameter that is not identified (ci95 null; its stderr stays when finite).
//
// Weak: a fit whose data leave a free direction, or a scaled parameter with h_k > kWeakHalfWidth
// (known to worse than ±10 % of its size, an order of magnitude short of the identification
// threshold), gets candidate experiments ranked (core/experiment_design.h). The threshold is stated
// in the JSON.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace fitbench::core {

inline constexpr double kIdentifiedHalfWidth = 1.0;
inline constexpr double kWeakHalfWidth = 0.1;
// A parameter whose right-singular-vector component on a numerically null direction exceeds this
// dominates it (the numerical rule of fit.h, FitResult::not_identifiable, uses the same cut).
inline constexpr double kNullDirectionWeight = 0.3;
// The smallest |coefficient| a combination's expression shows (the JSON's coefficients keep them all).
inline constexpr double kExpressionTerm = 0.01;

// The rule in one paragraph, as the fit document states it (identifiability.rule).
inline constexpr const char* kIdentifiabilityRule =
    "phi_k = theta_k/d_k: d_k = |theta_k| for a sign-definite parameter (lower >= 0 or upper <= 0; scale relative, "
    "phi_k read as ln|theta_k|), half the bound width for another parameter with finite bounds (scale bounds); one "
    "with neither (scale none) has no natural size: it is judged by the numerical rule (covariance.not_identifiable) "
    "only and eliminated from the scaled analysis through the Schur complement of the information. singular_values: "
    "of W^(1/2) J D after that elimination; combination i = sum_k v_ik phi_k with stderr sigma_hat/s_i is identified "
    "when quantile*stderr <= threshold (known to +-100% of the parameters' own sizes); a parameter when its own "
    "quantile*stderr/d_k <= threshold. numerical_rank: singular values >= rank_tolerance times the largest (the "
    "others are numerically null). experiments (when a direction is free or a parameter's half-width exceeds "
    "weak_threshold): candidate experiments by the gain in log det(F + lambda I), F the scaled information, "
    "lambda = quantile^2";

// What the analysis needs of one free parameter (in the fit's order of free parameters).
struct FreeParameter {
  std::string name;
  double value = 0.0, lower = 0.0, upper = 0.0;
  bool numerically_unidentifiable = false;  // named by FitResult::not_identifiable
  bool nuisance = false;                    // eliminated, not reported (noise coefficients)
};

// One free parameter as the analysis sees it (scale "relative", "bounds" or "none").
struct IdentifiedParameter {
  std::string name;
  std::string scale;
  double size = 0.0;                     // d_k, SI; NaN for "none"
  std::optional<double> half_width;      // h_k; none for "none" or when infinite
  bool identified = false;
};

struct Combination {
  std::vector<double> coefficients;      // v_i, one per scaled parameter (Identifiability::scaled order)
  double singular_value = 0.0;           // s_i of W^½ J D
  double value = 0.0;                    // Σ v_ik φ_k at the optimum (see above)
  std::optional<double> stderr_value;    // σ̂ / s_i; none for a numerically null direction
  std::optional<double> half_width;      // q σ̂ / s_i
  bool identified = false;
  // "0.894 ln(alpha0) + 0.447 ln(kappa_e) - 0.5 gamma0/3.14159": the terms with |v| ≥
  // kExpressionTerm (the coefficients keep them all).
  std::string expression;
};

// A candidate experiment ranked by core/experiment_design.h.
struct RankedExperiment {
  std::string name, description;
  std::size_t rows = 0;
  std::vector<std::string> identifies;   // parameters identified after it and not before
  double log_det_gain = 0.0;             // log det(F̃' + λI) − log det(F̃ + λI)
  std::size_t identified_combinations_before = 0, identified_combinations_after = 0;
  std::size_t identified_parameters_before = 0, identified_parameters_after = 0;
  std::optional<double> worst_half_width_before, worst_half_width_after;  // largest h_k of the scaled parameters (none: infinite)
};

struct Identifiability {
  double sigma_hat = 0.0;
  double quantile = 0.0;                 // q
  double threshold = kIdentifiedHalfWidth;
  double weak_threshold = kWeakHalfWidth;
  double rank_tolerance = 0.0;           // kMinReciprocalCondition
  std::size_t numerical_rank = 0;        // of B
  std::vector<IdentifiedParameter> parameters;  // every free parameter that is not a nuisance, in the fit's order
  std::vector<std::string> scaled;       // the scaled parameters, the order of the coefficients
  std::vector<double> singular_values;   // of B, descending
  std::vector<Combination> combinations; // one per singular value, in that order
  std::vector<std::string> not_identified;
  std::vector<std::string> held;         // "none" parameters the numerical rule names: held, not eliminated
  // Ranked candidate experiments (best first) when the fit has free or weak directions and the ranking
  // ran (experiment_design.h); `experiments_ranked` says whether it did.
  bool experiments_ranked = false;
  std::vector<RankedExperiment> experiments;
  // The analysis' input, for experiment_design.cc (which adds a candidate's rows to `root`); not in the
  // JSON, so empty after FitResult::from_json.
  Eigen::MatrixXd root;
  std::vector<FreeParameter> free;

  std::size_t identified_combinations() const;
  // Free directions, or a scaled parameter with h_k > weak_threshold.
  bool has_free_or_weak_directions() const;
  // The largest h_k of the scaled parameters; none when one is infinite (or there are none).
  std::optional<double> worst_half_width() const;
  // One sentence: "the data identify every free parameter" or "not identified: ...".
  std::string summary() const;
  // The human report's section (plain text).
  std::string report() const;
};

// The analysis above. `root` is F × F (or more rows) with rootᵀ root = JᵀWJ over `free` (F of them, the
// same order), `sigma_hat` σ̂ and `quantile` q as above. Pure: no I/O, never throws for the numbers
// (a non-finite root gives no combinations and every scaled parameter unidentified).
Identifiability analyse_identifiability(const Eigen::MatrixXd& root, const std::vector<FreeParameter>& free,
                                        double sigma_hat, double quantile);

// The numerical rule of fit.h (kMinReciprocalCondition) on the weighted Jacobian's square root `root`
// (rootᵀ root = JᵀWJ) and its columns' norms ‖J_c‖: the singular values and right singular vectors V of
// root · diag(1/‖J_c‖) (a column of norm 0 left as it is), the reciprocal condition s_min/s_max (0 when
// s_max = 0), and `flagged` per column: norm 0, or a component above kNullDirectionWeight on a singular
// vector whose s/s_max is below kMinReciprocalCondition. The second form takes the norms from `root`.
struct NumericalRule {
  Eigen::VectorXd singular_values;
  Eigen::MatrixXd V;
  double reciprocal_condition = 0.0;
  std::vector<bool> flagged;
};
NumericalRule numerical_rule(const Eigen::MatrixXd& root, const Eigen::VectorXd& column_norms);
NumericalRule numerical_rule(const Eigen::MatrixXd& root);

// log det(F̃ + λ I) over the scaled parameters, F̃ = BᵀB / σ̂² the scaled information after the
// elimination (its eigenvalues are (s_i / σ̂)²): the D-optimal criterion of experiment_design.h.
double log_det_regularised(const Identifiability& analysis, double lambda);

}  // namespace fitbench::core
