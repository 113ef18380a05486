#pragma once
// The global stage for multimodal fits: an NLopt global search over the free parameters inside their
// [lower, upper] bounds, followed by local polishing of the best distinct points with core::fit.
//
// Cost: ½ Σ w r², r = prediction − observation from model.make_cost for each row (built once),
// w = 1/σ² when the dataset carries the output sigma, else 1 — the cost Ceres minimises in core::fit,
// so a basin's cost equals ½ · metrics.chi2 of its polished fit.
//
// The search runs in coordinates scaled to the unit box (u = (x − lower) / (upper − lower)), starts
// from the table's initial values (clamped into the bounds) and stops after max_evaluations cost
// evaluations. Methods:
//   "crs2"   NLopt GN_CRS2_LM: controlled random search with local mutation (differential-evolution-like)
//   "isres"  NLopt GN_ISRES: improved stochastic ranking evolution strategy
//   "mlsl"   NLopt G_MLSL_LDS: multistart from low-discrepancy (Sobol) starts, each start refined by a local
//            optimiser: local_method "lbfgs" (LD_LBFGS with the analytic gradient from the cost
//            functions' Jacobians) or "bobyqa" (LN_BOBYQA, derivative free)
// Reproducible: nlopt::srand(seed) before the search, one thread; the same inputs and seed give the
// same points, evaluations, basins and best fit.
//
// Candidates for polishing (at most `polish`, lowest cost first, the best point always included):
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
//
// Errors (fitbench::InputError): a free parameter without finite bounds ("parameters.<name>", the first
// such parameter), an unknown method or local_method ("global.method", "global.local_method"),
// max_evaluations < 1 or polish < 1. The search's own outcome is never an exception: it is in
// `message` and in the polished fits' statuses.
#include <cstdint>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/core/parameter_table.h"
#include "fitbench/models/model.h"

namespace fitbench::core {

struct GlobalOptions {
  std::string method = "crs2";         // "crs2", "isres" or "mlsl"
  std::string local_method = "lbfgs";  // MLSL's local optimiser: "lbfgs" or "bobyqa" (ignored otherwise)
  std::uint64_t seed = 20261213;
  int max_evaluations = 20000;
  int population = 0;                  // 0: NLopt's default (crs2 10(n+1), isres 20(n+1), mlsl 4 samples per round)
  std::size_t polish = 8;              // distinct best points polished with core::fit
  double min_distance = 0.02;          // between candidates, in the unit box (Chebyshev)
  bool progress = true;                // "global: <evals> evaluations, best cost <c>" every 1000 evaluations and at the end
  std::ostream* progress_stream = &std::cerr;
  // The settings (not the progress stream), for provenance.
  nlohmann::json to_json() const;
};

struct Basin {
  double cost = 0.0;               // ½ Σ w r² of the representative (lowest-cost) polished fit
  std::vector<double> parameters;  // all parameters (model order, SI, canonical) of the representative
  std::size_t hits = 0;            // how many polished starts reached it
  FitStatus status = FitStatus::kFailed;  // of the representative
};

struct GlobalResult {
  FitResult best;                  // the polished fit with the lowest cost; no provenance, like core::fit
  std::vector<Basin> basins;       // sorted by cost; hits sum to the number of polished points
  int evaluations = 0;             // cost evaluations of the search, as NLopt counted them
  int max_evaluations = 0;
  std::uint64_t seed = 0;
  std::string method;
  std::string message;             // what the search did and how it ended
  // {method, seed, evaluations, max_evaluations, basins: [{cost, parameters: {name: value}, hits, status}], message}
  nlohmann::json to_json() const;
};

GlobalResult fit_global(const models::Model& model, const Dataset& dataset, const ParameterTable& table,
                        const GlobalOptions& options = {}, const FitOptions& fit_options = {});

}  // namespace fitbench::core
