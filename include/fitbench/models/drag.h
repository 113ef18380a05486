#pragma once
// Model `drag`: quasi-steady drag of a towed body.
//
//     F = ½ ρ C_D S U²                       (000 eq. 3; 001 eq. 18)
//
// Variables:  U  towing speed      [m/s]   (input)
//             F  measured drag     [N]     (output)
// Parameters (order of the block):
//   0  C_D   drag coefficient      [1]     bounds [0, ∞): a drag force opposes the motion
// Constants (card `constants`):
//   S    wetted surface area       [m^2]
//   rho  fluid density             [kg/m^3]
//
// C_D enters linearly, so the least-squares problem has a single minimum; the data-driven start is
// the linear least-squares solution  C_D = Σ F q / Σ q²,  q = ½ ρ S U².
#include <cstddef>
#include <vector>

#include "fitbench/models/model.h"

namespace fitbench::models {

struct Drag {
  static constexpr int kNumParameters = 1;

  double U_m_s;      // observed towing speed
  double F_N;        // observed drag force
  double rho_kg_m3;  // fluid density
  double S_m2;       // wetted surface area

  template <typename T>
  bool operator()(const T* const p, T* residual) const {
    const T& C_D = p[0];
    residual[0] = 0.5 * rho_kg_m3 * S_m2 * U_m_s * U_m_s * C_D - F_N;
    return true;
  }

  static ModelSpec spec() {
    ModelSpec s;
    s.name = "drag";
    s.title = "Drag curve of a towed body";
    s.equation = "F = 1/2 rho C_D S U^2";
    s.reference = "000 eq. 3, 001 eq. 18";
    s.inputs = {{"U", "m/s", "towing speed"}};
    s.output = {"F", "N", "drag force"};
    s.parameters = {{"C_D", "1", 0.1, 0.0, kInf, "drag coefficient"}};
    s.constants = {{"S", "m^2", true, "wetted surface area"},
                   {"rho", "kg/m^3", true, "fluid density"}};
    // 000 Table I: S = 218 cm², ρ = 1000 kg/m³, C_D = 0.12.
    s.example.parameters = {0.12};
    s.example.constants = {{"S", 218e-4}, {"rho", 1000.0}};
    s.example.input_min = 0.005;
    s.example.input_max = 0.06;
    s.example.points = 12;
    return s;
  }

  static Drag observation(const Observations& data, std::size_t i) {
    return Drag{data.variable("U")[i], data.variable("F")[i], data.constant("rho"), data.constant("S")};
  }

  static std::vector<double> initial_guess(const Observations& data) {
    const auto& U = data.variable("U");
    const auto& F = data.variable("F");
    const double k = 0.5 * data.constant("rho") * data.constant("S");
    double num = 0.0, den = 0.0;
    for (std::size_t i = 0; i < U.size(); ++i) {
      const double q = k * U[i] * U[i];
      num += F[i] * q;
      den += q * q;
    }
    const double c = den > 0.0 ? num / den : 0.1;
    return {c > 0.0 ? c : 0.1};
  }
};

}  // namespace fitbench::models
