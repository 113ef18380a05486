#include "scenario_family.h"

#include <cstddef>

namespace fitbench::sim::scenario_detail {
namespace {

// --- link_harmonics: three-link tail, link angles against time (three channels) ---

Signal links_signal(const Scenario& s, const std::vector<double>& x, core::NormalSource& noise) {
  const auto p = link_signal(s.links, x, s.sigma, noise);
  return Signal(p.begin(), p.end());
}

std::map<std::string, double> links_constants(const Scenario& s) { return {{"d", s.link_length}}; }

json links_card_constants(const Scenario& s) { return {{"d", {{"value", tidy(s.link_length)}, {"unit", "m"}}}}; }

bool cam_driven(const Scenario& s) { return s.links.drive == LinkTailPhysics::Drive::cam; }

void links_settings(const Scenario& s, json& j) {
  const bool cam = cam_driven(s);
  j["drive"] = cam ? "cam: one shaft, a chain of spatial cam joints, tan theta_j = lambda_j sin(2 pi f t + delta_j)"
                   : "servo: each link's absolute angle follows p_j = A_j sin(2 pi f t + Delta_j)";
  j["f"] = quantity(cam ? s.links.cam.f : s.links.servo.f, "Hz");
  for (std::size_t i = 0; i < kLinks; ++i) {
    const std::string n = std::to_string(i + 1);
    if (cam) {
      j["lambda" + n] = quantity(s.links.cam.lambda[i], "1");
      j["delta" + n] = quantity(s.links.cam.delta[i], "rad");
    } else {
      j["A" + n] = quantity(s.links.servo.A[i], "rad");
      j["Delta" + n] = quantity(s.links.servo.Delta[i], "rad");
    }
  }
  j["sample_rate"] = quantity(s.sample_rate, "Hz");
  j["link_length"] = quantity(s.link_length, "m");
  j["noise_order"] = "channel after channel: all samples of p1, then p2, then p3 (fitbench/sim/physics.h)";
}

json links_base_truth(const Scenario& s) {
  const HarmonicLinksPhysics h = cam_driven(s) ? small_angle_links(s.links.cam) : s.links.servo;
  json j = {{"f", quantity(h.f, "Hz")}};
  for (std::size_t i = 0; i < kLinks; ++i) {
    const std::string n = std::to_string(i + 1);
    j["A" + n] = quantity(h.A[i], "rad");
    j["Delta" + n] = quantity(h.Delta[i], "rad");
  }
  return j;
}

json links_effect_truth(const Scenario& s) {
  if (s.effect == "cam_law" && cam_driven(s)) return {{"c_cam", quantity(1.0, "1")}};
  no_truth(s);
}

std::string links_physics(const Scenario& s) {
  const std::string noise =
      "; marker tracking adds Gaussian noise (fitbench::core::NormalSource), drawn channel after channel (all "
      "samples of p1, then p2, then p3)";
  if (cam_driven(s)) {
    return "three-link tail driven by one shaft at f through a chain of spatial cam joints, the exact cam law "
           "(004 eq. 5): tan theta_j = lambda_j sin(2 pi f t + delta_j), p1 = theta1, p2 = theta1 + theta2, "
           "p3 = theta1 + theta2 + theta3" +
           noise +
           "; the base model link_harmonics is the small-angle chain, p_j = A_j sin(2 pi f t + Delta_j) with "
           "A_j e^{i Delta_j} = sum_{i<=j} lambda_i e^{i delta_i}";
  }
  return "three-link tail, each joint turned by its own servo so that the absolute link angles follow "
         "p_j = A_j sin(2 pi f t + Delta_j)" +
         noise + "; the base model link_harmonics is this law";
}

}  // namespace

Family link_harmonics_family() {
  return {"link_harmonics",
          {"t", "t_s", "s", "s", 1.0},
          {{"p1", "p1_deg", "deg", "rad", kDegPerRad},
           {"p2", "p2_deg", "deg", "rad", kDegPerRad},
           {"p3", "p3_deg", "deg", "rad", kDegPerRad}},
          "p", "link", time_axis, links_signal, links_constants, links_card_constants, links_settings, links_base_truth,
          links_effect_truth, links_physics};
}

}  // namespace fitbench::sim::scenario_detail
