#pragma once
// The profile likelihood of one parameter (`fitbench profile FIT.json PARAM`): the parameter held at
// each value of a grid, the others fitted again, and how much the cost rises,
//     Δ(θ) = 2 (cost(θ) − cost_min) / σ̂²  = (χ²(θ) − χ²_min) / σ̂²,
// cost = ½ χ² as core::fit minimises it (of the innovations under a noise model), σ̂² = 1 when the card
// gives the sigma and the fit's reduced χ² otherwise (core/identifiability.h). Where the linearised
// interval of FitResult is a statement about the curvature at the optimum, the profile follows the
// cost itself, so it shows what the data say about a parameter the identifiability analysis calls
// weak or not identified.
//
// Threshold: Δ = q², q the fit's own ci95 quantile: 1.96² = 3.84 = χ²₀.₉₅(1) when the card gives the
// sigma, t²_{dof, 0.975} (the F(1, dof) quantile of a likelihood ratio with the variance estimated)
// otherwise. With that choice a model linear in its parameters has the exact parabola
// Δ = ((θ − θ̂) / stderr)² and its profile interval IS the Wald interval value ± q·stderr.
//
// Grid (`points` values, 21 by default, plus the estimate itself when it is not one of them):
//   `low`/`high` given (SI): over [low, high];
//   else a parameter identified with a finite stderr: θ̂ ± 4 stderr, within the bounds; a
//     sign-definite parameter whose range would touch zero or span a factor 10 or more gets
//     θ̂·exp(±4 stderr/|θ̂|) instead (±4 stderr in ln θ);
//   else (not identified, or no stderr): the parameter's bounds when both are finite; a sign-definite
//     one with an infinite bound: a factor 100 either way of θ̂ (within the bounds); otherwise there is
//     no natural range and `low`/`high` must be given (InputError "profile.range").
//   The spacing is logarithmic when the range is positive and spans a factor 10 or more, linear
//   otherwise.
// Re-fits: core::fit with the parameter held, the others free within their bounds: first at the
// estimate from the fit's optimum, then outwards, each from its inner neighbour's solution (the left
// side, then the right): a deterministic sequence, as every fit is. cost_min is the re-fit of the
// whole model from the fit's values (the optimum, fitted again with these options).
// Interval: going out from the estimate on each side, the first grid point with Δ > q² and the usable
// point before it bracket the crossing; it is solved on the parabola through those two points and the
// next point inward (outward when there is none), in the grid's coordinate (ln θ on a log grid), which
// is exact for a quadratic profile (linear interpolation when that parabola has no root in the bracket).
// Failed re-fits are skipped. `shape`: "closed" (both ends found), "open_left" / "open_right" (Δ stays
// ≤ q² to that end of the grid), "flat" (both). A point whose Δ is below −10⁻³ q² found a lower
// cost than the fit: `lower_minimum` says where (the fit is not the minimum along this parameter).
//
// Errors (InputError): a parameter the model does not have ("profile.parameter", naming it and the
// model's parameters), one the fit held fixed, points < 3 or > 10000 ("profile.points"), a range that is
// not finite with low < high or leaves the bounds ("profile.range"), a fit without a noise scale
// (no sigma and no degrees of freedom). The re-fits' outcomes are statuses, never exceptions.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/core/parameter_table.h"
#include "fitbench/models/model.h"

namespace fitbench::core {

inline constexpr std::size_t kDefaultProfilePoints = 21;
inline constexpr double kProfileStderrs = 4.0;       // the default half-range, in standard errors
inline constexpr double kProfileDecades = 2.0;       // a factor 10² either way without a stderr or bounds

struct ProfileOptions {
  std::size_t points = kDefaultProfilePoints;
  std::optional<double> low, high;  // SI; both or neither
};

struct ProfilePoint {
  double value = 0.0;               // the parameter, held (SI)
  FitStatus status = FitStatus::kFailed;
  double cost = 0.0;                // ½ χ²
  double delta = 0.0;               // Δ; NaN when the re-fit failed
  std::vector<double> parameters;   // every parameter of the re-fit, model order (SI)
};

struct ProfileResult {
  std::string model, parameter, unit;
  std::vector<std::string> names;   // the model's parameters, the order of ProfilePoint::parameters
  double estimate = 0.0;
  std::optional<double> stderr_value, wald_low, wald_high;  // the fit's
  std::optional<bool> identified;                            // the fit's verdict
  double sigma_hat = 0.0, quantile = 0.0, threshold = 0.0;  // threshold = q²
  double cost_min = 0.0;
  std::string spacing;              // "linear" or "log"
  std::string range_source;         // "range", "stderr", "bounds" or "decades"
  double range_low = 0.0, range_high = 0.0;
  std::vector<ProfilePoint> points; // ascending values
  std::optional<double> low, high;  // where Δ crosses the threshold
  std::string shape;                // "closed", "open_left", "open_right" or "flat"
  std::optional<double> lower_minimum;  // a value where the profile went below the fit's cost
  std::string message;              // one sentence on what the profile says

  // {schema "profile", schema_version, model, parameter, unit, estimate, stderr, wald_ci95, identified,
  //  sigma_hat, quantile, threshold, cost_min, grid {spacing, source, low, high}, points [{value,
  //  status, cost, delta, parameters {name: value}}], interval {low, high, shape}, lower_minimum,
  //  message}; the caller adds `provenance` and `fitbench_version`.
  nlohmann::json to_json() const;
  std::string report() const;
};

// The profile of `parameter` around `fit`, a fit of `model` to `dataset` from `table` (the table
// the fit started from: bounds and fixed parameters; its values are replaced by the fit's).
ProfileResult profile_likelihood(const models::Model& model, const Dataset& dataset, const ParameterTable& table,
                                 const FitResult& fit, const std::string& parameter, const ProfileOptions& options = {},
                                 const FitOptions& fit_options = {});

}  // namespace fitbench::core
