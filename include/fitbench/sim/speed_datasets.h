#pragma once
// Swimming speed against drive frequency of 000's robotic fish with each of its four hybrid tails
// (000 §IV-C, Fig. 12: square-wave voltage of 3.3 V amplitude, the fish swimming freely, a timer over a
// marked stretch of the tank). Synthetic, labelled as such: the noise-free speed is the forward model
// of sim/forward.h (000 eq. 52 with its first three odd harmonics, Lighthill's thrust balanced by the
// body drag of 000 Table I: C_D = 0.12, S = 218 cm², ρ = 1000 kg/m³, β = 1) applied to the generating
// parameters of the tail's Bode dataset (scenarios.h: ipmc_000_tail1..4, the same κe, α0, r2, Γ2).
// Their use: `fitbench predict` of the tail's Bode FIT must reproduce them (tests/sim/speed_datasets_test.cc).
//
// File `datasets/speed_000_tail<N>.csv` (written by `fitbench simulate speed_000_tail<N> -o ...`):
//   # comment lines: what was measured, the drive, the drag used, the noise; the generator command
//   f_Hz,U_mm_per_s                  10 frequencies 0.2, 0.4, …, 2.0 Hz; speed in mm/s, 4 decimals
// and its truth file `datasets/truth/speed_000_tail<N>.truth.json`: the noise-free speeds [m/s], the
// tail's parameters and constants (SI, with units), the drive, the drag, σ and the seed. There is no
// card: no model is fitted to these speeds; they check the Bode fit's predictions.
// Noise: σ = 0.5 mm/s on every speed (a stopwatch over about 20 cm: a few per cent of 10–20 mm/s),
// normal, seeded (core::NormalSource); the same seed gives the same bytes.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fitbench/core/fit.h"
#include "fitbench/sim/forward.h"

namespace fitbench::sim {

struct SpeedDataset {
  std::string stem;       // "speed_000_tail1"
  std::string bode_stem;  // the tail's Bode scenario, "ipmc_000_tail1"
  std::uint64_t seed = 0; // the shipped file's
};

// speed_000_tail1..4.
const std::vector<SpeedDataset>& speed_datasets();
// nullptr for an unknown stem.
const SpeedDataset* find_speed_dataset(const std::string& stem);
// "speed_000_tail1, ..." for messages.
std::string speed_dataset_stems();

// What the generator holds fixed: the drive, the drag, β, the frequencies [Hz] and σ [m/s].
forward::Drive speed_drive();           // square wave, 3.3 V, 3 odd harmonics
forward::BodyDrag speed_drag();         // 000 Table I
std::vector<double> speed_frequencies_hz();
constexpr double kSpeedSigma_m_s = 0.5e-3;

// A fit (model, status converged, parameters and constants with values and SI units; nothing else)
// holding the generating parameters of `bode_stem`'s scenario: what TailModel::from_fit reads.
core::FitResult generating_tail_fit(const std::string& bode_stem);
// The same as the truth file's `tail` member: {"model", "status", "parameters" and "constants":
// {name: {"value", "unit"}}}.
nlohmann::json generating_tail_json(const std::string& bode_stem);

struct SimulatedSpeed {
  std::string csv;                 // the data file's bytes
  nlohmann::json truth;            // the truth file (dump(2) + "\n")
  std::vector<double> f_hz;        // the frequencies
  std::vector<double> clean_m_s;   // noise-free speeds [m/s]
  std::vector<double> noisy_m_s;   // as written (rounded to the file's 4 decimals of mm/s) [m/s]
};

// Throws InputError for a stem the table lacks.
SimulatedSpeed simulate_speed(const SpeedDataset& dataset, std::uint64_t seed);

}  // namespace fitbench::sim
