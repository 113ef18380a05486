#include "scenario_family.h"

#include <algorithm>
#include <cstddef>

#include "fitbench/models/registry.h"

namespace fitbench::sim::scenario_detail {
namespace {

// --- ipmc, ipmc_fin: Bode experiment, magnitude and phase of the displacement per volt ---

// ln(10)/20: a level of 1 dB is 0.1151... Np (the loader's constant, core/dataset.cc).
constexpr double kNepersPerDecibel = 0.11512925464970229;

double round4(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return std::strtod(buf, nullptr);
}

// f_i = f_min (f_max/f_min)^(i/(n-1)) [Hz], rounded to 4 significant digits (what a function generator is set to).
std::vector<double> bode_axis(const Scenario& s, std::size_t n) {
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = round4(s.f_min * std::pow(s.f_max / s.f_min, static_cast<double>(i) / static_cast<double>(n - 1)));
  }
  return x;
}

Signal bode_family_signal(const Scenario& s, const std::vector<double>& x, core::NormalSource& noise) {
  BodeSignal b = bode_signal(s.bode, x, noise);
  return {std::move(b.magnitude), std::move(b.phase)};
}

// |H| [m/V] as the level 20 lg(|H| / 1 mm/V) [dB(mm/V)].
double level_dB_mm_per_V(double magnitude_m_per_V) { return 20.0 * std::log10(magnitude_m_per_V * 1000.0); }

std::map<std::string, double> bode_constants(const Scenario& s) { return s.bode.constants; }

// The card's unit of each constant and the card value per SI value.
struct CardUnit {
  const char* unit;
  double per_si;
};
const std::map<std::string, CardUnit>& bode_card_units() {
  static const std::map<std::string, CardUnit> units = {
      {"L", {"mm", 1e3}},     {"W", {"mm", 1e3}},           {"h", {"um", 1e6}},       {"T", {"K", 1.0}},
      {"C_minus", {"mol/m^3", 1.0}}, {"mu_v", {"kg/m", 1.0}}, {"rho", {"kg/m^3", 1.0}}, {"L0", {"mm", 1e3}},
      {"L1", {"mm", 1e3}},    {"b0", {"mm", 1e3}},          {"b1", {"mm", 1e3}}};
  return units;
}

json bode_card_constants(const Scenario& s) {
  json j = json::object();
  for (const auto& [name, v] : s.bode.constants) {
    const CardUnit& u = bode_card_units().at(name);
    j[name] = {{"value", tidy(v * u.per_si)}, {"unit", u.unit}};
  }
  return j;
}

const models::ModelSpec& bode_spec(const Scenario& s) {
  const models::Model* m = models::Registry::instance().find(s.model);
  if (!m) throw std::logic_error("sim: scenario " + s.stem + ": model " + s.model + " is not registered");
  return m->spec;
}

// The card holds the model's fixed parameters at the simulation's values, in their SI units.
json bode_card_parameters(const Scenario& s) {
  json j = json::object();
  const auto& ps = bode_spec(s).parameters;
  for (std::size_t k = 0; k < ps.size(); ++k) {
    const bool card_fixed =
        std::find(s.card_fixed.begin(), s.card_fixed.end(), ps[k].name) != s.card_fixed.end();
    if (!ps[k].fixed && !card_fixed) continue;
    j[ps[k].name] = {{"initial", s.bode.parameters.at(k)}, {"fixed", true}, {"unit", ps[k].unit}};
  }
  return j;
}

double bode_card_sigma(const Scenario& s, std::size_t channel) {
  return channel == 0 ? s.bode.level_sigma_dB : s.bode.phase_sigma * kDegPerRad;
}

double bode_residual_sigma(const Scenario& s, std::size_t channel) {
  return channel == 0 ? kNepersPerDecibel * s.bode.level_sigma_dB : s.bode.phase_sigma;
}

json bode_truth_noise(const Scenario& s) {
  return {{"value", s.sigma},
          {"unit", "1"},
          {"note", "rms of the two channels' residual std. devs. (ln|H| [Np] and phase [rad]), for comparing "
                   "an unweighted rmse; the noise itself is on each channel as below"},
          {"level", quantity(s.bode.level_sigma_dB, "dB")},
          {"level_nepers", quantity(kNepersPerDecibel * s.bode.level_sigma_dB, "1")},
          {"phase", quantity(s.bode.phase_sigma, "rad")},
          {"phase_deg", quantity(tidy(s.bode.phase_sigma * kDegPerRad), "deg")}};
}

void bode_settings(const Scenario& s, json& j) {
  const BodePhysics& p = s.bode;
  j["f_min"] = quantity(s.f_min, "Hz");
  j["f_max"] = quantity(s.f_max, "Hz");
  j["frequencies"] = "f_i = f_min (f_max/f_min)^(i/(points-1)), i = 0 .. points - 1, rounded to 4 significant digits";
  j["drive_amplitude"] = quantity(3.3, "V");
  j["level_sigma"] = quantity(p.level_sigma_dB, "dB");
  j["phase_sigma"] = quantity(p.phase_sigma, "rad");
  j["tau_d"] = quantity(p.tau_d, "s");
  j["b_br"] = quantity(p.b_br, "1");
  j["tau_br"] = quantity(p.tau_br, "s");
  for (const auto& [name, v] : p.constants) {
    std::string unit;
    for (const auto& c : bode_spec(s).constants) {
      if (c.name == name) unit = c.si_unit;
    }
    j["constant_" + name] = quantity(v, unit);
  }
  j["noise_order"] = "every level in frequency order, then every phase (fitbench/sim/physics.h)";
  j["phase_branch"] = "unwrapped along the frequencies from the principal value at f_min";
}

json bode_base_truth(const Scenario& s) {
  json j = json::object();
  const auto& ps = bode_spec(s).parameters;
  for (std::size_t k = 0; k < ps.size(); ++k) j[ps[k].name] = quantity(s.bode.parameters.at(k), ps[k].unit);
  return j;
}

json bode_effect_truth(const Scenario& s) {
  if (s.effect == "delay") return {{"tau_d", quantity(s.bode.tau_d, "s")}};
  if (s.effect == "back_relaxation") {
    return {{"b_br", quantity(s.bode.b_br, "1")}, {"tau_br", quantity(s.bode.tau_br, "s")}};
  }
  no_truth(s);
}

std::string bode_physics(const Scenario& s) {
  const bool fin = s.model == "ipmc_fin";
  return std::string("sinusoidal drive at each frequency f, the response reduced to magnitude and phase: H = model ") +
         s.model + "'s response(p, f) at the base truth and the constants (" +
         (fin ? "000 eqs. 33-48: the IPMC loaded by the rigid fin's fluid force, displacement at the fin tip L1"
              : "000 eqs. 14-31, first bending mode: displacement at the IPMC tip") +
         "), times the sensor chain e^{-j 2 pi f tau_d} and the actuator's back-relaxation (1 - b_br/(1 + j 2 pi f "
         "tau_br)); measured level 20 lg(|H|/1 mm/V) plus Gaussian noise of level_sigma [dB] and phase (unwrapped) "
         "plus Gaussian noise of phase_sigma [rad] (fitbench::core::NormalSource, every level then every phase); "
         "the base model " + s.model + " is H alone";
}

}  // namespace

Family bode_family(const std::string& model) {
  return {model, {"f", "f_Hz", "Hz", "Hz", 1.0},
          {{"mag", "mag_dB", "dB(mm/V)", "m/V", 1.0, level_dB_mm_per_V}, {"phase", "phase_deg", "deg", "rad", kDegPerRad}},
          "H", "component", bode_axis, bode_family_signal, bode_constants, bode_card_constants, bode_settings,
          bode_base_truth, bode_effect_truth, bode_physics, "1", bode_card_parameters, bode_card_sigma,
          bode_residual_sigma, bode_truth_noise};
}

}  // namespace fitbench::sim::scenario_detail
