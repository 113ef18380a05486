#include "fitbench/json_number.h"
#include "fitbench/core/global.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <set>
#include <sstream>

#include <boost/random/sobol.hpp>
#include <ceres/cost_function.h>
#include <nlopt.hpp>

#include "fitbench/core/experiment_design.h"
#include "fitbench/errors.h"

namespace fitbench::core {

LeastSquaresCost::LeastSquaresCost(const models::Model& model, const Dataset& ds)
    : weight_(ds.uniform_weight()),
      row_sigma_(ds.row_sigma),
      cost_(model.make_batch_cost(ds.data)),
      residuals_(ds.size()),
      jacobian_(ds.size() * model.num_parameters()) {}

LeastSquaresCost::~LeastSquaresCost() = default;

double LeastSquaresCost::operator()(const std::vector<double>& p, double* gradient) {
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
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

namespace {

constexpr int kProgressEvery = 1000;

std::string format_cost(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

// The progress line: "global: <evaluations> evaluations, best cost <c>".
void report_progress(std::ostream* out, int evaluations, double best_cost) {
  if (!out) return;
  *out << "global: " << evaluations << " evaluations, best cost " << format_cost(best_cost) << "\n";
  out->flush();
}

// The searched coordinates: the free parameters whose bounds have a positive width, each mapped to
// [0, 1] (u = (x − lower) / width); `full` holds every parameter (a free one of zero width at its bound).
struct UnitBox {
  std::vector<double> full;
  std::vector<int> searched;        // parameter index of each search coordinate
  std::vector<double> lower, width;  // of each search coordinate
  std::vector<double> start;        // the table's initial values in the box (clamped into it)

  explicit UnitBox(const ParameterTable& table) : full(table.initial_values()) {
    for (std::size_t k = 0; k < table.size(); ++k) {
      const auto& p = table[k];
      if (p.fixed) continue;
      if (!(p.upper > p.lower)) {
        full[k] = p.lower;
        continue;
      }
      searched.push_back(static_cast<int>(k));
      lower.push_back(p.lower);
      width.push_back(p.upper - p.lower);
      const double x = full[k];
      start.push_back(std::isfinite(x) ? std::clamp((x - p.lower) / (p.upper - p.lower), 0.0, 1.0) : 0.5);
    }
  }
  unsigned dimension() const { return static_cast<unsigned>(searched.size()); }
  // `full` with the searched parameters at the box point u.
  const std::vector<double>& to_full(const double* u) {
    for (std::size_t c = 0; c < searched.size(); ++c) full[static_cast<std::size_t>(searched[c])] = lower[c] + width[c] * u[c];
    return full;
  }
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
  Search(LeastSquaresCost* objective, const UnitBox& box) : objective(objective), box(box) {}
  LeastSquaresCost* objective;
  UnitBox box;                        // its `full` is overwritten per evaluation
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

  // The convergence rule: no improvement of the best cost by more than `tolerance` (relative) over
  // `window` evaluations (window <= 0: never).
  nlopt::opt* opt = nullptr;
  int window = 0;
  double tolerance = 0.0;
  double reference_cost = std::numeric_limits<double>::infinity();
  int reference_evaluation = 0;
  bool converged = false;

  void end_run() {
    if (in_run) archive.offer(run_u, run_cost);
    in_run = false;
    run_cost = std::numeric_limits<double>::infinity();
  }

  void report(int count) {
    if (count == last_reported) return;
    report_progress(progress, count, best_cost);
    last_reported = count;
  }

  double evaluate(unsigned n, const double* u, double* grad) {
    const std::vector<double>& full = box.to_full(u);
    double cost = 0.0;
    if (grad) {
      full_gradient.assign(full.size(), 0.0);
      cost = (*objective)(full, full_gradient.data());
      for (unsigned c = 0; c < n; ++c) {
        grad[c] = full_gradient[static_cast<std::size_t>(box.searched[c])] * box.width[c];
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
    if (std::isfinite(cost) && (!std::isfinite(reference_cost) ||
                                reference_cost - cost > tolerance * std::abs(reference_cost))) {
      reference_cost = cost;
      reference_evaluation = evaluations;
    }
    if (window > 0 && !converged && evaluations - reference_evaluation >= window && opt) {
      converged = true;
      opt->force_stop();  // NLopt ends the search after this evaluation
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


// A polished end point and its cost ½ Σ w r².
struct Polished {
  FitResult fit;
  double cost;
};

bool unusable(const Polished& p) { return p.fit.status == FitStatus::kFailed || !std::isfinite(p.cost); }
bool unusable(const Basin& b) { return b.status == FitStatus::kFailed || !std::isfinite(b.cost); }

// The order of end points and basins: usable ones by cost, the unusable last (in their own order).
template <typename T>
bool ranks_before(const T& a, const T& b) {
  if (unusable(a) != unusable(b)) return unusable(b);
  if (unusable(a)) return false;
  return a.cost < b.cost;
}

// What a fit spent, in cost evaluations: a Jacobian counts 1 + free parameters.
int spent(const FitResult& r, std::size_t free) {
  return r.total_residual_evaluations + static_cast<int>(1 + free) * r.total_jacobian_evaluations;
}

// A polish (core::fit with `options`) from the full parameter vector x, recorded as a global start.
FitResult polish_from(const models::Model& model, const Dataset& ds, const ParameterTable& table,
                      const std::vector<double>& x, const FitOptions& options) {
  ParameterTable start = table;
  start.start_at(x, "global");
  FitOptions polish = options;
  polish.rank_experiments = false;  // ranked for the best fit only (fit_global)
  return fit(model, ds, start, polish);
}

// The basins, grown one polished end point at a time. An end point joins the first basin whose
// representative it matches (same_basin); the representative is the basin's lowest-cost end point.
class Catalogue {
 public:
  explicit Catalogue(const ParameterTable& table) : table_(table) {}

  void add(const std::vector<Polished>& polished, std::size_t i) {
    const Polished& p = polished[i];
    const std::vector<double> values = p.fit.values();
    for (std::size_t b = 0; b < basins_.size(); ++b) {
      if (!same_basin(basins_[b], p.cost, table_, values)) continue;
      ++basins_[b].hits;
      if (p.cost < basins_[b].cost) {
        basins_[b] = Basin{p.cost, values, basins_[b].hits, p.fit.status};
        representative_[b] = i;
      }
      return;
    }
    basins_.push_back(Basin{p.cost, values, 1, p.fit.status});
    representative_.push_back(i);
  }

  // The hits of the lowest-cost usable basin (0 when there is none).
  std::size_t best_hits() const {
    const std::size_t b = best();
    return b < basins_.size() ? basins_[b].hits : 0;
  }
  double best_cost() const {
    const std::size_t b = best();
    return b < basins_.size() ? basins_[b].cost : std::numeric_limits<double>::infinity();
  }

  // Sorted by cost (unusable last); the index into `polished` of each basin's representative.
  std::pair<std::vector<Basin>, std::vector<std::size_t>> sorted() const {
    std::vector<std::size_t> order(basins_.size());
    for (std::size_t b = 0; b < order.size(); ++b) order[b] = b;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return ranks_before(basins_[a], basins_[b]); });
    std::pair<std::vector<Basin>, std::vector<std::size_t>> out;
    for (std::size_t b : order) {
      out.first.push_back(basins_[b]);
      out.second.push_back(representative_[b]);
    }
    return out;
  }

 private:
  std::size_t best() const {
    std::size_t at = basins_.size();
    for (std::size_t b = 0; b < basins_.size(); ++b) {
      if (!unusable(basins_[b]) && (at == basins_.size() || basins_[b].cost < basins_[at].cost)) at = b;
    }
    return at;
  }
  const ParameterTable& table_;
  std::vector<Basin> basins_;
  std::vector<std::size_t> representative_;
};

// The points of a Sobol sequence in the unit box, every coordinate shifted by a seeded uniform
// offset modulo 1 (a Cranley–Patterson rotation).
class ScrambledSobol {
 public:
  ScrambledSobol(unsigned dimension, std::uint64_t seed) : sobol_(dimension), shift_(dimension) {
    std::mt19937_64 rng(seed);
    for (double& s : shift_) s = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  }
  std::vector<double> next() {
    std::vector<double> u(shift_.size());
    for (std::size_t c = 0; c < u.size(); ++c) {
      const double x = static_cast<double>(sobol_() >> 11) * 0x1.0p-53 + shift_[c];
      u[c] = x >= 1.0 ? x - 1.0 : x;
    }
    return u;
  }

 private:
  boost::random::sobol sobol_;
  std::vector<double> shift_;
};

}  // namespace

nlohmann::json GlobalOptions::to_json() const {
  nlohmann::json j = {{"method", method}, {"seed", seed}, {"max_evaluations", max_evaluations}};
  if (method == "multistart") {
    j["basin_hits"] = basin_hits;
    j["screen_iterations"] = screen_iterations;
    j["batch"] = batch;
  } else {
    j["population"] = population;
    j["polish"] = polish;
    j["min_distance"] = min_distance;
    j["convergence_window"] = convergence_window;
    j["convergence_tolerance"] = convergence_tolerance;
  }
  if (method == "mlsl") j["local_method"] = local_method;
  return j;
}

nlohmann::json GlobalResult::to_json() const {
  nlohmann::json basin_list = nlohmann::json::array();
  for (const auto& b : basins) {
    nlohmann::json params = nlohmann::json::object();
    for (std::size_t k = 0; k < b.parameters.size() && k < best.parameters.size(); ++k) {
      const double v = b.parameters[k];
      params[best.parameters[k].parameter.name] = number_or_null(v);
    }
    basin_list.push_back({{"cost", number_or_null(b.cost)},
                          {"parameters", params},
                          {"hits", b.hits},
                          {"status", to_string(b.status)},
                          {"equivalent", b.equivalent}});
  }
  return {{"method", method},
          {"seed", seed},
          {"evaluations", evaluations},
          {"search_evaluations", search_evaluations},
          {"polish_evaluations", polish_evaluations},
          {"max_evaluations", max_evaluations},
          {"starts", starts},
          {"converged", converged},
          {"stop", stop},
          {"equivalence_level", number_or_null(equivalence_level)},
          {"equivalent_basins", equivalent_basins},
          {"basins", basin_list},
          {"message", message}};
}

std::string GlobalResult::report() const {
  std::ostringstream o;
  o << "\nGlobal stage: " << method << ", seed " << seed << ", " << evaluations << " evaluations (budget "
    << max_evaluations << "), " << (converged ? "converged" : "not converged") << "\n  " << message << "\n";
  if (equivalent_basins > 1) {
    o << "  " << equivalent_basins << " basins fit equally well within the noise (2 (cost - best) / sigma_hat^2 <= "
      << format_cost(equivalence_level) << "): the data do not choose between them, and the parameters above are "
      << "those of basin 1 only\n";
  }
  o << "  Basins (distinct local minima after polishing, by cost):\n";
  std::size_t k = 0;
  for (const auto& b : basins) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", b.cost);
    o << "  " << ++k << ". cost " << buf << ", reached by " << b.hits << " start" << (b.hits == 1 ? "" : "s")
      << (b.equivalent && equivalent_basins > 1 ? ", equivalent to the best" : "") << ":";
    for (std::size_t i = 0; i < b.parameters.size() && i < best.parameters.size(); ++i) {
      std::snprintf(buf, sizeof buf, "%.6g", b.parameters[i]);
      o << " " << best.parameters[i].parameter.name << " = " << buf;
    }
    o << "\n";
  }
  return o.str();
}

namespace {

// The equivalence set (see the header): the basins within q² of the best in 2Δcost/σ̂², and when there
// are several, the best fit's warning.
void mark_equivalent(GlobalResult& result) {
  const FitMetrics& m = result.best.metrics;
  const double sigma2 = noise_variance(m);
  const double q = ci95_quantile(m.weighted, m.dof);
  result.equivalence_level = q * q;
  if (result.basins.empty() || !(sigma2 > 0.0) || !std::isfinite(sigma2) || !std::isfinite(q)) return;
  const double best = result.basins.front().cost;
  for (Basin& b : result.basins) {
    b.equivalent = b.status != FitStatus::kFailed && std::isfinite(b.cost) && 2.0 * (b.cost - best) / sigma2 <= q * q;
    if (b.equivalent) ++result.equivalent_basins;
  }
  if (result.equivalent_basins > 1) {
    result.best.warnings.push_back(std::to_string(result.equivalent_basins) +
                                   " basins of the global stage fit equally well within the noise (2 (cost - best) / "
                                   "sigma_hat^2 <= " + format_cost(result.equivalence_level) +
                                   "): the data do not choose between them; these values are one of them (global.basins "
                                   "lists all)");
  }
}

// multistart (see the header): screened Sobol starts continued in order of their screened cost,
// until the lowest basin has options.basin_hits end points or the budget is spent.
void multistart(const models::Model& model, const Dataset& ds, const ParameterTable& table,
                const GlobalOptions& options, const FitOptions& fit_options, UnitBox box, GlobalResult& result,
                std::vector<Polished>& polished, Catalogue& catalogue) {
  const unsigned n = box.dimension();
  const std::size_t free = table.num_free();
  const std::size_t batch = options.batch > 0 ? options.batch : 2 * options.basin_hits + n;
  FitOptions screen = fit_options;
  screen.max_iterations = options.screen_iterations;
  screen.max_restarts = 0;
  ScrambledSobol sobol(n, options.seed);
  std::ostream* progress = options.progress ? options.progress_stream : nullptr;
  int reported = 0;
  const auto report = [&] {  // after the polish that crosses each thousand evaluations
    if (result.polish_evaluations / kProgressEvery == reported / kProgressEvery) return;
    report_progress(progress, result.polish_evaluations, catalogue.best_cost());
    reported = result.polish_evaluations;
  };
  const auto budget_spent = [&] { return result.polish_evaluations >= result.max_evaluations; };
  bool first = true;
  while (true) {
    // Screen a batch of starts.
    std::vector<Polished> screened;
    for (std::size_t b = 0; b < batch; ++b) {
      if (budget_spent() && (!polished.empty() || !screened.empty())) break;
      const std::vector<double> u = first ? box.start : sobol.next();
      first = false;
      FitResult r = polish_from(model, ds, table, box.to_full(u.data()), screen);
      result.polish_evaluations += spent(r, free);
      ++result.starts;
      const double cost = 0.5 * r.metrics.chi2;
      screened.push_back({std::move(r), cost});
    }
    if (screened.empty()) {
      result.stop = "evaluation budget spent";
      return;
    }
    std::stable_sort(screened.begin(), screened.end(), ranks_before<Polished>);
    // Continue them to convergence, lowest screened cost first.
    for (const Polished& s : screened) {
      if (budget_spent() && !polished.empty()) {
        result.stop = "evaluation budget spent";
        return;
      }
      FitResult r = polish_from(model, ds, table, s.fit.values(), fit_options);
      result.polish_evaluations += spent(r, free);
      const double cost = 0.5 * r.metrics.chi2;
      polished.push_back({std::move(r), cost});
      catalogue.add(polished, polished.size() - 1);
      report();
      if (catalogue.best_hits() >= options.basin_hits) {
        result.converged = true;
        result.stop = "converged: the lowest basin was reached by " + std::to_string(options.basin_hits) +
                      (options.basin_hits == 1 ? " polished start" : " polished starts");
        return;
      }
    }
    if (budget_spent()) {
      result.stop = "evaluation budget spent";
      return;
    }
  }
}

}  // namespace

GlobalResult fit_global(const models::Model& model, const Dataset& ds, const ParameterTable& table,
                        const GlobalOptions& options, const FitOptions& fit_options) {
  // Settings first, then the bounds.
  nlopt::algorithm algorithm = nlopt::GN_CRS2_LM;
  std::string algorithm_name;
  const bool multi = options.method == "multistart";
  if (multi) {
    algorithm_name = "Ceres polishes from scrambled Sobol starts";
  } else if (options.method == "crs2") {
    algorithm = nlopt::GN_CRS2_LM;
    algorithm_name = "NLopt GN_CRS2_LM";
  } else if (options.method == "isres") {
    algorithm = nlopt::GN_ISRES;
    algorithm_name = "NLopt GN_ISRES";
  } else if (options.method == "mlsl") {
    algorithm = nlopt::G_MLSL_LDS;
    algorithm_name = "NLopt G_MLSL_LDS";
  } else {
    throw InputError("global.method",
                     "unknown global method '" + options.method + "' (use multistart, crs2, isres or mlsl)");
  }
  const bool mlsl = options.method == "mlsl";
  if (mlsl && options.local_method != "lbfgs" && options.local_method != "bobyqa") {
    throw InputError("global.local_method",
                     "unknown local method '" + options.local_method + "' for mlsl (use lbfgs or bobyqa)");
  }
  if (options.max_evaluations < 0) {
    throw InputError("global.max_evaluations",
                     "must be at least 1, or 0 for the default (got " + std::to_string(options.max_evaluations) + ")");
  }
  if (options.polish < 1) throw InputError("global.polish", "must be at least 1 (got 0): the best point is always polished");
  if (options.basin_hits < 1) throw InputError("global.basin_hits", "must be at least 1 (got 0)");
  if (options.screen_iterations < 1) {
    throw InputError("global.screen_iterations",
                     "must be at least 1 (got " + std::to_string(options.screen_iterations) + ")");
  }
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

  // The search space: free parameters with a bound interval of positive width (a zero-width one is
  // held at its bound during the search and polished like the others).
  UnitBox box(table);
  const std::size_t free = table.num_free();
  const unsigned n = box.dimension();
  result.max_evaluations =
      options.max_evaluations > 0 ? options.max_evaluations : kEvaluationsPerDimension * static_cast<int>(n + 1);

  std::vector<Polished> polished;
  Catalogue catalogue(table);
  std::vector<std::vector<double>> candidates;  // full parameter vectors, polished after an NLopt search
  if (n == 0) {
    result.stop = "nothing to search (every free parameter has min = max)";
    candidates.push_back(box.full);
  } else if (multi) {
    multistart(model, ds, table, options, fit_options, box, result, polished, catalogue);
  } else {
    LeastSquaresCost objective(model, ds);
    Search search(&objective, box);
    search.archive = Archive(options.polish, options.min_distance);
    search.track_local_searches = mlsl && options.local_method == "lbfgs";
    search.progress = options.progress ? options.progress_stream : nullptr;
    search.window = options.convergence_window == 0 ? 200 * static_cast<int>(n + 1) : options.convergence_window;
    search.tolerance = options.convergence_tolerance;

    nlopt::opt opt(algorithm, n);
    search.opt = &opt;
    opt.set_lower_bounds(std::vector<double>(n, 0.0));
    opt.set_upper_bounds(std::vector<double>(n, 1.0));
    opt.set_min_objective(nlopt_objective, &search);
    opt.set_maxeval(result.max_evaluations);
    if (options.population > 0) opt.set_population(static_cast<unsigned>(options.population));
    if (mlsl) {
      nlopt::opt local(options.local_method == "lbfgs" ? nlopt::LD_LBFGS : nlopt::LN_BOBYQA, n);
      local.set_ftol_rel(1e-10);
      local.set_xtol_rel(1e-8);
      opt.set_local_optimizer(local);
    }
    nlopt::srand(static_cast<unsigned long>(options.seed));
    std::vector<double> u = box.start;
    double f = 0.0;
    try {
      const nlopt::result r = opt.optimize(u, f);
      result.stop = nlopt_result_to_string(static_cast<nlopt_result>(r));
    } catch (const nlopt::forced_stop&) {
      result.stop = "NLopt stopped early: forced stop";
    } catch (const std::exception& e) {
      result.stop = std::string("NLopt stopped early: ") + e.what();
    }
    if (search.converged) {
      result.converged = true;
      std::ostringstream why;
      why << "converged: the best cost improved by less than " << options.convergence_tolerance
          << " (relative) over the last " << search.window << " evaluations";
      result.stop = why.str();
    }
    result.search_evaluations = opt.get_numevals();
    search.end_run();
    if (!search.best_u.empty()) {
      search.archive.offer(search.best_u, search.best_cost);  // the best point is always a candidate
      for (const auto& point : search.archive.points()) candidates.push_back(search.box.to_full(point.data()));
    }
    if (candidates.empty()) {  // no finite cost anywhere: polish the start
      candidates.push_back(search.box.to_full(box.start.data()));
    }
    search.report(result.search_evaluations);
  }

  // Polish each candidate of an NLopt search, lowest cost first, and sort the end points into basins.
  if (!candidates.empty()) {
    for (const auto& x : candidates) {
      FitResult r = polish_from(model, ds, table, x, fit_options);
      result.polish_evaluations += spent(r, free);
      const double cost = 0.5 * r.metrics.chi2;
      polished.push_back({std::move(r), cost});
    }
    std::stable_sort(polished.begin(), polished.end(), ranks_before<Polished>);
    for (std::size_t i = 0; i < polished.size(); ++i) catalogue.add(polished, i);
    result.starts = polished.size();
  }
  result.evaluations = result.search_evaluations + result.polish_evaluations;
  auto [basins, representative] = catalogue.sorted();
  result.basins = std::move(basins);
  result.best = std::move(polished[representative.front()].fit);
  mark_equivalent(result);
  if (fit_options.diagnose_and_derive && fit_options.rank_experiments) attach_experiments(model, ds, result.best);
  if (multi && options.progress) report_progress(options.progress_stream, result.evaluations, result.basins.front().cost);

  std::ostringstream m;
  m << options.method << " (" << algorithm_name;
  if (mlsl) m << ", local " << (options.local_method == "lbfgs" ? "LD_LBFGS" : "LN_BOBYQA");
  m << "): " << result.evaluations << " evaluations (budget " << result.max_evaluations << "), " << result.stop
    << "; ";
  if (multi) m << result.starts << (result.starts == 1 ? " start" : " starts") << " screened, ";
  m << polished.size() << (polished.size() == 1 ? " point" : " points") << " polished into " << result.basins.size()
    << (result.basins.size() == 1 ? " basin" : " basins") << "; best cost " << format_cost(result.basins.front().cost)
    << " (" << to_string(result.best.status) << ", " << result.basins.front().hits
    << (result.basins.front().hits == 1 ? " hit)" : " hits)");
  result.message = m.str();
  return result;
}

void add_global_members(nlohmann::json& document, const GlobalResult& global, const GlobalOptions& options) {
  document["global"] = global.to_json();
  document["basins"] = document["global"]["basins"];
  document["global"]["settings"] = options.to_json();
  document["provenance"]["global"] = options.to_json();
}

}  // namespace fitbench::core
