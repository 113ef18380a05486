// check_truth() (core/truth_check.h).
#include "fitbench/core/truth_check.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include <ceres/cost_function.h>

#include <Eigen/Dense>

namespace fitbench::core {

namespace {
std::string significant(double v, int digits) {
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}
}  // namespace

std::string TruthCheck::verdict() const {
  std::string missed;
  for (const auto& name : parameters_missed) missed += (missed.empty() ? "" : ",") + name;
  for (const std::size_t i : combinations_missed) {
    missed += (missed.empty() ? "" : ",") + ("combination " + std::to_string(i));
    for (const Shift& s : shifts) {
      if (s.combination != i) continue;
      missed += " (" + significant(std::abs(s.half_widths), 3) + " h";
      if (std::abs(s.from_gradient) >= 0.1) missed += ", " + significant(s.from_gradient * (s.half_widths < 0 ? -1.0 : 1.0), 2) + " h of it the gradient's";
      missed += ")";
    }
  }
  return missed.empty() ? "covered" : "MISSED " + missed;
}

TruthCheck check_truth(const models::Model& model, const Dataset& dataset, const FitResult& fitted,
                       const std::map<std::string, double>& truth) {
  TruthCheck out;
  std::vector<double> p_true = fitted.values();
  for (std::size_t k = 0; k < fitted.parameters.size(); ++k) {
    const ParameterEstimate& e = fitted.parameters[k];
    const auto t = truth.find(e.parameter.name);
    if (!e.parameter.fixed && t != truth.end()) p_true[k] = t->second;
    if (e.parameter.fixed || t == truth.end() || e.identified == false || !e.ci95_low || !e.ci95_high) continue;
    ++out.parameters_checked;
    if (!(*e.ci95_low <= t->second && t->second <= *e.ci95_high)) out.parameters_missed.push_back(e.parameter.name);
  }
  if (!fitted.identifiability || fitted.noise) return out;
  const Identifiability& a = fitted.identifiability.value();
  bool every_scaled_identified = true;
  for (const std::string& name : a.scaled) {
    if (!truth.count(name)) return out;  // a scaled parameter without a true value: nothing to check
    for (const IdentifiedParameter& e : a.parameters) {
      if (e.name == name && !e.identified) every_scaled_identified = false;
    }
  }
  if (every_scaled_identified) return out;  // their own intervals, checked above, say it all
  // Columns: the model's parameters by name; S the scaled ones, U the eliminated ("none", not held).
  std::map<std::string, std::size_t> column;
  for (std::size_t k = 0; k < model.spec.parameters.size(); ++k) column[model.spec.parameters[k].name] = k;
  std::vector<std::size_t> eliminated;
  for (const IdentifiedParameter& e : a.parameters) {
    const bool held = std::find(a.held.begin(), a.held.end(), e.name) != a.held.end();
    if (e.scale == "none" && !held) eliminated.push_back(column.at(e.name));
  }
  const std::size_t n = dataset.size(), P = model.spec.parameters.size();
  const std::unique_ptr<ceres::CostFunction> cost(model.make_batch_cost(dataset.data));
  const std::vector<double> p_hat = fitted.values();
  std::vector<double> r_hat(n), r_true(n), jac(n * P);
  const double* at_hat[] = {p_hat.data()};
  const double* at_true[] = {p_true.data()};
  double* jacobians[] = {jac.data()};
  std::vector<std::size_t> all_identified;
  for (std::size_t i = 0; i < a.combinations.size(); ++i) {
    if (a.combinations[i].identified) all_identified.push_back(i + 1);
  }
  out.combinations_checked = all_identified.size();
  if (!cost->Evaluate(at_hat, r_hat.data(), jacobians) || !cost->Evaluate(at_true, r_true.data(), nullptr)) {
    out.combinations_missed = all_identified;  // the truth cannot be evaluated on these rows
    return out;
  }
  // Weighted: B = W^½ J_S D and W^½ Δf, Δf = r(truth) − r(θ̂), with J_U's span projected out.
  std::vector<std::size_t> scaled_column;
  std::vector<double> size;
  for (const std::string& name : a.scaled) {
    scaled_column.push_back(column.at(name));
    size.push_back(std::find_if(a.parameters.begin(), a.parameters.end(), [&](const IdentifiedParameter& x) {
                     return x.name == name;
                   })->size);
  }
  Eigen::MatrixXd B(n, a.scaled.size()), JU(n, eliminated.size());
  Eigen::VectorXd df(n), rw(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double w = dataset.sqrt_weight(i);
    df(i) = w * (r_true[i] - r_hat[i]);
    rw(i) = w * r_hat[i];
    for (std::size_t k = 0; k < a.scaled.size(); ++k) B(i, k) = w * jac[i * P + scaled_column[k]] * size[k];
    for (std::size_t k = 0; k < eliminated.size(); ++k) JU(i, k) = w * jac[i * P + eliminated[k]];
  }
  if (!eliminated.empty()) {
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(JU);
    const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(n, eliminated.size());
    B -= Q * (Q.transpose() * B);
    df -= Q * (Q.transpose() * df);
    rw -= Q * (Q.transpose() * rw);
  }
  const Eigen::VectorXd g = B.transpose() * df, gradient = B.transpose() * rw;
  for (const std::size_t i : all_identified) {
    const Combination& c = a.combinations[i - 1];
    double shift = 0.0, from_gradient = 0.0;
    for (std::size_t k = 0; k < c.coefficients.size(); ++k) {
      shift += c.coefficients[k] * g(static_cast<Eigen::Index>(k));
      from_gradient -= c.coefficients[k] * gradient(static_cast<Eigen::Index>(k));
    }
    const double s2 = c.singular_value * c.singular_value;
    shift /= s2;
    from_gradient /= s2;
    out.shifts.push_back({i, shift / *c.half_width, from_gradient / *c.half_width});
    if (!(std::abs(shift) <= *c.half_width)) out.combinations_missed.push_back(i);
  }
  return out;
}

}  // namespace fitbench::core
