#include "fitbench/json_number.h"
#include "fitbench/core/noise.h"

#include "fitbench/core/ambient.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <memory>
#include <numeric>

#include <ceres/cost_function.h>
#include <Eigen/Dense>

namespace fitbench::core {
namespace {

using nlohmann::json;

// The AR(p) innovations of an inner residual block (noise.h, make_ar_cost). Coefficients are the
// trailing p entries of the one parameter block (free) or held in `fixed_` (fixed).
class ArInnovationCost final : public ceres::CostFunction {
 public:
  ArInnovationCost(ceres::CostFunction* inner, std::vector<std::size_t> segments, std::size_t p,
                   std::vector<double> fixed, bool free)
      : inner_(inner), segments_(std::move(segments)), p_(p), fixed_(std::move(fixed)), free_(free) {
    set_num_residuals(inner->num_residuals());
    P_ = static_cast<std::size_t>(inner->parameter_block_sizes()[0]);
    mutable_parameter_block_sizes()->push_back(static_cast<int>(P_ + (free_ ? p_ : 0)));
    segments_.push_back(static_cast<std::size_t>(inner->num_residuals()));  // sentinel: end of the last
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const std::size_t n = static_cast<std::size_t>(num_residuals());
    const double* q = parameters[0];
    const double* a = free_ ? q + P_ : fixed_.data();
    std::vector<double> r(n), jin;
    const bool want_jacobian = jacobians != nullptr && jacobians[0] != nullptr;
    if (want_jacobian) jin.resize(n * P_);
    double* inner_jacobians[] = {jin.data()};
    const double* inner_parameters[] = {q};
    if (!inner_->Evaluate(inner_parameters, r.data(), want_jacobian ? inner_jacobians : nullptr)) return false;
    const std::size_t cols = P_ + (free_ ? p_ : 0);
    for (std::size_t s = 0; s + 1 < segments_.size(); ++s) {
      const std::size_t begin = segments_[s], end = segments_[s + 1];
      for (std::size_t t = begin; t < end; ++t) {
        const std::size_t lags = std::min(p_, t - begin);
        double e = r[t];
        for (std::size_t j = 1; j <= lags; ++j) e -= a[j - 1] * r[t - j];
        residuals[t] = e;
        if (!want_jacobian) continue;
        double* row = jacobians[0] + t * cols;
        for (std::size_t k = 0; k < P_; ++k) {
          double v = jin[t * P_ + k];
          for (std::size_t j = 1; j <= lags; ++j) v -= a[j - 1] * jin[(t - j) * P_ + k];
          row[k] = v;
        }
        if (free_) {
          for (std::size_t j = 1; j <= p_; ++j) row[P_ + j - 1] = j <= lags ? -r[t - j] : 0.0;
        }
      }
    }
    return true;
  }

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  std::vector<std::size_t> segments_;
  std::size_t p_ = 0, P_ = 0;
  std::vector<double> fixed_;
  bool free_ = false;
};

// A cost of one block of size P + tail.size() with its trailing parameters held: one block of size P.
class HeldTailCost final : public ceres::CostFunction {
 public:
  HeldTailCost(ceres::CostFunction* inner, std::vector<double> tail) : inner_(inner), tail_(std::move(tail)) {
    set_num_residuals(inner->num_residuals());
    full_ = static_cast<std::size_t>(inner->parameter_block_sizes()[0]);
    P_ = full_ - tail_.size();
    mutable_parameter_block_sizes()->push_back(static_cast<int>(P_));
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    std::vector<double> q(parameters[0], parameters[0] + P_);
    q.insert(q.end(), tail_.begin(), tail_.end());
    const double* blocks[] = {q.data()};
    if (jacobians == nullptr || jacobians[0] == nullptr) return inner_->Evaluate(blocks, residuals, nullptr);
    const std::size_t n = static_cast<std::size_t>(num_residuals());
    std::vector<double> J(n * full_);
    double* jac[] = {J.data()};
    if (!inner_->Evaluate(blocks, residuals, jac)) return false;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t k = 0; k < P_; ++k) jacobians[0][i * P_ + k] = J[i * full_ + k];
    }
    return true;
  }

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  std::vector<double> tail_;
  std::size_t P_ = 0, full_ = 0;
};

}  // namespace

std::string NoiseModel::name() const {
  if (white()) return "white";
  if (ambient()) return "ambient forcing";
  return "AR(" + std::to_string(order()) + ")";
}

std::vector<models::ParameterSpec> noise_parameter_specs(const NoiseModel& noise) {
  std::vector<models::ParameterSpec> out;
  if (noise.ambient()) {
    out.push_back({"lambda", "1", 0.0, 0.0, kAmbientLambdaUpper,
                   "ambient forcing intensity q/(sigma^2 omega^3) (q: acceleration PSD, sigma: measurement noise)"});
    return out;
  }
  const std::size_t p = noise.order();
  for (std::size_t j = 1; j <= p; ++j) {
    const double c = ar_coefficient_bound(p, j);
    out.push_back({"ar" + std::to_string(j), "1", 0.0, -c, c,
                   "AR(" + std::to_string(p) + ") noise coefficient a_" + std::to_string(j)});
  }
  return out;
}

std::pair<int, int> oscillator_indices(const models::Model& model) {
  return {model.parameter_index("zeta"), model.parameter_index("omega")};
}

json NoiseModel::to_json() const {
  if (white()) return {{"model", "white"}, {"source", source}};
  if (ambient()) return {{"model", "ambient_forcing"}, {"lambda", lambda}, {"fixed", fixed}, {"source", source}};
  return {{"model", "ar"},
          {"order", order()},
          {"coefficients", ar},
          {"fixed", fixed},
          {"innovation_sigma", optional_number(innovation_sigma)},
          {"source", source}};
}

std::vector<std::size_t> record_segments(const std::vector<double>& t) {
  std::vector<std::size_t> starts;
  if (t.empty()) return starts;
  starts.push_back(0);
  std::vector<double> steps;
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (t[i] > t[i - 1]) steps.push_back(t[i] - t[i - 1]);
  }
  if (steps.empty()) {
    for (std::size_t i = 1; i < t.size(); ++i) starts.push_back(i);
    return starts;
  }
  std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
  const double h = steps[steps.size() / 2];
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (!(std::abs(t[i] - t[i - 1] - h) <= kSegmentStepTolerance * h)) starts.push_back(i);
  }
  return starts;
}

ceres::CostFunction* make_ar_cost(ceres::CostFunction* inner, std::vector<std::size_t> segments, std::size_t p) {
  return new ArInnovationCost(inner, std::move(segments), p, {}, true);
}

ceres::CostFunction* make_ar_cost_fixed(ceres::CostFunction* inner, std::vector<std::size_t> segments,
                                        std::vector<double> a) {
  const std::size_t p = a.size();
  return new ArInnovationCost(inner, std::move(segments), p, std::move(a), false);
}

ceres::CostFunction* make_innovation_cost(const models::Model& model, const models::Observations& data,
                                          const NoiseModel& noise) {
  ceres::CostFunction* inner = model.make_batch_cost(data);
  if (noise.white()) return inner;
  const std::vector<double>& t = data.variable(model.spec.inputs.front().name);
  if (noise.ambient()) {
    const auto [zeta, omega] = oscillator_indices(model);
    assert(zeta >= 0 && omega >= 0 && "ambient forcing needs a model with zeta and omega");
    return new HeldTailCost(make_ambient_forcing_cost(inner, t, zeta, omega), {noise.lambda});
  }
  return make_ar_cost_fixed(inner, record_segments(t), noise.ar);
}

void apply_innovations_filter(const NoiseModel& noise, const std::vector<double>& t, std::vector<double>& x) {
  assert(!noise.ambient() && "the ambient-forcing filter depends on the model: use make_innovation_cost");
  if (noise.white() || noise.order() == 0) return;
  std::vector<std::size_t> seg = record_segments(t);
  seg.push_back(x.size());
  const std::vector<double> r = x;
  for (std::size_t s = 0; s + 1 < seg.size(); ++s) {
    for (std::size_t i = seg[s]; i < seg[s + 1]; ++i) {
      const std::size_t lags = std::min(noise.order(), i - seg[s]);
      for (std::size_t j = 1; j <= lags; ++j) x[i] -= noise.ar[j - 1] * r[i - j];
    }
  }
}

double ar_coefficient_bound(std::size_t p, std::size_t j) {
  double c = 1.0;
  for (std::size_t i = 1; i <= j; ++i) c = c * static_cast<double>(p - j + i) / static_cast<double>(i);
  return c;
}

double ar_root_modulus(const std::vector<double>& a) {
  const Eigen::Index p = static_cast<Eigen::Index>(a.size());
  if (p == 0) return 0.0;
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(p, p);
  for (Eigen::Index j = 0; j < p; ++j) companion(0, j) = a[static_cast<std::size_t>(j)];
  for (Eigen::Index i = 1; i < p; ++i) companion(i, i - 1) = 1.0;
  Eigen::EigenSolver<Eigen::MatrixXd> solver(companion, false);
  double m = 0.0;
  for (Eigen::Index i = 0; i < p; ++i) m = std::max(m, std::abs(solver.eigenvalues()(i)));
  return m;
}

ArEstimate estimate_ar(const std::vector<double>& x, std::size_t max_order, std::size_t min_order) {
  ArEstimate out;
  const std::size_t m = x.size();
  while (max_order > 0 && m < 2 * max_order + 4 + max_order) --max_order;  // keep 2p + 4 samples after the first p
  min_order = std::min(min_order, max_order);
  if (m < 2) return out;
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(m);
  Eigen::VectorXd z(static_cast<Eigen::Index>(m));
  for (std::size_t i = 0; i < m; ++i) z(static_cast<Eigen::Index>(i)) = x[i] - mean;
  const Eigen::Index rows = static_cast<Eigen::Index>(m - max_order);
  out.samples = static_cast<std::size_t>(rows);
  const Eigen::VectorXd target = z.tail(rows);
  const double nr = static_cast<double>(rows);
  double best_bic = std::numeric_limits<double>::infinity();
  out.bic.assign(max_order + 1, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t p = min_order; p <= max_order; ++p) {
    Eigen::MatrixXd X(rows, static_cast<Eigen::Index>(p));
    for (std::size_t j = 1; j <= p; ++j) X.col(static_cast<Eigen::Index>(j - 1)) = z.segment(static_cast<Eigen::Index>(max_order - j), rows);
    Eigen::VectorXd coef = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(p));
    if (p > 0) coef = X.colPivHouseholderQr().solve(target);
    const double ssr = p > 0 ? (target - X * coef).squaredNorm() : target.squaredNorm();
    const double bic = nr * std::log(std::max(ssr, std::numeric_limits<double>::min()) / nr) +
                       static_cast<double>(p) * std::log(nr);
    out.bic[p] = bic;
    if (bic < best_bic) {
      best_bic = bic;
      out.ar.assign(coef.data(), coef.data() + coef.size());
      out.innovation_sigma = std::sqrt(ssr / std::max(1.0, nr - static_cast<double>(p) - 1.0));
    }
  }
  out.stationary = ar_root_modulus(out.ar) < 1.0;
  return out;
}

}  // namespace fitbench::core
