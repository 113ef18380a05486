#pragma once
// Simulated swimming experiments of 002's wire-driven fish for the `swimmer` model
// (models/swimmer.h): steady swimming at operating points (disc diameter d with its wire-law lever
// a, disc speed w), measured by an overhead camera as in 002 §4.2. Synthetic, labelled as such: the
// noise-free responses are the swimmer model at the true coefficients of `swimmer_truth()` with the
// shipped cards' constants (Swimmer::example_constants()), plus seeded normal noise
// (core::NormalSource; the same seed gives the same bytes).
//   swim_002_speed      002's 22 operating points (d1 = 0.07 m, a1 = 0.0401 m and d2 = 0.10 m,
//                       a2 = 0.0325 m, eleven disc speeds each from 3.6 to 14 rad/s), speed only
//   swim_002_speed_yaw  the same points, speed and the head's yaw amplitude
//   swim_002_rich       what the experiment ranking of swim_002_speed_yaw recommends (README,
//                       "The swimmer model"): the same points, speed and yaw swimming freely, then
//                       held at the nose on a force-torque sensor: the first-harmonic amplitudes of
//                       the lateral force and of the yaw moment about the nose
// Noise (one measurement at each point, a camera tracker over a few cycles): speed σ = 5 mm/s,
// yaw σ = 0.5°; tethered: force σ = 0.1 N, moment σ = 0.05 N m (the ranking's own precisions,
// Swimmer::kProposedSigma*). Files: `datasets/<stem>.csv` (d_m, a_m, w_rad_s, then U_cm_s,
// yaw_deg, side_force_N, tether_moment_N_m as measured), its card `<stem>.json` (a global stage
// of kSwimGlobalEvaluations; all fifteen coefficients free as in 002, except in swim_002_rich, which
// holds the three tail frictions as the model does by default: freed, its polish ran 1500 iterations
// along a flat valley without converging) and `truth/<stem>.truth.json` (the
// generator, seed, true coefficients, noise and noise-free responses; no fit opens it).
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace fitbench::sim {

struct SwimDataset {
  std::string stem;
  std::uint64_t seed = 0;
  std::string title;
  bool yaw = false, tether = false;  // channels beyond the speed
  std::vector<double> d_m, a_m, w_rad_s;  // the operating points
};

const std::vector<SwimDataset>& swim_datasets();
const SwimDataset* find_swim_dataset(const std::string& stem);  // nullptr when unknown
std::string swim_dataset_stems();

// The true coefficients, the model's parameter order (its example).
std::vector<double> swimmer_truth();

inline constexpr double kSwimSigmaSpeed_m_s = 0.005;
inline constexpr double kSwimSigmaYaw_deg = 0.5;
// The cards' global budget (card "global": {"max_evaluations": ...}): the multistart's screened and
// polished starts; the valley of equal minima is reached by the first polishes.
inline constexpr int kSwimGlobalEvaluations = 6000;

struct SimulatedSwim {
  std::string csv;
  std::string card;   // text, dump(2) + "\n"
  nlohmann::json truth;
};

// `truth_file`: the truth file's path relative to the card (the card names it).
SimulatedSwim simulate_swim(const SwimDataset& dataset, std::uint64_t seed, const std::string& csv_name,
                            const std::string& truth_file);

}  // namespace fitbench::sim
