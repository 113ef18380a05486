#pragma once
// What the pieces of the scenario simulator share (scenarios.h is the public contract): the
// description of a model family (the file columns and their units, the sampling, the physics that
// makes the signal, and what the truth file says), one per base model, and the small helpers the
// table, the families and the writer all use.
//   scenario_table.cc                 the fixed table of scenarios (scenarios(), find_scenario, ...)
//   scenario_drag.cc, scenario_decay.cc, scenario_tail_sine.cc, scenario_link_harmonics.cc,
//   scenario_bode.cc                  one family each (ipmc and ipmc_fin share the Bode family)
//   scenario_writer.cc                simulate(): the CSV, the card, the truth file, the observations
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fitbench/constants.h"
#include "fitbench/sim/scenarios.h"

namespace fitbench::sim::scenario_detail {

using nlohmann::json;

constexpr double kDegPerRad = 180.0 / kPi;

// A number as the card's text writes it ("18", "65", "0.0414").
inline std::string number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// Rounds to 12 significant digits: 2e-6 m in mm is 0.002, not 0.0019999999999999996.
inline double tidy(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return std::strtod(buf, nullptr);
}

// ---------------------------------------------------------------------------------------------
// Model families. Each base model's scenarios share one description: the file columns and their
// units, the sampling, the physics that makes the signal, and what the truth file says. Adding a
// family is one more entry in families(), not another branch in simulate().

// A model variable as the file holds it.
struct Column {
  std::string variable;  // model variable, the card's key ("U"; a channel name for a multi-output model)
  std::string column;    // file column header ("U_cm_s")
  std::string unit;      // unit in the file and on the card ("cm/s")
  std::string si_unit;   // SI unit of the variable ("m/s")
  double scale;          // file value per SI value (100)
  double (*to_file)(double si) = nullptr;  // the file value when not si * scale (a level in dB)
};

using Signal = std::vector<std::vector<double>>;  // one vector per output column, SI

struct Family {
  std::string model;
  Column input;
  std::vector<Column> outputs;   // one output column, or one per channel of a multi-output model
  std::string output_variable;   // the model's output ("F"; "p" for the stacked channels)
  std::string channel_variable;  // multi-output only: the channel number's variable ("link")
  std::vector<double> (*axis)(const Scenario&, std::size_t n);                        // input, SI
  Signal (*signal)(const Scenario&, const std::vector<double>& x, core::NormalSource&);  // outputs, SI
  std::map<std::string, double> (*constants)(const Scenario&);  // SI constants of the observations
  json (*card_constants)(const Scenario&);                       // the card's "constants"; null: none
  void (*settings)(const Scenario&, json& settings);             // adds to {"points": n}
  json (*base_truth)(const Scenario&);
  json (*effect_truth)(const Scenario&);  // only for a scenario with an effect
  std::string (*physics)(const Scenario&);
  // Optional (nullptr / empty: the defaults of the families above).
  std::string output_unit = "";                                  // SI unit of the output; "": outputs[0]'s
  json (*card_parameters)(const Scenario&) = nullptr;            // the card's "parameters"
  double (*card_sigma)(const Scenario&, std::size_t) = nullptr;  // a channel's card sigma; else sigma*scale
  // A channel's residual std. dev. (SI residual units): set, the rows are weighted one by one
  // (Simulated::row_sigma, as the loader does for these cards); else every row has `sigma`.
  double (*residual_sigma)(const Scenario&, std::size_t) = nullptr;
  json (*truth_noise)(const Scenario&) = nullptr;                // the truth's noise_sigma; else sigma
};

[[noreturn]] inline void no_truth(const Scenario& s) {
  throw std::logic_error("sim: scenario " + s.stem + " has an effect without truth: " + s.effect);
}

inline std::map<std::string, double> no_constants(const Scenario&) { return {}; }
inline json no_card_constants(const Scenario&) { return nullptr; }

// t_i = i / sample_rate [s] (decay, link_harmonics).
inline std::vector<double> time_axis(const Scenario& s, std::size_t n) {
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = static_cast<double>(i) / s.sample_rate;
  return x;
}

// The families (one file each), in the order of scenario_writer.cc's families().
Family drag_family();
Family decay_family();
Family tail_sine_family();
Family link_harmonics_family();
Family bode_family(const std::string& model);  // "ipmc" or "ipmc_fin"

}  // namespace fitbench::sim::scenario_detail
