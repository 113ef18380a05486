#pragma once
// Ambient forcing of a linear oscillator: the exact Gaussian likelihood of a record
//     y_i = m(t_i; θ) + x(t_i) + v_i
// by its Kalman-filter innovations (the prediction-error method), as a Ceres cost function that
// wraps a model's residual block. Statistics, not physics: the model's functor stays deterministic
// (architecture.md: noise models live beside the weights in core/).
//
// The physics
//   m(t; θ)  the model's deterministic prediction (decay: the free ring-down from its initial state);
//   x(t)     the oscillator's response to white force noise:  x'' + 2ζω x' + ω² x = w(t),
//            E[w(t) w(t')] = q δ(t − t'), q the two-sided acceleration PSD [{y}²/s³, m²/s³ for y in m];
//            x and x' are ZERO at the first sample of each segment (the deterministic initial state
//            belongs to m), so the filter starts with state 0 and covariance 0;
//   v_i      white measurement noise, variance σ² [{y}²], unknown (concentrated out, see below).
//   Stationary forced variance q/(4ζω³) (of x) and q/(4ζω) (of x'), for ζ > 0.
//
// The noise parameter (dimensionless)
//   λ = q / (σ² ω³),   so   q = λ σ² ω³.
//   It is the process-noise intensity in the oscillator's natural units: with time measured in
//   radians of the undamped oscillation (θ = ω t) and the state (x, x'/ω) in units of σ, the forcing
//   is white noise of intensity λ in the velocity equation, whatever ζ, ω, σ and the sampling are.
//   Hence the filter depends on θ only through ζ, ω·Δt and λ, and λ does not change when ζ does
//   (the stationary ratio q/(4ζω³)/σ² = λ/(4ζ) would tie the noise parameter to the damping).
//   Null (no forcing): λ = 0, on the boundary. Bounds: [0, kAmbientLambdaUpper = 1e12].
//   Why 1e12: at λ = 1e12 the forcing puts 1e12 σ² into x per radian, i.e. the measurement noise is
//   120 dB below the forced response's natural scale √(q/ω³), beyond the effective resolution of
//   real sensor chains (≈ 20 bits); there the measurement noise is negligible, the innovations no
//   longer depend on λ (the record is then an ARMA(2,1) process without measurement noise, whose
//   likelihood is finite), the cost is flat and the solver would drift. The bound also keeps the
//   innovation variance factors s_i ≤ ~1e13, where double arithmetic still resolves the "+1" of the
//   measurement noise in s_i = P_i + 1.
//   Values λ < 0 (unphysical) are evaluated as the analytic continuation of the same formulas while
//   every s_i stays > 0, so that central differences at the null work; otherwise Evaluate returns
//   false. ζ < 0 is evaluated the same way (continuation); ω < 0 returns false, ω = 0 makes the
//   filter the identity (no dynamics between samples).
//
// The residuals (what Ceres minimises)
//   r_i = inner residual = m(t_i; θ) − y_i = −(x_i + v_i): the project's sign (prediction − observation).
//   The filter runs on r directly, with state z = −(x, x'/ω)/σ: the forcing and noise are symmetric,
//   so z has the same law as (x, x'/ω)/σ and the likelihood of r equals that of y − m. Consequently
//   the innovations e_i below are those of r, i.e. the NEGATIVE of the innovations of y − m.
//   With the state covariance in units of σ² (time-varying gain from zero initial covariance):
//     e_i = r_i − (one-step prediction of r_i from r_1..r_{i−1} of its segment)   [{y}]
//     var(e_i) = σ² s_i,  s_i = 1 + P_i,  P_i the predicted position variance / σ²   [1]
//   The exact Gaussian log-likelihood with σ² concentrated out (σ̂² = Σ e_i²/s_i / n):
//     −2 ln L = n ln(Σ e_i²/s_i / n) + Σ ln s_i + n (1 + ln 2π)
//             = n ln(Σ ρ_i² / n) + n (1 + ln 2π),   ρ_i = (e_i/√s_i) · (Π_k s_k)^{1/(2n)}.
//   The cost returns ρ_i (n residuals). Minimising Σ ρ_i² is maximising L; the deviance the fitting
//   layer should use for LR tests and information criteria is D = n ln(Σ ρ_i²/n), the same formula
//   as for a white-noise fit with estimated variance, and the LR statistic against the null is
//   n ln(S_0/S_1) with S = Σ ρ_i². At λ = 0: P_i = 0, s_i = 1, e_i = r_i, so ρ_i = r_i EXACTLY
//   (bit for bit, and the Jacobian columns of θ equal the inner's bit for bit).
//   Covariance: the Gauss–Newton (Σρ²/n)(JᵀJ)⁻¹ of the fitting layer is the inverse Fisher
//   information of (θ, λ) with σ² profiled out, up to the start-up transient of the filter (where the
//   s_i still change, Gauss–Newton counts the information in their variation with weight 1/4 instead
//   of 1/2); in steady state the information is entirely in ∂e_i, which Gauss–Newton counts exactly.
//   For q's standard error (q also depends on σ̂², which is correlated with λ) see AmbientSummary.
//
// The filter (exact discretisation)
//   Between consecutive times t_{i−1}, t_i with Δt = t_i − t_{i−1} ≥ 0 the state propagates with the
//   transition matrix Φ(Δt) = exp(A Δt), A = [[0, 1], [−ω², −2ζω]], and the exact process-noise
//   covariance Q_d(Δt) = q ∫_0^Δt Φ(τ) G Gᵀ Φ(τ)ᵀ dτ, G = (0, 1)ᵀ. Gaps (Δt of several samples) are
//   propagated over the actual interval (what the Kalman filter does with missing samples); Δt = 0 is
//   a repeated measurement (Φ = I, Q_d = 0). When time goes backwards (Δt < 0) a new segment starts:
//   state and covariance reset to zero. Intervals equal within a relative 1e-9 (decimal time stamps)
//   share one discretisation (the first one's Δt); any other interval is discretised on its own.
//   Φ = e^{−ζθ}[C I + S (A' + ζ I)] with θ = ωΔt, A' = [[0,1],[−1,−2ζ]], C = C(u), S = θ·Sc(u),
//   u = (1 − ζ²) θ², C(u) = cos √u, Sc(u) = sin √u / √u (cosh, sinh for u < 0): both are entire
//   functions of u, evaluated by their Taylor series for |u| ≤ 1, so Φ is one analytic expression
//   through ζ = 1 (critical damping) for under-, critically and over-damped oscillators alike.
//   Q_d: 12-point Gauss–Legendre quadrature of Φ G Gᵀ Φᵀ on [0, θ/2^m], m chosen so that the fastest
//   rate (ζ + √(ζ²−1) or 1) times the subinterval is ≤ 1/2 (quadrature error far below rounding), then m
//   doublings Q(2T) = Q(T) + Φ(T) Q(T) Φ(T)ᵀ. No subtraction of large terms (P∞ − Φ P∞ Φᵀ would lose
//   digits at small ωΔt and fails at ζ = 0), and valid for every ζ ≥ 0.
//   Derivatives of the filter matrices with respect to (ζ, ω, λ): ceres::Jet<double, 3>.
//
// The Jacobian (one parameter block of size P + 1) is exact: the innovations filter is linear in r,
// so ∂e/∂θ_j = filter(∂r/∂θ_j) + (∂filter/∂θ_j) r, where the second term is nonzero for ζ, ω only;
// ∂e/∂λ and ∂s/∂(ζ, ω, λ) come from the Jet filter run on r; ρ's derivatives then follow from its
// formula (including the geometric-mean factor). Evaluate never throws; it returns false when the
// inner cost does, when ζ, ω or λ is not finite, ω < 0, some s_i ≤ 0, or any residual or Jacobian
// entry is not finite. Evaluate is const and allocates its own buffers: safe for concurrent calls.
#include <array>
#include <cstddef>
#include <memory>
#include <vector>

#include <Eigen/Core>

namespace ceres {
class CostFunction;
}

namespace fitbench::core {

inline constexpr double kAmbientLambdaUpper = 1e12;
// Relative tolerance under which two sampling intervals share one discretisation.
inline constexpr double kAmbientIntervalTolerance = 1e-9;

// The ambient-forcing cost around `inner`.
//   inner        n residuals r_i (prediction − observation, rows in the time order of the record),
//                ONE parameter block of size P (θ). Owned by the returned object (also when this
//                function throws).
//   t_s          the n sample times [s], finite, in record order (gaps allowed; a decrease starts a
//                new segment).
//   zeta_index, omega_index   where ζ [1] and ω [rad/s] sit in θ (decay model: 1 and 2); distinct.
// Returns a cost with n residuals ρ_i and ONE parameter block of size P + 1: θ followed by λ.
// Throws std::invalid_argument when inner is null, has not exactly one parameter block, its
// residual count differs from t_s.size() or is 0, an index is out of [0, P) or they coincide, or a
// time is not finite.
ceres::CostFunction* make_ambient_forcing_cost(ceres::CostFunction* inner, std::vector<double> t_s, int zeta_index,
                                               int omega_index);

// One exact discretisation step, physical state (x [{y}], x' [{y}/s]):
//   phi = Φ(Δt) = exp(A Δt),  q_d = Q_d(Δt) = q ∫_0^Δt Φ G Gᵀ Φᵀ dτ  ({y}², {y}²/s, {y}²/s²).
// zeta ≥ 0 [1], omega_rad_s > 0, dt_s ≥ 0, q ≥ 0 [{y}²/s³]. The same code the filter uses (there in
// the scaled state (x, x'/ω)/σ). Exposed for tests and for simulators that want the exact law.
struct OscillatorStep {
  Eigen::Matrix2d phi;
  Eigen::Matrix2d q_d;
};
OscillatorStep discretize_oscillator(double zeta, double omega_rad_s, double dt_s, double q);

// The filter's output at one parameter point.
struct AmbientInnovations {
  std::vector<double> e;   // innovations of r (= −innovations of y − m) [{y}], n entries
  std::vector<double> s;   // variance factors: var(e_i) = σ² s_i, s_i ≥ 1 [1]
  std::vector<std::size_t> segment_starts;  // indices where a segment (state reset) begins; [0] = 0
  // Mean over i of ∂ ln s_i / ∂(ζ, ω, λ) (ω per rad/s): how σ̂² moves with the noise parameters.
  std::array<double, 3> mean_dlns{};
  double zeta = 0.0, omega_rad_s = 0.0, lambda = 0.0;
  double typical_dt_s = 0.0;  // the interval that occurs most often (0 when n < 2 or no step)
};

// Runs the filter on residuals r (prediction − observation) at times t_s with (ζ, ω, λ).
// Throws std::invalid_argument for mismatched sizes, non-finite times, non-finite or negative ω,
// or when the filter breaks down (some s_i ≤ 0 or a non-finite value): unlike Evaluate, this is
// not inside a solver.
AmbientInnovations ambient_filter(const std::vector<double>& r, const std::vector<double>& t_s, double zeta,
                                  double omega_rad_s, double lambda);

// The same, from an ambient-forcing cost (made by make_ambient_forcing_cost) at its parameter
// block `parameters` (θ then λ, P + 1 values): evaluates the inner residuals and filters them.
// Throws std::invalid_argument when `cost` is not an ambient-forcing cost or the inner cost fails.
AmbientInnovations ambient_innovations(const ceres::CostFunction& cost, const double* parameters);

// The filter at fixed (ζ, ω, λ) as the linear map it is: x ↦ ρ(x), ρ_i = (e_i(x)/√s_i) (Π_k s_k)^{1/(2n)},
// exactly the residuals an ambient-forcing cost returns for inner residuals x at those parameters.
// Being linear, it also maps a column ∂r/∂β of the inner Jacobian, for any β the filter does not
// depend on (an effect's parameters), to the cost's column ∂ρ/∂β: what a score test needs, the
// gains computed once for any number of columns. Construction throws std::invalid_argument as
// ambient_filter does; apply() when x does not have one value per time.
class AmbientLinearFilter {
 public:
  AmbientLinearFilter(const std::vector<double>& t_s, double zeta, double omega_rad_s, double lambda);
  void apply(std::vector<double>& x) const;  // in place

 private:
  struct Impl;  // the interval plan, discretisations, gains and scale factors (ambient.cc)
  std::shared_ptr<const Impl> impl_;
};

// e_i / √s_i [{y}]: the standardised innovations, white with variance σ² when the model is right;
// what whiteness tests (runs, Ljung–Box, spectrum) should look at instead of the raw residual.
// Same sign convention as e (innovations of prediction − observation).
std::vector<double> standardized_innovations(const AmbientInnovations& f);

// A fitted cost summarised.
struct AmbientSummary {
  std::size_t n = 0;
  double sigma2 = 0.0;   // σ̂² = Σ e_i²/s_i / n [{y}²], the measurement-noise variance
  double lambda = 0.0;   // λ [1]
  double q = 0.0;        // q̂ = λ σ̂² ω³ [{y}²/s³], the forcing's two-sided acceleration PSD
  // q/(4ζω³) [{y}²], the stationary variance of the forced response (+inf for ζ ≤ 0 with q > 0).
  double forced_variance = 0.0;
  // Steady-state innovation variance σ̂² s_∞ [{y}²] at the typical interval (s_∞ from the Riccati
  // recursion iterated to convergence; 1 when λ = 0); steady_state_converged false when it had not
  // settled to 1e-14 within 10^6 steps (then the last iterate).
  double steady_state_s = 1.0;
  double steady_state_innovation_variance = 0.0;
  bool steady_state_converged = true;
  // For q's standard error by the delta method, including σ̂² (which falls when λ rises):
  //   var(q̂) = dq ᵀ C dq + q_variance_from_sigma2,
  // C the 3×3 covariance of (ζ, ω, λ) from the fit, dq = ∂q̂/∂(ζ, ω, λ) with σ̂²'s implied change
  // (∂σ̂² = −σ̂² mean_dlns · ∂(ζ, ω, λ)), and q_variance_from_sigma2 = 2 q̂²/n from σ̂²'s own sampling
  // error. Valid at λ = 0 too (dq = (0, 0, σ̂² ω³) there).
  std::array<double, 3> dq{};
  double q_variance_from_sigma2 = 0.0;
};
AmbientSummary summarize_ambient(const AmbientInnovations& f);

// √(dqᵀ C dq + q_variance_from_sigma2) [{y}²/s³]; C: covariance of (ζ, ω, λ) in that order.
double ambient_q_stderr(const AmbientSummary& s, const Eigen::Matrix3d& cov_zeta_omega_lambda);

}  // namespace fitbench::core
