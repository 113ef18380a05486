#pragma once
// Data-driven starting values for oscillatory models, shared by every model that needs them.
// These are estimates for a local solver to start from, not fits: they only need to land in the
// basin of the global minimum.
#include <cstddef>
#include <vector>

namespace fitbench::models {

// Dominant angular frequency [rad/s] of y(t) with its mean removed: the peak of the zero-padded
// periodogram (uniform sampling, parabolic refinement of the peak) or, for non-uniform sampling,
// the mean spacing of zero crossings. Returns 0 when no oscillation is found (fewer than 2 zero
// crossings and no spectral peak above the lowest resolvable frequency).
// t must be sorted increasing; t.size() == y.size() >= 4.
double dominant_angular_frequency(const std::vector<double>& t, const std::vector<double>& y);

// y(t) ≈ A e^{−σ (t − t_0)} cos(ω_d (t − t_0) + φ) + c, with t_0 = t.front().
struct DampedCosineEstimate {
  double omega_d_rad_s = 0.0;  // damped angular frequency
  double sigma_1_s = 0.0;      // decay rate of the envelope (ζ ω)
  double amplitude = 0.0;      // A at t_0
  double phase_rad = 0.0;      // φ at t_0
  double offset = 0.0;         // c
  double ssr = 0.0;            // residual sum of squares of the estimate on the rows searched
  bool found = false;          // false: no oscillation found (then only `offset` is meaningful)
};

// Frequency from dominant_angular_frequency, then a variable-projection grid search over the
// decay rate and a ±5% band of frequency: for each (σ, ω_d) the amplitude, phase and offset follow
// from linear least squares; the pair with the smallest residual sum of squares wins. Long records
// are subsampled to at most `max_points` rows for the search.
DampedCosineEstimate estimate_damped_cosine(const std::vector<double>& t, const std::vector<double>& y,
                                            std::size_t max_points = 4000);

// A non-oscillatory (critically or overdamped) free response:
//     y(t) ≈ c + A e^{−r_s τ} + B (e^{−r_s τ} − e^{−r_f τ})/(r_f − r_s),  τ = t − t.front(), r_f ≥ r_s > 0
// (B τ e^{−r_s τ} when r_f = r_s: critical damping), i.e. x'' + (r_s + r_f) x' + r_s r_f x = 0 with
// x(t_0) = A, x'(t_0) = B − r_s A. Variable projection over a grid of r_s (log-spaced from 0.1 per
// record to 2 per sample interval) and r_f/r_s (1 to 1e4): for each pair A, B, c follow from linear
// least squares; the smallest residual sum of squares wins, then a local refinement of the grid.
// The same subsampling as estimate_damped_cosine, so the two `ssr` compare like with like.
struct OverdampedEstimate {
  double rate_slow_1_s = 0.0;  // r_s
  double rate_fast_1_s = 0.0;  // r_f (= r_s: critically damped)
  double x_t0 = 0.0;           // x at t_0 = t.front(), relative to the offset
  double v_t0 = 0.0;           // dx/dt at t_0
  double offset = 0.0;         // c
  double ssr = 0.0;            // residual sum of squares on the rows searched
  bool found = false;          // false: fewer than 4 rows, y constant to rounding, or no decay within the
                               // record (the best r_s is the slowest of the grid: a ramp or drift)
};
OverdampedEstimate estimate_overdamped(const std::vector<double>& t, const std::vector<double>& y,
                                       std::size_t max_points = 4000);

}  // namespace fitbench::models
