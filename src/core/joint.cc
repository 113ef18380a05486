#include "fitbench/core/joint.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>

#include <ceres/cost_function.h>

#include "fitbench/errors.h"
#include "fitbench/models/registry.h"
#include "fitbench/models/residual_rows.h"

namespace fitbench::core {
namespace {

std::string card_where(const io::Card& card, const std::string& field = "") {
  return "card " + card.path + (field.empty() ? "" : ": " + field);
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

// ---------------------------------------------------------------------------------------------
// The composite model.

// One experiment inside the composite model.
struct Part {
  models::Model model;
  models::Observations data;       // the experiment's own rows, constants and units
  std::vector<std::size_t> index;  // global position of each of its parameters (its model's order)
  std::string label;
};

struct JointState {
  std::vector<Part> parts;
  std::vector<std::string> variables;  // of the common layout, without "experiment"
  std::size_t num_parameters = 0;      // global
};

template <typename T>
std::vector<T> gather(const std::vector<std::size_t>& index, const T* global) {
  std::vector<T> local(index.size());
  for (std::size_t k = 0; k < index.size(); ++k) local[k] = global[index[k]];
  return local;
}

// The rows of one experiment among those selected: their residual positions j (row selection[j]
// of `data`), and that experiment's Observations of them (with its constants and units).
struct ExperimentRows {
  std::size_t experiment = 0;
  std::vector<std::size_t> positions;
  models::Observations data;
};

// Splits rows `selection` of `data` (positions, any subset in any order; empty: all rows) by
// their experiment. Residual j of a composite block is selection[j]; `positions` index that order.
std::vector<ExperimentRows> split_rows(const JointState& s, const models::Observations& data,
                                       const std::vector<std::size_t>& selection) {
  const auto found = data.variables.find(kExperimentVariable);
  if (found == data.variables.end()) {
    throw InputError("joint model", std::string("the rows have no variable '") + kExperimentVariable +
                                        "' (the experiment of each row): evaluate it on rows of its combined dataset");
  }
  const std::vector<double>& experiment = found->second;
  const std::size_t n = selection.empty() ? data.size() : selection.size();
  std::vector<ExperimentRows> split(s.parts.size());
  for (std::size_t e = 0; e < split.size(); ++e) {
    split[e].experiment = e;
    split[e].data.constants = s.parts[e].data.constants;
    split[e].data.units = s.parts[e].data.units;
  }
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t i = selection.empty() ? j : selection[j];
    const double x = experiment.at(i);
    if (!(x >= 1.0 && x <= static_cast<double>(s.parts.size()) && x == std::floor(x))) {
      throw InputError("joint model", "row " + std::to_string(i + 1) + ": " + kExperimentVariable + " = " +
                                          format_number(x) + " is not one of 1.." + std::to_string(s.parts.size()));
    }
    split[static_cast<std::size_t>(x) - 1].positions.push_back(j);
  }
  for (auto& part : split) {
    for (const auto& name : s.variables) {
      const auto column = data.variables.find(name);
      if (column == data.variables.end()) {
        throw InputError("joint model", "the rows have no variable '" + name + "' of the experiments' layout");
      }
      auto& values = part.data.variables[name];
      for (std::size_t j : part.positions) values.push_back(column->second.at(selection.empty() ? j : selection[j]));
    }
  }
  split.erase(std::remove_if(split.begin(), split.end(), [](const ExperimentRows& r) { return r.positions.empty(); }),
              split.end());
  return split;
}

// The composite residual block: each experiment's batch cost on its rows, parameters gathered from
// the global vector, Jacobian columns scattered back.
class JointCost final : public ceres::CostFunction {
 public:
  JointCost(std::shared_ptr<const JointState> state, const models::Observations& data,
            const std::vector<std::size_t>& selection)
      : state_(std::move(state)) {
    std::size_t n = 0;
    for (auto& rows : split_rows(*state_, data, selection)) {
      n += rows.positions.size();
      ceres::CostFunction* cost = state_->parts[rows.experiment].model.make_batch_cost(rows.data);
      parts_.push_back({rows.experiment, std::move(rows.positions), std::unique_ptr<ceres::CostFunction>(cost)});
    }
    set_num_residuals(static_cast<int>(n));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(state_->num_parameters));
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const std::size_t G = state_->num_parameters;
    double* J = jacobians ? jacobians[0] : nullptr;  // row-major: num_residuals × G
    if (J) std::fill(J, J + static_cast<std::size_t>(num_residuals()) * G, 0.0);
    for (const auto& part : parts_) {
      const std::vector<std::size_t>& index = state_->parts[part.experiment].index;
      const std::size_t P = index.size(), m = part.positions.size();
      const std::vector<double> p = gather(index, parameters[0]);
      std::vector<double> r(m), local_jacobian(J ? m * P : 0);
      const double* blocks[] = {p.data()};
      double* local_jacobians[] = {local_jacobian.data()};
      if (!part.cost->Evaluate(blocks, r.data(), J ? local_jacobians : nullptr)) return false;
      for (std::size_t j = 0; j < m; ++j) {
        const std::size_t row = part.positions[j];
        residuals[row] = r[j];
        if (!J) continue;
        for (std::size_t k = 0; k < P; ++k) J[row * G + index[k]] = local_jacobian[j * P + k];
      }
    }
    return true;
  }

 private:
  struct CostPart {
    std::size_t experiment;
    std::vector<std::size_t> positions;
    std::unique_ptr<ceres::CostFunction> cost;
  };
  std::shared_ptr<const JointState> state_;
  std::vector<CostPart> parts_;
};

// The same as ResidualRows (values and DiffJets), from each experiment's own ResidualRows.
class JointRows final : public models::ResidualRows {
 public:
  JointRows(std::shared_ptr<const JointState> state, const models::Observations& data)
      : state_(std::move(state)), n_(data.size()) {
    for (auto& rows : split_rows(*state_, data, {})) {
      auto evaluator = state_->parts[rows.experiment].model.make_rows(rows.data);
      parts_.push_back({rows.experiment, std::move(rows.positions), std::move(evaluator)});
    }
  }
  std::size_t size() const override { return n_; }
  bool evaluate(const double* p, double* r) const override { return run(p, r); }
  bool evaluate(const models::DiffJet* p, models::DiffJet* r) const override { return run(p, r); }

 private:
  template <typename T>
  bool run(const T* global, T* r) const {
    for (const auto& part : parts_) {
      const std::vector<T> p = gather(state_->parts[part.experiment].index, global);
      std::vector<T> local(part.positions.size());
      if (!part.rows->evaluate(p.data(), local.data())) return false;
      for (std::size_t j = 0; j < local.size(); ++j) r[part.positions[j]] = local[j];
    }
    return true;
  }
  struct RowsPart {
    std::size_t experiment;
    std::vector<std::size_t> positions;
    std::unique_ptr<models::ResidualRows> rows;
  };
  std::shared_ptr<const JointState> state_;
  std::size_t n_;
  std::vector<RowsPart> parts_;
};

// ---------------------------------------------------------------------------------------------
// Checks and the merge of the experiments' parameter tables.

// The common data layout, as text per aspect (for comparison and messages).
std::vector<std::pair<std::string, std::string>> layout_of(const Experiment& x) {
  const auto& s = x.model.spec;
  const auto unit = [&](const std::string& name) {
    const auto it = x.dataset.data.units.find(name);
    return it == x.dataset.data.units.end() ? std::string("?") : it->second;
  };
  std::string inputs, channels;
  for (const auto& v : s.inputs) inputs += (inputs.empty() ? "" : ", ") + v.name + " [" + unit(v.name) + "]";
  for (const auto& c : s.channels) channels += (channels.empty() ? "" : ", ") + c.name + (c.logarithmic ? " (logarithmic)" : "");
  return {{"inputs", inputs},
          {"output", s.output.name + " [" + unit(s.output.name) + "]"},
          {"channels", channels.empty() ? "none" : channels},
          {"channel variable", s.channel_variable.empty() ? "none" : s.channel_variable}};
}

void check_experiments(const std::vector<Experiment>& xs, const std::vector<std::string>& labels) {
  if (xs.size() < 2) {
    throw InputError("joint", "a joint fit needs at least two experiments (got " + std::to_string(xs.size()) + ")");
  }
  const auto first_layout = layout_of(xs.front());
  for (std::size_t e = 0; e < xs.size(); ++e) {
    const auto& s = xs[e].model.spec;
    std::vector<std::string> names = {s.output.name, s.channel_variable};
    for (const auto& v : s.inputs) names.push_back(v.name);
    for (const auto& c : s.channels) names.push_back(c.name);
    if (std::find(names.begin(), names.end(), kExperimentVariable) != names.end()) {
      throw InputError(card_where(xs[e].dataset.card, std::string("columns.") + kExperimentVariable),
                       "the model " + s.name + " has a variable called '" + kExperimentVariable +
                           "', the name a joint fit gives the experiment of each row");
    }
    const auto layout = layout_of(xs[e]);
    for (std::size_t a = 0; a < layout.size(); ++a) {
      if (layout[a].second == first_layout[a].second) continue;
      throw InputError(card_where(xs[e].dataset.card),
                       "the data layout differs from card " + xs.front().dataset.card.path + "'s: " + layout[a].first +
                           " " + layout[a].second + " (model " + s.name + ") vs " + first_layout[a].second + " (model " +
                           xs.front().model.spec.name +
                           "); the experiments of a joint fit need the same inputs, output, channels and channel variable");
    }
    for (std::size_t b = 0; b < e; ++b) {
      if (labels[b] != labels[e]) continue;
      throw InputError(card_where(xs[e].dataset.card),
                       "its label '" + labels[e] + "' (the stem of its data file " + xs[e].dataset.card.data_path +
                           ") is also that of card " + xs[b].dataset.card.path + " (data file " +
                           xs[b].dataset.card.data_path +
                           "): labels name the per-experiment parameters, so give the data files distinct names");
    }
  }
  const auto with = std::find_if(xs.begin(), xs.end(), [](const Experiment& x) { return x.dataset.weighted(); });
  const auto without = std::find_if(xs.begin(), xs.end(), [](const Experiment& x) { return !x.dataset.weighted(); });
  if (with != xs.end() && without != xs.end()) {
    const auto& s = without->model.spec;
    const std::string response = s.channels.empty() ? s.output.name : s.channels.front().name;
    throw InputError(card_where(without->dataset.card, "columns." + response + ".sigma"),
                     "missing while card " + with->dataset.card.path +
                         " gives its sigma: give every experiment of a joint fit a sigma (a weighted fit), or none");
  }
}

// A setting of one card for a shared parameter, in SI.
struct Setting {
  std::size_t experiment;
  double value;
};

std::string setting_text(const std::string& field, double v, const std::string& unit) {
  if (field == "fixed") return v != 0.0 ? "true" : "false";
  return format_number(v) + (unit.empty() || unit == "1" ? "" : " " + unit);
}

// The row of shared parameter `name` from the experiments that have it (`uses`: experiment, k).
Parameter merge_shared(const std::string& name, const std::vector<std::pair<std::size_t, std::size_t>>& uses,
                       const std::vector<Experiment>& xs) {
  const auto& [e0, k0] = uses.front();
  Parameter merged = xs[e0].table[k0];
  const auto card_of = [&](std::size_t e) -> const io::Card& { return xs[e].dataset.card; };
  const std::string field_prefix = "parameters." + name;
  for (const auto& [e, k] : uses) {
    const Parameter& row = xs[e].table[k];
    if (row.unit != merged.unit) {
      throw InputError(card_where(card_of(e), field_prefix),
                       "the shared parameter " + name + " is in " + row.unit + " in model " + xs[e].model.spec.name +
                           " but in " + merged.unit + " in model " + xs[e0].model.spec.name + " (card " +
                           card_of(e0).path + "): a parameter shared by name must be the same quantity");
    }
    merged.lower = std::max(merged.lower, row.lower);
    merged.upper = std::min(merged.upper, row.upper);
  }
  // The fields cards set (the table holds them in SI: make_parameter_table copies an override).
  const auto agreed = [&](const std::string& field) -> std::optional<Setting> {
    std::optional<Setting> first;
    for (const auto& [e, k] : uses) {
      const auto it = card_of(e).parameters.find(name);
      if (it == card_of(e).parameters.end()) continue;
      const io::ParameterOverride& o = it->second;
      const Parameter& row = xs[e].table[k];
      std::optional<double> v;
      if (field == "initial" && o.initial) v = row.initial;
      if (field == "min" && o.min) v = row.lower;
      if (field == "max" && o.max) v = row.upper;
      if (field == "fixed" && o.fixed) v = row.fixed ? 1.0 : 0.0;
      if (!v) continue;
      if (!first) {
        first = Setting{e, *v};
        continue;
      }
      const double tolerance = 1e-12 * std::max(std::abs(first->value), std::abs(*v));
      if (std::abs(*v - first->value) > tolerance) {
        throw InputError(card_where(card_of(e), field_prefix + "." + field),
                         "= " + setting_text(field, *v, merged.unit) + " conflicts with card " +
                             card_of(first->experiment).path + "'s " + setting_text(field, first->value, merged.unit) +
                             ": " + name + " is shared by the experiments of a joint fit, so the cards that set it must agree");
      }
    }
    return first;
  };
  const auto initial = agreed("initial");
  agreed("min");
  agreed("max");
  const auto fixed = agreed("fixed");
  const io::Card& last_card = card_of(uses.back().first);
  if (merged.lower > merged.upper) {
    throw InputError(card_where(last_card, field_prefix),
                     "the bounds of the shared parameter " + name + " leave no value: [" + format_number(merged.lower) +
                         ", " + format_number(merged.upper) + "] " + merged.unit + " is their intersection over the cards");
  }
  if (initial) {
    merged.initial = initial->value;
    merged.initial_source = "card";
    if (merged.initial < merged.lower || merged.initial > merged.upper) {
      throw InputError(card_where(card_of(initial->experiment), field_prefix + ".initial"),
                       "= " + format_number(merged.initial) + " " + merged.unit + " is outside the bounds [" +
                           format_number(merged.lower) + ", " + format_number(merged.upper) +
                           "] of the shared parameter (the intersection of the cards' bounds)");
    }
  } else {
    merged.initial = std::min(std::max(merged.initial, merged.lower), merged.upper);
  }
  if (fixed) merged.fixed = fixed->value != 0.0;
  merged.value = merged.initial;
  return merged;
}

models::Model make_composite(const JointProblem& problem) {
  const auto& xs = problem.experiments;
  auto state = std::make_shared<JointState>();
  state->num_parameters = problem.table.size();
  for (const auto& [name, values] : xs.front().dataset.data.variables) state->variables.push_back(name);
  bool all_rows = true, any_derived = false, any_canonical = false;
  std::vector<std::string> model_names, equations;
  for (std::size_t e = 0; e < xs.size(); ++e) {
    state->parts.push_back({xs[e].model, xs[e].dataset.data, problem.global_index[e], problem.labels[e]});
    all_rows = all_rows && static_cast<bool>(xs[e].model.make_rows);
    any_derived = any_derived || static_cast<bool>(xs[e].model.derived);
    any_canonical = any_canonical || static_cast<bool>(xs[e].model.canonicalize);
    model_names.push_back(xs[e].model.spec.name);
    const std::string equation = xs[e].model.spec.name + ": " + xs[e].model.spec.equation;
    if (std::find(equations.begin(), equations.end(), equation) == equations.end()) equations.push_back(equation);
  }

  const auto& first = xs.front().model.spec;
  models::Model m;
  models::ModelSpec& s = m.spec;
  s.name = "joint(" + join(model_names) + ")";
  s.title = "joint fit of " + std::to_string(xs.size()) + " experiments: " + join(problem.labels);
  s.equation = join(equations);
  s.reference = first.reference;
  s.inputs = first.inputs;
  s.inputs.push_back({kExperimentVariable, "1", "experiment of the row (1-based, in the order of the joint fit)"});
  s.output = first.output;
  s.channels = first.channels;
  s.channel_variable = first.channel_variable;
  s.time_series = first.time_series;
  for (const auto& p : problem.table.rows()) {
    models::ParameterSpec ps;
    ps.name = p.name;
    ps.unit = p.unit;
    ps.default_initial = p.initial;
    ps.lower = p.lower;
    ps.upper = p.upper;
    ps.description = p.description;
    ps.fixed = p.fixed;
    ps.per_experiment = std::find(problem.shared.begin(), problem.shared.end(), p.name) == problem.shared.end();
    s.parameters.push_back(ps);
  }

  const std::shared_ptr<const JointState> shared_state = state;
  m.closed_form_jacobian = false;  // the batch block below differentiates with Jets
  m.rows_independent = false;      // and its rows are evaluated together
  m.make_batch_cost = [shared_state](const models::Observations& data) -> ceres::CostFunction* {
    return new JointCost(shared_state, data, {});
  };
  m.make_cost = [shared_state](const models::Observations& data, std::size_t i) -> ceres::CostFunction* {
    return new JointCost(shared_state, data, {i});
  };
  if (all_rows) {
    m.make_rows = [shared_state](const models::Observations& data) -> std::unique_ptr<models::ResidualRows> {
      return std::make_unique<JointRows>(shared_state, data);
    };
  }
  if (any_derived) {
    m.derived = [shared_state](const std::vector<double>& p, const models::Observations&) {
      std::vector<models::DerivedValue> out;
      for (const auto& part : shared_state->parts) {
        if (!part.model.derived) continue;
        for (auto d : part.model.derived(gather(part.index, p.data()), part.data)) {
          d.name += "[" + part.label + "]";
          out.push_back(d);
        }
      }
      return out;
    };
  }
  if (any_canonical) {
    m.canonicalize = [shared_state](std::vector<double>& p) {
      for (const auto& part : shared_state->parts) {
        if (!part.model.canonicalize) continue;
        std::vector<double> local = gather(part.index, p.data());
        part.model.canonicalize(local);
        for (std::size_t k = 0; k < local.size(); ++k) p[part.index[k]] = local[k];
      }
    };
  }
  return m;
}

Dataset combine_datasets(const JointProblem& problem) {
  const auto& xs = problem.experiments;
  Dataset combined;
  combined.card.model = problem.model.spec.name;
  combined.card.title = problem.model.spec.title;
  combined.data.units = xs.front().dataset.data.units;
  combined.data.units[kExperimentVariable] = "1";
  combined.channels = xs.front().dataset.channels;
  const bool weighted = xs.front().dataset.weighted();  // all alike (check_experiments)
  for (std::size_t e = 0; e < xs.size(); ++e) {
    const Dataset& ds = xs[e].dataset;
    for (const auto& [name, values] : ds.data.variables) {
      auto& column = combined.data.variables[name];
      column.insert(column.end(), values.begin(), values.end());
    }
    combined.data.variables[kExperimentVariable].insert(combined.data.variables[kExperimentVariable].end(), ds.size(),
                                                        static_cast<double>(e + 1));
    if (weighted) {
      for (std::size_t i = 0; i < ds.size(); ++i) combined.row_sigma.push_back(ds.row_sigma.empty() ? *ds.output_sigma : ds.row_sigma[i]);
    }
    combined.rows_in_file += ds.rows_in_file;
    combined.line_numbers.insert(combined.line_numbers.end(), ds.line_numbers.begin(), ds.line_numbers.end());
    for (const auto& w : ds.warnings) combined.warnings.push_back("[" + problem.labels[e] + "] " + w);
  }
  return combined;
}

}  // namespace

Experiment load_experiment(const io::Card& card) {
  const auto& registry = models::Registry::instance();
  const models::Model* model = registry.find(card.model);
  if (!model) {
    throw InputError(card_where(card, "model"), "unknown model '" + card.model + "' (known models: " + registry.names() + ")");
  }
  Experiment x;
  x.model = *model;
  x.dataset = load_dataset(card, x.model);
  x.table = make_parameter_table(x.model, x.dataset);
  return x;
}

std::string experiment_label(const Dataset& dataset) {
  return std::filesystem::path(dataset.card.data_path).stem().string();
}

std::vector<double> JointProblem::experiment_parameters(std::size_t e, const std::vector<double>& global) const {
  assert(e < global_index.size() && global.size() == table.size());
  return gather(global_index[e], global.data());
}

JointProblem make_joint_problem(std::vector<Experiment> experiments) {
  JointProblem problem;
  problem.experiments = std::move(experiments);
  const auto& xs = problem.experiments;
  for (const auto& x : xs) problem.labels.push_back(experiment_label(x.dataset));
  check_experiments(xs, problem.labels);

  // Which names are per experiment, and where each shared one is used (experiment, k), in order of
  // first appearance.
  std::map<std::string, std::pair<bool, std::size_t>> kind;  // name -> (per experiment, first experiment)
  std::vector<std::pair<std::string, std::vector<std::pair<std::size_t, std::size_t>>>> shared_uses;
  for (std::size_t e = 0; e < xs.size(); ++e) {
    const auto& parameters = xs[e].model.spec.parameters;
    for (std::size_t k = 0; k < parameters.size(); ++k) {
      const auto& ps = parameters[k];
      const auto [it, added] = kind.insert({ps.name, {ps.per_experiment, e}});
      if (!added && it->second.first != ps.per_experiment) {
        const std::size_t other = it->second.second;
        throw InputError(card_where(xs[e].dataset.card, "parameters." + ps.name),
                         ps.name + " is " + (ps.per_experiment ? "per experiment" : "shared") + " in model " +
                             xs[e].model.spec.name + " but " + (ps.per_experiment ? "shared" : "per experiment") +
                             " in model " + xs[other].model.spec.name + " (card " + xs[other].dataset.card.path +
                             "): a parameter matched by name must be one or the other in every model");
      }
      if (ps.per_experiment) continue;
      auto use = std::find_if(shared_uses.begin(), shared_uses.end(), [&](const auto& u) { return u.first == ps.name; });
      if (use == shared_uses.end()) use = shared_uses.insert(shared_uses.end(), {ps.name, {}});
      use->second.push_back({e, k});
    }
  }

  problem.global_index.resize(xs.size());
  for (std::size_t e = 0; e < xs.size(); ++e) problem.global_index[e].resize(xs[e].model.num_parameters());
  for (const auto& [name, uses] : shared_uses) {
    for (const auto& [e, k] : uses) problem.global_index[e][k] = problem.table.size();
    problem.table.rows().push_back(merge_shared(name, uses, xs));
    problem.shared.push_back(name);
  }
  for (std::size_t e = 0; e < xs.size(); ++e) {
    const auto& parameters = xs[e].model.spec.parameters;
    for (std::size_t k = 0; k < parameters.size(); ++k) {
      if (!parameters[k].per_experiment) continue;
      Parameter row = xs[e].table[k];
      row.name = parameters[k].name + "[" + problem.labels[e] + "]";
      row.description += " (experiment " + problem.labels[e] + ")";
      problem.global_index[e][k] = problem.table.size();
      problem.per_experiment[parameters[k].name].push_back(row.name);
      problem.table.rows().push_back(row);
    }
  }
  if (problem.table.num_free() == 0) {
    throw InputError("joint", "every parameter of the joint fit is fixed: nothing to fit (free at least one)");
  }

  problem.model = make_composite(problem);
  problem.dataset = combine_datasets(problem);
  return problem;
}

JointProblem make_joint_problem(const std::vector<io::Card>& cards) {
  std::vector<Experiment> experiments;
  for (const auto& card : cards) experiments.push_back(load_experiment(card));
  return make_joint_problem(std::move(experiments));
}

nlohmann::json make_joint_provenance(const JointProblem& problem, const FitOptions& options) {
  nlohmann::json p = nlohmann::json::object();
  nlohmann::json experiments = nlohmann::json::array();
  for (std::size_t e = 0; e < problem.experiments.size(); ++e) {
    const Experiment& x = problem.experiments[e];
    const nlohmann::json single = make_provenance(x.dataset, options);
    if (e == 0) {
      p["fitbench_version"] = single["fitbench_version"];
      p["solver"] = single["solver"];
    }
    experiments.push_back({{"label", problem.labels[e]},
                           {"card", single["card"]},
                           {"card_sha256", single["card_sha256"]},
                           {"dataset", single["dataset"]},
                           {"dataset_sha256", single["dataset_sha256"]},
                           {"model", x.model.spec.name},
                           {"rows", x.dataset.size()},
                           {"rows_in_file", x.dataset.rows_in_file},
                           {"range", single["range"]},
                           {"data_provenance", single["data_provenance"]}});
  }
  p["rows_in_file"] = problem.dataset.rows_in_file;
  p["rows_used"] = problem.dataset.size();
  if (problem.dataset.channels > 1) p["channels"] = problem.dataset.channels;
  p["joint"] = {{"experiments", experiments}, {"shared", problem.shared}, {"per_experiment", problem.per_experiment}};
  return p;
}

FitResult fit_joint(const JointProblem& problem, const FitOptions& options) {
  FitResult result = fit(problem.model, problem.dataset, problem.table, options);
  result.provenance = make_joint_provenance(problem, options);
  return result;
}

GlobalResult fit_joint_global(const JointProblem& problem, const GlobalOptions& global_options, const FitOptions& options) {
  GlobalResult out = fit_global(problem.model, problem.dataset, problem.table, global_options, options);
  out.best.provenance = make_joint_provenance(problem, options);
  return out;
}

}  // namespace fitbench::core
