#include "fitbench/core/global.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <set>
#include <sstream>

#include <ceres/cost_function.h>
#include <nlopt.hpp>

#include "fitbench/errors.h"

namespace fitbench::core {
namespace {

constexpr int kProgressEvery = 1000;

std::string format_cost(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

// ½ Σ w r² over the dataset, with the cost functions built once.
class Objective {
 public:
  Objective(const models::Model& model, const Dataset& ds)
      : weight_(ds.uniform_weight()),
        row_sigma_(ds.row_sigma),
        cost_(model.make_batch_cost(ds.data)),
        residuals_(ds.size()),
        jacobian_(ds.size() * model.num_parameters()) {}

  // `gradient` (size of p, or nullptr) receives ∂cost/∂p. Non-finite or failed evaluations give +inf.
  double operator()(const std::vector<double>& p, double* gradient) {
    const double* blocks[] = {p.data()};
    double* jacobians[] = {jacobian_.data()};
    if (gradient) std::fill(gradient, gradient + p.size(), 0.0);
    if (!cost_->Evaluate(blocks, residuals_.data(), gradient ? jacobians : nullptr)) return kInfinity;
    double sum = 0.0;
    const std::size_t P = p.size();
    for (std::size_t i = 0; i < residuals_.size(); ++i) {
      const double r = row_sigma_.empty() ? residuals_[i] : residuals_[i] / row_sigma_[i];
      sum += r * r;
      if (gradient) {
        const double g = row_sigma_.empty() ? weight_ * r : weight_ * r / row_sigma_[i];
        for (std::size_t k = 0; k < P; ++k) gradient[k] += g * jacobian_[i * P + k];
      }
    }
    const double value = 0.5 * weight_ * sum;
    return std::isfinite(value) ? value : kInfinity;
  }

 private:
  static constexpr double kInfinity = std::numeric_limits<double>::infinity();
  double weight_;                 // uniform 1/σ² (1 with per-row sigmas, which scale each residual)
  std::vector<double> row_sigma_;  // Dataset::row_sigma
  std::unique_ptr<ceres::CostFunction> cost_;  // every row, one block (models::BatchCost)
  std::vector<double> residuals_, jacobian_;
};

// The lowest-cost points seen, pairwise at least `min_distance` apart (Chebyshev, unit box).
class Archive {
 public:
  Archive(std::size_t capacity, double min_distance) : capacity_(capacity), min_distance_(min_distance) {}

  void offer(const std::vector<double>& u, double cost) {
    if (!std::isfinite(cost)) return;
    if (points_.size() >= capacity_ && cost >= points_.back().cost) return;
    for (const auto& e : points_) {
      if (e.cost <= cost && distance(e.u, u) < min_distance_) return;  // a better point nearby
    }
    points_.erase(std::remove_if(points_.begin(), points_.end(),
                                 [&](const Entry& e) { return distance(e.u, u) < min_distance_; }),
                  points_.end());
    const auto at = std::upper_bound(points_.begin(), points_.end(), cost,
                                     [](double c, const Entry& e) { return c < e.cost; });
    points_.insert(at, Entry{u, cost});
    if (points_.size() > capacity_) points_.pop_back();
  }

  std::vector<std::vector<double>> points() const {
    std::vector<std::vector<double>> out;
    for (const auto& e : points_) out.push_back(e.u);
    return out;
  }

 private:
  struct Entry {
    std::vector<double> u;
    double cost;
  };
  static double distance(const std::vector<double>& a, const std::vector<double>& b) {
    double d = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k) d = std::max(d, std::abs(a[k] - b[k]));
    return d;
  }
  std::size_t capacity_;
  double min_distance_;
  std::vector<Entry> points_;  // ascending cost
};

// Everything the NLopt callback needs.
struct Search {
  Objective* objective = nullptr;
  std::vector<double> full;           // all parameters; the searched ones are overwritten per evaluation
  std::vector<int> searched;          // parameter index of each search coordinate
  std::vector<double> lower, width;   // of each search coordinate
  std::vector<double> full_gradient;

  int evaluations = 0;
  double best_cost = std::numeric_limits<double>::infinity();
  std::vector<double> best_u;
  Archive archive{1, 0.0};

  // MLSL with a gradient-based local optimiser: recognise its local searches.
  bool track_local_searches = false;
  std::set<std::vector<double>> samples;  // points MLSL sampled (evaluated without a gradient)
  bool in_run = false;
  double run_cost = std::numeric_limits<double>::infinity();
  std::vector<double> run_u;

  std::ostream* progress = nullptr;
  int last_reported = -1;

  void to_full(const double* u) {
    for (std::size_t c = 0; c < searched.size(); ++c) full[static_cast<std::size_t>(searched[c])] = lower[c] + width[c] * u[c];
  }

  void end_run() {
    if (in_run) archive.offer(run_u, run_cost);
    in_run = false;
    run_cost = std::numeric_limits<double>::infinity();
  }

  void report(int count) {
    if (!progress || count == last_reported) return;
    *progress << "global: " << count << " evaluations, best cost " << format_cost(best_cost) << "\n";
    progress->flush();
    last_reported = count;
  }

  double evaluate(unsigned n, const double* u, double* grad) {
    to_full(u);
    double cost = 0.0;
    if (grad) {
      full_gradient.assign(full.size(), 0.0);
      cost = (*objective)(full, full_gradient.data());
      for (unsigned c = 0; c < n; ++c) {
        grad[c] = full_gradient[static_cast<std::size_t>(searched[c])] * width[c];
        if (!std::isfinite(grad[c])) grad[c] = 0.0;
      }
    } else {
      cost = (*objective)(full, nullptr);
    }
    ++evaluations;
    std::vector<double> point(u, u + n);
    if (cost < best_cost) {
      best_cost = cost;
      best_u = point;
    }
    if (track_local_searches) {
      if (!grad) {
        end_run();
        samples.insert(point);
      } else {
        if (in_run && samples.count(point)) end_run();  // a new local search starts at a sample point
        in_run = true;
        if (cost < run_cost) {
          run_cost = cost;
          run_u = point;
        }
      }
    } else {
      archive.offer(point, cost);
    }
    if (evaluations % kProgressEvery == 0) report(evaluations);
    return std::isfinite(cost) ? cost : HUGE_VAL;
  }
};

double nlopt_objective(unsigned n, const double* u, double* grad, void* data) {
  return static_cast<Search*>(data)->evaluate(n, u, grad);
}

bool same_basin(const Basin& a, double cost, const ParameterTable& table, const std::vector<double>& p) {
  if (!std::isfinite(a.cost) || !std::isfinite(cost)) return false;
  if (std::abs(a.cost - cost) > 1e-8 * std::max(std::abs(a.cost), std::abs(cost))) return false;
  for (std::size_t k = 0; k < table.size(); ++k) {
    if (table[k].fixed) continue;
    const double width = table[k].upper - table[k].lower;
    const double tol = std::max(1e-4 * width, 1e-6 * std::max(std::abs(a.parameters[k]), std::abs(p[k])));
    if (!(std::abs(a.parameters[k] - p[k]) <= tol)) return false;
  }
  return true;
}

}  // namespace

nlohmann::json GlobalOptions::to_json() const {
  nlohmann::json j = {{"method", method},
                      {"seed", seed},
                      {"max_evaluations", max_evaluations},
                      {"population", population},
                      {"polish", polish},
                      {"min_distance", min_distance}};
  if (method == "mlsl") j["local_method"] = local_method;
  return j;
}

nlohmann::json GlobalResult::to_json() const {
  nlohmann::json basin_list = nlohmann::json::array();
  for (const auto& b : basins) {
    nlohmann::json params = nlohmann::json::object();
    for (std::size_t k = 0; k < b.parameters.size() && k < best.parameters.size(); ++k) {
      const double v = b.parameters[k];
      params[best.parameters[k].parameter.name] = std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
    }
    basin_list.push_back({{"cost", std::isfinite(b.cost) ? nlohmann::json(b.cost) : nlohmann::json(nullptr)},
                          {"parameters", params},
                          {"hits", b.hits},
                          {"status", to_string(b.status)}});
  }
  return {{"method", method},         {"seed", seed},         {"evaluations", evaluations},
          {"max_evaluations", max_evaluations}, {"basins", basin_list}, {"message", message}};
}

GlobalResult fit_global(const models::Model& model, const Dataset& ds, const ParameterTable& table,
                        const GlobalOptions& options, const FitOptions& fit_options) {
  // Settings first, then the bounds.
  nlopt::algorithm algorithm;
  std::string algorithm_name;
  if (options.method == "crs2") {
    algorithm = nlopt::GN_CRS2_LM;
    algorithm_name = "NLopt GN_CRS2_LM";
  } else if (options.method == "isres") {
    algorithm = nlopt::GN_ISRES;
    algorithm_name = "NLopt GN_ISRES";
  } else if (options.method == "mlsl") {
    algorithm = nlopt::G_MLSL_LDS;
    algorithm_name = "NLopt G_MLSL_LDS";
  } else {
    throw InputError("global.method", "unknown global method '" + options.method + "' (use crs2, isres or mlsl)");
  }
  const bool mlsl = options.method == "mlsl";
  if (mlsl && options.local_method != "lbfgs" && options.local_method != "bobyqa") {
    throw InputError("global.local_method",
                     "unknown local method '" + options.local_method + "' for mlsl (use lbfgs or bobyqa)");
  }
  if (options.max_evaluations < 1) {
    throw InputError("global.max_evaluations", "must be at least 1 (got " + std::to_string(options.max_evaluations) + ")");
  }
  if (options.polish < 1) throw InputError("global.polish", "must be at least 1 (got 0): the best point is always polished");
  if (options.population < 0) {
    throw InputError("global.population", "must be >= 0 (0: NLopt's default; got " + std::to_string(options.population) + ")");
  }
  for (const auto& p : table.rows()) {
    if (p.fixed) continue;
    if (!std::isfinite(p.lower) || !std::isfinite(p.upper)) {
      throw InputError("parameters." + p.name, "the global stage needs finite bounds: give parameters." + p.name +
                                                   ".min and .max in the card (now [" + format_number(p.lower) + ", " +
                                                   format_number(p.upper) + "])");
    }
  }

  GlobalResult result;
  result.method = options.method;
  result.seed = options.seed;
  result.max_evaluations = options.max_evaluations;

  // The search space: free parameters with a bound interval of positive width (a zero-width one is
  // held at its bound during the search and polished like the others).
  Objective objective(model, ds);
  Search search;
  search.objective = &objective;
  search.full = table.initial_values();
  std::vector<double> u0;
  for (std::size_t k = 0; k < table.size(); ++k) {
    const auto& p = table[k];
    if (p.fixed) continue;
    if (!(p.upper > p.lower)) {
      search.full[k] = p.lower;
      continue;
    }
    search.searched.push_back(static_cast<int>(k));
    search.lower.push_back(p.lower);
    search.width.push_back(p.upper - p.lower);
    const double x = search.full[k];
    u0.push_back(std::isfinite(x) ? std::clamp((x - p.lower) / (p.upper - p.lower), 0.0, 1.0) : 0.5);
  }
  const unsigned n = static_cast<unsigned>(search.searched.size());
  search.archive = Archive(options.polish, options.min_distance);
  search.track_local_searches = mlsl && options.local_method == "lbfgs";
  search.progress = options.progress ? options.progress_stream : nullptr;

  std::string stop;
  std::vector<std::vector<double>> candidates;  // full parameter vectors
  if (n == 0) {
    result.evaluations = 0;
    stop = "nothing to search (every free parameter has min = max)";
    candidates.push_back(search.full);
  } else {
    nlopt::opt opt(algorithm, n);
    opt.set_lower_bounds(std::vector<double>(n, 0.0));
    opt.set_upper_bounds(std::vector<double>(n, 1.0));
    opt.set_min_objective(nlopt_objective, &search);
    opt.set_maxeval(options.max_evaluations);
    if (options.population > 0) opt.set_population(static_cast<unsigned>(options.population));
    if (mlsl) {
      nlopt::opt local(options.local_method == "lbfgs" ? nlopt::LD_LBFGS : nlopt::LN_BOBYQA, n);
      local.set_ftol_rel(1e-10);
      local.set_xtol_rel(1e-8);
      opt.set_local_optimizer(local);
    }
    nlopt::srand(static_cast<unsigned long>(options.seed));
    std::vector<double> u = u0;
    double f = 0.0;
    try {
      const nlopt::result r = opt.optimize(u, f);
      stop = nlopt_result_to_string(static_cast<nlopt_result>(r));
    } catch (const std::exception& e) {
      stop = std::string("NLopt stopped early: ") + e.what();
    }
    result.evaluations = opt.get_numevals();
    search.end_run();
    if (!search.best_u.empty()) {
      search.archive.offer(search.best_u, search.best_cost);  // the best point is always a candidate
      for (const auto& point : search.archive.points()) {
        search.to_full(point.data());
        candidates.push_back(search.full);
      }
    }
    if (candidates.empty()) {  // no finite cost anywhere: polish the start
      search.to_full(u0.data());
      candidates.push_back(search.full);
    }
    search.report(result.evaluations);
  }

  // Polish each candidate and sort the end points into basins.
  struct Polished {
    FitResult fit;
    double cost;
  };
  std::vector<Polished> polished;
  for (const auto& x : candidates) {
    ParameterTable start = table;
    for (std::size_t k = 0; k < start.size(); ++k) {
      if (start[k].fixed) continue;
      start[k].initial = start[k].value = x[k];
      start[k].initial_source = "global";
    }
    FitResult r = fit(model, ds, start, fit_options);
    const double cost = 0.5 * r.metrics.chi2;
    polished.push_back({std::move(r), cost});
  }
  const auto rank = [](const Polished& p) {
    return p.fit.status == FitStatus::kFailed || !std::isfinite(p.cost);
  };
  std::stable_sort(polished.begin(), polished.end(), [&](const Polished& a, const Polished& b) {
    if (rank(a) != rank(b)) return rank(b);
    if (rank(a)) return false;
    return a.cost < b.cost;
  });
  for (const auto& p : polished) {
    const std::vector<double> values = p.fit.values();
    bool merged = false;
    for (auto& b : result.basins) {
      if (same_basin(b, p.cost, table, values)) {
        ++b.hits;
        merged = true;
        break;
      }
    }
    if (!merged) result.basins.push_back(Basin{p.cost, values, 1, p.fit.status});
  }
  result.best = std::move(polished.front().fit);

  std::ostringstream m;
  m << options.method << " (" << algorithm_name;
  if (mlsl) m << ", local " << (options.local_method == "lbfgs" ? "LD_LBFGS" : "LN_BOBYQA");
  m << "): " << result.evaluations << " of " << options.max_evaluations << " evaluations, " << stop << "; "
    << candidates.size() << (candidates.size() == 1 ? " point" : " points") << " polished into " << result.basins.size()
    << (result.basins.size() == 1 ? " basin" : " basins") << "; best cost " << format_cost(result.basins.front().cost)
    << " (" << to_string(result.best.status) << ", " << result.basins.front().hits
    << (result.basins.front().hits == 1 ? " hit)" : " hits)");
  result.message = m.str();
  return result;
}

}  // namespace fitbench::core
