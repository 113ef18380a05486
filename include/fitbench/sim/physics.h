#pragma once
// Physics of the lab experiments, simulated from the equations of motion (not from the fitting
// models' formulas; the Bode experiment, below, is the exception), for test data with effects the
// fitted models lack.
//
// Ring-down (a tapped cantilever in water, read by a displacement sensor): the first bending mode
// x1 and an optional second mode x2, released from rest at x1(0) = X1, x2(0) = X2:
//
//     x1'' + 2ζω x1' + κ|x1'|x1' + ω² x1 (1 + e1 |x1| + β x1²) = −ω² Δ sign(x1') + a_f sin(ω_f t + φ_f) [t < t_f]
//     x2'' + 2ζ2 ω2 x2' + ω2² x2 = 0
//     y(t) = x1 + x2 + offset + drift·t  (+ measurement noise)
//
//   ζ, ω     linear damping ratio [1] and undamped angular frequency [rad/s] of the first mode
//            (ζ ≥ 1 allowed: an overdamped or critically damped release)
//   κ        quadratic (form-drag) damping coefficient [1/m]
//   e1, β    amplitude-dependent stiffness: the spring force ω² x1 (1 + e1|x1| + β x1²); e1 [1/m]
//            (quadratic, |x|x) and β [1/m²] (cubic); β > 0 or e1 > 0 harden, β < 0 or e1 < 0 soften.
//            The spring must stay a restoring, stiffening-positive spring over the swing:
//            1 + e1 r + β r² > 0 and 1 + 2 e1 r + 3 β r² > 0 for 0 ≤ r ≤ |X1| (checked)
//   Δ        Coulomb friction as a displacement [m]: friction force / linear stiffness
//   ζ2, ω2   damping ratio and angular frequency of the second mode
//   a_f, ω_f, φ_f, t_f  an external force per unit mass [m/s²] at ω_f [rad/s], phase φ_f [rad], acting
//            for 0 ≤ t < t_f [s] (t_f = ∞: all the record; a_f = 0: none): a hand pushing the strip at
//            the start of the record (t_f the release), or a machine shaking the bench
//
// Coulomb friction with stick: the sign of the friction force is the direction of motion s, which
// only changes at a velocity zero of x1. There the spring force decides: the mass stays (sticks
// for good; nothing else drives x1) when |x1 (1 + e1 |x1| + β x1²)| ≤ Δ (|x1| ≤ Δ for a linear spring),
// else it moves off with s = −sign(x1 (1 + e1 |x1| + β x1²)). A release with |X1 (...)| ≤ Δ never moves.
// (Friction together with an external force is not simulated: the stick rule assumes nothing drives x1.)
//
// Integration: classical fixed-step 4th-order Runge–Kutta on the state (x1, v1, x2, v2) from t = 0.
// Each gap between consecutive sample times is cut into n equal substeps, n the smallest integer
// with n ≥ 10 (substep at most a tenth of the sample spacing) and substep ≤ T_min/200, where T_min
// is the shortest period present: 2π/ω_max with ω_max = ω √(max(1, 1 + 2 e1 |X1| + 3β X1²)) (the
// stiffest point of the spring over the swing), with a second mode 2π/ω2, with a force 2π/ω_f, and
// for ζ > 1 the faster decay time 1/(ω (ζ + √(ζ²−1))) in place of a period (times 2π). The step is
// chosen against these only: κ|x1'| ≲ ω. The force is switched off at t_f; for RK4 to keep its order
// t_f should be a sample time and the force continuous there (the scenarios use whole drive periods,
// sin = 0 at t_f).
// Event location: with Δ > 0 or κ > 0 the right-hand side is not smooth where x1' = 0 (the sign
// switch of the friction force, the kink of |x1'|x1'), so every velocity zero of x1 is located by
// bisection of the RK4 substep length (to 2^−45 of a substep, below 1e−17 s at 1 kHz), the state is
// advanced exactly to it, the stick rule is applied there, and the substep is completed from it.
// Between velocity zeros the right-hand side is smooth (|x1'|x1' = s x1'²), so RK4 keeps its order.
// (e1 |x1| x1 has a continuous first derivative at x1 = 0 and a jump in the second: RK4's local error
// there is one order lower for the substep that crosses zero, about (ωh)⁴ e1|X| of the amplitude:
// below 1e−9 m for the scenarios' e1 ≤ 100 1/m.)
// Accuracy: RK4 on an oscillator has a phase error of about (ωh)⁵/120 rad and a relative amplitude
// error of (ωh)⁶/144 per step. At 1 kHz with ω = 54 rad/s (h = 0.1 ms, ωh = 0.0054) that is
// 5e−11 rad per period: tests/sim/physics_test.cc checks the linear case against the analytic
// damped cosine to 1e−9 of the amplitude over 0.6 s, and that Coulomb friction with ζ = 0 loses
// exactly 4Δ of amplitude per cycle (to 1e−6 relative) and sticks where the textbook says.
// With a second mode at ω2 = 6.3 ω the substep is T2/200 (ω2 h = 0.031): 5e−8 rad of the second
// mode's phase per period of it, negligible against any realistic noise.
//
// Ambient (random) forcing of the linear first mode: x'' + 2ζω x' + ω² x = w(t), w Gaussian white noise
// of two-sided power spectral density q [m²/s³] (E w(t) w(s) = q δ(t − s)), released from rest at X1.
// Not integrated by RK4 but by the EXACT discretisation of the linear stochastic oscillator over each
// gap Δt between samples: the state z = (x, x') moves as z_{k+1} = Φ z_k + η_k with the transition
// Φ = e^{AΔt}, A = [[0, 1], [−ω², −2ζω]], and η_k ~ N(0, Q_d) independent, the exact process-noise
// covariance Q_d = ∫_0^Δt e^{As} b q bᵀ e^{Aᵀs} ds (b = (0, 1)ᵀ). Because A is stable, Q_d = P∞ − Φ P∞ Φᵀ
// with the stationary covariance P∞ = diag(q/(4ζω³), q/(4ζω)) (the Lyapunov equation A P∞ + P∞ Aᵀ +
// b q bᵀ = 0); closed forms in oscillator_step(). η_k = L (n1, n2) with the Cholesky factor L of Q_d.
// Linear physics only (no κ, e1, β, Δ, second mode or deterministic force), 0 < ζ < 1.
// The stationary variance of x is q/(4ζω³) (tests/sim/physics_test.cc checks a long record against it).
//
// Measurement noise: white, sigma·N(0,1) per sample; or autoregressive (a sensor whose noise is
// coloured), AR(p): n_i = φ1 n_{i−1} + … + φp n_{i−p} + σ_e e_i, e_i ~ N(0,1), started from zeros and
// run for a burn-in of `burn_in` samples before the first recorded one, so that the recorded noise is
// stationary (the slowest pole's modulus^burn_in is the left-over of the start: 0.9^2000 = 1e−92). Its
// stationary autocovariance γ_k solves the Yule–Walker equations γ_k = Σ_j φ_j γ_{|k−j|} + σ_e² [k = 0],
// k = 0..p (ar_autocovariance()).
//
// Drag (towing tank, steady speed U):
//     F = ½ ρ C_D S U² + b U + c U^1.5 + F0  (+ noise)
//   quadratic (form) drag, a force linear in speed (creeping flow of appendages, a tether),
//   Blasius laminar skin friction ∝ U^1.5, and the force gauge's zero.
//
// Wire-driven tail (002 §4.1; the tail angle θ read by an angle sensor on the tail axis against
// the drive disc's angle γ): the wire transmission turns the disc into θ_free = k sin γ, with the
// amplitude k = cos ε (d − (√2/2) d) / a set by the pulley lever arm a, the wire inclination ε and
// the anchor distance d (002 eq. 32; models/kinematics.h). The tail may be clamped on its shaft off
// the body axis by b, and a stop on the mount may hold it at ±θ_lim (measured from the tail's own
// zero, so about b):
//     θ = b + clip(k sin γ, ±θ_lim)  (+ noise)
//   clip(x, ±L) = max(−L, min(L, x)): the tail rests on the stop while the disc turns through the
//   top of the swing (the wire goes slack) and follows again once k |sin γ| < θ_lim.
// θ_lim = ∞ (the default): no stop.
//
// Multi-link tail (004 §3; the absolute angles p1, p2, p3 of three links, by marker tracking):
//   servo drive: each link's absolute angle follows its own command,
//     p_j(t) = A_j sin(2π f t + Δ_j)
//   cam drive (004 eq. 5, one shaft at f through a chain of spatial cam joints): joint j turns by
//     tan θ_j = λ_j sin(2π f t + δ_j)   (the paper's λ_j cos(φ + δ_j) with the shaft angle
//                                        φ = 2π f t − π/2; λ_j = h_j / L_j of cam j)
//   and the links add up along the chain: p_1 = θ_1, p_2 = θ_1 + θ_2, p_3 = θ_1 + θ_2 + θ_3.
//   For small λ_j (atan x ≈ x) the cam chain is the servo drive with the phasors
//     A_j e^{iΔ_j} = Σ_{i≤j} λ_i e^{iδ_i}   (small_angle_links(); the inverse of
//   models::kinematics::cam_from_link_harmonics); the exact arctan adds odd harmonics of each joint.
//
// Frequency response (Bode experiment; 000 §IV-B: sinusoidal drive at a series of frequencies, the
// displacement read by a laser sensor and reduced to magnitude and phase per frequency): unlike the
// experiments above, the truth here IS a fitting model's formula, on purpose: the first-mode physics
// of 000 (the electrical dynamics, the modal receptance, the fin's fluid load) is what the models
// `ipmc` (IPMC alone, tip displacement) and `ipmc_fin` (hybrid tail, fin-tip displacement) compute,
// so H(jω) = that model's response(p, f) at the scenario's parameter block and constants. What the
// sensor chain adds is applied on top of it:
//     H_meas(jω) = H(jω) · e^{−jω τ_d} · (1 − b_br/(1 + jω τ_br))
//   τ_d     a pure delay of the sensor chain [s] (0: none)
//   b_br    back-relaxation of the actuator [1] (the slow part of the ionic response that relaxes
//           with the time constant τ_br [s]; 0: none)
// The noise is on the level and the phase the lock-in reduction gives:
//     20 lg|H_meas| + σ_L N(0,1) [dB],   ∠H_meas + σ_φ N(0,1) [rad]
// with the phase unwrapped along the frequency grid (continuous from the principal value at the
// first frequency; the models' residuals wrap the difference, so the branch does not matter to a fit).
//
// Noise: fitbench::core::NormalSource (seeded mt19937_64 + Box–Muller), one deviate per sample in
// sample order, so the same seed gives the same bytes on every machine. For the link tail, "sample
// order" is channel after channel: every sample of p1 in time order, then p2, then p3 (the order in
// which core::load_dataset stacks the channels of a multi-output dataset); the same for a Bode
// experiment: every level in frequency order, then every phase. A ring-down with AR measurement noise
// draws the burn-in's innovations first, then one per sample; one under ambient forcing draws the two
// process-noise deviates of every step first (step after step, in time order), then the measurement
// noise.
#include <array>
#include <complex>
#include <cstddef>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "fitbench/core/synth.h"

namespace fitbench::sim {

struct RingDownPhysics {
  double omega = 54.0;   // [rad/s] first mode, undamped
  double zeta = 0.14;    // [1]
  double kappa = 0.0;    // [1/m] quadratic damping
  double e1 = 0.0;       // [1/m] quadratic (|x| x) stiffness term; < 0 softens
  double beta = 0.0;     // [1/m^2] cubic stiffness term (e3); > 0 hardens, < 0 softens
  double Delta = 0.0;    // [m] Coulomb friction force / linear stiffness
  double X1 = 1e-3;      // [m] release of the first mode (from rest)
  double X2 = 0.0;       // [m] release of the second mode (from rest); 0: no second mode
  double omega2 = 0.0;   // [rad/s] second mode (needed when X2 != 0)
  double zeta2 = 0.0;    // [1]
  double offset = 0.0;   // [m] sensor zero
  double drift = 0.0;    // [m/s] sensor drift
  // External force per unit mass a_f sin(ω_f t + φ_f) on the first mode for 0 <= t < t_f.
  double force_amplitude = 0.0;  // a_f [m/s^2]; 0: none
  double force_omega = 0.0;      // ω_f [rad/s] (> 0 with a force)
  double force_phase = 0.0;      // φ_f [rad]
  double force_end = std::numeric_limits<double>::infinity();  // t_f [s]
  // Ambient forcing: white acceleration noise of two-sided PSD q [m^2/s^3] on the first mode; 0: none.
  // With q > 0 the record is the exact discretisation of the linear stochastic oscillator.
  double q = 0.0;
};

struct RingDownTrajectory {
  std::vector<double> x1, v1, x2, v2;  // at the sample times [m, m/s]
  // Located velocity zeros of x1 (only with Δ > 0 or κ > 0): time [s] and x1 there [m], the
  // release at t = 0 excluded.
  std::vector<double> turning_t, turning_x1;
  double stick_time = -1.0;  // [s] when x1 stuck for good (0: never moved), −1: never stuck
  double max_substep = 0.0;  // [s] the longest RK4 substep used
};

// Integrates from rest at t = 0 to each of `times` (non-decreasing, >= 0; SI). Throws InputError for
// physics out of range (ω <= 0, negative damping, Δ, κ; a second mode without ω2 > 0; ...).
RingDownTrajectory integrate_ring_down(const RingDownPhysics& physics, const std::vector<double>& times);

// Sensor signal y = x1 + x2 + offset + drift·t + sigma·N(0,1) at `times` [m]. With physics.q > 0 the
// first mode is the ambient-forced oscillator (ambient_ring_down, its deviates drawn first).
std::vector<double> ring_down_signal(const RingDownPhysics& physics, const std::vector<double>& times, double sigma,
                                     core::NormalSource& noise);

// Autoregressive measurement noise (header comment): n_i = Σ_k coefficients[k] n_{i−1−k} + innovation_sigma e_i.
struct ArNoise {
  std::vector<double> coefficients;  // φ1 .. φp [1]; empty: no AR noise
  double innovation_sigma = 0.0;     // σ_e [unit of the signal]
  std::size_t burn_in = 0;           // samples run (and dropped) before the first recorded one
};

// The stationary autocovariance γ_0 .. γ_max_lag of `noise` (Yule–Walker, solved exactly for γ_0..γ_p,
// then the recursion). Throws InputError for a non-stationary AR polynomial (a root of
// 1 − Σ φ_k z^k on or inside the unit circle shows as a non-positive γ_0 or a failed solve).
std::vector<double> ar_autocovariance(const ArNoise& noise, std::size_t max_lag);

// σ_e that gives the AR polynomial `coefficients` a stationary standard deviation `stationary_sigma`.
double ar_innovation_sigma(const std::vector<double>& coefficients, double stationary_sigma);

// n samples of the AR noise, after its burn-in (burn_in + n deviates of `source`, in time order).
std::vector<double> ar_noise(const ArNoise& noise, std::size_t n, core::NormalSource& source);

// The same ring-down with AR measurement noise in place of white (the deterministic physics only:
// q must be 0).
std::vector<double> ring_down_signal(const RingDownPhysics& physics, const std::vector<double>& times,
                                     const ArNoise& noise, core::NormalSource& source);

// One step Δt of the linear stochastic oscillator x'' + 2ζω x' + ω² x = w, E w(t)w(s) = q δ(t−s):
// z_{k+1} = Phi z_k + η, η ~ N(0, Q), z = (x, x'). Exact (header comment); 0 < ζ < 1, ω > 0, Δt >= 0, q >= 0.
struct OscillatorStep {
  std::array<double, 4> Phi{};  // row-major 2×2
  std::array<double, 4> Q{};    // row-major 2×2, symmetric positive semi-definite
};
OscillatorStep oscillator_step(double omega, double zeta, double q, double dt);

// The ambient-forced first mode x1 at `times` (released from rest at X1 at t = 0): the exact
// discretisation above, 2 deviates of `noise` per gap between consecutive sample times (none for a
// zero gap). Needs the linear physics (κ = e1 = β = Δ = 0, no second mode, no force), 0 < ζ < 1, q >= 0.
std::vector<double> ambient_ring_down(const RingDownPhysics& physics, const std::vector<double>& times,
                                      core::NormalSource& noise);

struct DragPhysics {
  double C_D = 0.12;     // [1]
  double S = 218e-4;     // [m^2] wetted surface
  double rho = 1000.0;   // [kg/m^3]
  double b = 0.0;        // [N.s/m] force linear in speed
  double c = 0.0;        // [N.s^1.5/m^1.5] laminar friction
  double F0 = 0.0;       // [N] gauge zero
};

// The noise-free force at speed U >= 0 [N].
double drag_force(const DragPhysics& physics, double U);

// Measured force F(U) + sigma·N(0,1) at each speed [N].
std::vector<double> drag_signal(const DragPhysics& physics, const std::vector<double>& speeds, double sigma,
                                core::NormalSource& noise);

struct TailPhysics {
  double k = 0.894;   // [rad] amplitude of the wire transmission (002 Table 2, large tail)
  double b = 0.0;     // [rad] clamping offset of the tail on its shaft
  double theta_limit = std::numeric_limits<double>::infinity();  // [rad] stop, > 0; ∞: none
};

// The noise-free tail angle at disc angle gamma [rad]: b + clip(k sin γ, ±θ_lim). Throws InputError
// for k outside (0, π/2], a non-finite b or θ_lim <= 0.
double tail_angle(const TailPhysics& physics, double gamma);

// Measured tail angle θ(γ) + sigma·N(0,1) at each disc angle [rad].
std::vector<double> tail_signal(const TailPhysics& physics, const std::vector<double>& gammas, double sigma,
                                core::NormalSource& noise);

inline constexpr std::size_t kLinks = 3;
using LinkAngles = std::array<double, kLinks>;  // p1, p2, p3 [rad]

struct HarmonicLinksPhysics {  // servo drive: p_j = A_j sin(2π f t + Δ_j)
  double f = 1.0;                          // [Hz]
  LinkAngles A{0.074, 0.519, 0.585};       // [rad] 004 Table 2
  LinkAngles Delta{0.0, -0.49, -1.33};     // [rad] 004 Table 2
};

struct CamChainPhysics {  // cam drive: tan θ_j = λ_j sin(2π f t + δ_j), p_j = θ_1 + … + θ_j
  double f = 1.0;                                        // [Hz] shaft frequency
  LinkAngles lambda{4.0 / 54.0, 11.8 / 26.0, 6.3 / 14.0};  // [1] h/L of each cam, 004 Table 3
  LinkAngles delta{0.0, -0.57, -2.35};                   // [rad] 004 Table 3
};

struct LinkTailPhysics {
  enum class Drive { servo, cam } drive = Drive::servo;
  HarmonicLinksPhysics servo;  // used with Drive::servo
  CamChainPhysics cam;         // used with Drive::cam
};

// Servo drive: the three absolute link angles at time t [s].
LinkAngles harmonic_link_angles(const HarmonicLinksPhysics& physics, double t);

// One cam joint: θ = atan(λ sin(2π f t + δ)) [rad].
double cam_joint_angle(double lambda, double delta, double f, double t);

// Cam drive: the three absolute link angles at time t, the joint angles summed along the chain.
LinkAngles cam_chain_angles(const CamChainPhysics& physics, double t);

// The servo drive the cam chain is for small λ: f and A_j e^{iΔ_j} = Σ_{i≤j} λ_i e^{iδ_i}, each Δ_j
// in (−π, π].
HarmonicLinksPhysics small_angle_links(const CamChainPhysics& physics);

// The link angles of `physics`' drive at time t.
LinkAngles link_angles(const LinkTailPhysics& physics, double t);

// Measured link angles at `times` (finite; SI), one vector per link (p1, p2, p3), each plus
// sigma·N(0,1), the deviates drawn channel after channel (all of p1, then p2, then p3). Throws
// InputError for f <= 0, negative or non-finite amplitudes or λ, non-finite phases or times.
std::array<std::vector<double>, kLinks> link_signal(const LinkTailPhysics& physics, const std::vector<double>& times,
                                                    double sigma, core::NormalSource& noise);

struct BodePhysics {
  std::string model;                        // "ipmc" (IPMC alone, tip) or "ipmc_fin" (hybrid tail, fin tip)
  std::vector<double> parameters;           // that model's parameter block, SI, in its order
  std::map<std::string, double> constants;  // that model's constants, SI (as a card gives them)
  double tau_d = 0.0;                       // [s] delay of the sensor chain
  double b_br = 0.0;                        // [1] back-relaxation fraction
  double tau_br = 0.0;                      // [s] back-relaxation time constant (> 0 when b_br != 0)
  double level_sigma_dB = 0.0;              // [dB] noise on 20 lg|H|
  double phase_sigma = 0.0;                 // [rad] noise on the phase
};

// The noise-free measured response H_meas(j 2π f) [m/V] at f > 0 [Hz] (the header comment). Throws
// InputError for an unknown model, a parameter block of the wrong size, missing constants, a
// negative τ_d, b_br outside [0, 1) or τ_br <= 0 with b_br > 0.
std::complex<double> bode_response(const BodePhysics& physics, double f_hz);

struct BodeSignal {
  std::vector<double> magnitude;  // |H| [m/V]
  std::vector<double> phase;      // ∠H [rad], unwrapped along the frequencies
};

// The measured magnitudes and phases at `frequencies` (increasing, > 0; Hz), the level and phase
// noise drawn channel after channel (every level, then every phase).
BodeSignal bode_signal(const BodePhysics& physics, const std::vector<double>& frequencies, core::NormalSource& noise);

}  // namespace fitbench::sim
