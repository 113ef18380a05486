#include "fitbench/core/synth.h"

#include "fitbench/core/dataset.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "fitbench/errors.h"
#include "fitbench/io/units.h"

namespace fitbench::core {

double NormalSource::next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Uniform in (0, 1] from the top 53 bits; Box–Muller.
  constexpr double kTwoPi = 6.283185307179586476925;
  const double u1 = (static_cast<double>(engine_() >> 11) + 1.0) * 0x1.0p-53;
  const double u2 = static_cast<double>(engine_() >> 11) * 0x1.0p-53;
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(kTwoPi * u2);
  has_spare_ = true;
  return r * std::cos(kTwoPi * u2);
}

std::vector<double> synthesis_parameters(const models::Model& model, const SynthOptions& o) {
  std::vector<double> p = model.spec.example.parameters;
  for (const auto& [name, v] : o.parameters) {
    const int k = model.parameter_index(name);
    if (k < 0) throw InputError("synth: --param " + name, "the model " + model.spec.name + " has no such parameter");
    if (!std::isfinite(v)) throw InputError("synth: --param " + name, "must be a finite number");
    p[static_cast<std::size_t>(k)] = v;
  }
  // Judged in the model's canonical form (a phase wrapped into one turn gives the same data).
  std::vector<double> canonical = p;
  if (model.canonicalize) model.canonicalize(canonical);
  for (const auto& [name, v] : o.parameters) {
    const std::size_t k = static_cast<std::size_t>(model.parameter_index(name));
    const auto& ps = model.spec.parameters[k];
    if (canonical[k] < ps.lower || canonical[k] > ps.upper) {
      throw InputError("synth: --param " + name, "= " + format_number(v) + " is outside the model's bounds [" +
                                                     format_number(ps.lower) + ", " + format_number(ps.upper) +
                                                     "] (a fit could not recover it)");
    }
  }
  return p;
}

models::Observations synthesize_observations(const models::Model& model, const SynthOptions& o) {
  const auto& spec = model.spec;
  // A model with several inputs synthesises at its example operating points (ExampleSpec::rows).
  const bool listed = spec.inputs.size() > 1;
  if (listed && spec.example.rows.empty()) {
    throw InputError("synth", "model " + spec.name + " has several inputs and no example operating points");
  }
  if (listed && (o.input_range || o.points)) {
    throw InputError(o.input_range ? "synth: --range" : "synth: --points",
                     "model " + spec.name + " has several inputs: synth uses its example operating points; "
                     "--range and --points apply to a model with one input");
  }
  const auto& input = spec.inputs[0];
  const auto& output = spec.output;

  const std::vector<double> p = synthesis_parameters(model, o);
  models::Observations data;
  data.constants = spec.example.constants;
  for (const auto& [name, v] : o.constants) {
    const models::ConstantSpec* known = nullptr;
    for (const auto& c : spec.constants) known = c.name == name ? &c : known;
    if (!known) throw InputError("synth: --const " + name, "the model " + spec.name + " uses no such constant");
    if (!std::isfinite(v)) throw InputError("synth: --const " + name, "must be a finite number");
    if (known->positive && !(v > 0.0)) {
      throw InputError("synth: --const " + name, "must be > 0 (got " + format_number(v) + "): " + known->description +
                                                     " is a positive physical quantity");
    }
    data.constants[name] = v;
  }
  const std::size_t n = listed ? spec.example.rows.at(input.name).size() : o.points ? o.points : spec.example.points;
  if (n < 2) throw InputError("synth: --points", "need at least 2 points");
  if (n > kMaxSynthPoints) {
    throw InputError("synth: --points", "at most " + std::to_string(kMaxSynthPoints) + " (got " + std::to_string(n) + ")");
  }
  if (!(o.noise_sigma >= 0.0) || !std::isfinite(o.noise_sigma)) {
    throw InputError("synth: --noise", "must be a finite number >= 0 (got " + format_number(o.noise_sigma) + ")");
  }
  if (o.input_range && !(std::isfinite(o.input_range->first) && std::isfinite(o.input_range->second) &&
                         o.input_range->first < o.input_range->second)) {
    throw InputError("synth: --range", "must be MIN MAX, finite, with MIN < MAX (got " + format_number(o.input_range->first) +
                                           " " + format_number(o.input_range->second) + ")");
  }
  const double lo = o.input_range ? o.input_range->first : spec.example.input_min;
  const double hi = o.input_range ? o.input_range->second : spec.example.input_max;
  // A multi-output model gets the grid once per channel (stacked as the loader stacks them).
  const std::size_t channels = std::max<std::size_t>(1, spec.channels.size());
  auto& x = data.variables[input.name];
  auto& y = data.variables[output.name];
  for (std::size_t c = 0; c < channels; ++c) {
    if (listed) {
      for (const auto& in : spec.inputs) {
        const auto& values = spec.example.rows.at(in.name);
        data.variables[in.name].insert(data.variables[in.name].end(), values.begin(), values.end());
      }
    } else {
      for (std::size_t i = 0; i < n; ++i) x.push_back(lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(n - 1));
    }
    if (!spec.channels.empty()) data.variables[spec.channel_variable].insert(data.variables[spec.channel_variable].end(), n, static_cast<double>(c + 1));
  }
  y.assign(n * channels, 0.0);
  if (!spec.channels.empty()) data.units[spec.channel_variable] = "1";
  for (std::size_t i = 0; i < y.size(); ++i) {
    if (model.logarithmic_row(data, i)) y[i] = 1.0;  // predict() needs a positive placeholder there
  }

  NormalSource noise(o.seed);
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = model.predict(data, i, p) + o.noise_sigma * noise.next();
  for (const auto& in : spec.inputs) data.units[in.name] = in.si_unit;
  data.units[output.name] = !output.si_unit.empty() ? output.si_unit
                            : !o.output_unit.empty() ? o.output_unit
                            : !spec.example.output_unit.empty() ? spec.example.output_unit : "1";
  return data;
}

SynthData synthesize(const models::Model& model, const SynthOptions& o, const std::string& csv_file_name) {
  const auto& spec = model.spec;
  if (spec.inputs.size() != 1) {
    throw InputError("synth", "model " + spec.name + " has several inputs; synth writes files for a model with one "
                              "(its simulated experiments: fitbench simulate --list)");
  }
  const models::Observations data = synthesize_observations(model, o);
  const std::vector<double> p = synthesis_parameters(model, o);
  const auto& input = spec.inputs[0];
  const auto& output = spec.output;
  // Rows of the file; a multi-output model writes one column per channel.
  const std::vector<models::VariableSpec> responses = spec.channels.empty() ? std::vector<models::VariableSpec>{output} : spec.channels;
  const std::size_t n = data.size() / responses.size();
  const auto& x = data.variable(input.name);
  const auto& out = data.variable(output.name);

  // Units written in the file.
  const io::Units& units = io::Units::instance();
  const std::string out_si = data.units.at(output.name);
  auto file_unit = [&](const models::VariableSpec& v, const std::string& si) {
    const auto it = o.units.find(v.name);
    return it == o.units.end() ? si : it->second;
  };
  for (const auto& [name, u] : o.units) {
    bool known = name == input.name || name == output.name;
    for (const auto& r : spec.channels) known = known || name == r.name;
    if (!known) throw InputError("synth: --unit " + name, "the model has no such variable");
  }
  // Each response column's unit: --unit of that channel, else --unit of the output (every channel
  // in the output's dimension), else the channel's own SI unit or the output's.
  const std::string in_unit = file_unit(input, input.si_unit);
  const auto in_conv = units.to_si(in_unit, input.si_unit, "synth: --unit " + input.name);
  std::vector<std::string> out_units;
  std::vector<io::UnitConversion> out_convs;
  for (const auto& r : responses) {
    const std::string si = r.si_unit.empty() || r.name == output.name ? out_si : r.si_unit;
    const std::string unit = o.units.count(r.name) ? o.units.at(r.name) : si == out_si ? file_unit(output, out_si) : si;
    out_units.push_back(unit);
    out_convs.push_back(units.to_si(unit, si, "synth: --unit " + r.name));
  }

  std::ostringstream csv;
  csv << "# synthetic data from fitbench synth: model " << spec.name << ", seed " << o.seed << "\n";
  csv << input.name;
  for (const auto& r : responses) csv << "," << r.name;
  csv << "\n";
  char buf[40];
  for (std::size_t i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, "%.10g", (x[i] - in_conv.offset) / in_conv.scale);
    csv << buf;
    for (std::size_t c = 0; c < responses.size(); ++c) {
      std::snprintf(buf, sizeof buf, ",%.10g", (out[c * n + i] - out_convs[c].offset) / out_convs[c].scale);
      csv << buf;
    }
    csv << "\n";
  }

  nlohmann::json card;
  card["model"] = spec.name;
  card["title"] = o.title.empty() ? "Synthetic " + spec.name + " data" : o.title;
  card["columns"] = {{input.name, {{"column", input.name}, {"unit", in_unit}}}};
  for (std::size_t c = 0; c < responses.size(); ++c) {
    nlohmann::json out_column = {{"column", responses[c].name}, {"unit", out_units[c]}};
    if (o.noise_sigma > 0.0) out_column["sigma"] = o.noise_sigma / out_convs[c].scale;
    card["columns"][responses[c].name] = out_column;
  }
  nlohmann::json constants = nlohmann::json::object();
  for (const auto& c : spec.constants) {
    const auto it = data.constants.find(c.name);
    if (it != data.constants.end()) constants[c.name] = {{"value", it->second}, {"unit", c.si_unit}};
  }
  if (!constants.empty()) card["constants"] = constants;
  nlohmann::json truth = nlohmann::json::object();
  for (std::size_t k = 0; k < p.size(); ++k) {
    // "{y}" and compound units such as "{y}/s" (decay's v0) in the output's SI unit.
    truth[spec.parameters[k].name] = {{"value", p[k]}, {"unit", resolve_unit(spec.parameters[k].unit, data)}};
  }
  card["provenance"] = {{"kind", "synthetic"},
                        {"source", o.source.empty() ? "fitbench synth with the model's example values" : o.source},
                        {"generator", o.command_line.empty() ? "fitbench synth " + spec.name : o.command_line},
                        {"seed", o.seed},
                        {"noise_sigma", {{"value", o.noise_sigma}, {"unit", out_si}}},
                        {"true_parameters", truth},
                        {"file", csv_file_name}};
  return {csv.str(), card};
}

}  // namespace fitbench::core
