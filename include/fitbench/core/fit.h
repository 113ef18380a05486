#pragma once
// The local fit: a bounded Ceres trust-region least-squares solve of a model against a dataset,
// with covariance, identifiability check, statistics and derived quantities.
//
// The solver (FitOptions; the defaults are what `fitbench fit` uses, the same for every model):
//   Ceres trust region, Levenberg–Marquardt, dense QR, Jacobi (column) scaling, one thread,
//   initial trust-region radius 1e4 (Ceres' default), at most max_iterations = 500 iterations per
//   Ceres run.
//   Tolerances: function, gradient and parameter tolerance all equal to the machine epsilon
//   (2.2e-16), so Ceres stops only where a step no longer changes the cost or the parameters
//   beyond rounding. Looser tolerances stop early on flat problems: with the former 1e-14 on the
//   relative cost change, poorly determined parameters were wrong in the 6th digit (NIST ENSO,
//   LRE 5.8; most NIST problems gained 1 to 3 digits). The price is a few more iterations.
//   Up to 20 consecutive invalid steps (Ceres' default: 5): where the linear model promises no
//   decrease at all (the start is already the minimum to rounding, as a linear fit from its exact
//   guess is), each invalid step shrinks the trust region, and 20 let it shrink until the parameter
//   tolerance declares convergence instead of Ceres giving up with a failure.
//   Bounds: Ceres keeps a bounded fit feasible by a projected Armijo line search along each step.
//   Its step-size interpolation is QUADRATIC (from the cost and slope at the start and the cost at
//   the trial step), not Ceres' default CUBIC, which also takes the gradient at every trial step: a
//   full Jacobian evaluation the trust-region iteration then repeats at the accepted point. A step
//   that passes the Armijo test at full length (most steps) is the same under both; the others are
//   shortened by a different factor. Measured on the refine of every shipped decay and IPMC dataset:
//   Jacobian evaluations about halved, the same decisions (BENCHMARKS.md, "refine of the shipped
//   datasets").
//   Restarts (at most max_restarts = 2 extra Ceres runs, each with a fresh trust region):
//     - a run that ends at its iteration budget, or fails with a finite cost (e.g. too many
//       consecutive non-finite steps), is continued from its last iterate (NIST MGH17 from start 1
//       needs about 580 iterations along a flat valley);
//     - a run that converges on a plateau, where a free parameter has lost all influence on the
//       residuals (a 100% change of it would move the weighted residual vector by less than
//       kDeadParameterInfluence of its norm; parameters at a bound or exactly 0 are not judged),
//       is restarted from its last iterate with those parameters reset to their initial values:
//       a long early step can throw a rate or an exponent out to where the model no longer
//       depends on it and the gradient vanishes (NIST BoxBOD from start 1: b2 = 84, exp(-b2 x) = 0).
//   No restart otherwise. The rules are the same for every model and dataset.
//   The result reported is the run with the lowest cost (the later run on ties): `status`,
//   `solver_message`, `iterations`, `residual_evaluations` and `jacobian_evaluations` are that
//   run's, and when there were restarts solver_message ends with "[fitbench: ...]" saying which
//   run ended how and what was done (Ceres' memory addresses, which differ from run to run, shown as
//   "<address>"); `runs` and the `total_*` counters cover all runs. A
//   converged result that still has parameters without influence gets a warning.
//   Accuracy, measured on the 27 NIST StRD nonlinear-regression problems from both starting points
//   (tests/core/nist_run_test.cc): at least 6 correct digits (LRE) in every certified parameter
//   and residual sum of squares; the floor is set by rounding in the cost, which hides changes
//   below about 1e-16 of it (ENSO: 6.5, its b8 has a standard error 2.4 times its value).
//
// Statistics (model and result are separate objects; the result is all a report needs):
//   residual r_i = prediction − observation (SI of the output); weight w_i = 1/σ² when the card
//   gives the output's sigma, else 1.
//   ssr   = Σ r_i²,  chi2 = Σ w_i r_i²,  n rows, k free parameters, dof = n − k
//   rmse  = √(ssr/n) [output unit]           r2 = 1 − ssr / Σ (y_i − ȳ)²
//   reduced_chi2 = chi2/dof                  (≈ 1 when the sigma is right; without sigma: the residual variance)
//   aic   = D + 2k,  aicc = aic + 2k(k+1)/(n−k−1),  bic = D + k ln n, with D = −2 ln L + const:
//   D = chi2 when the card gives the sigma (known variance), D = n ln(ssr/n) otherwise (variance
//   estimated by maximum likelihood)
//   covariance: (JᵀWJ)⁻¹ at the solution (from the SVD of the column-normalised Jacobian, so that
//   parameters of very different scales do not make it look singular), multiplied by reduced_chi2
//   when there is no sigma;
//   stderr = √diag, ci95 = value ± q·stderr with q the 97.5% quantile of Student's t with dof degrees
//   of freedom when the variance was estimated from the residuals, of the normal distribution
//   (1.96) when the card gave the sigma (Boost.Math).
// Residual diagnostics of every fit that did not fail: runs, Ljung–Box, Durbin–Watson, normality,
// heteroscedasticity against the input and the fitted value, and for time series the dominant
// residual frequency, each with statistic and p-value, and a one-line verdict (diagnostics/residuals.h).
// Identifiability: the singular values of the weighted Jacobian with unit-norm columns. When the
// reciprocal condition number falls below kMinReciprocalCondition, the covariance is NOT reported;
// instead the parameters that dominate the near-null directions are named as not identifiable.
// Then the statistical analysis of core/identifiability.h: the combinations the data determine in
// the parameters' own sizes, and `identified` per free parameter; a parameter that is not identified
// gets no 95% interval (ci95 absent; its stderr stays) and a warning.
//
// The solver's outcome is a status, never an exception (of the run reported, see above):
//   converged      Ceres reports convergence (function, gradient or parameter tolerance reached)
//   not_converged  iteration or time budget exhausted: the values are the last iterate, not a minimum
//   failed         the solve broke down (non-finite cost, numerical failure): values are not usable
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "fitbench/core/dataset.h"
#include "fitbench/core/identifiability.h"
#include "fitbench/core/noise.h"
#include "fitbench/core/parameter_table.h"
#include "fitbench/diagnostics/residuals.h"
#include "fitbench/models/model.h"

namespace fitbench::core {

inline constexpr double kMinReciprocalCondition = 1e-10;
// A free parameter whose 100% change would move the weighted residuals by less than this fraction
// of their norm has no influence on the fit at that point (a plateau; see the header comment).
inline constexpr double kDeadParameterInfluence = 1e-8;

// FitOptions::linear_solver's values, and the longest record "auto" solves by QR.
inline constexpr const char* kLinearSolverAuto = "auto";
inline constexpr const char* kLinearSolverQr = "qr";
inline constexpr const char* kLinearSolverCholesky = "cholesky";
inline constexpr std::size_t kQrMaxRows = 100000;
// A record of independent rows (models::Model::rows_independent) longer than this is given to Ceres
// as blocks of this many consecutive rows (the same residuals and Jacobian; one block's scratch).
inline constexpr std::size_t kRowsPerBlock = 65536;

struct FitOptions {
  int max_iterations = 500;  // per Ceres run
  double function_tolerance = std::numeric_limits<double>::epsilon();
  double gradient_tolerance = std::numeric_limits<double>::epsilon();
  double parameter_tolerance = std::numeric_limits<double>::epsilon();
  double initial_trust_region_radius = 1e4;
  int max_restarts = 2;      // extra runs after the first (see the header comment); 0: none
  // How each Levenberg–Marquardt step is solved: "qr", a dense QR of the (n × p) Jacobian, or
  // "cholesky", the normal equations (p × p; Ceres' DENSE_NORMAL_CHOLESKY): no copy of the Jacobian
  // and a fraction of the work on long records, at the price of squaring the condition number in
  // the step (not in the result: the residuals, the convergence test and the covariance are the
  // same). Both fit the 27 NIST StRD problems from both starts to 6 certified digits or more
  // (tests/core/nist_run_test.cc). "auto" (the default) follows Ceres' own guidance, QR for small
  // problems and the normal equations for many more residuals than parameters: QR up to kQrMaxRows
  // rows, Cholesky above. The request is recorded in provenance.solver, the solver that ran in the
  // result's solver.settings (FitResult::options).
  std::string linear_solver = kLinearSolverAuto;
  // After the solve: the residual diagnostics and the derived quantities (with their standard
  // errors). Values, status, statistics and covariance are the same without them; refine's
  // cross-validation fits, which use only the fitted values, turn them off. Not in to_json: every
  // fit a user sees has them.
  bool diagnose_and_derive = true;
  // With diagnose_and_derive, the candidate experiments of a fit with free or weak directions
  // (core/experiment_design.h). Trial fits whose result no one reads (the global stage's polishes,
  // refine's candidates) turn it off; the stage ranks for the fit it reports. Not in to_json either.
  bool rank_experiments = true;
  nlohmann::json to_json() const;
};

enum class FitStatus { kConverged, kNotConverged, kFailed };
const char* to_string(FitStatus status);

struct ParameterEstimate {
  Parameter parameter;                 // name, unit, initial, best value, bounds, fixed
  std::optional<double> stderr_value;  // absent for fixed parameters or without a covariance
  std::optional<double> ci95_low, ci95_high;  // absent also when the parameter is not identified
  bool at_bound = false;
  // The identifiability analysis' verdict (identifiability.h) for a free model parameter; absent for
  // fixed ones, noise coefficients, and fits without the analysis.
  std::optional<bool> identified;
};

struct DerivedEstimate {
  std::string name, unit, description;
  double value = 0.0;
  std::optional<double> stderr_value;
  bool headline = false;  // models::DerivedValue::headline
};

struct FitMetrics {
  std::size_t n = 0, k = 0, dof = 0;
  double ssr = 0.0, chi2 = 0.0, rmse = 0.0, max_abs_error = 0.0, r2 = 0.0;
  double reduced_chi2 = 0.0, aic = 0.0, aicc = 0.0, bic = 0.0;
  bool weighted = false;
  // One entry per channel when the rows come from more than one (models::ModelSpec::channels), in the
  // spec's order: the channel's rows, and the rmse and largest |residual| of its residuals in the
  // channel's own residual unit ("1" for a logarithmic channel). Empty for a single response. Read
  // these when the channels' units differ: the overall rmse then mixes units (FitResult::output_unit
  // is empty).
  struct Channel {
    std::string name, unit;
    std::size_t n = 0;
    double rmse = 0.0, max_abs_error = 0.0;
  };
  std::vector<Channel> channels;
};

struct FitResult {
  std::string model;
  std::string title;
  std::string output_variable;  // e.g. "F"
  std::string output_unit;      // SI unit of the output, residuals and rmse, e.g. "N"; empty when channels differ
  FitStatus status = FitStatus::kFailed;
  std::string solver_message;
  int iterations = 0;            // of the run reported
  int residual_evaluations = 0;  // of the run reported
  int jacobian_evaluations = 0;  // of the run reported
  int runs = 0;                  // Ceres runs made (1 + restarts)
  int total_iterations = 0, total_residual_evaluations = 0, total_jacobian_evaluations = 0;  // all runs
  FitOptions options;

  std::vector<ParameterEstimate> parameters;
  std::vector<std::string> free_names;  // order of the covariance/correlation rows
  bool covariance_available = false;
  std::string covariance_message;       // why it is not available
  Eigen::MatrixXd covariance;           // free × free, SI
  Eigen::MatrixXd correlation;          // free × free
  double reciprocal_condition = 0.0;
  std::vector<std::string> not_identifiable;
  // Which combinations of the free parameters the data determine, relative to the parameters' own
  // sizes (core/identifiability.h); absent for a failed fit, an unusable Jacobian, or no noise scale
  // (no sigma and no degrees of freedom).
  std::optional<Identifiability> identifiability;

  FitMetrics metrics;
  std::vector<double> residuals;        // prediction − observation, SI, per row
  // Residual diagnostics (diagnostics/residuals.h) against the model's first input, absent when the
  // fit failed or left non-finite residuals.
  std::optional<diagnostics::ResidualDiagnostics> diagnostics;
  std::vector<DerivedEstimate> derived;
  // The card's constants the model used (SI value and unit, e.g. a beam's L and W), so that a
  // forward model reading the JSON (`fitbench predict`) has everything the prediction needs.
  struct Constant {
    double value;
    std::string unit;
  };
  std::map<std::string, Constant> constants;
  std::vector<std::string> warnings;
  nlohmann::json provenance = nlohmann::json::object();

  // The measurement-noise model of the fit (noise.h), absent for white noise. Under a noise model
  // `residuals` stay prediction − observation, `innovations` are the whitened residuals, and the
  // metrics ssr, chi2, reduced_chi2, aic, aicc and bic are those of the innovations (the Gaussian
  // likelihood of the record under that noise model; k counts the free noise coefficients), while
  // rmse, max_abs_error and r2 stay those of the residuals; the diagnostics judge the innovations.
  struct Noise {
    NoiseModel model;                           // as fitted: ar holds the fitted coefficients
    std::vector<ParameterEstimate> coefficients;  // a_1..a_p with standard errors and 95% intervals
    double innovation_sigma = 0.0;              // SI: known (model.innovation_sigma) or √(ssr/dof)
    bool innovation_sigma_known = false;
    double innovation_rmse = 0.0;               // √(Σ e²/n), SI
    double root_modulus = 0.0;                  // largest root modulus of the AR polynomial (< 1: stationary)
    std::optional<double> card_sigma;           // the card's column sigma (marginal), for comparison
    // Ambient forcing (NoiseKind::kAmbientForcing): the measurement-noise std. dev. is innovation_sigma,
    // q the forcing's two-sided acceleration PSD [{y}²/s³] with its standard error, forced_variance the
    // stationary variance q/(4ζω³) of the forced response [{y}²].
    std::optional<double> q, q_stderr, forced_variance;
  };
  std::optional<Noise> noise;
  std::vector<double> innovations;      // empty for white noise
  // Top-level members of a fit document that to_json does not make itself (`fitbench fit --global`'s
  // `global` and `basins`): from_json keeps them here and to_json writes them back (its own members
  // win a clash). Empty for a fresh fit.
  nlohmann::json extra = nlohmann::json::object();

  bool converged() const { return status == FitStatus::kConverged; }
  std::vector<double> values() const;
  // The parameter set for simulators (documented in README.md, "The parameter JSON").
  nlohmann::json to_json() const;
  // Reads a fit document back: the inverse of to_json. `source` names it in messages (a file path).
  // The kind first: `schema` must be "fit" and `schema_version` an integer from 1 to kSchemaVersion
  // (schema.h); a document with neither was written before they existed and is read as version 1.
  // A refine document is refused with a message saying so: its members `baseline` and `final` are
  // fit documents of their own, which a caller passes here explicitly when it means one of them.
  // Then every member to_json writes must be there, of its kind (schema/fit.schema.json). null
  // (how NaN, infinities and absent values are written) reads as NaN for values and statistics, as
  // no value for stderr, ci95, card_sigma, q and forced_variance, and as -inf / +inf for min / max;
  // counts must be integers. Where the document repeats what it follows from, the two must agree:
  // fitbench_version and provenance.fitbench_version, noise.name with noise.model (and order),
  // noise.stationary with root_modulus, the units of the noise members with metrics.unit; AR
  // coefficients are ar1..ar<order>, ambient forcing's is lambda; covariance.parameters (no name
  // twice) and not_identifiable name parameters of the document, and the two matrices are square of
  // that size when the covariance is available, null otherwise. Prose the writer generates
  // (solver.settings.method, noise.equation, the descriptions of q and forced_variance) need only be
  // strings: to_json writes it anew. provenance is kept as it is; the members this struct's own code
  // reads (fitbench_version, dataset, card: strings; rows_in_file, channels: non-negative integers)
  // are checked when present. Members to_json does not write are kept in `extra` at the top level and
  // ignored inside the others (a later fitbench may add an optional field without a new version).
  // Not in the document, so left at their defaults: residuals, innovations, runs and the total_*
  // counters, options.diagnose_and_derive (true), DerivedEstimate::headline (false), the noise
  // coefficients' bounds, start and description. parameters, derived and constants come in the
  // document's order (sorted by name), not the model's; free_names keep the covariance's order.
  // For a document fitbench wrote, from_json(j, s).to_json().dump(2) == j.dump(2) (checked on every
  // shipped one, tests/core/fit_result_reader_test.cc).
  // Anything missing or malformed: InputError("<source>: <json path>", "<rule>, got <value>; ...")
  // (json_read.h); never a nlohmann::json exception.
  static FitResult from_json(const nlohmann::json& document, const std::string& source);
  // The human report (plain text with units).
  std::string report() const;
};

// Fits `model` to `dataset` starting from `table`, under the dataset's noise model (noise.h: white,
// or AR(p) fitted jointly with the model by prediction error). Never throws for solver outcomes
// (a noise model the model cannot carry — AR noise on a model that is not a time series, or with
// per-row sigmas — is an InputError, normally caught when the card is loaded) and does no
// file I/O: the caller attaches provenance (make_provenance) before writing the result.
FitResult fit(const models::Model& model, const Dataset& dataset, const ParameterTable& table,
              const FitOptions& options = {});

// The 97.5% quantile q of a fit's 95% intervals: Student's t with `dof` degrees of freedom when the
// noise variance was estimated from the residuals (NaN for dof = 0), the normal distribution (1.96)
// when the card gave the sigma (Boost.Math).
double ci95_quantile(bool variance_known, std::size_t dof);

// The noise variance σ̂² the covariance is scaled by: 1 when the card gave the sigma (the weights are
// then 1/σ²), else the reduced χ² (NaN without degrees of freedom).
double noise_variance(const FitMetrics& metrics);

// The fit document in the file at `path`: io::read_input_file (a regular file of at most
// io::kMaxJsonFileBytes), io::parse_json (a key repeated within an object is refused: the document
// would be ambiguous), then FitResult::from_json(document, path). Throws InputError.
FitResult read_fit_json(const std::string& path);

// Provenance block: dataset path and SHA-256, card path and SHA-256, the card's provenance,
// fitbench version, solver settings.
nlohmann::json make_provenance(const Dataset& dataset, const FitOptions& options);

}  // namespace fitbench::core
