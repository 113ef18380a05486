#pragma once
// Fitting a NIST StRD nonlinear-regression problem (io/nist.h) with the ordinary fitbench fit and
// scoring the result against NIST's certified values.
//
// run_nist() builds, in memory, what `fitbench fit` would build from a card: a Dataset whose
// variables are the file's columns (x, or x1 and x2 for Nelson, and y; unit "1"; card.path and
// card.data_path are the .dat file; no sigma, so the covariance is scaled by the residual variance)
// and a ParameterTable from NIST starting values 1 or 2 (no bounds, nothing fixed). It then calls
// core::fit with the given options, by default exactly the FitOptions a user of `fitbench fit`
// gets. The certified values are read only afterwards, to score the result:
//
//   LRE(x, c) = −log10(|x − c| / |c|)   (log relative error: about the number of correct digits),
//   capped to [0, 11] (11 also when x == c exactly; 0 when x is not finite). NIST certifies 11
//   digits, so 11 means "all the digits there are".
//   lre_params = min over parameters, lre_ssr = LRE of metrics.ssr against the certified residual
//   sum of squares.
//   evaluations = residual + Jacobian evaluations of all solver runs; seconds = wall time of the
//   fit (std::chrono::steady_clock).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/core/parameter_table.h"
#include "fitbench/io/nist.h"
#include "fitbench/models/model.h"

namespace fitbench::core {

inline constexpr double kMaxLre = 11.0;

// −log10(|value − certified| / |certified|) in [0, kMaxLre]; with certified == 0, −log10|value|.
double log_relative_error(double value, double certified);

struct NistParameterOutcome {
  std::string name;
  double value = 0.0;
  double certified = 0.0;
  double lre = 0.0;
};

struct NistOutcome {
  std::string name;   // NIST dataset name
  int start = 1;      // 1 or 2
  std::vector<NistParameterOutcome> parameters;
  double ssr = 0.0, certified_ssr = 0.0;
  double lre_params = 0.0, lre_ssr = 0.0;
  FitStatus status = FitStatus::kFailed;
  int evaluations = 0;
  double seconds = 0.0;
  FitResult result;   // the full fit
};

// The dataset of `problem` for `model` (whose inputs must be the file's predictor columns).
// Throws InputError when they do not match.
Dataset nist_dataset(const io::NistProblem& problem, const models::Model& model);
// Parameters b1..bk starting at NIST starting values `start` (1 or 2), unbounded.
ParameterTable nist_parameter_table(const io::NistProblem& problem, const models::Model& model, int start);

// Fits `problem` from starting values `start` (1 or 2). Throws InputError when fitbench has no
// model of that name (models/nist.h) or `start` is not 1 or 2; solver outcomes are in `status`.
NistOutcome run_nist(const io::NistProblem& problem, int start, const FitOptions& options = {});

// {name, start, parameters: [{name, value, certified, lre}], ssr, certified_ssr, lre_params,
//  lre_ssr, status, evaluations, seconds}
nlohmann::json to_json(const NistOutcome& outcome);

}  // namespace fitbench::core
