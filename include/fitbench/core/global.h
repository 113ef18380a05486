#pragma once
// The global stage for multimodal fits: an NLopt global search over the free parameters inside their
// [lower, upper] bounds, followed by local polishing of the best distinct points with core::fit.
//
// Cost: ½ Σ w r², r = prediction − observation from model.make_cost for each row (built once),
// w = 1/σ² when the dataset carries the output sigma, else 1 — the cost Ceres minimises in core::fit,
// so a basin's cost equals ½ · metrics.chi2 of its polished fit.
//
// The search runs in coordinates scaled to the unit box (u = (x − lower) / (upper − lower)) and starts
// from the table's initial values (clamped into the bounds). Methods:
//   "multistart" (the default) Ceres polishes (core::fit with the caller's FitOptions) from the
//            table's start and then from the points of a scrambled Sobol sequence (Boost.Random's
//            `sobol`, every coordinate shifted by a seeded uniform offset modulo 1: a
//            Cranley–Patterson rotation, so each seed is another low-discrepancy set). The starts come
//            in batches of `batch` (0: 2 · basin_hits + free parameters). Each start of a batch is
//            first screened by a short polish of `screen_iterations` Levenberg–Marquardt iterations
//            (no restarts); the screened runs are then continued to convergence in order of their
//            screened cost, lowest first, and each end point is sorted into its basin. The search
//            stops when the lowest-cost basin has been reached by `basin_hits` polished starts
//            (converged: the rule the JSON records), or when the next polish would start with the
//            evaluation budget spent. Independent starts that all end in one lowest basin are the
//            evidence that no start of the box does better; a basin reached once is not.
//   "crs2"   NLopt GN_CRS2_LM: controlled random search with local mutation (differential-evolution-like)
//   "isres"  NLopt GN_ISRES: improved stochastic ranking evolution strategy
//   "mlsl"   NLopt G_MLSL_LDS: multistart from low-discrepancy (Sobol) starts, each start refined by a local
//            optimiser: local_method "lbfgs" (LD_LBFGS with the analytic gradient from the cost
//            functions' Jacobians) or "bobyqa" (LN_BOBYQA, derivative free)
//   The NLopt methods stop when the best cost has not improved by more than convergence_tolerance
//   (relative) over the last convergence_window evaluations (0: 200 · (free parameters + 1);
//   negative: never, the budget only), or at the budget; then their best distinct points are polished
//   (below).
// Budget: max_evaluations (0: kEvaluationsPerDimension · (free parameters + 1)): the NLopt search's
// evaluations, or multistart's polishes. Counting: one evaluation of the cost is one; a Ceres
// Jacobian evaluation counts 1 + (free parameters), what forward differences would cost (as scipy
// counts its polish). `evaluations` is everything spent, search and polishes.
// Reproducible: nlopt::srand(seed) before an NLopt search, the Sobol shift from std::mt19937_64(seed);
// one thread; the same inputs and seed give the same points, evaluations, basins and best fit.
//
// Candidates for polishing after an NLopt search (at most `polish`, lowest cost first, the best point
// always included):
//   crs2, isres, mlsl+bobyqa: the evaluated points of lowest cost such that any two are at least
//            min_distance apart (Chebyshev distance in the unit box): a lower point displaces the worse
//            points within min_distance of it;
//   mlsl+lbfgs: the end points of MLSL's local searches (the best point of each search, recognised
//            because each search starts at one of MLSL's sample points and asks for the gradient),
//            kept distinct by the same rule.
// Each candidate is polished with core::fit from a copy of the table whose free initial values are the
// candidate (initial_source "global"). Polished end points fall in the same basin when every free
// parameter agrees to max(1e-4 · bound width, 1e-6 · |value|) and the costs agree to 1e-8 relative.
// Basins are sorted by cost (failed polishes and non-finite costs last); `best` is the representative
// (lowest-cost fit) of the first basin.
// Equivalence set: the basins whose cost is within the noise of the best,
//     2 (cost − best cost) / σ̂² ≤ q²,
// σ̂² = 1 when the dataset gives the sigma and the best fit's reduced χ² otherwise, q the best fit's ci95
// quantile: q² = 1.96² = 3.84 = χ²₀.₉₅(1) with a known sigma, t²_{dof, 0.975} (the F(1, dof) quantile
// of the likelihood ratio with the variance estimated) otherwise — the level at which core/profile.h
// draws a parameter's 95% interval, so two basins are equivalent exactly when neither lies outside the
// other's 95% likelihood region. The best basin is always in it. They are marked `equivalent`, counted in
// `equivalent_basins`; with more than one, the best fit gets a warning that the data do not choose
// between them and report() says so instead of presenting one answer.
//
// Errors (fitbench::InputError): a free parameter without finite bounds ("parameters.<name>", the first
// such parameter), an unknown method or local_method ("global.method", "global.local_method"),
// max_evaluations < 0, polish < 1, basin_hits < 1, screen_iterations < 1. The search's own outcome is never an exception: it is in
// `message` and in the polished fits' statuses.
#include <cstdint>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace ceres {
class CostFunction;
}

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/core/parameter_table.h"
#include "fitbench/models/model.h"

namespace fitbench::core {

// ½ Σ w r² of `model` on `ds` (w the dataset's weights: 1/σ² or per-row sigmas), the cost the global
// stage and Ceres minimise, with the model's cost function built once. Also what the Python module's
// fitbench.Objective hands to other optimisers. `p` holds every model parameter; `gradient` (size of
// p, or nullptr) receives ∂cost/∂p. A failed or non-finite evaluation gives +inf. Not thread-safe (it
// keeps its scratch).
class LeastSquaresCost {
 public:
  LeastSquaresCost(const models::Model& model, const Dataset& ds);
  ~LeastSquaresCost();
  double operator()(const std::vector<double>& p, double* gradient = nullptr);

 private:
  double weight_;                 // uniform 1/σ² (1 with per-row sigmas, which scale each residual)
  std::vector<double> row_sigma_;  // Dataset::row_sigma
  std::unique_ptr<ceres::CostFunction> cost_;  // every row, one block (models::BatchCost)
  std::vector<double> residuals_, jacobian_;
};


// The default budget per searched dimension (max_evaluations = 0).
inline constexpr int kEvaluationsPerDimension = 2000;

struct GlobalOptions {
  std::string method = "multistart";   // "multistart", "crs2", "isres" or "mlsl"
  std::string local_method = "lbfgs";  // MLSL's local optimiser: "lbfgs" or "bobyqa" (ignored otherwise)
  std::uint64_t seed = 20261213;
  int max_evaluations = 0;             // 0: kEvaluationsPerDimension · (free parameters + 1)
  // multistart
  std::size_t basin_hits = 3;          // polished starts in the lowest basin that stop the search
  int screen_iterations = 5;           // Levenberg–Marquardt iterations of a start's screening polish
  std::size_t batch = 0;               // starts per batch; 0: 2 · basin_hits + free parameters
  // NLopt methods
  int convergence_window = 0;          // evaluations without improvement that stop; 0: 200 (n + 1); < 0: never
  double convergence_tolerance = 1e-6; // relative improvement of the best cost that counts
  int population = 0;                  // 0: NLopt's default (crs2 10(n+1), isres 20(n+1), mlsl 4 samples per round)
  std::size_t polish = 8;              // distinct best points polished with core::fit
  double min_distance = 0.02;          // between candidates, in the unit box (Chebyshev)
  bool progress = true;                // "global: <evals> evaluations, best cost <c>" every 1000 evaluations and at the end
                                       // (multistart: after the polish that crosses each thousand)
  std::ostream* progress_stream = &std::cerr;
  // The settings (not the progress stream), for provenance; max_evaluations as given (0: default).
  nlohmann::json to_json() const;
};

struct Basin {
  double cost = 0.0;               // ½ Σ w r² of the representative (lowest-cost) polished fit
  std::vector<double> parameters;  // all parameters (model order, SI, canonical) of the representative
  std::size_t hits = 0;            // how many polished starts reached it
  FitStatus status = FitStatus::kFailed;  // of the representative
  bool equivalent = false;         // in the equivalence set of the best (see above)
};

struct GlobalResult {
  FitResult best;                  // the polished fit with the lowest cost; no provenance, like core::fit
  std::vector<Basin> basins;       // sorted by cost; hits sum to the number of polished points
  int evaluations = 0;             // all spent: search_evaluations + polish_evaluations
  int search_evaluations = 0;      // of the NLopt search, as NLopt counted them (0 for multistart)
  int polish_evaluations = 0;      // of the Ceres polishes (a Jacobian counts 1 + free parameters)
  int max_evaluations = 0;         // the budget applied (the default resolved)
  std::size_t starts = 0;          // points polished
  bool converged = false;          // the stopping rule was met (not the budget)
  std::string stop;                // why the search ended
  std::uint64_t seed = 0;
  std::string method;
  std::string message;             // what the search did and how it ended
  double equivalence_level = 0.0;  // q² (see "Equivalence set")
  std::size_t equivalent_basins = 0;
  // {method, seed, evaluations, search_evaluations, polish_evaluations, max_evaluations, starts, converged,
  //  stop, equivalence_level, equivalent_basins, basins: [{cost, parameters: {name: value}, hits, status,
  //  equivalent}], message}
  nlohmann::json to_json() const;
  // The human report of the stage: method, budget, message, the equivalence set, the basins.
  std::string report() const;
};

GlobalResult fit_global(const models::Model& model, const Dataset& dataset, const ParameterTable& table,
                        const GlobalOptions& options = {}, const FitOptions& fit_options = {});

// What a fit document (FitResult::to_json of `global.best`, with its provenance) gets from the
// global stage that found it: `global` (GlobalResult::to_json plus `settings`, the options as run),
// `basins` (the same list at the top level) and `provenance.global` (the settings). `fitbench fit
// --global`, a card's global block and `fit --joint --global` write it alike.
void add_global_members(nlohmann::json& document, const GlobalResult& global, const GlobalOptions& options);

}  // namespace fitbench::core
