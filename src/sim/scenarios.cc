#include "fitbench/sim/scenarios.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "fitbench/errors.h"

namespace fitbench::sim {
namespace {

using nlohmann::json;

constexpr double kPi = 3.14159265358979323846;

// What the card says; the same for every stem of a rig.
const char* const kDragTitle = "Drag of the prototype body, towing tank, load cell";
const char* const kDragNotes =
    "Body towed at 12 steady speeds from 0.5 to 6 cm/s in fresh water at 1000 kg/m^3; wetted surface "
    "218 cm^2; each force is the mean over the steady part of the run; load cell noise about 0.02 mN.";
const char* const kDecayTitle = "IPMC strip ring-down in water, laser displacement sensor, 1 kHz";
const char* const kDecayNotes =
    "Tip of a cantilevered IPMC strip in water, held at about 1 mm and released from rest at t = 0; "
    "600 samples at 1 kHz; sensor noise about 2 um.";

Scenario drag_scenario(const std::string& stem, std::uint64_t seed) {
  Scenario s;
  s.stem = stem;
  s.model = "drag";
  s.seed = seed;
  s.sigma = 2e-5;
  s.points = 12;
  s.drag.C_D = 0.12;
  s.drag.S = 218e-4;
  s.drag.rho = 1000.0;
  s.speed_min = 0.005;
  s.speed_max = 0.06;
  s.title = kDragTitle;
  s.notes = kDragNotes;
  return s;
}

Scenario decay_scenario(const std::string& stem, std::uint64_t seed) {
  Scenario s;
  s.stem = stem;
  s.model = "decay";
  s.seed = seed;
  s.sigma = 2e-6;
  s.points = 600;
  s.ring.omega = 54.0;
  s.ring.zeta = 0.14;
  s.ring.X1 = 1e-3;
  s.sample_rate = 1000.0;
  s.title = kDecayTitle;
  s.notes = kDecayNotes;
  return s;
}

std::vector<Scenario> make_table() {
  std::vector<Scenario> t;
  t.push_back(drag_scenario("drag_100", 20261200));

  t.push_back(drag_scenario("drag_101", 20261202));
  t.back().effect = "offset";
  t.back().drag.F0 = 1e-4;
  t.back().effect_physics =
      "the load cell's zero is off by a constant force F0 at every speed (re-zeroed with a preload on it)";

  t.push_back(drag_scenario("drag_102", 20261203));
  t.back().effect = "linear_drag";
  // U and U^1.5 are 99% correlated over this speed range once U² is fitted: telling a linear term
  // from laminar friction needs a fine sweep (48 speeds) and a clear term (b U = 0.3 mN at 3 cm/s).
  t.back().points = 48;
  t.back().notes =
      "Body towed at 48 steady speeds from 0.5 to 6 cm/s in fresh water at 1000 kg/m^3; wetted surface "
      "218 cm^2; each force is the mean over the steady part of the run; load cell noise about 0.02 mN.";
  t.back().drag.b = 1e-2;
  t.back().effect_physics =
      "a viscous force b U linear in speed (creeping flow past the towing strut and appendages), on top of "
      "the quadratic drag";

  t.push_back(decay_scenario("decay_100", 20261211));

  t.push_back(decay_scenario("decay_101", 20261212));
  t.back().effect = "quadratic_damping";
  t.back().ring.kappa = 150.0;
  t.back().effect_physics =
      "form drag of the strip in water: a damping force kappa |x1'| x1' quadratic in velocity, so large "
      "swings decay faster than the exponential envelope";

  t.push_back(decay_scenario("decay_102", 20261213));
  t.back().effect = "coulomb_friction";
  t.back().ring.Delta = 3e-6;
  t.back().effect_physics =
      "dry (Coulomb) friction in the clamp: a constant force against the motion, omega^2 Delta sign(x1'), "
      "which takes 4 Delta of amplitude per cycle and holds the strip where the spring force falls below "
      "it at a velocity zero";

  t.push_back(decay_scenario("decay_103", 20261214));
  t.back().effect = "second_mode";
  t.back().ring.X2 = 0.03e-3;
  t.back().ring.omega2 = 6.3 * 54.0;
  t.back().ring.zeta2 = 0.05;
  t.back().effect_physics =
      "the tap also excites the second bending mode, x2 = X2 at release, at omega2 = 6.3 omega (clamped "
      "beam: (4.6941/1.8751)^2 = 6.27) with damping ratio zeta2; the sensor sees x1 + x2";

  t.push_back(decay_scenario("decay_104", 20261215));
  t.back().effect = "outside_library:hardening_spring";
  t.back().ring.beta = 1e5;
  t.back().effect_physics =
      "a hardening spring, restoring force omega^2 x1 (1 + beta x1^2): the frequency rises with the "
      "amplitude (by 3/8 beta A^2, 3.75% at the release) and falls to omega as the swing decays; no "
      "effect of the library describes it";
  return t;
}

json quantity(double value, const std::string& unit) { return {{"value", value}, {"unit", unit}}; }

// Rounds to 12 significant digits: 2e-6 m in mm is 0.002, not 0.0019999999999999996.
double tidy(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return std::strtod(buf, nullptr);
}

std::string number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// ψ = atan2(ζ, √(1−ζ²)): a release from rest is A e^{−ζωt} cos(ω_d t − ψ) with A = X / cos ψ.
double release_phase(double zeta) { return std::atan2(zeta, std::sqrt(1.0 - zeta * zeta)); }

std::vector<double> sample_axis(const Scenario& s, std::size_t n) {
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double k = static_cast<double>(i);
    x[i] = s.model == "drag" ? s.speed_min + (s.speed_max - s.speed_min) * k / static_cast<double>(n - 1)
                             : k / s.sample_rate;
  }
  return x;
}

json settings(const Scenario& s, std::size_t n) {
  json j;
  j["points"] = n;
  if (s.model == "drag") {
    const DragPhysics& p = s.drag;
    j["C_D"] = quantity(p.C_D, "1");
    j["S"] = quantity(p.S, "m^2");
    j["rho"] = quantity(p.rho, "kg/m^3");
    j["b"] = quantity(p.b, "N.s/m");
    j["c"] = quantity(p.c, "N.s^1.5/m^1.5");
    j["F0"] = quantity(p.F0, "N");
    j["speed_min"] = quantity(s.speed_min, "m/s");
    j["speed_max"] = quantity(s.speed_max, "m/s");
  } else {
    const RingDownPhysics& p = s.ring;
    j["omega"] = quantity(p.omega, "rad/s");
    j["zeta"] = quantity(p.zeta, "1");
    j["kappa"] = quantity(p.kappa, "1/m");
    j["beta"] = quantity(p.beta, "1/m^2");
    j["Delta"] = quantity(p.Delta, "m");
    j["X1"] = quantity(p.X1, "m");
    j["X2"] = quantity(p.X2, "m");
    j["omega2"] = quantity(p.omega2, "rad/s");
    j["zeta2"] = quantity(p.zeta2, "1");
    j["sensor_offset"] = quantity(p.offset, "m");
    j["sensor_drift"] = quantity(p.drift, "m/s");
    j["sample_rate"] = quantity(s.sample_rate, "Hz");
    j["integrator"] =
        "classical RK4 from rest at t = 0, substep = sample spacing / n with n >= 10 and substep <= "
        "(shortest period)/200; velocity zeros of x1 located by bisection when Delta > 0 or kappa > 0 "
        "(fitbench/sim/physics.h)";
  }
  return j;
}

json base_truth(const Scenario& s) {
  if (s.model == "drag") return {{"C_D", quantity(s.drag.C_D, "1")}};
  const RingDownPhysics& p = s.ring;
  const double psi = release_phase(p.zeta);
  double y0 = (p.X1 - std::copysign(p.Delta, p.X1)) / std::cos(psi), phi = -psi;
  if (y0 < 0.0) {  // the model keeps y0 >= 0 and puts the sign in φ
    y0 = -y0;
    phi += phi > 0.0 ? -kPi : kPi;
  }
  return {{"y0", quantity(y0, "m")},
          {"zeta", quantity(p.zeta, "1")},
          {"omega", quantity(p.omega, "rad/s")},
          {"phi", quantity(phi, "rad")},
          {"offset", quantity(p.offset, "m")}};
}

json effect_truth(const Scenario& s) {
  const std::string& e = s.effect;
  if (e.empty()) return nullptr;
  if (e == "offset") return {{"F0", quantity(s.drag.F0, "N")}};
  if (e == "linear_drag") return {{"b", quantity(s.drag.b, "N.s/m")}};
  if (e == "laminar_friction") return {{"c", quantity(s.drag.c, "N.s^1.5/m^1.5")}};
  if (e == "quadratic_damping") return {{"kappa", quantity(s.ring.kappa, "1/m")}};
  if (e == "coulomb_friction") return {{"Delta", quantity(s.ring.Delta, "m")}};
  if (e == "drift") return {{"d", quantity(s.ring.drift, "m/s")}};
  if (e == "second_mode") {
    const double psi2 = release_phase(s.ring.zeta2);
    return {{"A2", quantity(s.ring.X2 / std::cos(psi2), "m")},
            {"zeta2", quantity(s.ring.zeta2, "1")},
            {"ratio", quantity(s.ring.omega2 / s.ring.omega, "1")},
            {"phi2", quantity(-psi2, "rad")}};
  }
  if (e == "outside_library:hardening_spring") {
    return {{"beta", quantity(s.ring.beta, "1/m^2")},
            {"note", "no effect of the library has this parameter: beta of the simulated spring force "
                     "omega^2 x1 (1 + beta x1^2)"}};
  }
  throw std::logic_error("sim: scenario " + s.stem + " has an effect without truth: " + e);
}

std::string physics_text(const Scenario& s) {
  if (s.model == "drag") {
    return "towing tank at steady speeds U: F = 1/2 rho C_D S U^2 + b U + c U^1.5 + F0 plus Gaussian noise "
           "(fitbench::core::NormalSource); the base model drag has only the first term";
  }
  return "ring-down of a cantilever released from rest at x1 = X1, x2 = X2: x1'' + 2 zeta omega x1' + kappa "
         "|x1'| x1' + omega^2 x1 (1 + beta x1^2) = -omega^2 Delta sign(x1') (sticking at a velocity zero "
         "where |x1 (1 + beta x1^2)| <= Delta), x2'' + 2 zeta2 omega2 x2' + omega2^2 x2 = 0, integrated by "
         "RK4; sensor y = x1 + x2 + offset + drift t plus Gaussian noise (fitbench::core::NormalSource); "
         "the base model decay is the linear first mode with a sensor offset";
}

}  // namespace

const std::vector<Scenario>& scenarios() {
  static const std::vector<Scenario> table = make_table();
  return table;
}

const Scenario* find_scenario(const std::string& stem) {
  for (const auto& s : scenarios()) {
    if (s.stem == stem) return &s;
  }
  return nullptr;
}

std::string scenario_stems() {
  std::string list;
  for (const auto& s : scenarios()) list += (list.empty() ? "" : ", ") + s.stem;
  return list;
}

std::string generator_command(const Scenario& s, std::uint64_t seed) {
  return "fitbench simulate " + s.stem + " --seed " + std::to_string(seed) + " -o datasets/" + s.stem + ".csv";
}

Simulated simulate(const Scenario& s, std::uint64_t seed, std::size_t points) {
  const std::size_t n = points ? points : s.points;
  if (n < 2) throw InputError("simulate " + s.stem + ": points", "need at least 2 rows (got " + std::to_string(n) + ")");
  const bool drag = s.model == "drag";
  const std::vector<double> x = sample_axis(s, n);
  core::NormalSource noise(seed);
  const std::vector<double> y =
      drag ? drag_signal(s.drag, x, s.sigma, noise) : ring_down_signal(s.ring, x, s.sigma, noise);

  // File columns: drag in cm/s and mN, decay in s and mm.
  const std::string x_name = drag ? "U" : "t", y_name = drag ? "F" : "y";
  const std::string x_column = drag ? "U_cm_s" : "t_s", y_column = drag ? "F_mN" : "y_mm";
  const std::string x_unit = drag ? "cm/s" : "s", y_unit = drag ? "mN" : "mm";
  const double x_scale = drag ? 100.0 : 1.0, y_scale = 1000.0;  // file unit per SI unit

  Simulated out;
  out.sigma = s.sigma;
  std::ostringstream csv;
  csv << "# " << s.title << "\n";
  csv << "# synthetic data: fitbench simulate " << s.stem << " --seed " << seed << "\n";
  csv << x_column << "," << y_column << "\n";
  for (std::size_t i = 0; i < n; ++i) csv << number(x[i] * x_scale) << "," << number(y[i] * y_scale) << "\n";
  out.csv = csv.str();

  auto& obs = out.observations;
  obs.variables[x_name] = x;
  obs.variables[y_name] = y;
  obs.units[x_name] = drag ? "m/s" : "s";
  obs.units[y_name] = drag ? "N" : "m";
  if (drag) obs.constants = {{"S", s.drag.S}, {"rho", s.drag.rho}};

  json& card = out.card;
  card["model"] = s.model;
  card["title"] = s.title;
  card["notes"] = s.notes;
  card["columns"] = {{x_name, {{"column", x_column}, {"unit", x_unit}}},
                     {y_name, {{"column", y_column}, {"unit", y_unit}, {"sigma", tidy(s.sigma * y_scale)}}}};
  if (drag) {
    card["constants"] = {{"S", {{"value", tidy(s.drag.S * 1e4)}, {"unit", "cm^2"}}},
                         {"rho", {{"value", tidy(s.drag.rho)}, {"unit", "kg/m^3"}}}};
  }
  const std::string truth_path = "truth/" + s.stem + ".truth.json";
  card["provenance"] = {{"kind", "synthetic"},
                        {"generator", generator_command(s, seed)},
                        {"seed", seed},
                        {"truth", truth_path},
                        {"note", "generator, seed and true values are in the truth file; the fit never reads it"}};

  json& truth = out.truth;
  truth["stem"] = s.stem;
  truth["model"] = s.model;
  truth["generator"] = generator_command(s, seed);
  truth["seed"] = seed;
  truth["physics"] = physics_text(s);
  truth["effect"] = s.effect.empty() ? json(nullptr) : json(s.effect);
  truth["effect_physics"] = s.effect.empty() ? json("none: a clean control") : json(s.effect_physics);
  truth["noise_sigma"] = quantity(s.sigma, drag ? "N" : "m");
  truth["settings"] = settings(s, n);
  truth["base_truth"] = base_truth(s);
  truth["effect_truth"] = effect_truth(s);
  truth["data"] = {{"file", s.stem + ".csv"}, {"card", s.stem + ".json"}};
  truth["note"] = "the answer key of a simulated dataset: the card and the data do not name the effect, and the fit "
                  "never reads this file";
  return out;
}

core::Dataset in_memory_dataset(const Simulated& simulated) {
  core::Dataset ds;
  ds.data = simulated.observations;
  ds.output_sigma = simulated.sigma;
  ds.rows_in_file = ds.data.size();
  ds.card.path = "(memory)";
  ds.card.data_path = "(memory)";
  ds.card.model = simulated.card.value("model", "");
  ds.card.title = simulated.card.value("title", "");
  ds.card.provenance = simulated.card.value("provenance", json::object());
  return ds;
}

std::string card_text(const Simulated& simulated) { return simulated.card.dump(2) + "\n"; }
std::string truth_text(const Simulated& simulated) { return simulated.truth.dump(2) + "\n"; }

}  // namespace fitbench::sim
