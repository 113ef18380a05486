#include "fit_white.h"

#include <algorithm>
#include <cctype>
#include <cassert>
#include <cmath>
#include <memory>
#include <optional>

#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <ceres/ceres.h>
#include <Eigen/QR>
#include <Eigen/SVD>

namespace fitbench::core {
namespace {

// Ceres names parameter blocks by their address in some messages ("Parameter block 0x55d0... has a
// lower bound ..."): an address differs from run to run, and the same input must give the same bytes.
std::string without_addresses(const std::string& message) {
  std::string out;
  for (std::size_t i = 0; i < message.size();) {
    if (message.compare(i, 2, "0x") == 0 && i + 2 < message.size() && std::isxdigit(static_cast<unsigned char>(message[i + 2]))) {
      std::size_t end = i + 2;
      while (end < message.size() && std::isxdigit(static_cast<unsigned char>(message[end]))) ++end;
      out += "<address>";
      i = end;
    } else {
      out += message[i++];
    }
  }
  return out;
}

// Residual i and its Jacobian row divided by sigma[i]: per-row weights for Ceres. Owns `inner`.
class RowScaledCost final : public ceres::CostFunction {
 public:
  RowScaledCost(ceres::CostFunction* inner, const std::vector<double>& sigma) : inner_(inner), sigma_(sigma) {
    set_num_residuals(inner->num_residuals());
    *mutable_parameter_block_sizes() = inner->parameter_block_sizes();
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    if (!inner_->Evaluate(parameters, residuals, jacobians)) return false;
    const int P = parameter_block_sizes()[0];
    for (std::size_t i = 0; i < sigma_.size(); ++i) {
      residuals[i] /= sigma_[i];
      if (jacobians && jacobians[0]) {
        for (int k = 0; k < P; ++k) jacobians[0][i * static_cast<std::size_t>(P) + static_cast<std::size_t>(k)] /= sigma_[i];
      }
    }
    return true;
  }

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  std::vector<double> sigma_;
};

// The row ranges the model's rows are evaluated in: one block of every row, or, for a model whose
// rows are independent (Model::rows_independent), consecutive blocks of kRowsPerBlock rows. Ceres
// then keeps one block's Jacobian scratch instead of the whole record's (it copies each block's
// Jacobian into its own matrix), and the analysis below never holds an n × p Jacobian.
std::vector<std::pair<std::size_t, std::size_t>> row_blocks(const models::Model& model, std::size_t n) {
  std::vector<std::pair<std::size_t, std::size_t>> blocks;
  if (!model.rows_independent || n <= kRowsPerBlock) return {{0, n}};
  for (std::size_t begin = 0; begin < n; begin += kRowsPerBlock) blocks.emplace_back(begin, std::min(n, begin + kRowsPerBlock));
  return blocks;
}

// The model's batch residual block over rows [begin, end) of ds, one of `blocks` (row_blocks): the
// dataset itself when it is the only block, else a copy of those rows.
ceres::CostFunction* block_cost(const models::Model& model, const Dataset& ds,
                                const std::vector<std::pair<std::size_t, std::size_t>>& blocks, std::size_t begin,
                                std::size_t end) {
  return model.make_batch_cost(blocks.size() == 1 ? ds.data : ds.data.rows(begin, end));
}

// The weighted Jacobian of the free parameters (row i × √w_i, column c = parameter free_index[c]),
// reduced to what the statistics need without storing it: R of its thin QR (free × free, upper
// triangular, JᵀWJ = RᵀR), accumulated over chunks of kChunkRows rows (the QR of [R; next chunk]
// each time; row blocks are whole chunks, so the chunks do not depend on them), and its column norms.
struct WeightedJacobianFactor {
  Eigen::MatrixXd R;
  Eigen::VectorXd column_norms;
};

class WeightedJacobianFactorizer {
 public:
  static constexpr Eigen::Index kChunkRows = 256;
  static_assert(kRowsPerBlock % static_cast<std::size_t>(kChunkRows) == 0, "row blocks must be whole chunks");

  WeightedJacobianFactorizer(const Dataset& ds, const std::vector<int>& free_index)
      : ds_(ds), free_index_(free_index), F_(static_cast<Eigen::Index>(free_index.size())),
        R_(Eigen::MatrixXd::Zero(F_, F_)), sum_squares_(Eigen::VectorXd::Zero(F_)), stack_(F_ + kChunkRows, F_) {}

  // Rows first_row … first_row + m − 1 of the dataset: `jacobian` row-major m × P (all parameters).
  void add(const double* jacobian, std::size_t m, std::size_t P, std::size_t first_row) {
    if (F_ == 0) return;
    for (std::size_t start = 0; start < m; start += static_cast<std::size_t>(kChunkRows)) {
      const Eigen::Index rows = static_cast<Eigen::Index>(std::min<std::size_t>(kChunkRows, m - start));
      stack_.topRows(F_) = R_;
      for (Eigen::Index i = 0; i < rows; ++i) {
        const std::size_t row = start + static_cast<std::size_t>(i);
        const double weight_sqrt = ds_.sqrt_weight(first_row + row);
        for (Eigen::Index c = 0; c < F_; ++c) {
          const double v = weight_sqrt * jacobian[row * P + static_cast<std::size_t>(free_index_[static_cast<std::size_t>(c)])];
          stack_(F_ + i, c) = v;
          sum_squares_(c) += v * v;
        }
      }
      qr_.compute(stack_.topRows(F_ + rows));
      R_ = qr_.matrixQR().topRows(F_).triangularView<Eigen::Upper>();
    }
  }

  WeightedJacobianFactor result() const { return {R_, sum_squares_.cwiseSqrt()}; }

 private:
  const Dataset& ds_;
  const std::vector<int>& free_index_;
  Eigen::Index F_;
  Eigen::MatrixXd R_;
  Eigen::VectorXd sum_squares_;
  Eigen::MatrixXd stack_;
  Eigen::HouseholderQR<Eigen::MatrixXd> qr_;
};

// The rows at one parameter vector: the unweighted residuals and the factor of the weighted
// Jacobian, from the model's batch residual blocks, evaluated once and shared by the plateau check,
// the statistics and the covariance. `usable`: the blocks accepted the point and every residual and
// Jacobian entry is finite (else the factor is not formed; when a block refuses the point the
// residuals are NaN).
struct PointAnalysis {
  std::vector<double> p;
  std::vector<double> residuals;
  WeightedJacobianFactor factor;
  bool usable = false;
};

PointAnalysis analyse(const models::Model& model, const Dataset& ds, const std::vector<double>& p,
                      const std::vector<int>& free_index) {
  PointAnalysis at;
  at.p = p;
  const std::size_t n = ds.size(), P = p.size();
  at.residuals.assign(n, 0.0);
  at.usable = true;
  WeightedJacobianFactorizer factorizer(ds, free_index);
  const auto blocks = row_blocks(model, n);
  std::vector<double> jacobian;
  const auto finite = [](double v) { return std::isfinite(v); };
  for (const auto& [begin, end] : blocks) {
    const std::size_t m = end - begin;
    jacobian.assign(m * P, 0.0);
    const double* parameter_blocks[] = {at.p.data()};
    double* jacobians[] = {jacobian.data()};
    std::unique_ptr<ceres::CostFunction> cost(block_cost(model, ds, blocks, begin, end));
    if (!cost->Evaluate(parameter_blocks, at.residuals.data() + begin, jacobians)) {
      std::fill(at.residuals.begin(), at.residuals.end(), std::numeric_limits<double>::quiet_NaN());
      at.usable = false;
      return at;
    }
    at.usable = at.usable && std::all_of(at.residuals.begin() + static_cast<std::ptrdiff_t>(begin),
                                         at.residuals.begin() + static_cast<std::ptrdiff_t>(end), finite) &&
                std::all_of(jacobian.begin(), jacobian.end(), finite);
    if (at.usable) factorizer.add(jacobian.data(), m, P, begin);
  }
  if (at.usable) at.factor = factorizer.result();
  return at;
}

// Free parameters (indices into p) without influence at at.p: |p_k| ‖J_k‖ < kDeadParameterInfluence ‖r‖
// with the weighted Jacobian column J_k and weighted residuals r. Parameters at a bound or exactly
// zero, and non-finite evaluations, are not judged.
std::vector<int> dead_parameters(const PointAnalysis& at, const Dataset& ds, const std::vector<int>& free_index,
                                 const ParameterTable& table) {
  std::vector<int> dead;
  if (!at.usable) return dead;
  double r_norm = 0.0;
  for (std::size_t i = 0; i < at.residuals.size(); ++i) {
    const double r = ds.sqrt_weight(i) * at.residuals[i];
    r_norm += r * r;
  }
  r_norm = std::sqrt(r_norm);
  if (!std::isfinite(r_norm) || r_norm == 0.0) return dead;
  for (std::size_t c = 0; c < free_index.size(); ++c) {
    const int k = free_index[c];
    const double v = at.p[static_cast<std::size_t>(k)];
    if (v == 0.0 || v <= table[k].lower || v >= table[k].upper) continue;
    if (std::abs(v) * at.factor.column_norms(static_cast<Eigen::Index>(c)) < kDeadParameterInfluence * r_norm) dead.push_back(k);
  }
  return dead;
}

// The analysis at p, reusing `cached` when it was made at exactly p.
const PointAnalysis& analyse_point(std::optional<PointAnalysis>& cached, const models::Model& model, const Dataset& ds,
                                   const std::vector<double>& p, const std::vector<int>& free_index) {
  if (!cached || cached->p != p) cached = analyse(model, ds, p, free_index);
  return *cached;
}




// ------------------------------------------------------------------------------------------------
// The fit under white noise, step by step (fit_white below runs them in this order).

// The result's description of the fit: the model, the dataset's title and output unit, the options
// asked for, the dataset's warnings and the model's constants that the data give.
FitResult describe_fit(const models::Model& model, const Dataset& ds, const FitOptions& options) {
  FitResult result;
  result.model = model.spec.name;
  result.title = ds.card.title;
  result.output_variable = model.spec.output.name;
  result.output_unit = ds.output_unit(model);
  result.options = options;
  result.warnings = ds.warnings;
  for (const auto& c : model.spec.constants) {
    if (ds.data.has_constant(c.name)) result.constants[c.name] = {ds.data.constant(c.name), c.si_unit};
  }
  return result;
}

// The least-squares problem on the parameter block p (its storage is the problem's): the model's
// residual blocks, the fixed parameters held, the free ones bounded.
void build_problem(ceres::Problem& problem, const models::Model& model, const Dataset& ds, const ParameterTable& table,
                   std::vector<double>& p, const std::vector<int>& fixed_index, const std::vector<int>& free_index) {
  const std::size_t P = table.size();
  // One residual block holding every row (models::BatchCost). When the card's sigma is one value
  // for every row, a uniform weight does not move the minimum: Ceres solves the unweighted
  // problem (so its absolute tolerances do not depend on the unit of sigma), and the weight enters
  // the statistics and the covariance below (C = σ² (JᵀJ)⁻¹). Per-row sigmas (Dataset::row_sigma)
  // do move it: Ceres then solves for the residuals r_i/σ_i.
  // A long record of independent rows goes in as several blocks of consecutive rows (row_blocks).
  const auto blocks = row_blocks(model, ds.size());
  for (const auto& [begin, end] : blocks) {
    ceres::CostFunction* cost = block_cost(model, ds, blocks, begin, end);
    if (!ds.row_sigma.empty()) {
      cost = new RowScaledCost(cost, std::vector<double>(ds.row_sigma.begin() + static_cast<std::ptrdiff_t>(begin),
                                                         ds.row_sigma.begin() + static_cast<std::ptrdiff_t>(end)));
    }
    problem.AddResidualBlock(cost, nullptr, p.data());
  }
  if (!fixed_index.empty()) problem.SetManifold(p.data(), new ceres::SubsetManifold(static_cast<int>(P), fixed_index));
  for (int k : free_index) {
    if (std::isfinite(table[k].lower)) problem.SetParameterLowerBound(p.data(), k, table[k].lower);
    if (std::isfinite(table[k].upper)) problem.SetParameterUpperBound(p.data(), k, table[k].upper);
  }
}

// Ceres' options from the fit's; resolves the step solver asked for (auto: by the number of rows)
// into result.options.linear_solver.
ceres::Solver::Options solver_options(const FitOptions& options, const Dataset& ds, FitResult& result) {
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  assert(options.linear_solver == kLinearSolverAuto || options.linear_solver == kLinearSolverQr ||
         options.linear_solver == kLinearSolverCholesky);
  result.options.linear_solver = options.linear_solver != kLinearSolverAuto ? options.linear_solver
                                 : ds.size() <= kQrMaxRows                  ? kLinearSolverQr
                                                                            : kLinearSolverCholesky;
  so.linear_solver_type =
      result.options.linear_solver == kLinearSolverCholesky ? ceres::DENSE_NORMAL_CHOLESKY : ceres::DENSE_QR;
  so.jacobi_scaling = true;
  so.initial_trust_region_radius = options.initial_trust_region_radius;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.function_tolerance;
  so.gradient_tolerance = options.gradient_tolerance;
  so.parameter_tolerance = options.parameter_tolerance;
  so.num_threads = 1;  // same bytes out for the same input
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.max_num_consecutive_invalid_steps = 20;  // see fit.h: lets the radius shrink to Ceres' minimum
  so.line_search_interpolation_type = ceres::QUADRATIC;  // see fit.h: no gradient at the line search's trial steps
  return so;
}

// The run reported (the lowest cost of all runs) and why the others were made.
struct Solution {
  ceres::Solver::Summary summary;
  int best_run = 0;
  std::vector<std::string> notes;  // one per restart
};

// The runs (fit.h, "Restarts"): each starts with a fresh trust region from `start`. Counts every
// run's work in `result`; leaves p at the best run's end. `analysis`: the rows at the last point
// analysed (one evaluation per point).
Solution solve_with_restarts(ceres::Problem& problem, const ceres::Solver::Options& so, std::vector<double>& p,
                             const models::Model& model, const Dataset& ds, const ParameterTable& table,
                             const std::vector<int>& free_index, const FitOptions& options, FitResult& result,
                             std::optional<PointAnalysis>& analysis) {
  const std::vector<double> initial = p;
  std::vector<double> start = p, best_p = p;
  Solution best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int run = 0; run <= std::max(0, options.max_restarts); ++run) {
    std::copy(start.begin(), start.end(), p.begin());  // p's storage is the parameter block
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    ++result.runs;
    result.total_iterations += static_cast<int>(summary.iterations.size()) - 1;
    result.total_residual_evaluations += summary.num_residual_evaluations;
    result.total_jacobian_evaluations += summary.num_jacobian_evaluations;
    const double cost = std::isfinite(summary.final_cost) ? summary.final_cost : std::numeric_limits<double>::infinity();
    if (run == 0 || cost <= best_cost) {
      best.summary = summary;
      best_p = p;
      best_cost = cost;
      best.best_run = run;
    }
    if (run == options.max_restarts) break;
    // Decide whether, and from where, to run again.
    const bool finite_end = std::isfinite(summary.final_cost);
    if (summary.termination_type == ceres::NO_CONVERGENCE ||
        (summary.termination_type == ceres::FAILURE && finite_end && summary.iterations.size() > 1)) {
      best.notes.push_back("run " + std::to_string(run + 1) + " ended without converging (" +
                           (summary.termination_type == ceres::NO_CONVERGENCE ? "iteration budget" : "solver failure") +
                           "): continued from its last iterate");
      start = p;
      continue;
    }
    if (summary.termination_type == ceres::CONVERGENCE) {
      const PointAnalysis& at = analyse_point(analysis, model, ds, p, free_index);
      const std::vector<int> dead = dead_parameters(at, ds, free_index, table);
      if (!dead.empty()) {
        std::string names;
        start = p;
        for (int k : dead) {
          names += (names.empty() ? "" : ", ") + table[k].name;
          start[k] = initial[k];
        }
        best.notes.push_back("run " + std::to_string(run + 1) + " converged on a plateau where " + names +
                             " had no influence on the residuals: restarted from its last iterate with " +
                             (dead.size() == 1 ? "that parameter" : "those parameters") +
                             " reset to the initial value" + (dead.size() == 1 ? "" : "s"));
        continue;
      }
    }
    break;
  }
  std::copy(best_p.begin(), best_p.end(), p.begin());
  return best;
}

// What the reported run says: the step solver used, the message, its work, the status, and a
// warning when it converged on a plateau (p: its end).
void record_solution(FitResult& result, const Solution& solution, const models::Model& model, const Dataset& ds,
                     const ParameterTable& table, const std::vector<double>& p, const std::vector<int>& free_index,
                     std::optional<PointAnalysis>& analysis) {
  const ceres::Solver::Summary& summary = solution.summary;
  // The step solver as Ceres reports having used it (so the JSON says what ran, not only what was
  // asked); the request resolved above stands if Ceres refused the problem before choosing one.
  if (summary.linear_solver_type_used == ceres::DENSE_NORMAL_CHOLESKY) result.options.linear_solver = kLinearSolverCholesky;
  if (summary.linear_solver_type_used == ceres::DENSE_QR) result.options.linear_solver = kLinearSolverQr;

  result.solver_message = without_addresses(summary.message);
  if (!solution.notes.empty()) {
    std::string note;
    for (const auto& n : solution.notes) note += (note.empty() ? "" : "; ") + n;
    result.solver_message += " [fitbench: " + note + "; reported: run " + std::to_string(solution.best_run + 1) +
                             " of " + std::to_string(result.runs) + ", the lowest cost]";
  }
  result.iterations = static_cast<int>(summary.iterations.size()) - 1;
  result.residual_evaluations = summary.num_residual_evaluations;
  result.jacobian_evaluations = summary.num_jacobian_evaluations;
  switch (summary.termination_type) {
    case ceres::CONVERGENCE: result.status = FitStatus::kConverged; break;
    case ceres::NO_CONVERGENCE: result.status = FitStatus::kNotConverged; break;
    default: result.status = FitStatus::kFailed; break;
  }
  if (!std::isfinite(summary.final_cost)) result.status = FitStatus::kFailed;
  if (result.status == FitStatus::kConverged) {
    const PointAnalysis& at = analyse_point(analysis, model, ds, p, free_index);
    const std::vector<int> dead = dead_parameters(at, ds, free_index, table);
    if (!dead.empty()) {
      std::string names;
      for (int k : dead) names += (names.empty() ? "" : ", ") + table[k].name;
      result.warnings.push_back("the fit stopped on a plateau: " + names + (dead.size() == 1 ? " has" : " have") +
                                " no influence on the predictions at the values reported, so this is not a proper "
                                "minimum; try other initial values");
    }
  }
}

// The goodness of fit from result.residuals: SSR, χ², RMSE, R², AIC, AICc, BIC (k free parameters).
void compute_metrics(FitResult& result, const models::Model& model, const Dataset& ds, std::size_t free_count) {
  FitMetrics& m = result.metrics;
  m.n = ds.size();
  m.k = free_count;
  m.dof = m.n > m.k ? m.n - m.k : 0;
  m.weighted = ds.weighted();
  const auto& y = ds.data.variable(model.spec.output.name);
  double mean_y = 0.0;
  for (double v : y) mean_y += v / static_cast<double>(y.size());
  double sst = 0.0;
  for (std::size_t i = 0; i < m.n; ++i) {
    const double r = result.residuals[i];
    m.ssr += r * r;
    m.chi2 += std::pow(ds.sqrt_weight(i) * r, 2);
    m.max_abs_error = std::max(m.max_abs_error, std::abs(r));
    sst += (y[i] - mean_y) * (y[i] - mean_y);
  }
  if (ds.row_sigma.empty()) m.chi2 = m.ssr * ds.uniform_weight();  // one weight for all rows
  const double n = static_cast<double>(m.n), k = static_cast<double>(m.k);
  m.rmse = std::sqrt(m.ssr / n);
  m.r2 = sst > 0.0 ? 1.0 - m.ssr / sst : std::numeric_limits<double>::quiet_NaN();
  m.reduced_chi2 = m.dof > 0 ? m.chi2 / static_cast<double>(m.dof) : std::numeric_limits<double>::quiet_NaN();
  // −2 ln L up to a constant: χ² when the card gives the sigma, n ln(SSR/n) when the variance is
  // estimated (profiled out). The likelihood-ratio test of refine uses the same two forms.
  const double log_term = m.weighted ? m.chi2 : n * std::log(std::max(m.chi2, std::numeric_limits<double>::min()) / n);
  m.aic = log_term + 2.0 * k;
  m.aicc = (n - k - 1.0) > 0.0 ? m.aic + 2.0 * k * (k + 1.0) / (n - k - 1.0) : std::numeric_limits<double>::quiet_NaN();
  m.bic = log_term + k * std::log(n);
  m.channels.clear();
  if (ds.channels > 1) {
    const auto& channel = ds.data.variable(model.spec.channel_variable);
    const std::size_t count = model.spec.channels.size();
    std::vector<FitMetrics::Channel> by(count);
    std::vector<double> ssr(count, 0.0);
    for (std::size_t i = 0; i < m.n; ++i) {
      const auto c = static_cast<std::size_t>(channel[i]) - 1;
      assert(c < count);
      ++by[c].n;
      ssr[c] += result.residuals[i] * result.residuals[i];
      by[c].max_abs_error = std::max(by[c].max_abs_error, std::abs(result.residuals[i]));
    }
    for (std::size_t c = 0; c < count; ++c) {
      if (by[c].n == 0) continue;  // an optional channel the card left out
      const models::VariableSpec& spec = model.spec.channels[c];
      by[c].name = spec.name;
      by[c].unit = spec.logarithmic ? "1" : spec.si_unit.empty() ? ds.output_unit(model) : spec.si_unit;
      by[c].rmse = std::sqrt(ssr[c] / static_cast<double>(by[c].n));
      m.channels.push_back(by[c]);
    }
  }
}

// The residual diagnostics (diagnostics/residuals.h) against the model's first input.
void run_diagnostics(FitResult& result, const models::Model& model, const Dataset& ds) {
  const std::size_t n = result.metrics.n;
  const auto& y = ds.data.variable(model.spec.output.name);
  const auto& x = ds.data.variable(model.spec.inputs.front().name);
  std::vector<double> fitted(n);
  for (std::size_t i = 0; i < n; ++i) {
    fitted[i] = model.logarithmic_row(ds.data, i) ? y[i] * std::exp(result.residuals[i]) : y[i] + result.residuals[i];
  }
  if (ds.row_sigma.empty()) {
    result.diagnostics = diagnostics::diagnose(result.residuals, x, fitted, model.spec.time_series);
  } else {  // rows of different variances: the tests judge the standardised residuals r_i/σ_i
    std::vector<double> standardised(n);
    for (std::size_t i = 0; i < n; ++i) standardised[i] = result.residuals[i] * ds.sqrt_weight(i);
    result.diagnostics = diagnostics::diagnose(standardised, x, fitted, model.spec.time_series);
  }
}

// Every parameter at p (a warning for a free one that ended at a bound, judged at p_solver: the
// values before canonicalisation, to which the bounds apply) and the free ones' names.
void record_parameters(FitResult& result, const ParameterTable& table, const std::vector<double>& p,
                       const std::vector<double>& p_solver, const std::vector<int>& free_index) {
  for (std::size_t k2 = 0; k2 < table.size(); ++k2) {
    ParameterEstimate e;
    e.parameter = table[k2];
    e.parameter.value = p[k2];
    if (!e.parameter.fixed) {
      // Within 1e-10 of the bound, relative to the bound's own size (a bound of 1e12 must not make a
      // value of 5 near the other bound, 0).
      const auto near = [](double v, double bound) {
        return std::isfinite(bound) && std::abs(v - bound) <= 1e-10 * std::max(1.0, std::abs(bound));
      };
      const double v = p_solver[k2];
      e.at_bound = near(v, e.parameter.lower) || near(v, e.parameter.upper);
      if (e.at_bound) {
        result.warnings.push_back("parameter " + e.parameter.name + " ended at a bound: its uncertainty assumes an "
                                  "interior minimum and is not reliable; widen the bound or fix the parameter");
      }
    }
    result.parameters.push_back(e);
  }
  for (int kf : free_index) result.free_names.push_back(table[kf].name);
}

// Identifiability from the column-normalised Jacobian, and the covariance and correlation of the
// free parameters when they are identifiable (`factor`: the weighted Jacobian's, when `usable`).
void identifiability_and_covariance(FitResult& result, const WeightedJacobianFactor& factor, bool usable) {
  const FitMetrics& m = result.metrics;
  if (result.status != FitStatus::kFailed && usable) {
    // The singular values and right singular vectors of the column-normalised weighted Jacobian
    // Js = J D⁻¹ (D = column norms) are those of R D⁻¹ (J = QR), a free × free matrix.
    const NumericalRule rule = numerical_rule(factor.R, factor.column_norms);
    const auto& s = rule.singular_values;
    result.reciprocal_condition = rule.reciprocal_condition;
    const std::vector<bool>& flagged = rule.flagged;
    for (std::size_t c = 0; c < flagged.size(); ++c) {
      if (flagged[c]) result.not_identifiable.push_back(result.free_names[c]);
    }
    if (!result.not_identifiable.empty()) {
      std::string names;
      for (const auto& nm : result.not_identifiable) names += (names.empty() ? "" : ", ") + nm;
      result.covariance_message = "covariance not reported: the Jacobian is rank-deficient (reciprocal condition " +
                                  std::to_string(result.reciprocal_condition) + "); not identifiable from these data: " +
                                  names + ". Fix one of them in the card or add data that separates them";
      result.warnings.push_back(result.covariance_message);
    } else if (m.dof == 0 && !m.weighted) {
      result.covariance_message = "covariance not reported: no degrees of freedom left (n = k) and no sigma in the card";
      result.warnings.push_back(result.covariance_message);
    } else {
      // C = (JᵀWJ)⁻¹ = D⁻¹ V S⁻² Vᵀ D⁻¹ from that SVD: well conditioned whenever the parameters are
      // identifiable, however differently they are scaled (Ceres' covariance works on the unscaled
      // JᵀJ and refuses those). × the residual variance s² = ssr/dof when there is no sigma (J is
      // then unweighted).
      const Eigen::VectorXd& norms = factor.column_norms;
      const Eigen::VectorXd inv_s2 = s.array().square().inverse();
      const Eigen::MatrixXd Vs = norms.cwiseInverse().asDiagonal() * rule.V;
      const double scale = noise_variance(m);
      result.covariance = scale * (Vs * inv_s2.asDiagonal() * Vs.transpose());
      result.covariance = 0.5 * (result.covariance + result.covariance.transpose()).eval();
      const Eigen::Index F = result.covariance.rows();
      result.correlation = result.covariance;
      for (Eigen::Index a = 0; a < F; ++a) {
        for (Eigen::Index b = 0; b < F; ++b) {
          result.correlation(a, b) /= std::sqrt(result.covariance(a, a) * result.covariance(b, b));
        }
      }
      result.covariance_available = result.covariance.allFinite() && F > 0;
      if (!result.covariance_available) {
        result.covariance_message = "covariance not reported: the normal matrix could not be inverted";
        result.warnings.push_back(result.covariance_message);
      }
    }
  } else if (result.status == FitStatus::kFailed) {
    result.covariance_message = "covariance not reported: the fit failed";
  }
}

// The identifiability analysis (core/identifiability.h) from the weighted Jacobian's factor, for a
// fit that did not fail and has a noise scale (σ̂ from the card's sigma, or the residuals with dof > 0);
// each free parameter's `identified`, and a warning naming those that are not. The table's rows from
// `nuisance_begin` on are nuisances (noise coefficients).
void identifiability(FitResult& result, const WeightedJacobianFactor& factor, bool usable,
                     const std::vector<int>& free_index, std::size_t nuisance_begin) {
  const FitMetrics& m = result.metrics;
  if (result.status == FitStatus::kFailed || !usable) return;
  const double sigma2 = noise_variance(m);
  const double q = ci95_quantile(m.weighted, m.dof);
  if (!(sigma2 >= 0.0) || !std::isfinite(sigma2) || !std::isfinite(q)) return;
  std::vector<FreeParameter> free;
  for (int k : free_index) {
    const Parameter& p = result.parameters[static_cast<std::size_t>(k)].parameter;
    FreeParameter f{p.name, p.value, p.lower, p.upper, false, static_cast<std::size_t>(k) >= nuisance_begin};
    f.numerically_unidentifiable = std::find(result.not_identifiable.begin(), result.not_identifiable.end(), p.name) !=
                                   result.not_identifiable.end();
    free.push_back(f);
  }
  result.identifiability = analyse_identifiability(factor.R, free, std::sqrt(sigma2), q);
  for (const IdentifiedParameter& e : result.identifiability->parameters) {
    for (auto& estimate : result.parameters) {
      if (estimate.parameter.name == e.name) estimate.identified = e.identified;
    }
  }
  if (!result.identifiability->not_identified.empty()) result.warnings.push_back(result.identifiability->summary());
}

// With the covariance: each free parameter's standard error, its 95% interval unless the
// identifiability analysis found it not identified, and a warning for each pair that is almost
// fully correlated.
void standard_errors(FitResult& result, const std::vector<int>& free_index) {
  if (!result.covariance_available) return;
  const double t = ci95_quantile(result.metrics.weighted, result.metrics.dof);
  for (std::size_t c = 0; c < free_index.size(); ++c) {
    auto& e = result.parameters[static_cast<std::size_t>(free_index[c])];
    const double se = std::sqrt(result.covariance(static_cast<Eigen::Index>(c), static_cast<Eigen::Index>(c)));
    e.stderr_value = se;
    if (e.identified == false) continue;  // no interval that would read as one
    e.ci95_low = e.parameter.value - t * se;
    e.ci95_high = e.parameter.value + t * se;
  }
  for (Eigen::Index a = 0; a < result.correlation.rows(); ++a) {
    for (Eigen::Index b = a + 1; b < result.correlation.cols(); ++b) {
      if (std::abs(result.correlation(a, b)) > 0.999) {
        result.warnings.push_back("parameters " + result.free_names[a] + " and " + result.free_names[b] +
                                  " are almost fully correlated (" + std::to_string(result.correlation(a, b)) +
                                  "): the data barely separate them");
      }
    }
  }
}

// The model's derived quantities at p, with the delta method through the covariance.
void derived_quantities(FitResult& result, const models::Model& model, const Dataset& ds, const std::vector<double>& p,
                        const std::vector<int>& free_index) {
  const auto base = model.derived(p, ds.data);
  std::vector<std::vector<double>> gradient(base.size(), std::vector<double>(free_index.size(), 0.0));
  if (result.covariance_available) {
    for (std::size_t c = 0; c < free_index.size(); ++c) {
      const int kf = free_index[c];
      const double se = std::sqrt(result.covariance(static_cast<Eigen::Index>(c), static_cast<Eigen::Index>(c)));
      const double h = std::max(1e-6 * se, 1e-9 * std::max(1.0, std::abs(p[kf])));
      std::vector<double> up = p, down = p;
      up[kf] += h;
      down[kf] -= h;
      const auto fu = model.derived(up, ds.data), fd = model.derived(down, ds.data);
      for (std::size_t d = 0; d < base.size() && d < fu.size() && d < fd.size(); ++d) {
        gradient[d][c] = (fu[d].value - fd[d].value) / (2 * h);
      }
    }
  }
  for (std::size_t d = 0; d < base.size(); ++d) {
    DerivedEstimate de{base[d].name, base[d].unit, base[d].description, base[d].value, std::nullopt, base[d].headline};
    if (result.covariance_available) {
      const Eigen::Map<const Eigen::VectorXd> g(gradient[d].data(), static_cast<Eigen::Index>(gradient[d].size()));
      const double var = g.dot(result.covariance * g);
      if (std::isfinite(var) && var >= 0.0) de.stderr_value = std::sqrt(var);
    }
    result.derived.push_back(de);
  }
}

}  // namespace

double ci95_quantile(bool variance_known, std::size_t dof) {
  if (variance_known) return boost::math::quantile(boost::math::normal(), 0.975);
  if (dof == 0) return std::numeric_limits<double>::quiet_NaN();
  return boost::math::quantile(boost::math::students_t(static_cast<double>(dof)), 0.975);
}

double noise_variance(const FitMetrics& metrics) { return metrics.weighted ? 1.0 : metrics.reduced_chi2; }

namespace detail {

FitResult fit_white(const models::Model& model, const Dataset& ds, const ParameterTable& table, const FitOptions& options,
                    std::size_t nuisance) {
  assert(table.size() == model.num_parameters());
  FitResult result = describe_fit(model, ds, options);
  std::vector<double> p = table.initial_values();
  std::vector<int> fixed_index, free_index;
  for (std::size_t k = 0; k < table.size(); ++k) (table[k].fixed ? fixed_index : free_index).push_back(static_cast<int>(k));

  ceres::Problem::Options problem_options;
  ceres::Problem problem(problem_options);
  build_problem(problem, model, ds, table, p, fixed_index, free_index);
  const ceres::Solver::Options so = solver_options(options, ds, result);
  std::optional<PointAnalysis> analysis;  // the rows at the last point analysed (one evaluation per point)
  const Solution solution = solve_with_restarts(problem, so, p, model, ds, table, free_index, options, result, analysis);
  record_solution(result, solution, model, ds, table, p, free_index, analysis);
  const std::vector<double> p_solver = p;  // before canonicalisation: the bounds apply to these values
  if (model.canonicalize) model.canonicalize(p);

  // Residuals, Jacobian, statistics.
  analyse_point(analysis, model, ds, p, free_index);
  const bool jacobian_usable = analysis->usable;
  const WeightedJacobianFactor factor = std::move(analysis->factor);
  result.residuals = std::move(analysis->residuals);
  analysis.reset();
  compute_metrics(result, model, ds, free_index.size());
  if (!std::isfinite(result.metrics.ssr)) result.status = FitStatus::kFailed;
  if (result.status != FitStatus::kFailed && options.diagnose_and_derive) run_diagnostics(result, model, ds);
  record_parameters(result, table, p, p_solver, free_index);
  identifiability_and_covariance(result, factor, jacobian_usable);
  identifiability(result, factor, jacobian_usable, free_index, table.size() - std::min(nuisance, table.size()));
  standard_errors(result, free_index);
  if (model.derived && result.status != FitStatus::kFailed && options.diagnose_and_derive) {
    derived_quantities(result, model, ds, p, free_index);
  }
  return result;
}

}  // namespace detail
}  // namespace fitbench::core
