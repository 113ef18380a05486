#include "scenario_family.h"

#include <cstddef>

namespace fitbench::sim::scenario_detail {
namespace {

// --- drag: towing tank, force against speed ---

std::vector<double> drag_axis(const Scenario& s, std::size_t n) {
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double k = static_cast<double>(i);
    x[i] = s.speed_min + (s.speed_max - s.speed_min) * k / static_cast<double>(n - 1);
  }
  return x;
}

Signal drag_family_signal(const Scenario& s, const std::vector<double>& x, core::NormalSource& noise) {
  return {drag_signal(s.drag, x, s.sigma, noise)};
}

std::map<std::string, double> drag_constants(const Scenario& s) { return {{"S", s.drag.S}, {"rho", s.drag.rho}}; }

json drag_card_constants(const Scenario& s) {
  return {{"S", {{"value", tidy(s.drag.S * 1e4)}, {"unit", "cm^2"}}},
          {"rho", {{"value", tidy(s.drag.rho)}, {"unit", "kg/m^3"}}}};
}

void drag_settings(const Scenario& s, json& j) {
  const DragPhysics& p = s.drag;
  j["C_D"] = quantity(p.C_D, "1");
  j["S"] = quantity(p.S, "m^2");
  j["rho"] = quantity(p.rho, "kg/m^3");
  j["b"] = quantity(p.b, "N.s/m");
  j["c"] = quantity(p.c, "N.s^1.5/m^1.5");
  j["F0"] = quantity(p.F0, "N");
  j["speed_min"] = quantity(s.speed_min, "m/s");
  j["speed_max"] = quantity(s.speed_max, "m/s");
}

json drag_base_truth(const Scenario& s) { return {{"C_D", quantity(s.drag.C_D, "1")}}; }

json drag_effect_truth(const Scenario& s) {
  const std::string& e = s.effect;
  if (e == "offset") return {{"F0", quantity(s.drag.F0, "N")}};
  if (e == "linear_drag") return {{"b", quantity(s.drag.b, "N.s/m")}};
  if (e == "laminar_friction") return {{"c", quantity(s.drag.c, "N.s^1.5/m^1.5")}};
  no_truth(s);
}

std::string drag_physics(const Scenario&) {
  return "towing tank at steady speeds U: F = 1/2 rho C_D S U^2 + b U + c U^1.5 + F0 plus Gaussian noise "
         "(fitbench::core::NormalSource); the base model drag has only the first term";
}

}  // namespace

Family drag_family() {
  return {"drag", {"U", "U_cm_s", "cm/s", "m/s", 100.0}, {{"F", "F_mN", "mN", "N", 1000.0}}, "F", "", drag_axis,
          drag_family_signal, drag_constants, drag_card_constants, drag_settings, drag_base_truth, drag_effect_truth,
          drag_physics};
}

}  // namespace fitbench::sim::scenario_detail
