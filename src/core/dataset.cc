#include "fitbench/core/dataset.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "fitbench/errors.h"
#include "fitbench/io/table.h"
#include "fitbench/io/units.h"

namespace fitbench::core {
namespace {

std::string card_where(const io::Card& card, const std::string& field) { return "card " + card.path + ": " + field; }

// "dB(m/V)" -> "m/V": an amplitude level 20 lg(x / 1 m/V), accepted on logarithmic channels only.
std::optional<std::string> decibel_reference(const std::string& unit) {
  if (unit.size() < 5 || unit.compare(0, 3, "dB(") != 0 || unit.back() != ')') return std::nullopt;
  return unit.substr(3, unit.size() - 4);
}
constexpr double kNepersPerDecibel = 0.11512925464970229;  // ln(10)/20: a level of 1 dB is ln|x| + 0.1151…

// Replaces the channel columns of a multi-output dataset by the stacked output and channel number
// (models/model.h, ModelSpec::channels): channel after channel (the card's mapped ones, `mapped`:
// indices into spec.channels), each with every kept file row; a row's channel number is its spec
// index + 1.
void stack_channels(const models::ModelSpec& spec, const std::vector<std::size_t>& mapped, Dataset& ds) {
  auto& vars = ds.data.variables;
  const std::size_t n = ds.line_numbers.size();
  std::map<std::string, std::vector<double>> stacked;
  for (const auto& in : spec.inputs) {
    auto& column = stacked[in.name];
    for (std::size_t k = 0; k < mapped.size(); ++k) column.insert(column.end(), vars[in.name].begin(), vars[in.name].end());
  }
  auto& out = stacked[spec.output.name];
  auto& channel = stacked[spec.channel_variable];
  std::vector<int> lines;
  for (const std::size_t c : mapped) {
    const auto& column = vars.at(spec.channels[c].name);
    out.insert(out.end(), column.begin(), column.end());
    channel.insert(channel.end(), n, static_cast<double>(c + 1));
    lines.insert(lines.end(), ds.line_numbers.begin(), ds.line_numbers.end());
    ds.data.units.erase(spec.channels[c].name);
  }
  vars = std::move(stacked);
  ds.line_numbers = std::move(lines);
}

}  // namespace

const Parameter* ParameterTable::find(const std::string& name) const {
  for (const auto& p : rows_) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

void ParameterTable::start_at(const std::vector<double>& values, const std::string& source) {
  for (std::size_t k = 0; k < rows_.size() && k < values.size(); ++k) {
    if (rows_[k].fixed) continue;
    rows_[k].initial = rows_[k].value = values[k];
    rows_[k].initial_source = source;
  }
}

std::size_t ParameterTable::num_free() const {
  return static_cast<std::size_t>(std::count_if(rows_.begin(), rows_.end(), [](const Parameter& p) { return !p.fixed; }));
}

std::vector<double> ParameterTable::values() const {
  std::vector<double> v;
  for (const auto& p : rows_) v.push_back(p.value);
  return v;
}

std::vector<double> ParameterTable::initial_values() const {
  std::vector<double> v;
  for (const auto& p : rows_) v.push_back(p.initial);
  return v;
}

std::string resolve_unit(const std::string& unit, const models::Observations& data) {
  // Every "{var}" inside the unit becomes the SI unit of variable var ("{y}/s" with y in m: "m/s").
  std::string out;
  std::size_t pos = 0;
  while (pos < unit.size()) {
    const std::size_t open = unit.find('{', pos);
    const std::size_t close = open == std::string::npos ? std::string::npos : unit.find('}', open);
    if (close == std::string::npos) {
      out += unit.substr(pos);
      break;
    }
    out += unit.substr(pos, open - pos);
    const auto it = data.units.find(unit.substr(open + 1, close - open - 1));
    const std::string si = it != data.units.end() ? it->second : unit.substr(open, close - open + 1);
    // A compound unit ("m.s") inside a product or quotient needs parentheses ("1/(m.s)").
    const bool bare = si.find_first_of("./ ") == std::string::npos || unit == unit.substr(open, close - open + 1);
    out += bare ? si : "(" + si + ")";
    pos = close + 1;
  }
  return out;
}

namespace {

// The card's noise block (io::NoiseSpec) as the dataset's noise model (noise.h): units converted,
// a rest window's samples read from the whole file and its AR model estimated there.
void load_noise_model(const io::Card& card, const models::Model& model, const io::Table& table,
                      const std::map<std::string, const std::vector<double>*>& raw,
                      const std::map<std::string, io::UnitConversion>& conversions, Dataset& ds) {
  const models::ModelSpec& spec = model.spec;
  const io::NoiseSpec& n = *card.noise;
  NoiseModel noise;
  if (n.model == "white") {
    noise.source = "card";
    ds.noise = noise;
    return;
  }
  if (!spec.time_series) {
    throw InputError(card_where(card, "noise.model"), "\"" + n.model + "\" needs a time series, and the model " + spec.name +
                                                          " is not one (its rows are not samples of one record): remove the "
                                                          "noise block or use \"white\"");
  }
  if (!spec.channels.empty()) {
    throw InputError(card_where(card, "noise.model"), "\"" + n.model + "\" is not available for a model with several channels (" +
                                                          spec.name + "): use \"white\"");
  }
  if (n.model == "ambient_forcing") {
    const auto [zeta, omega] = oscillator_indices(model);
    if (zeta < 0 || omega < 0) {
      throw InputError(card_where(card, "noise.model"), "\"ambient_forcing\" needs an oscillator model with parameters zeta "
                                                          "and omega (model " + spec.name + " has none): use \"white\" or \"ar\"");
    }
    noise.kind = NoiseKind::kAmbientForcing;
    noise.lambda = n.lambda ? *n.lambda : 1.0;
    noise.source = "card: ambient forcing, intensity fitted";
  } else {
    noise.kind = NoiseKind::kAutoregressive;
  }
  const std::string& t_name = spec.inputs.front().name;
  const std::string& y_name = spec.output.name;
  const std::string t_unit = card.columns.at(t_name).unit, y_unit = card.columns.at(y_name).unit;
  if (noise.ambient()) {
    // nothing more: the intensity is fitted with the model
  } else if (!n.coefficients.empty()) {
    noise.ar = n.coefficients;
    noise.fixed = true;
    if (n.sigma) noise.innovation_sigma = conversions.at(y_name).difference(*n.sigma);
    noise.source = "card: fixed coefficients";
    if (!(ar_root_modulus(noise.ar) < 1.0)) {
      throw InputError(card_where(card, "noise.coefficients"),
                       "not a stationary AR model (a root of the polynomial has modulus " +
                           format_number(ar_root_modulus(noise.ar)) + " >= 1): check the signs (n_t = sum a_j n_(t-j) + e_t)");
    }
  } else if (n.rest) {
    const double t0 = conversions.at(t_name)(n.rest->first), t1 = conversions.at(t_name)(n.rest->second);
    std::vector<double> rest;
    for (std::size_t i = 0; i < table.rows(); ++i) {
      const double t = conversions.at(t_name)((*raw.at(t_name))[i]);
      if (t >= t0 && t <= t1) rest.push_back(conversions.at(y_name)((*raw.at(y_name))[i]));
    }
    constexpr std::size_t kMinRestSamples = 12;
    if (rest.size() < kMinRestSamples) {
      throw InputError(card_where(card, "noise.rest"),
                       "only " + std::to_string(rest.size()) + " samples of " + card.data_path + " lie in [" +
                           format_number(n.rest->first) + ", " + format_number(n.rest->second) + "] " + t_unit +
                           ": a rest window needs at least " + std::to_string(kMinRestSamples) + " to estimate the noise");
    }
    const std::size_t max_order = n.order ? *n.order : n.max_order;
    const ArEstimate e = estimate_ar(rest, max_order, n.order ? *n.order : 0);
    if (n.order && e.ar.size() != *n.order) {
      throw InputError(card_where(card, "noise.order"),
                       "AR(" + std::to_string(*n.order) + ") cannot be estimated from the " + std::to_string(rest.size()) +
                           " samples of the rest window: give a lower order or a longer window");
    }
    noise.ar = e.ar;
    noise.fixed = true;
    noise.innovation_sigma = e.innovation_sigma;
    noise.source = "card: rest window [" + format_number(n.rest->first) + ", " + format_number(n.rest->second) + "] " +
                   t_unit + " (" + std::to_string(rest.size()) + " samples): AR(" + std::to_string(e.ar.size()) + ")" +
                   (n.order ? std::string(" as the card says") : " by BIC over orders 0.." + std::to_string(e.bic.size() - 1)) +
                   ", innovation sigma " + format_number(e.innovation_sigma) + " " + ds.data.units.at(y_name);
    if (!e.stationary) {
      throw InputError(card_where(card, "noise.rest"), "the AR(" + std::to_string(e.ar.size()) +
                                                           ") model estimated from the rest window is not stationary: the "
                                                           "window is not at rest, or too short");
    }
  } else if (n.order) {
    noise.ar.assign(*n.order, 0.0);
    noise.source = "card: AR(" + std::to_string(*n.order) + "), coefficients fitted";
  } else {
    noise.choose_order_up_to = n.max_order;
    noise.source = "card: AR order by BIC over 1.." + std::to_string(n.max_order);
  }
  if (ds.output_sigma) {
    ds.card_sigma = ds.output_sigma;
    ds.warnings.push_back("under the " + std::string(noise.innovation_sigma ? "card's" : "fitted") + " " +
                          (noise.ambient() ? "ambient-forcing" : "AR") + " noise model the column sigma of " + y_name + " (" + format_number(*card.columns.at(y_name).sigma) +
                          " " + y_unit + ", the noise's marginal std. dev.) is reported but does not weight the fit: the "
                          "innovations' std. dev. does (" + (noise.innovation_sigma ? "known" : "estimated") + ")");
  }
  ds.output_sigma = noise.innovation_sigma;
  ds.noise = noise;
}

}  // namespace

Dataset load_dataset(const io::Card& card, const models::Model& model) {
  return load_dataset(card, model, nullptr);
}

Dataset load_dataset(const io::Card& card, const models::Model& model, const io::Table& table) {
  return load_dataset(card, model, &table);
}

Dataset load_dataset(const io::Card& card, const models::Model& model, const io::Table* given) {
  const auto& spec = model.spec;
  const io::Units& units = io::Units::instance();
  Dataset ds;
  ds.card = card;

  // The columns the card maps: the inputs, then the output or, for a multi-output model, each channel.
  const bool stacked = !spec.channels.empty();
  std::vector<models::VariableSpec> variables = spec.inputs;
  // The channels the card maps (an optional one it leaves out is not measured), as spec indices.
  std::vector<std::size_t> mapped;
  std::vector<models::VariableSpec> channels;
  if (stacked) {
    for (std::size_t c = 0; c < spec.channels.size(); ++c) {
      if (spec.channels[c].optional && card.columns.count(spec.channels[c].name) == 0) continue;
      mapped.push_back(c);
      channels.push_back(spec.channels[c]);
      variables.push_back(spec.channels[c]);
    }
    if (mapped.empty()) {
      std::string names;
      for (const auto& c : spec.channels) names += (names.empty() ? "" : ", ") + c.name;
      throw InputError(card_where(card, "columns"), "maps none of the model " + spec.name + "'s measured responses (" +
                                                        names + "): map at least one to a column of the data file");
    }
  } else {
    variables.push_back(spec.output);
  }
  const auto is_response = [&](const std::string& name) {
    if (!stacked) return name == spec.output.name;
    for (const auto& c : spec.channels) {
      if (c.name == name) return true;
    }
    return false;
  };
  std::set<std::string> variable_names;
  std::string variable_list;
  for (const auto& v : variables) {
    variable_names.insert(v.name);
    variable_list += (variable_list.empty() ? "" : ", ") + v.name;
  }
  for (const auto& c : spec.channels) {  // unmapped optional channels are variables of the model too
    if (variable_names.insert(c.name).second) variable_list += ", " + c.name + " (optional)";
  }
  for (const auto& [name, mapping] : card.columns) {
    if (variable_names.count(name) == 0) {
      throw InputError(card_where(card, "columns." + name),
                       "the model " + spec.name + " has no variable '" + name + "' (its variables: " + variable_list + ")");
    }
  }
  for (const auto& v : variables) {
    if (card.columns.count(v.name) == 0) {
      throw InputError(card_where(card, "columns." + v.name),
                       "missing: map the model variable " + v.name + " (" + v.description +
                           (v.si_unit.empty() ? "" : ", [" + v.si_unit + "]") + ") to a column of the data file");
    }
  }
  for (const auto& [name, window] : card.range) {
    if (variable_names.count(name) == 0) {
      throw InputError(card_where(card, "range." + name),
                       "the model " + spec.name + " has no variable '" + name + "' (its variables: " + variable_list + ")");
    }
    if (stacked && is_response(name)) {
      throw InputError(card_where(card, "range." + name),
                       "a window on one of several measured responses would drop rows of the others: put the window on " +
                           spec.inputs.front().name);
    }
  }

  // Constants.
  std::set<std::string> constant_names;
  std::string constant_list;
  for (const auto& c : spec.constants) {
    constant_names.insert(c.name);
    constant_list += (constant_list.empty() ? "" : ", ") + c.name + " [" + c.si_unit + "]";
  }
  for (const auto& [name, value] : card.constants) {
    if (constant_names.count(name) == 0) {
      throw InputError(card_where(card, "constants." + name),
                       "the model " + spec.name + " uses no constant '" + name + "' (it uses: " +
                           (constant_list.empty() ? "none" : constant_list) + ")");
    }
  }
  for (const auto& c : spec.constants) {
    const auto it = card.constants.find(c.name);
    if (it == card.constants.end()) {
      if (c.required) {
        throw InputError(card_where(card, "constants." + c.name),
                         "missing: the model " + spec.name + " needs " + c.name + " (" + c.description + ") in " +
                             c.si_unit + " or a compatible unit");
      }
      continue;
    }
    const auto conv = units.to_si(it->second.unit, c.si_unit, card_where(card, "constants." + c.name + ".unit"));
    const double v = conv(it->second.value);
    if (!std::isfinite(v)) {
      throw InputError(card_where(card, "constants." + c.name + ".value"), "must be finite");
    }
    if (c.positive && !(v > 0.0)) {
      throw InputError(card_where(card, "constants." + c.name + ".value"),
                       "must be > 0 (got " + format_number(it->second.value) + " " + it->second.unit + "): " +
                           c.description + " is a positive physical quantity");
    }
    ds.data.constants[c.name] = v;
  }

  // Data file (read only once the card has passed its checks), or the table given.
  std::optional<io::Table> read;
  if (!given) read = io::read_table(card.data_path, card.csv);
  const io::Table& table = given ? *given : *read;
  ds.rows_in_file = table.rows();
  ds.data_sha256 = table.sha256;
  std::string header_list;
  for (const auto& h : table.headers) header_list += (header_list.empty() ? "'" : ", '") + h + "'";

  std::map<std::string, const std::vector<double>*> raw;
  std::map<std::string, io::UnitConversion> conversions;
  std::set<std::string> decibel_columns;  // logarithmic channels given as levels, "dB(<unit>)"
  std::map<int, std::string> column_users;  // column index -> the variable mapped to it
  for (const auto& v : variables) {
    const auto& mapping = card.columns.at(v.name);
    const int index = table.column_index(mapping.column);
    if (index < 0) {
      throw InputError(card_where(card, "columns." + v.name + ".column"),
                       "column '" + mapping.column + "' not found in " + card.data_path + " (its columns: " +
                           header_list + ")");
    }
    if (!column_users.emplace(index, v.name).second) {
      throw InputError(card_where(card, "columns." + v.name + ".column"),
                       "column '" + mapping.column + "' is already mapped to " + column_users.at(index) +
                           ": each variable needs its own column");
    }
    raw[v.name] = &table.columns[static_cast<std::size_t>(index)];
    const std::string where = card_where(card, "columns." + v.name + ".unit");
    const std::optional<std::string> decibels = v.logarithmic ? decibel_reference(mapping.unit) : std::nullopt;
    const std::string& unit = decibels ? *decibels : mapping.unit;
    const std::string si = v.si_unit.empty() ? units.si_unit_for(unit, where) : v.si_unit;
    conversions[v.name] = units.to_si(unit, si, where);
    if (decibels) decibel_columns.insert(v.name);
    ds.data.units[v.name] = si;
    if (mapping.sigma) {
      if (decibels) {
        // nothing here: the channel's sigma is a level, converted below with the channels'
      } else if (is_response(v.name)) {
        ds.output_sigma = conversions[v.name].difference(*mapping.sigma);
      } else {
        ds.warnings.push_back("columns." + v.name + ".sigma is recorded but not used: only the output's sigma (" +
                              spec.output.name + ") weights the fit; errors in the inputs are not modelled");
      }
    }
  }
  // Per-channel sigmas of the residual (SI); filled when the channels are not weighted alike.
  std::vector<std::optional<double>> channel_sigma;
  if (stacked) {
    // One dimension for all channels unless each declares its own unit (ModelSpec::channels).
    const std::string& first = channels.front().name;
    bool own_units = true;
    for (const auto& c : spec.channels) own_units = own_units && !c.si_unit.empty();
    bool alike = true;
    for (const auto& c : channels) {
      if (!own_units && ds.data.units.at(c.name) != ds.data.units.at(first)) {
        throw InputError(card_where(card, "columns." + c.name + ".unit"),
                         "'" + card.columns.at(c.name).unit + "' is not of the dimension of " + first + " ('" +
                             card.columns.at(first).unit + "'): the channels of " + spec.output.name + " share one dimension");
      }
      const auto& a = card.columns.at(c.name).sigma;
      const auto& b = card.columns.at(first).sigma;
      if (a.has_value() != b.has_value()) {
        throw InputError(card_where(card, "columns." + (a ? first : c.name) + ".sigma"),
                         "missing while columns." + (a ? c.name : first) + ".sigma is given: give every channel of " +
                             spec.output.name + " a sigma, or none");
      }
      // A level's sigma [dB] is already the residual's, in nepers after × ln(10)/20.
      const bool level = decibel_columns.count(c.name) != 0;
      channel_sigma.push_back(!a ? std::nullopt
                              : level ? std::optional<double>(kNepersPerDecibel * *a)
                                      : std::optional<double>(conversions.at(c.name).difference(*a)));
      alike = alike && !c.logarithmic && (!a || *channel_sigma.back() == *channel_sigma.front());
    }
    if (alike) {
      channel_sigma.clear();  // every row alike: output_sigma (set above from the channels) weights them
    } else {
      ds.output_sigma.reset();
    }
    // With their own units, the residuals' unit is the one the mapped channels share (a logarithmic
    // channel's residual is in "1"), else the output's ("" when the spec gives none: mixed units).
    std::string residual_unit = ds.data.units.at(first);
    if (own_units) {
      const auto unit_of = [&](const models::VariableSpec& c) { return c.logarithmic ? std::string("1") : ds.data.units.at(c.name); };
      residual_unit = unit_of(channels.front());
      for (const auto& c : channels) {
        if (unit_of(c) != residual_unit) residual_unit = spec.output.si_unit;
      }
    }
    ds.data.units[spec.output.name] = residual_unit;
    ds.data.units[spec.channel_variable] = "1";
  }

  // Rows inside the window.
  for (std::size_t i = 0; i < table.rows(); ++i) {
    bool keep = true;
    for (const auto& [name, window] : card.range) {
      const double x = (*raw[name])[i];
      if ((window.first && x < *window.first) || (window.second && x > *window.second)) keep = false;
    }
    if (!keep) continue;
    for (const auto& v : variables) {
      const double x = (*raw[v.name])[i];
      const double value = decibel_columns.count(v.name) ? conversions[v.name](std::pow(10.0, x / 20.0)) : conversions[v.name](x);
      if (!std::isfinite(value)) {
        throw InputError(card.data_path + ":" + std::to_string(table.line_numbers[i]),
                         "column '" + card.columns.at(v.name).column + "' (" + v.name + "): " + format_number(x) + " " +
                             card.columns.at(v.name).unit + " is beyond the range of a double once converted to " +
                             ds.data.units.at(v.name));
      }
      if (v.logarithmic && !(value > 0.0)) {
        throw InputError(card.data_path + ":" + std::to_string(table.line_numbers[i]),
                         "column '" + card.columns.at(v.name).column + "' (" + v.name + ") is " + format_number(value) +
                             ": " + v.name + " is fitted on a logarithmic scale and must be > 0");
      }
      ds.data.variables[v.name].push_back(value);
    }
    ds.line_numbers.push_back(table.line_numbers[i]);
  }
  if (ds.line_numbers.empty()) {
    throw InputError(card_where(card, "range"), "no rows of " + card.data_path + " (" + std::to_string(table.rows()) +
                                                    " rows) fall inside the window: widen it");
  }
  if (spec.time_series) {
    // A record's samples in time order, each time once: the oscillator models integrate forward and
    // the noise models use the order (shuffled or reversed rows would fit some other, wrong record).
    const std::string& time = spec.inputs.front().name;
    const auto& t = ds.data.variable(time);
    for (std::size_t i = 1; i < t.size(); ++i) {
      if (!(t[i] > t[i - 1])) {
        throw InputError(card.data_path + ":" + std::to_string(ds.line_numbers[i]),
                         "column '" + card.columns.at(time).column + "' (" + time + ") is " +
                             format_number(t[i]) + " " + ds.data.units.at(time) + ", not after " +
                             format_number(t[i - 1]) + " on line " + std::to_string(ds.line_numbers[i - 1]) +
                             ": the rows of a time series must be in time order, each time once (sort them by time)");
      }
    }
  }
  if (card.noise) load_noise_model(card, model, table, raw, conversions, ds);
  if (stacked) {
    stack_channels(spec, mapped, ds);
    ds.channels = mapped.size();
    if (!channel_sigma.empty() && channel_sigma.front()) {
      const auto& y = ds.data.variable(spec.output.name);
      const auto& channel = ds.data.variable(spec.channel_variable);
      std::vector<std::size_t> position(spec.channels.size(), 0);  // spec index -> index in `mapped`
      for (std::size_t k = 0; k < mapped.size(); ++k) position[mapped[k]] = k;
      for (std::size_t i = 0; i < y.size(); ++i) {
        const auto c = static_cast<std::size_t>(channel[i]) - 1;
        const double sigma = *channel_sigma[position[c]];
        const bool per_value = spec.channels[c].logarithmic && decibel_columns.count(spec.channels[c].name) == 0;
        ds.row_sigma.push_back(per_value ? sigma / std::abs(y[i]) : sigma);
      }
    }
  }
  return ds;
}

ParameterTable make_parameter_table(const models::Model& model, Dataset& ds) {
  const auto& spec = model.spec;
  const io::Card& card = ds.card;
  ParameterTable table;
  std::vector<double> guess;
  if (model.initial_guess) {
    guess = model.initial_guess(ds.data);
    if (guess.empty()) {
      ds.warnings.push_back("the data-driven initial guess of " + spec.name +
                            " found nothing to start from; the fit starts from the model's defaults");
    }
  }
  std::string parameter_list;
  for (const auto& p : spec.parameters) parameter_list += (parameter_list.empty() ? "" : ", ") + p.name;
  for (const auto& [name, o] : card.parameters) {
    if (model.parameter_index(name) < 0) {
      throw InputError(card_where(card, "parameters." + name),
                       "the model " + spec.name + " has no parameter '" + name + "' (its parameters: " + parameter_list + ")");
    }
  }
  const io::Units& units = io::Units::instance();
  for (std::size_t k = 0; k < spec.parameters.size(); ++k) {
    const auto& ps = spec.parameters[k];
    Parameter p;
    p.name = ps.name;
    p.unit = resolve_unit(ps.unit, ds.data);
    p.description = ps.description;
    p.lower = ps.lower;
    p.upper = ps.upper;
    p.fixed = ps.fixed;
    if (!guess.empty() && !ps.fixed) {
      // Our own estimate: keep it strictly inside the physical bounds.
      p.initial = std::min(std::max(guess[k], ps.lower), ps.upper);
      p.initial_source = "data";
    } else {
      p.initial = ps.default_initial;
      p.initial_source = "default";
    }
    const auto it = card.parameters.find(ps.name);
    if (it != card.parameters.end()) {
      const auto& o = it->second;
      const std::string f = "parameters." + ps.name;
      io::UnitConversion conv;
      if (!o.unit.empty()) conv = units.to_si(o.unit, p.unit, card_where(card, f + ".unit"));
      const std::string range = "[" + format_number(ps.lower) + ", " + format_number(ps.upper) + "] " + p.unit;
      // A card bound narrows the model's physical range; it may not leave it.
      auto physical_bound = [&](const std::optional<double>& given, const char* key, double* bound) {
        if (!given) return;
        const double v = conv(*given);
        if (v < ps.lower || v > ps.upper) {
          throw InputError(card_where(card, f + "." + key), "= " + format_number(v) + " " + p.unit +
                                                                " is outside the model's physical range " + range);
        }
        *bound = v;
      };
      physical_bound(o.min, "min", &p.lower);
      physical_bound(o.max, "max", &p.upper);
      if (p.lower > p.upper) {
        throw InputError(card_where(card, f), "min > max after unit conversion (" + format_number(p.lower) + " > " +
                                                  format_number(p.upper) + " " + p.unit + ")");
      }
      if (o.initial) {
        p.initial = conv(*o.initial);
        p.initial_source = "card";
        if (p.initial < p.lower || p.initial > p.upper) {
          throw InputError(card_where(card, f + ".initial"),
                           "= " + format_number(p.initial) + " " + p.unit + " is outside the bounds [" +
                               format_number(p.lower) + ", " + format_number(p.upper) + "]");
        }
      } else {
        p.initial = std::min(std::max(p.initial, p.lower), p.upper);
      }
      if (o.fixed) p.fixed = *o.fixed;
      if (p.fixed && !ps.fixed && !o.initial) {
        throw InputError(card_where(card, f + ".fixed"),
                         "true without a value: give \"initial\", the value to hold " + ps.name + " at (" +
                             (p.unit == "1" ? std::string("dimensionless") : "in " + p.unit) + ")");
      }
      if (!p.fixed && p.lower == p.upper) {
        throw InputError(card_where(card, f), "min = max = " + format_number(p.lower) + (p.unit == "1" ? "" : " " + p.unit) +
                                                  " leaves one value: hold it with \"fixed\": true and \"initial\": " +
                                                  format_number(p.lower) + ", or widen the bounds");
      }
    }
    if (!std::isfinite(p.initial)) {
      throw InputError(card_where(card, "parameters." + ps.name + ".initial"),
                       "the " + p.initial_source + " start of " + ps.name + " is " + format_number(p.initial) +
                           ": give a finite \"initial\" in the card");
    }
    p.value = p.initial;
    table.rows().push_back(p);
  }
  const std::size_t free = table.num_free();
  if (free == 0) {
    throw InputError(card_where(card, "parameters"), "every parameter is fixed: nothing to fit (free at least one)");
  }
  if (ds.size() < free) {
    throw InputError(card.data_path, "only " + std::to_string(ds.size()) + (ds.size() == 1 ? " row" : " rows") +
                                         (card.range.empty() ? "" : " inside the range window") + " for " +
                                         std::to_string(free) + " free parameters: add data or fix parameters");
  }
  return table;
}

}  // namespace fitbench::core
