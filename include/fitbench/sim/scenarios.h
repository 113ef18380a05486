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
//   decay_104  decay           outside_library:hardening_spring    β = 1e5 1/m²
//   tail_100   tail_sine       none (clean control)                k = 0.894 rad (θ_max = 51.2°), σ = 0.01 rad
//   tail_101   tail_sine       bias (tail clamped off its zero)    b = 0.03 rad (1.7°)
//   tail_102   tail_sine       saturation (a stop on the mount)    θ_lim = (1 − s) k, s = 0.1 (θ_lim = 46.1°)
//   links_100  link_harmonics  none (clean control, servo drive)   004 Table 2: A = 0.074, 0.519, 0.585 rad,
//                                                                  Δ = 0, −0.49, −1.33 rad, f = 1 Hz,
//                                                                  σ = 0.002 rad
//   links_101  link_harmonics  cam_law (the exact cam chain)       004 Table 3: λ = 4/54, 11.8/26, 6.3/14,
//                                                                  δ = 0, −0.57, −2.35 rad, f = 1 Hz, c_cam = 1
// (drag: 12 speeds (drag_102: 48) evenly from 0.005 to 0.06 m/s, written in cm/s and mN; decay: 600 samples at
// 1 kHz from the release at t = 0, written in s and mm; tail: 72 disc angles 0°, 5°, …, 355°, written in
// degrees, card constants ε = 0.1309 rad and d = 0.1 m (002 Table 2, large tail); links: 200 samples at
// 50 Hz from t = 0 (4 periods), columns t_s, p1_deg, p2_deg, p3_deg, the same σ on every channel, card
// constant d = 0.1 m.) The strengths were chosen so that the base
// model's best fit leaves an RMSE of about 1.5 to 4 times the noise (tests/sim/scenarios_test.cc
// measures it): clearly visible, like a real lab artefact. RMSE/σ of the base fit, shipped seed
// (mean over 50 other seeds): drag_101 3.61 (3.39), drag_102 4.69 (4.63, seeds 1..50; an earlier
// version of this table said 2.20 (2.47), which the shipped file no longer gives), decay_101 3.68 (3.67),
// decay_102 2.57 (2.57), decay_103 2.61 (2.60), decay_104 1.93 (1.94); the controls 0.89 and 0.95.
// Kinematics (mean over the seeds 1..50): tail_101 3.36 (3.16), tail_102 2.69 (2.72), links_101 2.97
// (2.96); the controls tail_100 0.92 (0.99) and links_100 0.99 (0.99). For links_101 the paper's λ, δ
// and the tracking noise of links_100 already give 2.97: σ was not adjusted.
// (tests/sim/scenarios_test.cc, DISABLED_PrintRmseOverSigmaForTheHeaderTable, prints these numbers.)
// Default seeds: drag_100 20261200 (20261201, the first pick, gave a 1-in-70 noise draw, χ²/dof =
// 2.16, unfit for a control), drag_101..102 20261202..03, decay_100..104 20261211..15, tail_100
// 20261220 (20261221, the first pick, gave χ²/dof = 0.64, a 1-in-120 draw), tail_101..102
// 20261222..23, links_100 20261229 (the first pick 20261224 left A1 outside its 95% interval; see
// scenarios.cc for 20261226..28), links_101 20261225.
//
// Base truth of a ring-down released from rest at X (what the decay model's y0, φ mean here):
//   ψ = atan2(ζ, √(1−ζ²)),  φ = −ψ,  y0 = X / cos ψ;  with Coulomb friction y0 = (X − Δ) / cos ψ
//   (the first swing is about +Δ); a second mode: A2 = X2 / cos ψ2, φ2 = −ψ2, ratio = ω2/ω.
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
  std::string model;            // base model: "drag", "decay", "tail_sine" or "link_harmonics"; also
                                // selects the family (columns, units, physics) in scenarios.cc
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
  // tail_sine: disc angles evenly over one turn, gamma_i = 360° i / points; wire geometry for the
  // card's constants (epsilon [rad], d [m]; 002 Table 2)
  TailPhysics tail;
  double wire_epsilon = 0.0, wire_d = 0.0;
  // link_harmonics: samples at t = i / sample_rate [s]; link length for the card's constant d [m]
  LinkTailPhysics links;
  double link_length = 0.0;
  // What the card says (an experimenter's words: nothing about the effect).
  std::string title, notes;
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
};

// Simulates `scenario` with `seed`; `points` > 0 replaces the number of rows (drag: the same speed
// range, more or fewer speeds; decay, link_harmonics: the same sampling rate, a longer or shorter
// record; tail_sine: the full turn in finer or coarser steps).
// Throws InputError for points < 2.
Simulated simulate(const Scenario& scenario, std::uint64_t seed, std::size_t points = 0);

// The simulated rows as a dataset for core::fit (the card's sigma set), without files.
core::Dataset in_memory_dataset(const Simulated& simulated);

// The card and truth files' bytes.
std::string card_text(const Simulated& simulated);
std::string truth_text(const Simulated& simulated);

}  // namespace fitbench::sim
