#include "scenario_family.h"

#include <cstddef>

#include "fitbench/models/kinematics.h"

namespace fitbench::sim::scenario_detail {
namespace {

// --- tail_sine: wire-driven tail, tail angle against disc angle ---

// γ_i = 360° i / n, evenly over one turn (written in degrees).
std::vector<double> disc_axis(const Scenario&, std::size_t n) {
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = 360.0 * static_cast<double>(i) / static_cast<double>(n) / kDegPerRad;
  return x;
}

Signal tail_family_signal(const Scenario& s, const std::vector<double>& x, core::NormalSource& noise) {
  return {tail_signal(s.tail, x, s.sigma, noise)};
}

std::map<std::string, double> tail_constants(const Scenario& s) {
  return {{"epsilon", s.wire_epsilon}, {"d", s.wire_d}};
}

json tail_card_constants(const Scenario& s) {
  return {{"epsilon", {{"value", tidy(s.wire_epsilon)}, {"unit", "rad"}}},
          {"d", {{"value", tidy(s.wire_d)}, {"unit", "m"}}}};
}

void tail_settings(const Scenario& s, json& j) {
  const TailPhysics& p = s.tail;
  j["k"] = quantity(p.k, "rad");
  j["b"] = quantity(p.b, "rad");
  if (std::isfinite(p.theta_limit)) {
    j["theta_limit"] = quantity(p.theta_limit, "rad");
  } else {
    j["theta_limit"] = "none (no stop)";
  }
  j["disc_angles"] = "gamma_i = 360 deg i / points, i = 0 .. points - 1 (one turn)";
  j["epsilon"] = quantity(s.wire_epsilon, "rad");
  j["d"] = quantity(s.wire_d, "m");
  j["lever_arm"] = quantity(models::kinematics::wire_tail_lever_arm_m(p.k, s.wire_epsilon, s.wire_d), "m");
}

json tail_base_truth(const Scenario& s) {
  return {{"k", quantity(s.tail.k, "rad")}, {"gamma0", quantity(0.0, "rad")}};
}

json tail_effect_truth(const Scenario& s) {
  const std::string& e = s.effect;
  if (e == "bias") return {{"b", quantity(s.tail.b, "rad")}};
  if (e == "saturation") return {{"s", quantity(tidy(1.0 - s.tail.theta_limit / s.tail.k), "1")}};
  no_truth(s);
}

std::string tail_physics(const Scenario&) {
  return "wire-driven tail read at rest at disc angles gamma: the wire transmission gives k sin gamma (002 eqs. 30 "
         "and 32), the tail clamped on its shaft b off the body axis, a stop on the mount at +-theta_limit from the "
         "tail's own zero (none when theta_limit is absent): theta = b + clip(k sin gamma, +-theta_limit), plus "
         "Gaussian noise (fitbench::core::NormalSource) in disc-angle order; the base model tail_sine is "
         "k sin(gamma + gamma0) with gamma0 fixed at 0";
}

}  // namespace

Family tail_sine_family() {
  return {"tail_sine",
          {"gamma", "gamma_deg", "deg", "rad", kDegPerRad},
          {{"theta", "theta_deg", "deg", "rad", kDegPerRad}},
          "theta", "", disc_axis, tail_family_signal, tail_constants, tail_card_constants, tail_settings, tail_base_truth,
          tail_effect_truth, tail_physics};
}

}  // namespace fitbench::sim::scenario_detail
