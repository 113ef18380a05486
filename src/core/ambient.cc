// Ambient forcing of a linear oscillator: Kalman-filter innovations as a Ceres cost (see ambient.h).
#include "fitbench/core/ambient.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include <ceres/cost_function.h>
#include <ceres/jet.h>

#include "fitbench/models/ipmc_physics.h"

namespace fitbench::core {
namespace {

using Jet3 = ceres::Jet<double, 3>;  // derivatives with respect to (ζ, ω, λ)

inline double value_of(double x) { return x; }
inline double value_of(const Jet3& x) { return x.a; }

inline bool finite(double x) { return std::isfinite(x); }
inline bool finite(const Jet3& x) { return ceres::isfinite(x); }

// Gauss–Legendre nodes and weights on [0, 1]: the project's n-point rule on [−1, 1]
// (models::ipmc::gauss_legendre_rule, also used for the IPMC's generalised force), mapped once.
constexpr int kGaussNodes = 12;
struct GaussRule {
  std::array<double, kGaussNodes> x{}, w{};
};
const GaussRule& gauss_rule() {
  static const GaussRule rule = [] {
    const models::ipmc::GaussLegendreRule& r = models::ipmc::gauss_legendre_rule(kGaussNodes);
    GaussRule g;
    for (int k = 0; k < kGaussNodes; ++k) {
      g.x[static_cast<std::size_t>(k)] = 0.5 * (1.0 + r.x[static_cast<std::size_t>(k)]);
      g.w[static_cast<std::size_t>(k)] = 0.5 * r.w[static_cast<std::size_t>(k)];
    }
    return g;
  }();
  return rule;
}

// C(u) = cos √u and Sc(u) = sin √u / √u by their Taylor series (|u| ≤ 1: the next term is below
// 1/28! ≈ 3e-30 relative).
template <typename T>
void cos_sinc_series(const T& u, T& c, T& sc) {
  constexpr int kTerms = 14;
  // c_k = (−1)^k/(2k)!, d_k = (−1)^k/(2k+1)!
  double ck[kTerms], dk[kTerms];
  double f = 1.0;
  for (int k = 0; k < kTerms; ++k) {
    if (k > 0) f *= -1.0 / ((2.0 * k - 1.0) * (2.0 * k));
    ck[k] = f;
    dk[k] = f / (2.0 * k + 1.0);
  }
  c = T(ck[kTerms - 1]);
  sc = T(dk[kTerms - 1]);
  for (int k = kTerms - 2; k >= 0; --k) {
    c = c * u + ck[k];
    sc = sc * u + dk[k];
  }
}

// Φ(θ) of the scaled oscillator (state (x, x'/ω), time θ = ω t): [p11, p12, p21, p22].
template <typename T>
void transition(const T& zeta, const T& theta, T* p) {
  using std::cos;
  using std::exp;
  using std::sin;
  using std::sqrt;
  const T u = (1.0 - zeta * zeta) * theta * theta;
  const double uv = value_of(u);
  T ec, es;  // e^{−ζθ} C and e^{−ζθ} θ Sc
  if (std::abs(uv) <= 1.0) {
    T c, sc;
    cos_sinc_series(u, c, sc);
    const T e = exp(-zeta * theta);
    ec = e * c;
    es = e * theta * sc;
  } else if (uv > 0.0) {
    const T w = sqrt(u);
    const T e = exp(-zeta * theta);
    ec = e * cos(w);
    es = e * (sin(w) / w) * theta;
  } else {
    const T w = sqrt(-u);
    const T ep = exp(w - zeta * theta);
    const T em = exp(-w - zeta * theta);
    ec = 0.5 * (ep + em);
    es = (0.5 * (ep - em) / w) * theta;
  }
  p[0] = ec + zeta * es;
  p[1] = es;
  p[2] = -es;
  p[3] = ec - zeta * es;
}

// One step of the scaled filter: Φ(θ) and Q_u(θ) = ∫_0^θ Φ G Gᵀ Φᵀ dτ (unit intensity).
template <typename T>
struct Disc {
  T p[4];
  T q11, q12, q22;
};

template <typename T>
bool discretize(const T& zeta, const T& theta, Disc<T>& d) {
  const double zv = value_of(zeta), tv = value_of(theta);
  if (!std::isfinite(zv) || !std::isfinite(tv) || tv < 0.0) return false;
  const double az = std::abs(zv);
  const double rate = std::max(1.0, az + std::sqrt(std::max(0.0, az * az - 1.0)));
  int m = 0;
  const double need = 2.0 * tv * rate;  // θ·rate/2^m ≤ 1/2
  if (need > 1.0) m = static_cast<int>(std::ceil(std::log2(need)));
  if (m > 1000) return false;
  const T t0 = theta * std::ldexp(1.0, -m);
  const GaussRule& g = gauss_rule();
  T q11(0.0), q12(0.0), q22(0.0);
  for (int k = 0; k < kGaussNodes; ++k) {
    T ph[4];
    transition(zeta, t0 * g.x[k], ph);
    const T w = t0 * g.w[k];
    q11 += w * ph[1] * ph[1];
    q12 += w * ph[1] * ph[3];
    q22 += w * ph[3] * ph[3];
  }
  T span = t0;
  for (int l = 0; l < m; ++l) {
    T ph[4];
    transition(zeta, span, ph);
    // Q ← Q + Φ Q Φᵀ
    const T m11 = ph[0] * q11 + ph[1] * q12, m12 = ph[0] * q12 + ph[1] * q22;
    const T m21 = ph[2] * q11 + ph[3] * q12, m22 = ph[2] * q12 + ph[3] * q22;
    const T n11 = m11 * ph[0] + m12 * ph[1];
    const T n12 = m11 * ph[2] + m12 * ph[3];
    const T n22 = m21 * ph[2] + m22 * ph[3];
    q11 += n11;
    q12 += n12;
    q22 += n22;
    span = span * 2.0;
  }
  transition(zeta, theta, d.p);
  d.q11 = q11;
  d.q12 = q12;
  d.q22 = q22;
  for (const T* x : {&d.p[0], &d.p[1], &d.p[2], &d.p[3], &d.q11, &d.q12, &d.q22}) {
    if (!finite(*x)) return false;
  }
  return true;
}

// The record's time structure: per sample the class of its interval (−1: a segment starts here).
struct Plan {
  std::vector<int> step_class;
  std::vector<double> class_dt;
  std::vector<std::size_t> segment_starts;
  int typical = -1;
};

Plan make_plan(const std::vector<double>& t) {
  Plan plan;
  plan.step_class.assign(t.size(), -1);
  std::map<double, int> by_dt;
  std::vector<std::size_t> count;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i])) throw std::invalid_argument("ambient forcing: time " + std::to_string(i) + " is not finite");
    if (i == 0) {
      plan.segment_starts.push_back(0);
      continue;
    }
    const double dt = t[i] - t[i - 1];
    if (dt < 0.0) {
      plan.segment_starts.push_back(i);
      continue;
    }
    const double tol = kAmbientIntervalTolerance * dt;
    auto it = by_dt.lower_bound(dt - tol);
    int c;
    if (it != by_dt.end() && it->first <= dt + tol) {
      c = it->second;
    } else {
      c = static_cast<int>(plan.class_dt.size());
      plan.class_dt.push_back(dt);
      count.push_back(0);
      by_dt.emplace(dt, c);
    }
    plan.step_class[i] = c;
    ++count[c];
  }
  for (std::size_t c = 0; c < count.size(); ++c) {
    if (plan.typical < 0 || count[c] > count[plan.typical]) plan.typical = static_cast<int>(c);
  }
  return plan;
}

// Discretisations of every interval class at (ζ, ω, λ), Q scaled by λ.
template <typename T>
bool discretize_all(const Plan& plan, const T& zeta, const T& omega, const T& lambda, std::vector<Disc<T>>& out) {
  out.resize(plan.class_dt.size());
  for (std::size_t c = 0; c < plan.class_dt.size(); ++c) {
    if (!discretize(zeta, omega * plan.class_dt[c], out[c])) return false;
    out[c].q11 = lambda * out[c].q11;
    out[c].q12 = lambda * out[c].q12;
    out[c].q22 = lambda * out[c].q22;
  }
  return true;
}

// The innovations filter on r (scaled units: measurement variance 1). Writes e_i, s_i and the gain's
// values (k1, k2 may be null). False when some s_i ≤ 0 or a value is not finite.
template <typename T>
bool run_filter(const double* r, const Plan& plan, const std::vector<Disc<T>>& d, T* e, T* s, double* k1, double* k2) {
  T z1(0.0), z2(0.0), p11(0.0), p12(0.0), p22(0.0);
  const std::size_t n = plan.step_class.size();
  for (std::size_t i = 0; i < n; ++i) {
    const int c = plan.step_class[i];
    if (c < 0) {
      z1 = T(0.0);
      z2 = T(0.0);
      p11 = T(0.0);
      p12 = T(0.0);
      p22 = T(0.0);
    } else {
      const Disc<T>& D = d[c];
      const T n1 = D.p[0] * z1 + D.p[1] * z2;
      const T n2 = D.p[2] * z1 + D.p[3] * z2;
      z1 = n1;
      z2 = n2;
      const T m11 = D.p[0] * p11 + D.p[1] * p12, m12 = D.p[0] * p12 + D.p[1] * p22;
      const T m21 = D.p[2] * p11 + D.p[3] * p12, m22 = D.p[2] * p12 + D.p[3] * p22;
      p11 = m11 * D.p[0] + m12 * D.p[1] + D.q11;
      p12 = m11 * D.p[2] + m12 * D.p[3] + D.q12;
      p22 = m21 * D.p[2] + m22 * D.p[3] + D.q22;
    }
    e[i] = r[i] - z1;
    s[i] = p11 + 1.0;
    if (!(value_of(s[i]) > 0.0) || !finite(s[i]) || !finite(e[i])) return false;
    const T g1 = p11 / s[i], g2 = p12 / s[i];
    z1 += g1 * e[i];
    z2 += g2 * e[i];
    p22 -= p12 * g2;
    p11 = g1;
    p12 = g2;
    if (k1 != nullptr) {
      k1[i] = value_of(g1);
      k2[i] = value_of(g2);
    }
  }
  return true;
}

// The same linear filter (gain given) applied to column `col` of a row-major n×stride matrix u;
// writes into column `col` of out (same layout).
template <typename T>
void filter_column(const double* u, std::size_t stride, std::size_t col, const Plan& plan,
                   const std::vector<Disc<T>>& d, const double* k1, const double* k2, double* out) {
  double z1 = 0.0, z2 = 0.0;
  const std::size_t n = plan.step_class.size();
  for (std::size_t i = 0; i < n; ++i) {
    const int c = plan.step_class[i];
    if (c < 0) {
      z1 = 0.0;
      z2 = 0.0;
    } else {
      const Disc<T>& D = d[c];
      const double n1 = value_of(D.p[0]) * z1 + value_of(D.p[1]) * z2;
      const double n2 = value_of(D.p[2]) * z1 + value_of(D.p[3]) * z2;
      z1 = n1;
      z2 = n2;
    }
    const double eps = u[i * stride + col] - z1;
    out[i * stride + col] = eps;
    z1 += k1[i] * eps;
    z2 += k2[i] * eps;
  }
}

class AmbientForcingCost final : public ceres::CostFunction {
 public:
  AmbientForcingCost(std::unique_ptr<ceres::CostFunction> inner, std::vector<double> t_s, int zeta_index,
                     int omega_index)
      : inner_(std::move(inner)), t_(std::move(t_s)), zi_(zeta_index), oi_(omega_index) {
    if (inner_ == nullptr) throw std::invalid_argument("ambient forcing: inner cost is null");
    if (inner_->parameter_block_sizes().size() != 1) {
      throw std::invalid_argument("ambient forcing: the inner cost must have exactly one parameter block");
    }
    p_ = inner_->parameter_block_sizes()[0];
    n_ = inner_->num_residuals();
    if (n_ <= 0 || static_cast<std::size_t>(n_) != t_.size()) {
      throw std::invalid_argument("ambient forcing: the inner cost has " + std::to_string(n_) + " residuals but " +
                                  std::to_string(t_.size()) + " times were given");
    }
    if (zi_ < 0 || zi_ >= p_ || oi_ < 0 || oi_ >= p_ || zi_ == oi_) {
      throw std::invalid_argument("ambient forcing: zeta_index and omega_index must be distinct and in [0, " +
                                  std::to_string(p_) + ")");
    }
    plan_ = make_plan(t_);
    set_num_residuals(n_);
    mutable_parameter_block_sizes()->push_back(p_ + 1);
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* p = parameters[0];
    const double zeta = p[zi_], omega = p[oi_], lambda = p[p_];
    if (!std::isfinite(zeta) || !std::isfinite(omega) || !std::isfinite(lambda) || omega < 0.0) return false;
    const std::size_t n = static_cast<std::size_t>(n_), P = static_cast<std::size_t>(p_);
    std::vector<double> r(n);
    const bool want_j = jacobians != nullptr && jacobians[0] != nullptr;
    std::vector<double> jr(want_j ? n * P : 0);
    double* jr_ptr = jr.data();
    const double* inner_params[1] = {p};
    if (!inner_->Evaluate(inner_params, r.data(), want_j ? &jr_ptr : nullptr)) return false;
    for (double x : r) {
      if (!std::isfinite(x)) return false;
    }
    if (!want_j) {
      std::vector<Disc<double>> d;
      if (!discretize_all(plan_, zeta, omega, lambda, d)) return false;
      std::vector<double> e(n), s(n);
      if (!run_filter(r.data(), plan_, d, e.data(), s.data(), nullptr, nullptr)) return false;
      double sum_ln = 0.0;
      for (double x : s) sum_ln += std::log(x);
      const double g = std::exp(sum_ln / (2.0 * n));
      for (std::size_t i = 0; i < n; ++i) {
        residuals[i] = e[i] / std::sqrt(s[i]) * g;
        if (!std::isfinite(residuals[i])) return false;
      }
      return true;
    }

    std::vector<Disc<Jet3>> d;
    if (!discretize_all(plan_, Jet3(zeta, 0), Jet3(omega, 1), Jet3(lambda, 2), d)) return false;
    std::vector<Jet3> e(n), s(n);
    std::vector<double> k1(n), k2(n);
    if (!run_filter(r.data(), plan_, d, e.data(), s.data(), k1.data(), k2.data())) return false;
    // filter(∂r/∂θ_j) for every column of the inner Jacobian.
    std::vector<double> fj(n * P);
    for (std::size_t j = 0; j < P; ++j) filter_column(jr.data(), P, j, plan_, d, k1.data(), k2.data(), fj.data());

    double sum_ln = 0.0;
    double dlng[3] = {0.0, 0.0, 0.0};  // ∂ ln g / ∂(ζ, ω, λ), g = (Π s)^{1/(2n)}
    for (std::size_t i = 0; i < n; ++i) {
      sum_ln += std::log(s[i].a);
      for (int c = 0; c < 3; ++c) dlng[c] += s[i].v[c] / s[i].a;
    }
    for (double& x : dlng) x /= 2.0 * n;
    const double g = std::exp(sum_ln / (2.0 * n));
    double* J = jacobians[0];
    const std::size_t W = P + 1;
    const int col_of[3] = {zi_, oi_, p_};
    for (std::size_t i = 0; i < n; ++i) {
      const double rs = std::sqrt(s[i].a);
      const double rho = e[i].a / rs * g;
      residuals[i] = rho;
      if (!std::isfinite(rho)) return false;
      for (std::size_t j = 0; j < P; ++j) J[i * W + j] = g * (fj[i * P + j] / rs);
      J[i * W + P] = 0.0;
      for (int c = 0; c < 3; ++c) {
        const std::size_t j = static_cast<std::size_t>(col_of[c]);
        const double de = (j < P ? fj[i * P + j] : 0.0) + e[i].v[c];
        J[i * W + j] = g * (de / rs - 0.5 * e[i].a * s[i].v[c] / (s[i].a * rs)) + rho * dlng[c];
      }
      for (std::size_t j = 0; j < W; ++j) {
        if (!std::isfinite(J[i * W + j])) return false;
      }
    }
    return true;
  }

  const ceres::CostFunction& inner() const { return *inner_; }
  const std::vector<double>& times() const { return t_; }
  int zeta_index() const { return zi_; }
  int omega_index() const { return oi_; }
  int inner_size() const { return p_; }

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  std::vector<double> t_;
  int zi_, oi_;
  int p_ = 0, n_ = 0;
  Plan plan_;
};

}  // namespace

ceres::CostFunction* make_ambient_forcing_cost(ceres::CostFunction* inner, std::vector<double> t_s, int zeta_index,
                                               int omega_index) {
  std::unique_ptr<ceres::CostFunction> owned(inner);
  return new AmbientForcingCost(std::move(owned), std::move(t_s), zeta_index, omega_index);
}

OscillatorStep discretize_oscillator(double zeta, double omega_rad_s, double dt_s, double q) {
  if (!(omega_rad_s > 0.0) || !(dt_s >= 0.0) || !std::isfinite(zeta) || !std::isfinite(q)) {
    throw std::invalid_argument("discretize_oscillator: needs finite zeta and q, omega > 0 and dt >= 0");
  }
  Disc<double> d;
  if (!discretize(zeta, omega_rad_s * dt_s, d)) {
    throw std::invalid_argument("discretize_oscillator: the discretisation is not finite");
  }
  // Scaled state (x, x'/ω), time ω t, intensity q/ω³ → physical (x, x'): T = diag(1, ω).
  const double w = omega_rad_s, qs = q / (w * w * w);
  OscillatorStep out;
  out.phi << d.p[0], d.p[1] / w, d.p[2] * w, d.p[3];
  out.q_d << qs * d.q11, qs * d.q12 * w, qs * d.q12 * w, qs * d.q22 * w * w;
  return out;
}

namespace {
AmbientInnovations filter_with_plan(const std::vector<double>& r, const Plan& plan, double zeta, double omega,
                                    double lambda) {
  if (!std::isfinite(zeta) || !std::isfinite(omega) || !std::isfinite(lambda) || omega < 0.0) {
    throw std::invalid_argument("ambient_filter: zeta, omega, lambda must be finite and omega >= 0");
  }
  const std::size_t n = r.size();
  std::vector<Disc<Jet3>> d;
  std::vector<Jet3> e(n), s(n);
  if (!discretize_all(plan, Jet3(zeta, 0), Jet3(omega, 1), Jet3(lambda, 2), d) ||
      !run_filter(r.data(), plan, d, e.data(), s.data(), nullptr, nullptr)) {
    throw std::invalid_argument("ambient_filter: the filter broke down (a variance factor <= 0 or a non-finite value)");
  }
  AmbientInnovations out;
  out.e.resize(n);
  out.s.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.e[i] = e[i].a;
    out.s[i] = s[i].a;
    for (int c = 0; c < 3; ++c) out.mean_dlns[c] += s[i].v[c] / s[i].a;
  }
  if (n > 0) {
    for (double& x : out.mean_dlns) x /= static_cast<double>(n);
  }
  out.segment_starts = plan.segment_starts;
  out.zeta = zeta;
  out.omega_rad_s = omega;
  out.lambda = lambda;
  out.typical_dt_s = plan.typical >= 0 ? plan.class_dt[plan.typical] : 0.0;
  return out;
}
}  // namespace

AmbientInnovations ambient_filter(const std::vector<double>& r, const std::vector<double>& t_s, double zeta,
                                  double omega_rad_s, double lambda) {
  if (r.size() != t_s.size()) throw std::invalid_argument("ambient_filter: r and t_s differ in length");
  return filter_with_plan(r, make_plan(t_s), zeta, omega_rad_s, lambda);
}

struct AmbientLinearFilter::Impl {
  Plan plan;
  std::vector<Disc<double>> d;
  std::vector<double> k1, k2, scale;
};

AmbientLinearFilter::AmbientLinearFilter(const std::vector<double>& t_s, double zeta, double omega_rad_s, double lambda) {
  if (!std::isfinite(zeta) || !std::isfinite(omega_rad_s) || !std::isfinite(lambda) || omega_rad_s < 0.0) {
    throw std::invalid_argument("AmbientLinearFilter: zeta, omega, lambda must be finite and omega >= 0");
  }
  auto impl = std::make_shared<Impl>();
  impl->plan = make_plan(t_s);
  const std::size_t n = t_s.size();
  std::vector<double> zero(n, 0.0), e(n), s(n);
  impl->k1.resize(n);
  impl->k2.resize(n);
  if (!discretize_all(impl->plan, zeta, omega_rad_s, lambda, impl->d) ||
      !run_filter(zero.data(), impl->plan, impl->d, e.data(), s.data(), impl->k1.data(), impl->k2.data())) {
    throw std::invalid_argument("AmbientLinearFilter: the filter broke down (a variance factor <= 0 or a non-finite value)");
  }
  double sum_ln = 0.0;
  for (double x : s) sum_ln += std::log(x);
  const double g = n > 0 ? std::exp(sum_ln / (2.0 * static_cast<double>(n))) : 1.0;
  impl->scale.resize(n);
  for (std::size_t i = 0; i < n; ++i) impl->scale[i] = g / std::sqrt(s[i]);
  impl_ = std::move(impl);
}

void AmbientLinearFilter::apply(std::vector<double>& x) const {
  const Impl& m = *impl_;
  if (x.size() != m.scale.size()) throw std::invalid_argument("AmbientLinearFilter::apply: the series has the wrong length");
  std::vector<double> e(x.size());
  filter_column(x.data(), 1, 0, m.plan, m.d, m.k1.data(), m.k2.data(), e.data());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = e[i] * m.scale[i];
}

AmbientInnovations ambient_innovations(const ceres::CostFunction& cost, const double* parameters) {
  const auto* a = dynamic_cast<const AmbientForcingCost*>(&cost);
  if (a == nullptr) throw std::invalid_argument("ambient_innovations: not an ambient-forcing cost");
  std::vector<double> r(a->times().size());
  const double* blocks[1] = {parameters};
  if (!a->inner().Evaluate(blocks, r.data(), nullptr)) {
    throw std::invalid_argument("ambient_innovations: the inner cost failed to evaluate");
  }
  return ambient_filter(r, a->times(), parameters[a->zeta_index()], parameters[a->omega_index()],
                        parameters[a->inner_size()]);
}

std::vector<double> standardized_innovations(const AmbientInnovations& f) {
  std::vector<double> out(f.e.size());
  for (std::size_t i = 0; i < f.e.size(); ++i) out[i] = f.e[i] / std::sqrt(f.s[i]);
  return out;
}

AmbientSummary summarize_ambient(const AmbientInnovations& f) {
  AmbientSummary out;
  out.n = f.e.size();
  double sum = 0.0;
  for (std::size_t i = 0; i < out.n; ++i) sum += f.e[i] * f.e[i] / f.s[i];
  out.sigma2 = out.n > 0 ? sum / static_cast<double>(out.n) : 0.0;
  out.lambda = f.lambda;
  const double w = f.omega_rad_s, w3 = w * w * w;
  out.q = f.lambda * out.sigma2 * w3;
  if (f.zeta > 0.0) {
    out.forced_variance = out.q / (4.0 * f.zeta * w3);
  } else {
    out.forced_variance = out.q > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
  }
  out.steady_state_s = 1.0;
  out.steady_state_converged = true;
  if (f.lambda != 0.0 && f.typical_dt_s > 0.0) {
    Disc<double> d;
    if (discretize(f.zeta, w * f.typical_dt_s, d)) {
      double p11 = 0.0, p12 = 0.0, p22 = 0.0, s_prev = 0.0, s = 1.0;
      out.steady_state_converged = false;
      for (int it = 0; it < 1000000; ++it) {
        const double m11 = d.p[0] * p11 + d.p[1] * p12, m12 = d.p[0] * p12 + d.p[1] * p22;
        const double m21 = d.p[2] * p11 + d.p[3] * p12, m22 = d.p[2] * p12 + d.p[3] * p22;
        p11 = m11 * d.p[0] + m12 * d.p[1] + f.lambda * d.q11;
        p12 = m11 * d.p[2] + m12 * d.p[3] + f.lambda * d.q12;
        p22 = m21 * d.p[2] + m22 * d.p[3] + f.lambda * d.q22;
        s = p11 + 1.0;
        if (it > 0 && std::abs(s - s_prev) <= 1e-14 * s) {
          out.steady_state_converged = true;
          break;
        }
        s_prev = s;
        const double g1 = p11 / s, g2 = p12 / s;
        p22 -= p12 * g2;
        p11 = g1;
        p12 = g2;
      }
      out.steady_state_s = s;
    } else {
      out.steady_state_converged = false;
    }
  }
  out.steady_state_innovation_variance = out.sigma2 * out.steady_state_s;
  // q = λ σ² ω³ with σ̂² moving as −σ̂² mean_dlns·δ(ζ, ω, λ).
  const double h[3] = {0.0, 3.0 * f.lambda * out.sigma2 * w * w, out.sigma2 * w3};
  for (int c = 0; c < 3; ++c) out.dq[c] = h[c] - out.q * f.mean_dlns[c];
  out.q_variance_from_sigma2 = out.n > 0 ? 2.0 * out.q * out.q / static_cast<double>(out.n) : 0.0;
  return out;
}

double ambient_q_stderr(const AmbientSummary& s, const Eigen::Matrix3d& cov_zeta_omega_lambda) {
  const Eigen::Vector3d g(s.dq[0], s.dq[1], s.dq[2]);
  return std::sqrt(g.dot(cov_zeta_omega_lambda * g) + s.q_variance_from_sigma2);
}

}  // namespace fitbench::core
