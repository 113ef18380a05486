#pragma once
// Measurement-noise models: what the fitting layer assumes about the residual of a sampled record
// besides its scale. Statistics, not physics: no residual functor knows of them; the fitting layer
// (core::fit) wraps a model's residual block in the noise model's whitening filter.
//
//   white   r_i independent with one variance (the default; what every fit did before noise models)
//   ar(p)   coloured noise of a uniformly sampled record, an autoregression of order p:
//               n_t = Σ_{j=1..p} a_j n_{t−j} + e_t,   e_t white with the INNOVATION variance σ_e²
//           (n = −r, the noise part of the residual r = prediction − observation; the filter is
//           linear, so the sign does not matter). Its innovations are
//               e_t = r_t − Σ_{j=1..min(p, t − s)} a_j r_{t−j}
//           with s the first sample of the segment that holds t (see record_segments).
//   ambient forcing  (decay and decay with effects: a model with parameters zeta and omega) the
//           oscillator also shaken by random ambient forcing, x'' + 2ζω x' + ω² x = w(t), plus white
//           measurement noise: the exact likelihood of the Kalman-filter innovations (core/ambient.h),
//           one noise parameter, the dimensionless intensity lambda = q/(σ² ω³) ≥ 0 (null 0).
//
// The fit under AR(p) noise is a PREDICTION-ERROR fit: Ceres minimises Σ e_t² over the model's
// parameters and a_1..a_p together (one residual block: the model's batch residuals filtered by the
// AR polynomial; exact Jacobians: ∂e/∂θ is the filtered model Jacobian, ∂e_t/∂a_j = −r_{t−j}). This,
// not an iterated generalised least squares, because one Ceres problem gives the joint optimum, the
// joint covariance (the model's standard errors then account for the colour of the noise and for
// the AR coefficients being estimated) and one likelihood for the information criteria, with no
// outer loop whose convergence would need its own test. It is the conditional Gaussian likelihood:
// the first p samples of each segment are predicted from the samples before them in the segment only
// (the filter truncated), so they carry a somewhat larger variance than the innovations; the bias
// this leaves is of order p/n per segment, asymptotically nothing.
// The coefficients are bounded by |a_j| ≤ C(p, j) (binomial), the box that holds every stationary
// AR(p); stationarity itself (every root of z^p − a_1 z^{p−1} − … − a_p inside the unit circle) is
// checked after the fit and a warning given when it fails.
//
// Segments: the filter runs along rows in input order and restarts where the record is not one
// sample apart: where the time step differs from the record's sampling step (the median of the
// positive steps) by more than kSegmentStepTolerance of it (a cross-validation fold removed, a
// channel of a multi-output model starting again at t = 0). AR noise needs a time-series model
// (ModelSpec::time_series) with rows of one sigma (not per-row sigmas): core::load_dataset and
// core::fit say so as an InputError otherwise.
//
// Weights under a noise model: Dataset::output_sigma is then the std. dev. of the INNOVATIONS when it
// is known (a rest window, or a fixed model with its sigma: a χ² fit with known variance), and empty
// when it is estimated from the innovations (the usual case; the card's column sigma is the marginal
// std. dev. of the noise and no longer a weight: the dataset warns).
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "fitbench/models/model.h"

namespace ceres {
class CostFunction;
}

namespace fitbench::core {

// Two consecutive rows belong to one segment when their time step is within this fraction of the
// record's sampling step.
inline constexpr double kSegmentStepTolerance = 1e-3;
// The highest AR order refine and the rest-window estimate try by default (the real records of
// issue 13 need 3; 8 leaves room).
inline constexpr std::size_t kDefaultMaxArOrder = 8;

enum class NoiseKind { kWhite, kAutoregressive, kAmbientForcing };

struct NoiseModel {
  NoiseKind kind = NoiseKind::kWhite;
  // a_1..a_p (p = order()): the values held when `fixed`, else where the fit starts.
  std::vector<double> ar;
  // Ambient forcing: the intensity lambda [1] (core/ambient.h), where the fit starts or, fixed, is held.
  double lambda = 0.0;
  bool fixed = false;
  // SI std. dev. of the innovations e_t when it is known (a rest window; a card's fixed model);
  // empty: estimated from the innovations by the fit.
  std::optional<double> innovation_sigma;
  // > 0: the order is not given; core::fit chooses it by BIC from 1 to this (each order's coefficients
  // fitted jointly with the model, from a least-squares AR fit of the white-noise residual), and the
  // result's noise model records the order chosen. 0: the order is order().
  std::size_t choose_order_up_to = 0;
  // How it was chosen, in words for the report: "card", "card: rest window [0, 3.3] s, AR(3) by BIC
  // over orders 0..8", "refine: AR(3) by BIC over orders 1..8".
  std::string source;

  std::size_t order() const { return ar.size(); }
  bool white() const { return kind == NoiseKind::kWhite; }
  bool ambient() const { return kind == NoiseKind::kAmbientForcing; }
  // The noise parameters appended to the model's in a joint fit: ar1..arp, or lambda.
  std::size_t num_parameters() const { return ambient() ? 1 : ar.size(); }
  // "white", "AR(3)", "ambient forcing".
  std::string name() const;
  // {"model": "white"} or {"model": "ar", "order", "coefficients", "fixed", "innovation_sigma", "source"}.
  nlohmann::json to_json() const;
};

// Start index of every segment of a record sampled at times t (rows in input order; see the header).
// Always starts with 0 for a non-empty t.
std::vector<std::size_t> record_segments(const std::vector<double>& t);

// The AR(p) innovations of `inner`'s residuals. `inner` (owned by the result) has n residuals, one
// per row, and ONE parameter block of size P. With free coefficients the result has ONE block of
// size P + p (the inner block followed by a_1..a_p); with fixed ones (a given) ONE block of size P.
// `segments` as record_segments gives for the rows.
ceres::CostFunction* make_ar_cost(ceres::CostFunction* inner, std::vector<std::size_t> segments, std::size_t p);
ceres::CostFunction* make_ar_cost_fixed(ceres::CostFunction* inner, std::vector<std::size_t> segments,
                                        std::vector<double> a);

// The innovations of `model` on `data` under `noise` with its coefficients held (white: the model's
// own batch residual block; ambient forcing: the scaled innovations ρ of core/ambient.h at the held
// lambda). One parameter block, the model's. Owned by the caller.
ceres::CostFunction* make_innovation_cost(const models::Model& model, const models::Observations& data,
                                          const NoiseModel& noise);

// Applies the innovations filter of `noise` (AR coefficients as held) to a series in place, along the
// segments of the times t (the residuals of a fit, or one column of a Jacobian). White: nothing.
// Not for ambient forcing, whose filter depends on the model's zeta and omega (asserted).
void apply_innovations_filter(const NoiseModel& noise, const std::vector<double>& t, std::vector<double>& x);

// The noise parameters' table rows appended to a model's in a joint fit: ar_j in [−C(p, j), C(p, j)],
// or lambda in [0, kAmbientLambdaUpper].
std::vector<models::ParameterSpec> noise_parameter_specs(const NoiseModel& noise);

// The index of zeta and omega in a model's parameters, for ambient forcing; (-1, -1) when the model
// has no such pair (then ambient forcing does not apply).
std::pair<int, int> oscillator_indices(const models::Model& model);

// Least-squares AR fit of a series (its mean removed first), conditional on its first samples.
struct ArEstimate {
  std::vector<double> ar;             // a_1..a_p of the chosen order
  double innovation_sigma = 0.0;      // √(SSR/(m − p − 1)) of the chosen order, m the samples used
  std::vector<double> bic;            // BIC of each order 0..max_order tried, over the same samples
  std::size_t samples = 0;            // m: the samples whose prediction entered every order alike
  bool stationary = true;
};
// Tries the orders 0..max_order (p0 ≤ p ≤ max_order when min_order = p0) on the same samples
// (those from max_order on), picks the lowest BIC. Orders that leave fewer than 2p + 4 samples are
// not tried. An empty or constant series gives order 0 and sigma 0.
ArEstimate estimate_ar(const std::vector<double>& x, std::size_t max_order, std::size_t min_order = 0);

// Largest modulus of the roots of z^p − a_1 z^{p−1} − … − a_p (< 1: stationary); 0 for p = 0.
double ar_root_modulus(const std::vector<double>& a);

// Binomial bound C(p, j) of |a_j| for a stationary AR(p), j = 1..p.
double ar_coefficient_bound(std::size_t p, std::size_t j);

}  // namespace fitbench::core
