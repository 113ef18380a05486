// Candidate experiments ranked by the D-optimal criterion (rules: include/fitbench/core/experiment_design.h).
#include "fitbench/core/experiment_design.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include <Eigen/QR>

namespace fitbench::core {
namespace {

constexpr std::size_t kMaxGroups = 16;  // more distinct groups: one repeat of the whole dataset, no grid
constexpr Eigen::Index kChunkRows = 256;

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// Rows that share every variable but the first input and the output, in order of first appearance.
struct Group {
  std::vector<double> key;
  std::vector<std::size_t> rows;
  std::string label;
};

std::vector<std::string> other_variables(const models::Model& model, const models::Observations& data) {
  std::vector<std::string> names;
  for (const auto& [name, values] : data.variables) {
    if (name != model.spec.inputs.front().name && name != model.spec.output.name) names.push_back(name);
  }
  return names;
}

std::vector<double> key_of(const models::Observations& data, const std::vector<std::string>& names, std::size_t i) {
  std::vector<double> key;
  for (const auto& n : names) key.push_back(data.variable(n)[i]);
  return key;
}

std::vector<Group> groups_of(const models::Model& model, const Dataset& ds) {
  const std::vector<std::string> names = other_variables(model, ds.data);
  std::vector<Group> groups;
  std::map<std::vector<double>, std::size_t> index;
  for (std::size_t i = 0; i < ds.size(); ++i) {
    std::vector<double> key = key_of(ds.data, names, i);
    const auto [it, added] = index.emplace(key, groups.size());
    if (added) {
      Group g;
      g.key = key;
      std::string label;
      for (std::size_t v = 0; v < names.size(); ++v) {
        const bool channel = names[v] == model.spec.channel_variable && !model.spec.channels.empty();
        const auto c = static_cast<std::size_t>(key[v]);
        const std::string part = channel && c >= 1 && c <= model.spec.channels.size()
                                     ? model.spec.channels[c - 1].name
                                     : names[v] + "=" + fmt(key[v]);
        label += (label.empty() ? "" : ",") + part;
      }
      g.label = label.empty() ? model.spec.output.name : label;
      groups.push_back(g);
    }
    groups[it->second].rows.push_back(i);
  }
  return groups;
}

// The variables (all but the output) of `rows` of the dataset, with its constants and units.
models::Observations rows_of(const models::Model& model, const Dataset& ds, const std::vector<std::size_t>& rows) {
  models::Observations o;
  o.constants = ds.data.constants;
  o.units = ds.data.units;
  for (const auto& [name, values] : ds.data.variables) {
    if (name == model.spec.output.name) continue;
    auto& column = o.variables[name];
    for (std::size_t i : rows) column.push_back(values[i]);
  }
  return o;
}

// The widened range of the first input and its grid (experiment_design.h).
std::vector<double> grid_over(double a, double b) {
  const double low = a > 0.0 ? 0.5 * a : 2.0 * a, high = b > 0.0 ? 2.0 * b : 0.5 * b;
  std::vector<double> values;
  const bool log_grid = low > 0.0 && high / low >= 10.0;
  for (std::size_t i = 0; i < kGridCandidates; ++i) {
    const double t = static_cast<double>(i) / static_cast<double>(kGridCandidates - 1);
    values.push_back(log_grid ? low * std::pow(high / low, t) : low + (high - low) * t);
  }
  return values;
}

// `root` with `rows` (each a row of the weighted Jacobian over the free parameters) added: the R of
// the QR of [root; rows], chunk by chunk.
Eigen::MatrixXd add_rows(const Eigen::MatrixXd& root, const Eigen::MatrixXd& rows) {
  const Eigen::Index F = root.cols();
  Eigen::MatrixXd R = root.topRows(std::min(root.rows(), F));
  if (R.rows() < F) {
    Eigen::MatrixXd padded = Eigen::MatrixXd::Zero(F, F);
    padded.topRows(R.rows()) = R;
    R = padded;
  }
  for (Eigen::Index start = 0; start < rows.rows(); start += kChunkRows) {
    const Eigen::Index m = std::min(kChunkRows, rows.rows() - start);
    Eigen::MatrixXd stack(F + m, F);
    stack.topRows(F) = R;
    stack.bottomRows(m) = rows.middleRows(start, m);
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(stack);
    R = qr.matrixQR().topRows(F).triangularView<Eigen::Upper>();
  }
  return R;
}

// The analysis with the root `root`, its numerical rule judged anew.
Identifiability reanalyse(const Identifiability& before, const Eigen::MatrixXd& root) {
  std::vector<FreeParameter> free = before.free;
  const NumericalRule rule = numerical_rule(root);
  for (std::size_t c = 0; c < free.size() && c < rule.flagged.size(); ++c) free[c].numerically_unidentifiable = rule.flagged[c];
  return analyse_identifiability(root, free, before.sigma_hat, before.quantile);
}

std::size_t identified_parameters(const Identifiability& a) {
  return static_cast<std::size_t>(
      std::count_if(a.parameters.begin(), a.parameters.end(), [](const IdentifiedParameter& e) { return e.identified; }));
}

}  // namespace

std::vector<models::CandidateExperiment> generic_candidates(const models::Model& model, const Dataset& ds) {
  std::vector<models::CandidateExperiment> out;
  std::vector<Group> groups = groups_of(model, ds);
  const std::string& x = model.spec.inputs.front().name;
  const std::string xunit = ds.data.units.count(x) ? ds.data.units.at(x) : model.spec.inputs.front().si_unit;
  if (groups.size() > kMaxGroups) {
    std::vector<std::size_t> all(ds.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    out.push_back({"repeat", "repeat the dataset's " + std::to_string(ds.size()) + " measurements", rows_of(model, ds, all), {}});
    return out;
  }
  for (const Group& g : groups) {
    out.push_back({"repeat_" + g.label,
                   "repeat the " + std::to_string(g.rows.size()) + " measurements of " + g.label + " at the dataset's own " + x,
                   rows_of(model, ds, g.rows),
                   {}});
  }
  if (!model.rows_independent) return out;
  const auto& xs = ds.data.variable(x);
  for (const Group& g : groups) {
    double a = xs[g.rows.front()], b = a;
    for (std::size_t i : g.rows) {
      a = std::min(a, xs[i]);
      b = std::max(b, xs[i]);
    }
    for (double v : grid_over(a, b)) {
      models::CandidateExperiment c;
      c.name = g.label + "_at_" + x + "=" + fmt(v);
      c.description = "measure " + g.label + " at " + x + " = " + fmt(v) + (xunit.empty() || xunit == "1" ? "" : " " + xunit) +
                      " (" + std::to_string(g.rows.size()) + " times)";
      c.rows = rows_of(model, ds, std::vector<std::size_t>(g.rows.size(), g.rows.front()));
      std::fill(c.rows.variables[x].begin(), c.rows.variables[x].end(), v);
      out.push_back(std::move(c));
    }
  }
  return out;
}

std::vector<RankedExperiment> rank_experiments(const models::Model& model, const Dataset& ds, const FitResult& fit,
                                               std::size_t keep) {
  std::vector<RankedExperiment> ranked;
  if (!fit.identifiability || fit.identifiability->root.size() == 0) return ranked;
  const Identifiability& before = *fit.identifiability;
  const double lambda = before.quantile * before.quantile;
  const double base = log_det_regularised(before, lambda);
  const std::vector<double> p = fit.values();
  const std::size_t P = p.size();
  std::vector<int> column;  // model parameter of each free column (−1: a nuisance)
  for (const FreeParameter& f : before.free) column.push_back(f.nuisance ? -1 : model.parameter_index(f.name));
  const std::vector<Group> groups = groups_of(model, ds);
  const std::vector<std::string> others = other_variables(model, ds.data);
  const std::string& x = model.spec.inputs.front().name;
  const auto& xs = ds.data.variable(x);
  const std::vector<models::CandidateExperiment> candidates =
      model.candidate_experiments ? model.candidate_experiments(ds.data) : generic_candidates(model, ds);
  for (const models::CandidateExperiment& c : candidates) {
    std::vector<double> jacobian;
    const std::vector<double> prediction = model.predict(c.rows, p, &jacobian);
    const std::size_t n = prediction.size();
    if (n == 0 || jacobian.size() != n * P) continue;
    Eigen::MatrixXd rows = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(column.size()));
    bool finite = true;
    for (std::size_t i = 0; i < n && finite; ++i) {
      const bool logarithmic = model.logarithmic_row(c.rows, i);
      // The residual's sigma of this row.
      double sigma = std::numeric_limits<double>::quiet_NaN();
      if (i < c.sigma.size()) {
        sigma = logarithmic ? c.sigma[i] / std::abs(prediction[i]) : c.sigma[i];
      } else if (ds.weighted()) {
        const std::vector<double> key = key_of(c.rows, others, i);
        for (const Group& g : groups) {
          if (g.key != key) continue;
          std::size_t nearest = g.rows.front();
          for (std::size_t r : g.rows) {
            if (std::abs(xs[r] - c.rows.variable(x)[i]) < std::abs(xs[nearest] - c.rows.variable(x)[i])) nearest = r;
          }
          sigma = 1.0 / ds.sqrt_weight(nearest);
        }
        if (!std::isfinite(sigma) && ds.output_sigma) sigma = *ds.output_sigma;
      }
      if (!std::isfinite(sigma)) sigma = before.sigma_hat;
      const double scale = before.sigma_hat / sigma / (logarithmic ? prediction[i] : 1.0);
      for (std::size_t col = 0; col < column.size(); ++col) {
        if (column[col] < 0) continue;
        const double v = scale * jacobian[i * P + static_cast<std::size_t>(column[col])];
        finite = finite && std::isfinite(v);
        rows(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(col)) = v;
      }
    }
    if (!finite) continue;
    const Identifiability after = reanalyse(before, add_rows(before.root, rows));
    RankedExperiment r;
    r.name = c.name;
    r.description = c.description;
    r.rows = n;
    r.log_det_gain = log_det_regularised(after, lambda) - base;
    if (!std::isfinite(r.log_det_gain)) continue;
    for (std::size_t k = 0; k < after.parameters.size() && k < before.parameters.size(); ++k) {
      if (after.parameters[k].identified && !before.parameters[k].identified) r.identifies.push_back(after.parameters[k].name);
    }
    r.identified_combinations_before = before.identified_combinations();
    r.identified_combinations_after = after.identified_combinations();
    r.identified_parameters_before = identified_parameters(before);
    r.identified_parameters_after = identified_parameters(after);
    r.worst_half_width_before = before.worst_half_width();
    r.worst_half_width_after = after.worst_half_width();
    ranked.push_back(std::move(r));
  }
  std::stable_sort(ranked.begin(), ranked.end(), [](const RankedExperiment& a, const RankedExperiment& b) {
    return a.log_det_gain != b.log_det_gain ? a.log_det_gain > b.log_det_gain : a.name < b.name;
  });
  if (ranked.size() > keep) ranked.resize(keep);
  return ranked;
}

void attach_experiments(const models::Model& model, const Dataset& ds, FitResult& fit) {
  if (!fit.converged() || !fit.identifiability || fit.identifiability->experiments_ranked ||
      !fit.identifiability->has_free_or_weak_directions()) {
    return;
  }
  fit.identifiability->experiments = rank_experiments(model, ds, fit);
  fit.identifiability->experiments_ranked = true;
}

}  // namespace fitbench::core
