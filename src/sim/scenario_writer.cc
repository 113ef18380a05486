#include "scenario_family.h"

#include <sstream>
#include <stdexcept>
#include <utility>

#include "fitbench/errors.h"

namespace fitbench::sim {
namespace {

using namespace scenario_detail;

// Adding a family is one more entry here (and its file), not another branch in simulate().
const std::vector<Family>& families() {
  static const std::vector<Family> table = {drag_family(),           decay_family(),      tail_sine_family(),
                                            link_harmonics_family(), bode_family("ipmc"), bode_family("ipmc_fin")};
  return table;
}

const Family& family_of(const Scenario& s) {
  for (const auto& f : families()) {
    if (f.model == s.model) return f;
  }
  throw std::logic_error("sim: scenario " + s.stem + " has a model without a family: " + s.model);
}

}  // namespace

Simulated simulate(const Scenario& s, std::uint64_t seed, std::size_t points) {
  const std::size_t n = points ? points : s.points;
  if (n < 2) throw InputError("simulate " + s.stem + ": points", "need at least 2 rows (got " + std::to_string(n) + ")");
  const Family& family = family_of(s);
  const Column& in = family.input;
  const std::vector<double> x = family.axis(s, n);
  core::NormalSource noise(seed);
  const Signal y = family.signal(s, x, noise);
  const bool stacked = !family.channel_variable.empty();

  Simulated out;
  out.sigma = s.sigma;
  out.channels = family.outputs.size();
  std::ostringstream csv;
  csv << "# " << s.title << "\n";
  csv << "# synthetic data: fitbench simulate " << s.stem << " --seed " << seed << "\n";
  csv << in.column;
  for (const Column& c : family.outputs) csv << "," << c.column;
  csv << "\n";
  for (std::size_t i = 0; i < n; ++i) {
    csv << number(x[i] * in.scale);
    for (std::size_t c = 0; c < family.outputs.size(); ++c) {
      const Column& col = family.outputs[c];
      csv << "," << number(col.to_file ? col.to_file(y[c][i]) : y[c][i] * col.scale);
    }
    csv << "\n";
  }
  out.csv = csv.str();

  // The observations as core::load_dataset builds them: a multi-output model's channels stacked,
  // channel after channel, with the channel number in channel_variable.
  auto& obs = out.observations;
  const std::string& y_name = family.output_variable;
  obs.units[in.variable] = in.si_unit;
  obs.units[y_name] = family.output_unit.empty() ? family.outputs.front().si_unit : family.output_unit;
  if (stacked) {
    auto &t = obs.variables[in.variable], &p = obs.variables[y_name], &channel = obs.variables[family.channel_variable];
    for (std::size_t c = 0; c < y.size(); ++c) {
      t.insert(t.end(), x.begin(), x.end());
      p.insert(p.end(), y[c].begin(), y[c].end());
      channel.insert(channel.end(), n, static_cast<double>(c + 1));
    }
    obs.units[family.channel_variable] = "1";
  } else {
    obs.variables[in.variable] = x;
    obs.variables[y_name] = y.front();
  }
  obs.constants = family.constants(s);
  for (std::size_t c = 0; c < family.outputs.size(); ++c) {
    out.channel_sigma.push_back(family.residual_sigma ? family.residual_sigma(s, c) : s.sigma);
  }
  if (family.residual_sigma) {  // rows weighted one by one, channel after channel as stacked
    for (std::size_t c = 0; c < family.outputs.size(); ++c) out.row_sigma.insert(out.row_sigma.end(), n, out.channel_sigma[c]);
  }

  json& card = out.card;
  card["model"] = s.model;
  card["title"] = s.title;
  card["notes"] = s.notes;
  card["columns"] = {{in.variable, {{"column", in.column}, {"unit", in.unit}}}};
  for (std::size_t k = 0; k < family.outputs.size(); ++k) {
    const Column& c = family.outputs[k];
    const double sigma = family.card_sigma ? family.card_sigma(s, k) : s.sigma * c.scale;
    card["columns"][c.variable] = {{"column", c.column}, {"unit", c.unit}, {"sigma", tidy(sigma)}};
  }
  if (json constants = family.card_constants(s); !constants.is_null()) card["constants"] = constants;
  if (family.card_parameters) {
    if (json parameters = family.card_parameters(s); !parameters.empty()) card["parameters"] = parameters;
  }
  const std::string truth_path = "truth/" + s.stem + ".truth.json";
  card["provenance"] = {{"kind", "synthetic"},
                        {"generator", generator_command(s, seed)},
                        {"seed", seed},
                        {"truth", truth_path},
                        {"note", "generator, seed and true values are in the truth file; the fit never reads it"}};
  if (!s.source.empty()) card["provenance"]["source"] = s.source;

  json settings = {{"points", n}};
  family.settings(s, settings);
  json& truth = out.truth;
  truth["stem"] = s.stem;
  truth["model"] = s.model;
  truth["generator"] = generator_command(s, seed);
  truth["seed"] = seed;
  truth["physics"] = family.physics(s);
  truth["effect"] = s.effect.empty() ? json(nullptr) : json(s.effect);
  truth["effect_physics"] = s.effect.empty() ? json("none: a clean control") : json(s.effect_physics);
  truth["noise_sigma"] =
      family.truth_noise ? family.truth_noise(s) : quantity(s.sigma, family.outputs.front().si_unit);
  if (!s.ar.coefficients.empty()) {
    const std::vector<double> gamma = ar_autocovariance(s.ar, 3);
    const std::string unit = family.outputs.front().si_unit;
    truth["noise"] = {
        {"model", "ar"},
        {"order", s.ar.coefficients.size()},
        {"coefficients", s.ar.coefficients},
        {"recursion", "n_i = sum_k coefficients[k-1] n_(i-k) + innovation_sigma e_i, e_i ~ N(0, 1)"},
        {"innovation_sigma", quantity(s.ar.innovation_sigma, unit)},
        {"stationary_sigma", quantity(std::sqrt(gamma[0]), unit)},
        {"autocorrelation_lag1", gamma[1] / gamma[0]},
        {"autocorrelation_lag2", gamma[2] / gamma[0]},
        {"autocorrelation_lag3", gamma[3] / gamma[0]},
        {"burn_in", quantity(static_cast<double>(s.ar.burn_in), "samples")},
        {"note", "noise_sigma is the stationary std. dev. (what the card's sigma says); the innovations have "
                 "innovation_sigma"}};
  }
  if (!s.source.empty()) truth["source"] = s.source;
  if (!s.assumptions.empty()) truth["assumptions"] = s.assumptions;
  truth["settings"] = settings;
  truth["base_truth"] = family.base_truth(s);
  truth["effect_truth"] = s.effect.empty() ? json(nullptr) : family.effect_truth(s);
  truth["data"] = {{"file", s.stem + ".csv"}, {"card", s.stem + ".json"}};
  truth["note"] = "the answer key of a simulated dataset: the card and the data do not name the effect, and the fit "
                  "never reads this file";
  return out;
}

core::Dataset in_memory_dataset(const Simulated& simulated) {
  core::Dataset ds;
  ds.data = simulated.observations;
  if (simulated.row_sigma.empty()) {
    ds.output_sigma = simulated.sigma;
  } else {
    ds.row_sigma = simulated.row_sigma;
  }
  ds.channels = simulated.channels;
  ds.rows_in_file = ds.data.size() / simulated.channels;
  ds.card.path = "(memory)";
  ds.card.data_path = "(memory)";
  ds.card.model = simulated.card.value("model", "");
  ds.card.title = simulated.card.value("title", "");
  ds.card.provenance = simulated.card.value("provenance", json::object());
  // The card's parameter overrides, as read_card reads them (a scenario's card gives initial, fixed
  // and the parameter's SI unit).
  const json parameters = simulated.card.value("parameters", json::object());
  for (const auto& [name, spec] : parameters.items()) {
    io::ParameterOverride o;
    if (spec.contains("initial")) o.initial = spec.at("initial").get<double>();
    if (spec.contains("fixed")) o.fixed = spec.at("fixed").get<bool>();
    o.unit = spec.value("unit", "");
    ds.card.parameters[name] = o;
  }
  return ds;
}

std::string card_text(const Simulated& simulated) { return simulated.card.dump(2) + "\n"; }
std::string truth_text(const Simulated& simulated) { return simulated.truth.dump(2) + "\n"; }

json quantity(double value, const std::string& unit) { return {{"value", value}, {"unit", unit}}; }

}  // namespace fitbench::sim
