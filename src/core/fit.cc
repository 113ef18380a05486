#include "fitbench/json_number.h"
#include "fitbench/core/fit.h"

#include <algorithm>
#include <cctype>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <ceres/ceres.h>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "fitbench/core/ambient.h"
#include "fitbench/errors.h"
#include "fitbench/io/files.h"
#include "fitbench/version.h"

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

// Two-sided 95% quantile: Student t with `dof` degrees of freedom when the noise variance was
// estimated from the residuals, the normal distribution when the card gave the sigma.
double quantile_975(bool variance_known, std::size_t dof) {
  if (variance_known) return boost::math::quantile(boost::math::normal(), 0.975);
  if (dof == 0) return std::numeric_limits<double>::quiet_NaN();
  return boost::math::quantile(boost::math::students_t(static_cast<double>(dof)), 0.975);
}

}  // namespace

std::vector<double> FitResult::values() const {
  std::vector<double> v;
  for (const auto& e : parameters) v.push_back(e.parameter.value);
  return v;
}

namespace {

// The fit under white noise: every fit before noise models, and the inner fit of fit_under_noise.
FitResult fit_white(const models::Model& model, const Dataset& ds, const ParameterTable& table, const FitOptions& options) {
  assert(table.size() == model.num_parameters());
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

  const std::size_t P = table.size();
  std::vector<double> p = table.initial_values();
  std::vector<int> fixed_index, free_index;
  for (std::size_t k = 0; k < P; ++k) (table[k].fixed ? fixed_index : free_index).push_back(static_cast<int>(k));

  ceres::Problem::Options problem_options;
  ceres::Problem problem(problem_options);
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

  // The runs (fit.h, "Restarts"): each starts with a fresh trust region from `start`.
  const std::vector<double> initial = p;
  std::vector<double> start = p, best_p = p;
  ceres::Solver::Summary best;
  double best_cost = std::numeric_limits<double>::infinity();
  int best_run = 0;
  std::vector<std::string> notes;
  std::optional<PointAnalysis> analysis;  // the rows at the last point analysed (one evaluation per point)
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
      best = summary;
      best_p = p;
      best_cost = cost;
      best_run = run;
    }
    if (run == options.max_restarts) break;
    // Decide whether, and from where, to run again.
    const bool finite_end = std::isfinite(summary.final_cost);
    if (summary.termination_type == ceres::NO_CONVERGENCE ||
        (summary.termination_type == ceres::FAILURE && finite_end && summary.iterations.size() > 1)) {
      notes.push_back("run " + std::to_string(run + 1) + " ended without converging (" +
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
        notes.push_back("run " + std::to_string(run + 1) + " converged on a plateau where " + names +
                        " had no influence on the residuals: restarted from its last iterate with " +
                        (dead.size() == 1 ? "that parameter" : "those parameters") + " reset to the initial value" +
                        (dead.size() == 1 ? "" : "s"));
        continue;
      }
    }
    break;
  }
  std::copy(best_p.begin(), best_p.end(), p.begin());
  const ceres::Solver::Summary& summary = best;
  // The step solver as Ceres reports having used it (so the JSON says what ran, not only what was
  // asked); the request resolved above stands if Ceres refused the problem before choosing one.
  if (summary.linear_solver_type_used == ceres::DENSE_NORMAL_CHOLESKY) result.options.linear_solver = kLinearSolverCholesky;
  if (summary.linear_solver_type_used == ceres::DENSE_QR) result.options.linear_solver = kLinearSolverQr;

  result.solver_message = without_addresses(summary.message);
  if (!notes.empty()) {
    std::string note;
    for (const auto& n : notes) note += (note.empty() ? "" : "; ") + n;
    result.solver_message += " [fitbench: " + note + "; reported: run " + std::to_string(best_run + 1) + " of " +
                             std::to_string(result.runs) + ", the lowest cost]";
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
  const std::vector<double> p_solver = p;  // before canonicalisation: the bounds apply to these values
  if (model.canonicalize) model.canonicalize(p);

  // Residuals, Jacobian, statistics.
  analyse_point(analysis, model, ds, p, free_index);
  const bool jacobian_usable = analysis->usable;
  const WeightedJacobianFactor factor = std::move(analysis->factor);
  result.residuals = std::move(analysis->residuals);
  analysis.reset();
  FitMetrics& m = result.metrics;
  m.n = ds.size();
  m.k = free_index.size();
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
  if (!std::isfinite(m.ssr)) result.status = FitStatus::kFailed;
  if (result.status != FitStatus::kFailed && options.diagnose_and_derive) {
    const auto& x = ds.data.variable(model.spec.inputs.front().name);
    std::vector<double> fitted(m.n);
    for (std::size_t i = 0; i < m.n; ++i) {
      fitted[i] = model.logarithmic_row(ds.data, i) ? y[i] * std::exp(result.residuals[i]) : y[i] + result.residuals[i];
    }
    if (ds.row_sigma.empty()) {
      result.diagnostics = diagnostics::diagnose(result.residuals, x, fitted, model.spec.time_series);
    } else {  // rows of different variances: the tests judge the standardised residuals r_i/σ_i
      std::vector<double> standardised(m.n);
      for (std::size_t i = 0; i < m.n; ++i) standardised[i] = result.residuals[i] * ds.sqrt_weight(i);
      result.diagnostics = diagnostics::diagnose(standardised, x, fitted, model.spec.time_series);
    }
  }

  // Parameters.
  for (std::size_t k2 = 0; k2 < P; ++k2) {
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

  // Identifiability from the column-normalised Jacobian.
  if (result.status != FitStatus::kFailed && jacobian_usable) {
    // The singular values and right singular vectors of the column-normalised weighted Jacobian
    // Js = J D⁻¹ (D = column norms) are those of R D⁻¹ (J = QR), a free × free matrix.
    const Eigen::Index F = factor.R.cols();
    Eigen::MatrixXd Rs = factor.R;
    std::vector<int> dead;
    for (Eigen::Index c = 0; c < F; ++c) {
      const double norm = factor.column_norms(c);
      if (norm > 0.0) Rs.col(c) /= norm; else dead.push_back(static_cast<int>(c));
    }
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(Rs, Eigen::ComputeFullV);
    const auto& s = svd.singularValues();
    result.reciprocal_condition = (s.size() > 0 && s(0) > 0.0) ? s(s.size() - 1) / s(0) : 0.0;
    std::vector<bool> flagged(free_index.size(), false);
    for (int c : dead) flagged[static_cast<std::size_t>(c)] = true;
    for (Eigen::Index j = 0; j < s.size(); ++j) {
      if (s(0) > 0.0 && s(j) / s(0) >= kMinReciprocalCondition) continue;
      for (Eigen::Index c = 0; c < svd.matrixV().rows(); ++c) {
        if (std::abs(svd.matrixV()(c, j)) > 0.3) flagged[static_cast<std::size_t>(c)] = true;
      }
    }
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
      const Eigen::MatrixXd Vs = norms.cwiseInverse().asDiagonal() * svd.matrixV();
      const double scale = m.weighted ? 1.0 : m.reduced_chi2;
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

  if (result.covariance_available) {
    const double t = quantile_975(m.weighted, m.dof);
    for (std::size_t c = 0; c < free_index.size(); ++c) {
      auto& e = result.parameters[static_cast<std::size_t>(free_index[c])];
      const double se = std::sqrt(result.covariance(static_cast<Eigen::Index>(c), static_cast<Eigen::Index>(c)));
      e.stderr_value = se;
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

  // Derived quantities, with the delta method through the covariance.
  if (model.derived && result.status != FitStatus::kFailed && options.diagnose_and_derive) {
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
  return result;
}

// `model` with the AR coefficients of `noise` appended to its parameter block (free) or held (fixed),
// its batch residuals the innovations (noise.h). Derived quantities and canonicalisation act on the
// model's own parameters.
models::Model whitened_model(const models::Model& model, const NoiseModel& noise) {
  models::Model w = model;
  w.rows_independent = false;  // an innovation depends on the rows before it
  const std::size_t P = model.num_parameters();
  const std::string t_name = model.spec.inputs.front().name;
  const auto [zeta_index, omega_index] = oscillator_indices(model);
  if (noise.fixed) {
    w.make_batch_cost = [model, noise](const models::Observations& data) {
      return make_innovation_cost(model, data, noise);
    };
  } else {
    for (const auto& spec : noise_parameter_specs(noise)) w.spec.parameters.push_back(spec);
    if (noise.ambient()) {
      w.make_batch_cost = [model, t_name, zeta_index = zeta_index, omega_index = omega_index](const models::Observations& data) {
        return make_ambient_forcing_cost(model.make_batch_cost(data), data.variable(t_name), zeta_index, omega_index);
      };
    } else {
      const std::size_t p = noise.order();
      w.make_batch_cost = [model, p, t_name](const models::Observations& data) {
        return make_ar_cost(model.make_batch_cost(data), record_segments(data.variable(t_name)), p);
      };
    }
    if (model.derived) {
      w.derived = [model, P](const std::vector<double>& q, const models::Observations& data) {
        return model.derived(std::vector<double>(q.begin(), q.begin() + static_cast<std::ptrdiff_t>(P)), data);
      };
    }
    if (model.canonicalize) {
      w.canonicalize = [model, P](std::vector<double>& q) {
        std::vector<double> head(q.begin(), q.begin() + static_cast<std::ptrdiff_t>(P));
        model.canonicalize(head);
        std::copy(head.begin(), head.end(), q.begin());
      };
    }
  }
  w.make_cost = nullptr;  // rows are not independent under coloured noise: only the batch block exists
  w.make_rows = nullptr;
  return w;
}

// The prediction-error fit under AR noise (noise.h): the inner fit is fit_white of the whitened
// model, then the noise coefficients are moved out of the parameter list and covariance, and the
// residuals, rmse, R² and diagnostics are restated for the model itself.
FitResult fit_under_noise(const models::Model& model, const Dataset& ds, const ParameterTable& table,
                          const FitOptions& options) {
  if (!model.spec.time_series) {
    throw InputError("noise", "an AR noise model needs a time series (model " + model.spec.name +
                                  " is not one): use the white noise model");
  }
  if (!ds.row_sigma.empty()) {
    throw InputError("noise", "an AR noise model needs one sigma for every row (this dataset weighs its rows "
                              "differently): use the white noise model");
  }
  const NoiseModel& noise = ds.noise;
  if (noise.ambient() && (oscillator_indices(model).first < 0 || oscillator_indices(model).second < 0)) {
    throw InputError("noise", "ambient forcing needs an oscillator model with parameters zeta and omega (model " +
                                  model.spec.name + " has none): use white or AR noise");
  }
  const std::size_t P = model.num_parameters(), p = noise.num_parameters();
  const models::Model w = whitened_model(model, noise);
  ParameterTable extended = table;
  if (!noise.fixed) {
    for (std::size_t j = 0; j < p; ++j) {
      const auto& spec = w.spec.parameters[P + j];
      Parameter a;
      a.name = spec.name;
      a.unit = spec.unit;
      a.description = spec.description;
      a.lower = spec.lower;
      a.upper = spec.upper;
      const double start = noise.ambient() ? noise.lambda : (j < noise.ar.size() ? noise.ar[j] : 0.0);
      a.initial = a.value = std::clamp(start, a.lower, a.upper);
      a.initial_source = "noise";
      extended.rows().push_back(a);
    }
  }
  FitResult result = fit_white(w, ds, extended, options);

  FitResult::Noise out;
  out.model = noise;
  out.card_sigma = ds.card_sigma;
  std::vector<std::size_t> keep;  // covariance rows of the model's own free parameters
  if (!noise.fixed) {
    for (std::size_t j = 0; j < p; ++j) {
      out.coefficients.push_back(result.parameters[P + j]);
      (noise.ambient() ? out.model.lambda : out.model.ar[j]) = result.parameters[P + j].parameter.value;
    }
    result.parameters.resize(P);
    std::vector<std::string> names;
    for (std::size_t c = 0; c < result.free_names.size(); ++c) {
      if (table.find(result.free_names[c]) == nullptr) continue;  // a noise parameter
      keep.push_back(c);
      names.push_back(result.free_names[c]);
    }
    if (result.covariance_available) {
      const Eigen::Index F = static_cast<Eigen::Index>(keep.size());
      Eigen::MatrixXd cov(F, F), cor(F, F);
      for (Eigen::Index a = 0; a < F; ++a) {
        for (Eigen::Index b = 0; b < F; ++b) {
          cov(a, b) = result.covariance(static_cast<Eigen::Index>(keep[a]), static_cast<Eigen::Index>(keep[b]));
          cor(a, b) = result.correlation(static_cast<Eigen::Index>(keep[a]), static_cast<Eigen::Index>(keep[b]));
        }
      }
      result.covariance = cov;
      result.correlation = cor;
    }
    result.free_names = names;
  } else {
    const auto specs = noise_parameter_specs(noise);
    for (std::size_t j = 0; j < p; ++j) {
      ParameterEstimate e;
      e.parameter.name = specs[j].name;
      e.parameter.unit = "1";
      e.parameter.value = e.parameter.initial = noise.ambient() ? noise.lambda : noise.ar[j];
      e.parameter.lower = specs[j].lower;
      e.parameter.upper = specs[j].upper;
      e.parameter.fixed = true;
      e.parameter.initial_source = "noise";
      e.parameter.description = specs[j].description + " (held)";
      out.coefficients.push_back(e);
    }
  }
  out.root_modulus = ar_root_modulus(out.model.ar);
  if (!noise.ambient() && !(out.root_modulus < 1.0) && p > 0) {
    result.warnings.push_back("the fitted AR(" + std::to_string(p) + ") noise is not stationary (largest root modulus " +
                              std::to_string(out.root_modulus) + " >= 1): the noise model does not describe these "
                              "data; try a lower order or the white noise model");
  }

  // The model's own residuals beside the innovations.
  result.innovations = result.residuals;
  FitMetrics& m = result.metrics;
  out.innovation_rmse = m.n ? std::sqrt(m.ssr / static_cast<double>(m.n)) : 0.0;
  out.innovation_sigma_known = ds.output_sigma.has_value();
  out.innovation_sigma = ds.output_sigma ? *ds.output_sigma : (m.dof ? std::sqrt(m.ssr / static_cast<double>(m.dof)) : 0.0);
  std::vector<double> theta = result.values();
  {
    std::unique_ptr<ceres::CostFunction> cost(model.make_batch_cost(ds.data));
    std::vector<double> r(ds.size());
    const double* blocks[] = {theta.data()};
    if (cost->Evaluate(blocks, r.data(), nullptr)) {
      result.residuals = r;
    } else {
      std::fill(result.residuals.begin(), result.residuals.end(), std::numeric_limits<double>::quiet_NaN());
    }
  }
  if (noise.ambient() && result.status != FitStatus::kFailed) {
    // The standardised innovations e_i/√s_i (the cost's ρ_i differ from them by one constant factor)
    // and the forcing in physical units.
    std::vector<double> q = theta;
    q.push_back(out.model.lambda);
    const auto [zi, oi] = oscillator_indices(model);
    std::unique_ptr<ceres::CostFunction> cost(
        make_ambient_forcing_cost(model.make_batch_cost(ds.data), ds.data.variable(model.spec.inputs.front().name), zi, oi));
    try {
      const AmbientInnovations f = ambient_innovations(*cost, q.data());
      result.innovations = standardized_innovations(f);
      const AmbientSummary sum = summarize_ambient(f);
      out.innovation_sigma = std::sqrt(sum.sigma2);
      out.innovation_rmse = out.innovation_sigma;
      out.q = sum.q;
      out.forced_variance = sum.forced_variance;
      // (ζ, ω, λ) covariance: ζ and ω from the model's block, λ from the noise parameter's standard error
      // (their cross terms from the joint covariance before it was reduced are not kept here: the
      // dominant term is λ's own).
      Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
      const auto se = [&](const std::string& name) {
        for (const auto& e : result.parameters) {
          if (e.parameter.name == name && e.stderr_value) return *e.stderr_value;
        }
        return 0.0;
      };
      c(0, 0) = std::pow(se("zeta"), 2);
      c(1, 1) = std::pow(se("omega"), 2);
      if (!out.coefficients.empty() && out.coefficients.front().stderr_value) c(2, 2) = std::pow(*out.coefficients.front().stderr_value, 2);
      out.q_stderr = ambient_q_stderr(sum, c);
    } catch (const std::invalid_argument& e) {
      result.warnings.push_back(std::string("ambient forcing: the innovations could not be evaluated at the fit: ") + e.what());
    }
  }
  const auto& y = ds.data.variable(model.spec.output.name);
  double mean_y = 0.0, sst = 0.0, ssr_raw = 0.0;
  for (double v : y) mean_y += v / static_cast<double>(y.size());
  m.max_abs_error = 0.0;
  for (std::size_t i = 0; i < m.n; ++i) {
    ssr_raw += result.residuals[i] * result.residuals[i];
    m.max_abs_error = std::max(m.max_abs_error, std::abs(result.residuals[i]));
    sst += (y[i] - mean_y) * (y[i] - mean_y);
  }
  m.rmse = m.n ? std::sqrt(ssr_raw / static_cast<double>(m.n)) : 0.0;
  m.r2 = sst > 0.0 ? 1.0 - ssr_raw / sst : std::numeric_limits<double>::quiet_NaN();
  if (result.status != FitStatus::kFailed && std::isfinite(ssr_raw) && options.diagnose_and_derive) {
    std::vector<double> fitted(m.n);
    for (std::size_t i = 0; i < m.n; ++i) fitted[i] = y[i] + result.residuals[i];
    result.diagnostics = diagnostics::diagnose(result.innovations, ds.data.variable(model.spec.inputs.front().name),
                                               fitted, true);
  }
  result.noise = out;
  return result;
}

// The AR order by BIC (NoiseModel::choose_order_up_to): every order from 1 up, each from the white
// fit's values and a least-squares AR fit of its residual; the converged fit of lowest BIC.
FitResult fit_choosing_order(const models::Model& model, const Dataset& ds, const ParameterTable& table,
                             const FitOptions& options) {
  const FitResult white = fit_white(model, ds, table, options);
  ParameterTable start = table;
  if (white.status != FitStatus::kFailed) {
    for (std::size_t k = 0; k < start.size(); ++k) {
      if (!start[k].fixed) start[k].value = start[k].initial = white.parameters[k].parameter.value;
    }
  }
  std::optional<FitResult> best;
  std::string tried;
  // The order a least-squares AR fit of the white fit's residual prefers by BIC (at least 1), and its
  // neighbours, are fitted jointly with the model; the joint fit of lowest BIC wins. (Fitting every
  // order jointly costs max_order fits for the same answer: the joint BIC and the residual's differ
  // only by the model's small readjustment.)
  const std::size_t max_order = ds.noise.choose_order_up_to;
  const std::size_t preferred =
      std::clamp<std::size_t>(estimate_ar(white.residuals, max_order, 1).ar.size(), 1, max_order);
  const std::size_t first = std::max<std::size_t>(1, preferred - 1), last = std::min(max_order, preferred + 1);
  for (std::size_t p = first; p <= last; ++p) {
    Dataset d = ds;
    d.noise.choose_order_up_to = 0;
    const ArEstimate e = estimate_ar(white.residuals, p, p);
    d.noise.ar = e.ar.size() == p && e.stationary ? e.ar : std::vector<double>(p, 0.0);
    FitResult f = fit_under_noise(model, d, start, options);
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%zu: %.1f", tried.empty() ? "" : ", ", p, f.metrics.bic);
    tried += f.converged() ? buf : std::string(tried.empty() ? "" : ", ") + std::to_string(p) + ": not converged";
    if (!best || (f.converged() && (!best->converged() || f.metrics.bic < best->metrics.bic))) best = std::move(f);
  }
  if (!best) return white;
  best->noise->model.source = ds.noise.source + ": AR(" + std::to_string(best->noise->model.order()) +
                              ") chosen (a least-squares AR fit of the white residual prefers AR(" +
                              std::to_string(preferred) + ") over 1.." + std::to_string(max_order) +
                              "; joint fits, BIC by order " + tried + ")";
  return *best;
}

}  // namespace

FitResult fit(const models::Model& model, const Dataset& ds, const ParameterTable& table, const FitOptions& options) {
  if (ds.noise.white()) return fit_white(model, ds, table, options);
  if (ds.noise.choose_order_up_to > 0) return fit_choosing_order(model, ds, table, options);
  return fit_under_noise(model, ds, table, options);
}

nlohmann::json make_provenance(const Dataset& ds, const FitOptions& options) {
  nlohmann::json p;
  p["dataset"] = ds.card.data_path;
  p["dataset_sha256"] = ds.data_sha256;
  p["card"] = ds.card.path;
  p["card_sha256"] = ds.card.sha256;
  p["data_provenance"] = ds.card.provenance;
  p["fitbench_version"] = kVersion;
  p["solver"] = options.to_json();
  p["rows_in_file"] = ds.rows_in_file;
  p["rows_used"] = ds.size();
  if (ds.channels > 1) p["channels"] = ds.channels;
  nlohmann::json range = nlohmann::json::object();
  for (const auto& [name, w] : ds.card.range) {
    range[name] = {optional_number(w.first), optional_number(w.second)};
  }
  p["range"] = range;
  return p;
}

}  // namespace fitbench::core
