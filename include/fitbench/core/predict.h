#pragma once
// Prediction from a fitted parameter set, with its uncertainty band, for every registered model (and
// a model with effects, e.g. "tail_sine+bias", as refine's final fit names it).
//
//   Prediction p = predict(fit, x);      x: values of the model's input variable (SI)
//
// The model is evaluated directly: one evaluation of its batch residual block over all points
// (models::Model::predict), which also gives ∂prediction/∂p. The standard error of each prediction
// is the delta method through the fit's covariance of the free parameters, σ_i² = g_iᵀ Σ g_i with
// g_i = ∂prediction_i/∂p_free (tests/core/predict_test.cc checks it against Monte Carlo draws of the
// parameters from N(p̂, Σ)). It is the band of the model curve (the confidence band), not of a new
// measurement (add the noise variance for that). A multi-output model predicts every channel at each
// x (`channels`, each with its own unit). The constants are the fit's own (FitResult::constants).
//
// Failure modes: a model this build does not know, a model with more than one input variable, an
// empty x or a non-finite x are InputError (naming "predict"). A fit whose covariance is not available
// gives the values with `band` false and `band_message` saying why; a point where the model refuses
// its parameters gives NaN (null in the JSON) there.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fitbench/core/fit.h"

namespace fitbench::core {

struct PredictedChannel {
  std::string name, unit;                     // the output (or the channel), its SI unit
  std::vector<double> value, stderr_value;    // per x; stderr NaN without a band
};

struct Prediction {
  std::string model;
  std::string input, input_unit;              // the model's input variable and its SI unit
  std::vector<double> x;                      // SI
  std::vector<PredictedChannel> channels;     // one for a single-output model
  bool band = false;                          // standard errors available
  std::string band_message;                   // why not, when !band
  // {"model", "input": {name, unit, values}, "outputs": [{name, unit, values, stderr}], "band",
  //  "band_message", "method": "delta method through the fit's covariance"}; NaN as null.
  nlohmann::json to_json() const;
};

Prediction predict(const FitResult& fit, const std::vector<double>& x);

}  // namespace fitbench::core
