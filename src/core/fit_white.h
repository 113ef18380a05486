#pragma once
// The fit under white noise (fit_white.cc), the fit that fit() runs for a dataset without a noise
// model and the inner fit of the noise models' prediction-error fit (fit.cc). Private to core/.
#include "fitbench/core/fit.h"

namespace fitbench::core::detail {

// Least squares of the model's residuals (weighted by the card's sigmas) from the table's initial
// values, with restarts (fit.h, "Restarts"); the statistics, diagnostics, covariance and derived
// quantities at the best run's end. The last `nuisance` rows of the table (the noise model's
// coefficients, fit.cc) are eliminated from the identifiability analysis, not reported in it
// (core/identifiability.h).
FitResult fit_white(const models::Model& model, const Dataset& ds, const ParameterTable& table, const FitOptions& options,
                    std::size_t nuisance = 0);

}  // namespace fitbench::core::detail
