#pragma once
// The shipped simulated experiments: a fixed table of scenarios, each one lab experiment simulated
// from its physics (physics.h) with one effect the fitted base model lacks, or none (the clean
// controls). `fitbench simulate STEM` writes one as datasets/<stem>.csv, its card <stem>.json and
// the truth file truth/<stem>.truth.json.
//
// The stems are deliberately neutral, and the card and the CSV comment lines say only what an
// experimenter would write on a card (the rig, the sensor, the sampling, the sensor's noise as the
// output column's "sigma"): whether a fit finds the effect must depend on the data alone. The truth
// file holds everything else: the generator command and seed, the physics and the effect in plain
// words, the noise sigma (SI), `effect` (the effect library's name; null for a clean control;
// "outside_library:<what>" for physics no effect describes), `base_truth` (the base model's
// parameters as the fitting model parameterises them) and `effect_truth` (the effect's parameters
// in the library's parameterisation), every number with its unit. The fit never reads it.
//
//   stem       model           effect                              strength
//   drag_100   drag            none (clean control)                C_D = 0.12, S = 218 cm², ρ = 1000 kg/m³,
//                                                                  σ = 2e-5 N
//   drag_101   drag            offset (gauge zero)                 F0 = 1e-4 N
//   drag_102   drag            linear_drag                         b = 1e-2 N·s/m, 48 speeds (U and U^1.5 are 99%
//                                                                  correlated here once U² is fitted)
//   decay_100  decay           none (clean control)                ω = 54 rad/s, ζ = 0.14, X1 = 1 mm, σ = 2 µm
//   decay_101  decay           quadratic_damping                   κ = 150 1/m
//   decay_102  decay           coulomb_friction                    Δ = 3 µm
//   decay_103  decay           second_mode                         X2 = 0.03 mm, ω2 = 6.3 ω, ζ2 = 0.05
//   decay_104  decay           outside_library:hardening_spring    β = 1e5 1/m² (explainable once amplitude_stiffness
//                                                                  lands: e3 = β; kept as shipped)
//   decay_105  decay           none (AR(2) sensor noise)           as decay_100, 1000 samples; noise AR(2) φ = (−0.4, 0.2):
//                                                                  lag-1 autocorrelation −0.5, stationary σ = 2 µm,
//                                                                  innovation σ_e = 1.697 µm
//   decay_106  decay           none (AR(3) sensor noise)           as decay_105, AR(3) φ = (−1.0672, −0.9834, −0.162):
//                                                                  poles 0.9 e^{±i 2π 0.33} (a narrow band at 330 Hz)
//                                                                  and −0.2; lag-1 −0.509, lag-3 +0.720, σ = 2 µm,
//                                                                  σ_e = 0.941 µm
//   decay_107  decay           coulomb_friction (AR(2) noise)      Δ = 3 µm (decay_102's), noise as decay_105
//   decay_108  decay           second_mode (AR(3) noise)           decay_103's X2, ω2, ζ2; noise as decay_106
//   decay_109  decay           ambient_forcing                     q = 3.2e-6 m²/s³ (√(q/(4ζω³)) = 6.0 µm, 3 σ), white
//                                                                  σ = 2 µm, 2000 samples
//   decay_110  decay           forced_start                        from rest at 0, a_f sin(ω_f t) for t < t_release =
//                                                                  0.24 s (two periods, ω_f = 52.36 rad/s), a_f =
//                                                                  0.035 m/s²: the swing grows to about 36 µm
//   decay_111  decay           none (overdamped release)           ζ = 1.4
//   decay_112  decay           none (critically damped release)    ζ = 1
//   decay_113  decay           amplitude_stiffness (softening)     e1 = −100 1/m, e3 = 0
//   decay_114  decay           amplitude_stiffness (hardening)     e1 = 0, e3 = 1.5e5 1/m²
//   decay_115  decay           outside_library:periodic_forcing    a_f sin(ω_f t) through the record, ω_f = 1.7 ω,
//                                                                  a_f = 0.025 m/s² (steady response 4.4 µm)
//   tail_100   tail_sine       none (clean control)                k = 0.894 rad (θ_max = 51.2°), σ = 0.01 rad
//   tail_101   tail_sine       bias (tail clamped off its zero)    b = 0.03 rad (1.7°)
//   tail_102   tail_sine       saturation (a stop on the mount)    θ_lim = (1 − s) k, s = 0.1 (θ_lim = 46.1°)
//   links_100  link_harmonics  none (clean control, servo drive)   004 Table 2: A = 0.074, 0.519, 0.585 rad,
//                                                                  Δ = 0, −0.49, −1.33 rad, f = 1 Hz,
//                                                                  σ = 0.002 rad
//   links_101  link_harmonics  cam_law (the exact cam chain)       004 Table 3: λ = 4/54, 11.8/26, 6.3/14,
//                                                                  δ = 0, −0.57, −2.35 rad, f = 1 Hz, c_cam = 1
//   ipmc_000_alone ipmc        none (000 Tables II–III)            κe = 2.48e-5 F/m, α0 = 0.08 J/C, r2 = 0.04 Ω·m free;
//                                                                  d = 5.39e-9 m²/s, r1 = 210 Ω/m, R_p = 38 Ω·m,
//                                                                  ω1 = 54 rad/s, ζ1 = 0.14 fixed (the models' defaults);
//                                                                  L = 23 mm, W = 15 mm, h = 115 µm, T = 300 K,
//                                                                  C⁻ = 1091 mol/m³, μ_v = 0.2 kg/m
//   ipmc_000_tail1 ipmc_fin    none (000 Table IV, tail 1)         L0 = 18, L1 = 58, b0 = 20, b1 = 40 mm, ρ = 1000 kg/m³,
//                                                                  Γ2 = 1.00 + 0.10i (assumed: 000 only plots Γ2, Fig. 11)
//   ipmc_000_tail2 ipmc_fin    none (tail 2)                       L1 = 48, b1 = 50 mm, Γ2 = 0.90 + 0.12i (assumed)
//   ipmc_000_tail3 ipmc_fin    none (tail 3)                       L1 = 43, b1 = 65 mm, W = 20 mm, μ_v = 0.3556 kg/m
//                                                                  (0.2 (20/15)², the added mass ∝ W²), Γ2 = 0.80 + 0.15i
//   ipmc_000_tail4 ipmc_fin    none (tail 4)                       L1 = 48, b1 = 50 mm, W = 20 mm, μ_v = 0.3556 kg/m,
//                                                                  Γ2 = 0.85 + 0.12i (assumed)
//   ipmc_001_strip1 ipmc       none (001 Tables 1-2, IPMC 1)       κe = 9.8e-6 F/m (exponent unreadable: assumed; held
//                                                                  on the card), α0 = 0.135 J/C, r2 = 4.8e-4 Ω·m,
//                                                                  d = 6.38e-7 m²/s, r1 = 2210 Ω/m, R_p = 249 Ω·m;
//                                                                  L = 26.6 mm, W = 6.2 mm, h = 175 µm, T = 297 K,
//                                                                  C⁻ = 1113 mol/m³, μ_v = 0.0414 kg/m, ω1 = 34.66 rad/s,
//                                                                  ζ1 = 0.061 (computed: 001 gives Y, no mass or damping);
//                                                                  0.1-20 Hz
//   ipmc_001_strip2 ipmc       none (IPMC 2)                       L = 42.5 mm, W = 12 mm, h = 100 µm, μ_v = 0.1495 kg/m,
//                                                                  ω1 = 4.294 rad/s, ζ1 = 0.091; 0.1-3 Hz (its 2nd and
//                                                                  3rd modes, 4.6 and 13 Hz, lie in 001's 0.1-20 Hz)
//   ipmc_100   ipmc            none (clean control)                as ipmc_000_alone
//   ipmc_101   ipmc            delay (sensor chain)                H e^{−jωτ_d}, τ_d = 10 ms (36° of lag at 10 Hz)
//   ipmc_102   ipmc            back_relaxation                     H (1 − b_br/(1 + jωτ_br)), b_br = 0.3, τ_br = 2 s
// (drag: 12 speeds (drag_102: 48) evenly from 0.005 to 0.06 m/s, written in cm/s and mN; decay: 600 samples at
// 1 kHz from the release at t = 0, written in s and mm (decay_105..108: 1000 samples, decay_109: 2000, below); tail: 72 disc angles 0°, 5°, …, 355°, written in
// degrees, card constants ε = 0.1309 rad and d = 0.1 m (002 Table 2, large tail); links: 200 samples at
// 50 Hz from t = 0 (4 periods), columns t_s, p1_deg, p2_deg, p3_deg, the same σ on every channel, card
// constant d = 0.1 m; Bode (ipmc, ipmc_fin): 3.3 V sine drive at 25 frequencies log-spaced from 0.05 to
// 10 Hz (000 §IV-B; rounded to 4 significant digits), columns f_Hz, mag_dB (level 20 lg(|H| / 1 mm/V),
// card unit "dB(mm/V)") and phase_deg, noise σ = 0.3 dB on the level and 2° on the phase (the card's
// column sigmas; the loader weighs the rows by them: ln-magnitude σ = 0.3 ln10/20 = 0.0345 Np, phase σ =
// 0.0349 rad; Scenario::sigma is their rms, 0.0347), the card holding d, r1, R_p, ω1, ζ1 fixed (and κe,
// Scenario::card_fixed, for 001's strips and ipmc_100..102) and giving 000 Table II's constants (001's
// strips: 001 Tables 1-2, 0.1-20 and 0.1-3 Hz); H is the model's own response(p, f) (physics.h), displacement at the IPMC
// tip or the fin tip.) The strengths were chosen so that the base
// model's best fit leaves an RMSE of about 1.5 to 4 times the noise (tests/sim/scenarios_test.cc
// measures it): clearly visible, like a real lab artefact. RMSE/σ of the base fit, shipped seed
// (mean over 50 other seeds): drag_101 3.61 (3.39), drag_102 4.69 (4.63, seeds 1..50; an earlier
// version of this table said 2.20 (2.47), which the shipped file no longer gives), decay_101 3.68 (3.67),
// decay_102 2.57 (2.57), decay_103 2.61 (2.60), decay_104 1.93 (1.94); the controls 0.89 and 0.95.
// Kinematics (mean over the seeds 1..50): tail_101 3.36 (3.16), tail_102 2.69 (2.72), links_101 2.97
// (2.96); the controls tail_100 0.92 (0.99) and links_100 0.99 (0.99). For links_101 the paper's λ, δ
// and the tracking noise of links_100 already give 2.97: σ was not adjusted.
// Bode (RMSE/σ as √(χ²/n), each channel in its own σ; mean over the seeds 1..50): ipmc_101 4.26 (4.26),
// ipmc_102 2.01 (2.10); the clean ipmc_000_alone 0.89 (0.96), tails 1–4 1.03, 1.03, 0.84, 0.91 (0.94 each),
// ipmc_001_strip1, strip2 0.93, 0.87 (0.98 each), ipmc_100 0.93 (0.97). The first strengths, τ_d = 5 ms
// and τ_br = 5 s, were too weak: a 5 ms delay is told from an extra pole only by the pole's magnitude
// drop, (ωτ)²/2 = 0.4 dB at 10 Hz, inside the noise (20 of 100 seeds put extra_pole first), and a 5 s
// back-relaxation has its corner 1/(2π τ_br) = 0.03 Hz below the band (RMSE/σ 1.34). 10 ms and 2 s
// are what the shipped files hold (15 ms gave RMSE/σ 6.3, beyond an ordinary artefact). The cards of
// ipmc_100..102 hold κe at 000's value: the base model is nearly degenerate in κe, α0, r2 (ipmc.h:
// |ρ| ≈ 0.998), and with κe free a misfit sent the base fit down the valley κe → 0 at fixed α0 √κe and
// r2 √κe, where it did not converge (22 of the seeds 1..50 of ipmc_101 with τ_d = 5 ms).
// (tests/sim/scenarios_test.cc, DISABLED_PrintRmseOverSigmaForTheHeaderTable, prints these numbers.)
// Default seeds: decay_105..115 20261305..15 except decay_109 20261318 (20261309, the first pick, gave
// RMSE/σ 2.26, the lowest of the seeds 1..50, whose median is 2.88); drag_100 20261200 (20261201, the first pick, gave a 1-in-70 noise draw, χ²/dof =
// 2.16, unfit for a control), drag_101..102 20261202..03, decay_100..104 20261211..15, tail_100
// 20261220 (20261221, the first pick, gave χ²/dof = 0.64, a 1-in-120 draw), tail_101..102
// 20261222..23, links_100 20261229 (the first pick 20261224 left A1 outside its 95% interval; see
// scenario_table.cc for 20261226..28), links_101 20261225; ipmc_000_alone 20261230, ipmc_000_tail1 20261231,
// tail2..4 20261235..37 (the first picks 20261232..34 each left a free parameter outside its 95%
// interval), ipmc_001_strip1..2 20261250..51, ipmc_100 20261244 (20261240, the first pick, gave χ²/dof =
// 1.50 on 47 dof, a 1-in-70 draw; 20261243 0.64, 1 in 37), ipmc_101 20261245 and ipmc_102 20261246 (the
// first picks 20261241 and 20261242, with κe free on the card, sent the base fit down the κe → 0 valley
// without converging).
//
// Base truth of a ring-down released from rest at X, in the decay model's (x0, zeta, omega, v0, offset):
//   x0 = X (the displacement at t = 0 from the rest level), v0 = 0, at any ζ (under-, critically and
//   overdamped). With Coulomb friction x0 = X − Δ sign(X), v0 = 0: until its first velocity zero the strip
//   swings about the equilibrium shifted by Δ towards the release (coulomb_friction's first segment is
//   the base model shifted by −sign(D1) Δ = +sign(X) Δ), so the base part starts at X − Δ sign(X).
//   A second mode keeps its own parameterisation: A2 = X2 / cos ψ2, φ2 = −ψ2 with ψ2 = atan2(ζ2, √(1−ζ2²)),
//   ratio = ω2/ω. A forced start (decay_110): the free decay after the release at t_release, (x, v) there
//   from the integration, carried back to t = 0 by the linear free motion: the base model at the base
//   truth IS the record from t_release on. A force through the whole record (decay_115): x0 = X − x_p(0),
//   v0 = −x_p'(0) with x_p the steady-state forced response, so base model + x_p is the physics.
//   Ambient forcing: x0 = X, v0 = 0 (the mean response; the forcing is zero-mean). Amplitude-dependent
//   stiffness: x0 = X, v0 = 0 (the release; the base model then has the wrong frequency).
//
// The ring-downs of real records (issues 13 and 14), decay_105..115. Measurement noise like a real
// sensor's (decay_105..108): AR(2) with lag-1 autocorrelation −0.5, and AR(3) with a narrow-band pair of
// poles of modulus 0.9 at 0.33 of the sampling rate plus a real pole −0.2 (lag-1 −0.51, lag-3 +0.72: the
// rest noise of the seismometer records in ../shared/realdata), each run through a burn-in of 2000
// samples from zeros so that the record is stationary; the card's sigma and noise_sigma are the
// stationary std. dev. (2 µm, what a rest measurement gives), the truth's `noise` block holds the model,
// coefficients and innovation σ. 1000 samples (1 s): the ring-down falls to 1 % of its start (5 σ) by
// 0.6 s and below σ from 0.82 s on, so the last 0.4 s are mostly noise and an AR(8) fitted with the
// model (issue 13: p up to 8 by BIC) has some 1000 residuals of which the ring-down dominates only the
// first half. (A record with a true rest segment, the swing below 0.1 σ, would need 1.15 s or more.) decay_109 (ambient forcing) has 2000 samples (2 s): the release has died out by 0.6 s, and
// the 1.4 s after it, about 19 correlation times 1/(ζω) = 0.13 s of the forced swinging, are what tells
// the process noise from the measurement noise in a Kalman likelihood. The rest have the rig's 600.
// Strengths: decay_107, 108 at decay_102's and decay_103's; decay_109: the stationary forced swing
// √(q/(4ζω³)) = 6.0 µm, three times the sensor noise, the whole 1.4 s after the ring-down (and it is
// what the base fit leaves: its residual is that swing); decay_110: a push at the damped resonance
// that builds the swing up over two periods to about 36 µm (18 σ), then a free decay (the
// base model misfits the growing part; a push of 1 mm would leave RMSE/σ of some 100, not a
// subtle artefact); decay_113/114: frequency shifts at the release of about 4 e1 X/(3π) = −4.2 % and
// 3/8 e3 X² = +5.6 %; decay_115: a steady forced response of 4.4 µm at 1.7 ω, inside no effect's range
// (second_mode needs ω2/ω ≥ 2.5).
// RMSE/σ of the base fit (the decay model in its (x0, zeta, omega, v0, offset) form), shipped seed (mean
// over the seeds 1..50, measured with `fitbench simulate --seed` and `fitbench fit`): decay_107 2.22
// (2.24), decay_108 2.08 (2.10), decay_109 3.11 (2.97; seeds 1..50 range 2.25-3.77: the forced swing is
// random), decay_110 3.63 (3.62; a_f = 0.05 m/s², the first pick, gave 5.09), decay_113 2.38 (2.47),
// decay_114 2.72 (2.73), decay_115 1.80 (1.82); the controls decay_105 1.00 (0.99), decay_106 1.01
// (0.99), decay_111 0.97 (0.99), decay_112 1.02 (1.00). (The whole-record fit of decay_110 gives ζ = 0.033 against the true
// 0.14, as the seismometer's Q4_5 did: 0.033 against 0.115.)
// Base truth of a Bode experiment: the scenario's parameter block itself (the model's parameters in its
// order, Γ2 of ipmc_fin included); effect truth: delay's tau_d [s], back_relaxation's b_br [1] and tau_br [s].
// Base truth of the kinematics: tail_sine k = the wire transmission's k, γ0 = 0 (also with a stop:
// saturation's s = 1 − θ_lim/k is relative to that k); link_harmonics for the cam chain: f and the
// small-angle phasors A_j e^{iΔ_j} = Σ_{i≤j} λ_i e^{iδ_i} (sim::small_angle_links), with which
// link_harmonics+cam_law at c_cam = 1 is the simulated chain exactly (the fitted A_j of the base
// model alone are smaller: the arctan's fundamental is 2 tan(atan(λ)/2) < λ).
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fitbench/core/dataset.h"
#include "fitbench/models/model.h"
#include "fitbench/sim/physics.h"

namespace fitbench::sim {

struct Scenario {
  std::string stem;             // output file stem, e.g. "decay_101"
  std::string model;            // base model: "drag", "decay", "tail_sine", "link_harmonics", "ipmc" or
                                // "ipmc_fin"; also selects the family (columns, units, physics):
                                // src/sim/scenario_<family>.cc
  std::uint64_t seed = 0;       // default seed (the shipped file's)
  std::string effect;           // effect library name; "" for a clean control; "outside_library:..."
  std::string effect_physics;   // the effect in plain words (truth file only)
  double sigma = 0.0;           // noise std. dev. of the output, SI
  std::size_t points = 0;       // rows (file rows: link_harmonics has three responses per row)
  // drag: speeds evenly spaced from speed_min to speed_max [m/s]
  DragPhysics drag;
  double speed_min = 0.0, speed_max = 0.0;
  // decay: samples at t = i / sample_rate [s]
  RingDownPhysics ring;
  double sample_rate = 0.0;     // [Hz] decay and link_harmonics
  // decay: autoregressive measurement noise in place of white (empty coefficients: white, `sigma`);
  // with it `sigma` is the noise's stationary std. dev. (what the card says) and ar.innovation_sigma
  // the innovations' (physics.h)
  ArNoise ar;
  // tail_sine: disc angles evenly over one turn, gamma_i = 360° i / points; wire geometry for the
  // card's constants (epsilon [rad], d [m]; 002 Table 2)
  TailPhysics tail;
  double wire_epsilon = 0.0, wire_d = 0.0;
  // link_harmonics: samples at t = i / sample_rate [s]; link length for the card's constant d [m]
  LinkTailPhysics links;
  double link_length = 0.0;
  // ipmc, ipmc_fin (Bode): frequencies log-spaced from f_min to f_max [Hz], f_i = f_min (f_max/f_min)^(i/(n-1))
  // rounded to 4 significant digits; the model, its parameter block, constants, sensor-chain effects and the
  // level and phase noise in `bode` (sigma: the rms of the two channels' residual sigmas, for the tests)
  BodePhysics bode;
  double f_min = 0.0, f_max = 0.0;
  // Free parameters of the model that the card holds fixed at the simulation's values (the Bode family:
  // the beam-alone refine stems fix kappa_e, which a beam-alone Bode cannot separate from alpha0 and r2;
  // ipmc.h). Empty: the card fixes only what the model's spec fixes.
  std::vector<std::string> card_fixed;
  // What the card says (an experimenter's words: nothing about the effect).
  std::string title, notes;
  // Scenarios that reproduce a paper's tables: where the numbers come from (the card's
  // provenance.source and the truth file's "source") and what was assumed beyond the paper (the truth
  // file's "assumptions"). Empty for the neutral stems.
  std::string source, assumptions;
};

// The fixed table, in the order above.
const std::vector<Scenario>& scenarios();

// nullptr for an unknown stem.
const Scenario* find_scenario(const std::string& stem);

// "drag_100, drag_101, ..." for messages.
std::string scenario_stems();

// "fitbench simulate <stem> --seed <seed> -o datasets/<stem>.csv": the same for every invocation.
std::string generator_command(const Scenario& scenario, std::uint64_t seed);

struct Simulated {
  std::string csv;                    // the data file's bytes
  nlohmann::json card;                // the card (dump(2) + "\n" is the file)
  nlohmann::json truth;               // the truth file (dump(2) + "\n")
  models::Observations observations;  // the same rows in SI, unrounded (constants and units set);
                                      // a multi-output model's channels stacked as core::load_dataset does
  double sigma = 0.0;                 // SI noise std. dev. of the output
  std::size_t channels = 1;           // responses per file row
  // Std. dev. of each channel's RESIDUAL (SI residual units; one entry per output column): sigma for
  // every channel except the Bode family's (ln-magnitude [Np] = level sigma [dB] ln10/20, phase [rad]).
  std::vector<double> channel_sigma;
  // Per-row residual std. dev. as core::load_dataset sets Dataset::row_sigma for the card (the Bode
  // family: a level channel and channels of different sigmas); empty: every row has `sigma`.
  std::vector<double> row_sigma;
};

// Simulates `scenario` with `seed`; `points` > 0 replaces the number of rows (drag: the same speed
// range, more or fewer speeds; decay, link_harmonics: the same sampling rate, a longer or shorter
// record; tail_sine: the full turn in finer or coarser steps).
// Throws InputError for points < 2.
Simulated simulate(const Scenario& scenario, std::uint64_t seed, std::size_t points = 0);

// The simulated rows as a dataset for core::fit (the card's sigma and parameter overrides set), without
// files.
core::Dataset in_memory_dataset(const Simulated& simulated);

// The card and truth files' bytes.
// {"value": value, "unit": unit}: how the truth files write a quantity.
nlohmann::json quantity(double value, const std::string& unit);

std::string card_text(const Simulated& simulated);
std::string truth_text(const Simulated& simulated);

}  // namespace fitbench::sim
