#include "fitbench/json_number.h"
#include "fitbench/schema.h"
#include "fitbench/constants.h"
#include "fitbench/refine/refine.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <ceres/cost_function.h>

#include "fitbench/core/ambient.h"
#include "fitbench/core/experiment_design.h"
#include "fitbench/core/noise.h"
#include "fitbench/diagnostics/residuals.h"
#include "fitbench/models/registry.h"

namespace fitbench::refine {
namespace {

using models::Effect;
using models::Model;
using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// A baseline correlation at least this close to ±1 is reported in the verdict (refine.h).
constexpr double kNearlySingularCorrelation = 0.999;
// Two accepted effects whose BICs differ by less than this are reported as hard to tell apart
// (a BIC difference below 2 is "not worth more than a bare mention", Kass and Raftery 1995).
constexpr double kIndistinguishableBic = 2.0;

std::string fmt(double v, int digits = 3) {
  if (!std::isfinite(v)) return std::isnan(v) ? "-" : (v > 0 ? "inf" : "-inf");
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}


double chi2_tail(double x, double dof) {
  if (!(x > 0.0)) return 1.0;
  boost::math::chi_squared_distribution<double> d(dof);
  return boost::math::cdf(boost::math::complement(d, x));
}

// The model fitted so far: the base model with the effects added in earlier rounds.
struct Current {
  std::vector<const Effect*> effects;
  Model model;
  core::ParameterTable table;  // initial = value = the fit's values
  core::FitResult fit;
  double heldout = kNaN;
  diagnostics::ResidualDiagnostics diagnosis;
};

core::ParameterTable table_at(const core::ParameterTable& table, const std::vector<double>& values) {
  core::ParameterTable t = table;
  for (std::size_t k = 0; k < t.size(); ++k) {
    t[k].value = t[k].initial = values[k];
    t[k].initial_source = "refine";
  }
  return t;
}

// Residuals (prediction − observation) and Jacobian of `model` at p, all rows; divided row by row
// by σ_i when the dataset has per-row sigmas (core::Dataset::row_sigma), so that every test below
// sees residuals of one variance.
struct Linearization {
  Eigen::VectorXd r;
  Eigen::MatrixXd J;  // n × P
  bool finite = false;
};

// Under a noise model (core::Dataset::noise) both are whitened by its filter, coefficients held: the
// tests then see innovations.
Linearization linearize(const Model& model, const core::Dataset& ds, const std::vector<double>& p) {
  const std::size_t n = ds.size(), P = p.size();
  std::unique_ptr<ceres::CostFunction> cost(core::make_innovation_cost(model, ds.data, ds.noise));
  std::vector<double> r(n), J(n * P);
  const double* blocks[] = {p.data()};
  double* jac[] = {J.data()};
  Linearization lin;
  if (!cost->Evaluate(blocks, r.data(), jac)) return lin;
  for (std::size_t i = 0; i < ds.row_sigma.size(); ++i) {
    r[i] /= ds.row_sigma[i];
    for (std::size_t k = 0; k < P; ++k) J[i * P + k] /= ds.row_sigma[i];
  }
  lin.r = Eigen::Map<Eigen::VectorXd>(r.data(), static_cast<Eigen::Index>(n));
  lin.J = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      J.data(), static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(P));
  lin.finite = lin.r.allFinite() && lin.J.allFinite();
  return lin;
}

// A failed fit has no diagnostics: it is treated as structured (nothing is white about it).
diagnostics::ResidualDiagnostics diagnosis_of(const core::FitResult& fit) {
  if (fit.diagnostics) return *fit.diagnostics;
  diagnostics::ResidualDiagnostics d;
  d.white = false;
  d.verdict = "not diagnosed: the fit failed";
  return d;
}

core::Dataset subset(const core::Dataset& ds, const std::vector<std::size_t>& rows) {
  core::Dataset out;
  out.card = ds.card;
  out.output_sigma = ds.output_sigma;
  out.noise = ds.noise;
  out.card_sigma = ds.card_sigma;
  for (std::size_t i : rows) {
    if (i < ds.row_sigma.size()) out.row_sigma.push_back(ds.row_sigma[i]);
  }
  out.rows_in_file = ds.rows_in_file;
  out.data.constants = ds.data.constants;
  out.data.units = ds.data.units;
  for (const auto& [name, values] : ds.data.variables) {
    auto& v = out.data.variables[name];
    v.reserve(rows.size());
    for (std::size_t i : rows) v.push_back(values[i]);
  }
  for (std::size_t i : rows) {
    if (i < ds.line_numbers.size()) out.line_numbers.push_back(ds.line_numbers[i]);
  }
  return out;
}

// Projects the effect columns E off the current model's free columns (Q: orthonormal basis of them)
// and returns the LM statistic (without σ²) and the one-step estimate of the effect parameters.
struct Projection {
  double lm_times_sigma2 = 0.0;
  Eigen::VectorXd step;  // −(ZᵀZ)⁺ Zᵀ r
};

Projection project(const Eigen::MatrixXd& Q, const Eigen::MatrixXd& E, const Eigen::VectorXd& r) {
  Eigen::MatrixXd Z = E;
  if (Q.cols() > 0) Z -= Q * (Q.transpose() * E);
  const Eigen::VectorXd g = Z.transpose() * r;
  const Eigen::MatrixXd A = Z.transpose() * Z;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const double smax = svd.singularValues().size() ? svd.singularValues()(0) : 0.0;
  Eigen::VectorXd inv = svd.singularValues();
  for (Eigen::Index k = 0; k < inv.size(); ++k) inv(k) = inv(k) > 1e-12 * smax && inv(k) > 0 ? 1.0 / inv(k) : 0.0;
  const Eigen::MatrixXd Ainv = svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
  Projection p;
  p.step = -(Ainv * g);
  p.lm_times_sigma2 = g.dot(Ainv * g);
  return p;
}

// What the score test knows about one candidate besides its result: grid points for multistarts.
struct ScoreWork {
  ScoreTest test;
  bool fallback = false;
  std::size_t grid_size = 1;                    // Bonferroni factor of a sup-score
  std::vector<std::size_t> identified;          // effect parameter indices with non-vanishing directions
  std::vector<std::vector<double>> starts;      // effect parameter vectors to fit from, best first
};

double clip(double v, double lo, double hi) { return std::min(std::max(v, lo), hi); }

// Where the score cannot say where to start: a tenth of the effect's example strength and the example
// strength itself (the null may be where the model is not differentiable).
std::vector<std::vector<double>> fallback_starts(const Effect& e) {
  const std::vector<double> null = e.null_values();
  std::vector<double> tenth(null.size());
  for (std::size_t k = 0; k < null.size(); ++k) tenth[k] = null[k] + 0.1 * (e.spec.example[k] - null[k]);
  return {tenth, e.spec.example};
}

const Effect* find(const std::vector<const Effect*>& effects, const std::string& name) {
  for (const Effect* e : effects) {
    if (e->spec.name == name) return e;
  }
  assert(false && "a candidate that is not in the list");
  return nullptr;
}

// The held-out one-step prediction error of the noise model of `ds` at the model's values in `table`
// (held): per fold, the noise parameters alone are fitted on the other folds' rows, and the
// innovations of every row under them are taken on the fold's rows; root mean square over all rows.
// NaN when a fold fit fails.
double heldout_noise_error(const Model& model, const core::Dataset& ds, const core::ParameterTable& table,
                           std::size_t folds, const core::FitOptions& options) {
  const std::size_t n = ds.size();
  if (n < 2) return kNaN;
  core::ParameterTable held = table;
  for (std::size_t k = 0; k < held.size(); ++k) held[k].fixed = true;
  const std::vector<double> theta = table.values();
  const std::vector<std::size_t> fold_of = cv_folds(model, ds.data, folds);
  const std::size_t K = *std::max_element(fold_of.begin(), fold_of.end()) + 1;
  std::vector<double> r(n);
  double sum = 0.0;
  for (std::size_t f = 0; f < K; ++f) {
    std::vector<std::size_t> train;
    for (std::size_t i = 0; i < n; ++i) {
      if (fold_of[i] != f) train.push_back(i);
    }
    const core::FitResult fr = core::fit(model, subset(ds, train), held, options);
    if (fr.status == core::FitStatus::kFailed || !fr.noise) return kNaN;
    std::unique_ptr<ceres::CostFunction> innovations(core::make_innovation_cost(model, ds.data, fr.noise->model));
    const double* blocks[] = {theta.data()};
    if (!innovations->Evaluate(blocks, r.data(), nullptr)) return kNaN;
    for (std::size_t i = 0; i < n; ++i) {
      if (fold_of[i] == f) sum += r[i] * r[i];
    }
  }
  return std::sqrt(sum / static_cast<double>(n));
}

// "0.5" for a dimensionless value, "3.2e-06 m" otherwise: a number with its unit for a sentence.
std::string with_unit(double value, const std::string& unit) {
  return fmt(value, 4) + (unit == "1" || unit.empty() ? "" : " " + unit);
}

// The backward innovations e_i = x_i − Σ_j a_j x_(i+j) (lags past the end left out) of rows
// from..n−1 of x, in that order: the residual of a stationary AR process predicted from its future.
std::vector<double> backward_innovations(const std::vector<double>& x, const std::vector<double>& a, std::size_t from) {
  std::vector<double> e;
  e.reserve(x.size() - from);
  for (std::size_t i = from; i < x.size(); ++i) {
    double v = x[i];
    for (std::size_t j = 1; j <= a.size() && i + j < x.size(); ++j) v -= a[j - 1] * x[i + j];
    e.push_back(v);
  }
  return e;
}

// "the baseline fit ends with zeta at its bound (…)", "… x0 and v0 are correlated at 0.99999 …", or
// "" when neither: a fit that needs a bound or cannot separate two parameters is reported as such
// before anything is traced from it.
std::string baseline_warning(const core::FitResult& fit) {
  std::string out;
  for (const auto& est : fit.parameters) {
    if (est.parameter.fixed || !est.at_bound) continue;
    out += (out.empty() ? "" : ", ") + est.parameter.name + " at its bound (" + with_unit(est.parameter.value, est.parameter.unit) + ")";
  }
  if (!out.empty()) out = "the baseline fit ends with " + out;
  double worst = 0.0;
  std::string pair;
  const auto& C = fit.correlation;
  for (Eigen::Index a = 0; a < C.rows(); ++a) {
    for (Eigen::Index b = a + 1; b < C.cols(); ++b) {
      if (std::fabs(C(a, b)) > std::fabs(worst) && static_cast<std::size_t>(b) < fit.free_names.size()) {
        worst = C(a, b);
        pair = fit.free_names[static_cast<std::size_t>(a)] + " and " + fit.free_names[static_cast<std::size_t>(b)];
      }
    }
  }
  if (std::fabs(worst) >= kNearlySingularCorrelation) {
    out += (out.empty() ? "the baseline fit's " : "; its ") + pair + " are correlated at " + fmt(worst, 6) +
           " (the data hardly separate them)";
  }
  return out;
}

class Refiner {
 public:
  // `o` runs every fit, with fit.rank_experiments off; with `rank_reported`, run() ranks the candidate
  // experiments (core/experiment_design.h) of the two fits it reports, not of the many it tries.
  Refiner(const Model& base, const core::Dataset& ds, const core::ParameterTable& table, const RefineOptions& o,
          bool rank_reported)
      : base_(base), input_(ds), ds_(ds), table_(table), o_(o), n_(ds.size()), rank_reported_(rank_reported) {}

  RefineResult run();

 private:
  void say(const std::string& line) const {
    if (o_.progress) *o_.progress << "refine: " << line << "\n" << std::flush;
  }
  // The residual variance: 1 with per-row sigmas (the tests then work on standardised rows).
  double noise_variance(const Current& cur) const {
    if (!ds_.row_sigma.empty()) return 1.0;
    if (ds_.output_sigma) return *ds_.output_sigma * *ds_.output_sigma;
    const auto& x = ds_.data.variable(base_.spec.inputs.front().name);
    if (base_.spec.time_series && base_.spec.channels.empty()) {
      // A sampled record: the innovation variance of a high-order AR fit of the residual. What the
      // past of the residual predicts (a narrow-band vibration, a slow misfit) is not counted as
      // noise; the current sample's noise is unpredictable from the past, so this does not fall
      // below the white noise variance.
      const core::ArEstimate e = core::estimate_ar(cur.fit.residuals, core::kDefaultMaxArOrder);
      if (e.samples > 0) return e.innovation_sigma * e.innovation_sigma;
    }
    const double s = diagnostics::difference_noise_sigma(cur.fit.residuals, x);
    return s * s;
  }
  // "AR(3) noise", "ambient forcing": what the verdict rests on, for sentences.
  std::string noise_phrase() const {
    return ds_.noise.ambient() ? std::string("ambient forcing") : ds_.noise.name() + " noise";
  }
  std::string noise_level_source() const {
    if (!ds_.row_sigma.empty()) return "the card's sigmas (per row)";
    if (ds_.output_sigma) {
      return ds_.noise.white() ? "the card's sigma" : "the innovation sigma of the " + noise_phrase() + " model (known)";
    }
    if (!ds_.noise.white()) return "the innovations of the fitted " + noise_phrase() + " model";
    if (base_.spec.time_series && base_.spec.channels.empty()) {
      return "no sigma in the card: the innovation variance of a least-squares AR fit (order by BIC up to " +
             std::to_string(core::kDefaultMaxArOrder) + ") of the residual";
    }
    return "no sigma in the card: the difference-based estimate of the residual (diagnostics::difference_noise_sigma)";
  }
  // The noise candidate of a round (refine.h): AR noise, order by BIC, against white for the current
  // model. Fills `c`; `adopted` is the dataset under the fitted noise model.
  void noise_candidate(const Current& cur, std::size_t round, core::NoiseKind kind, Candidate& c,
                       core::Dataset& adopted) const;
  // −2 ln L(from) − (−2 ln L(to)) on the current rows: the χ² difference with a known sigma, n ln(SSR
  // ratio) with the variance estimated. The LR statistic of `to` against `from`.
  double deviance_drop(const core::FitMetrics& from, const core::FitMetrics& to) const {
    return ds_.weighted() ? from.chi2 - to.chi2 : static_cast<double>(n_) * std::log(from.ssr / to.ssr);
  }
  bool noise_applicable() const {
    return o_.noise_models && !ds_.card.noise && ds_.noise.white() && base_.spec.time_series &&
           base_.spec.channels.empty() && ds_.row_sigma.empty();
  }
  Current make_current(std::vector<const Effect*> effects, const core::ParameterTable& fitted_table,
                       core::FitResult fit, double heldout) const {
    Current c;
    c.effects = std::move(effects);
    c.model = c.effects.empty() ? base_ : models::compose(base_, c.effects);
    c.table = table_at(fitted_table, fit.values());
    c.fit = std::move(fit);
    c.heldout = heldout;
    c.diagnosis = diagnosis_of(c.fit);
    return c;
  }
  // The free-decay check (refine.h). Fills `check`; when it adopts a window, `window` is the
  // current model refitted on it and ds_ is NOT yet changed (run() does that).
  void check_free_decay(const Current& cur, FreeDecayCheck& check, std::vector<std::size_t>& window_rows,
                        std::optional<core::FitResult>& window_fit) const;
  ScoreWork score(const Current& cur, const Effect& e) const;
  // Effects a noise model explains (refine.h): after a noise model is adopted in `round`, removes
  // the effects added before it that no longer pass under it; updates cur and out.
  void prune_effects(Current& cur, RefineResult& out, std::size_t round);
  void evaluate(const Current& cur, const Effect& e, const ScoreWork& work, std::size_t m, Candidate& c,
                core::ParameterTable& fitted_table) const;
  ErrorSummary summary(const Current& cur) const;

  const Model& base_;
  const core::Dataset& input_;  // the caller's, as given: the baseline's rows
  core::Dataset ds_;  // the caller's, with the noise model refine settles on (step 0)
  const core::ParameterTable& table_;
  const RefineOptions& o_;
  std::size_t n_;
  bool rank_reported_;
  std::vector<std::string> ambiguous_;
};

void Refiner::check_free_decay(const Current& cur, FreeDecayCheck& check, std::vector<std::size_t>& window_rows,
                               std::optional<core::FitResult>& window_fit) const {
  const auto [zi, oi] = core::oscillator_indices(cur.model);
  int offset_index = -1;
  for (std::size_t k = 0; k < base_.spec.parameters.size(); ++k) {
    if (base_.spec.parameters[k].output_level) offset_index = static_cast<int>(k);
  }
  const auto skip = [&](const std::string& why) {
    check.checked = false;
    check.skipped = why;
  };
  if (!o_.free_decay_check) return skip("turned off (options.free_decay_check = false)");
  if (ds_.card.refine_free_decay_check && !*ds_.card.refine_free_decay_check) {
    return skip("turned off by the card (\"refine\": {\"free_decay_check\": false})");
  }
  if (zi < 0 || oi < 0 || offset_index < 0 || !base_.spec.time_series || !base_.spec.channels.empty()) {
    return skip("not an oscillator's record (the model has no zeta, omega and rest level)");
  }
  if (!cur.fit.converged()) return skip("the baseline fit did not converge");
  const auto& t = ds_.data.variable(base_.spec.inputs.front().name);
  const auto& y = ds_.data.variable(base_.spec.output.name);
  for (std::size_t i = 1; i < n_; ++i) {
    if (!(t[i] > t[i - 1])) return skip("the time column is not increasing (row " + std::to_string(i + 1) + ")");
  }
  const std::vector<double> theta = cur.fit.values();
  const double zeta = theta[static_cast<std::size_t>(zi)], omega = theta[static_cast<std::size_t>(oi)];
  const double half = zeta < 1.0 ? kPi / (omega * std::sqrt(1.0 - zeta * zeta))
                                 : 1.0 / (omega * (zeta - std::sqrt(zeta * zeta - 1.0)));
  std::vector<double> steps;
  for (std::size_t i = 1; i < n_; ++i) steps.push_back(t[i] - t[i - 1]);
  std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
  const double dt = steps.empty() ? 0.0 : steps[steps.size() / 2];
  const std::size_t L = dt > 0.0 && std::isfinite(half) ? static_cast<std::size_t>(std::lround(half / dt)) : 0;
  check.half_period_s = half;
  check.segment_samples = L;
  constexpr std::size_t kMinSegmentSamples = 4;
  if (L < kMinSegmentSamples) {
    return skip("a half period of the fit (" + fmt(half, 4) + " s) spans fewer than " +
                std::to_string(kMinSegmentSamples) + " samples");
  }
  const std::size_t K = (n_ / 2) / L;
  if (K < 1) return skip("the record is shorter than two half periods of the fit (" + fmt(half, 4) + " s)");
  check.checked = true;
  check.level = o_.alpha / static_cast<double>(K);
  say("free-decay check: " + std::to_string(K) + " candidate starts, one every " + fmt(half, 4) + " s (" +
      std::to_string(L) + " samples)");

  std::unique_ptr<ceres::CostFunction> all_rows(cur.model.make_batch_cost(ds_.data));
  // Per candidate start k: its fit, its residual over every row and the AR model of that residual on
  // the window (the stability test below reuses the chosen start's).
  std::vector<std::optional<core::FitResult>> fits(K + 1);
  std::vector<std::vector<double>> residuals(K + 1);
  std::vector<core::ArEstimate> ars(K + 1);
  const std::size_t P = cur.table.size();
  std::vector<double> r(n_), jac(n_ * P), column(n_);
  bool run_ended = false;
  std::size_t passes_in_a_row = 0, first_failing = 0;
  std::vector<std::size_t> free_cols;
  for (std::size_t c = 0; c < P; ++c) {
    if (!cur.table[c].fixed) free_cols.push_back(c);
  }
  for (std::size_t k = 1; k <= K; ++k) {
    const std::size_t s0 = (k - 1) * L, s1 = k * L;
    FreeDecaySegment seg;
    seg.t_start = t[s0];
    seg.t_end = t[s1 - 1];
    seg.samples = L;
    std::vector<std::size_t> rows(n_ - s1);
    std::iota(rows.begin(), rows.end(), s1);
    core::FitResult f = core::fit(cur.model, subset(ds_, rows), cur.table, o_.fit);
    const std::vector<double> p = f.values();
    const double* blocks[] = {p.data()};
    double* jacobians[] = {jac.data()};
    if (!f.converged() || !all_rows->Evaluate(blocks, r.data(), jacobians)) {
      seg.fit_failed = true;
      check.segments.push_back(seg);
      continue;
    }
    for (std::size_t i = 0; i < ds_.row_sigma.size(); ++i) {
      r[i] /= ds_.row_sigma[i];
      for (std::size_t c = 0; c < P; ++c) jac[i * P + c] /= ds_.row_sigma[i];
    }
    const core::ArEstimate ar = core::estimate_ar(std::vector<double>(r.begin() + static_cast<std::ptrdiff_t>(s1), r.end()),
                                                  core::kDefaultMaxArOrder);
    // Backward innovations of the residual and of the free Jacobian columns, rows s0..n−1.
    const auto rows_from = static_cast<Eigen::Index>(n_ - s0);
    std::vector<double> innovations = backward_innovations(r, ar.ar, s0);
    const Eigen::VectorXd e = Eigen::Map<Eigen::VectorXd>(innovations.data(), rows_from);
    Eigen::MatrixXd G(rows_from, static_cast<Eigen::Index>(free_cols.size()));
    for (std::size_t c = 0; c < free_cols.size(); ++c) {
      for (std::size_t i = 0; i < n_; ++i) column[i] = jac[i * P + free_cols[c]];
      innovations = backward_innovations(column, ar.ar, s0);
      G.col(static_cast<Eigen::Index>(c)) = Eigen::Map<Eigen::VectorXd>(innovations.data(), rows_from);
    }
    // Chow's predictive test: the segment's prediction errors have covariance
    // σ_e² (I + G_s (G_wᵀ G_w)⁻¹ G_sᵀ): the noise plus the window fit's own uncertainty carried back.
    const auto Ls = static_cast<Eigen::Index>(L);
    const Eigen::MatrixXd Gw = G.bottomRows(rows_from - Ls), Gs = G.topRows(Ls);
    const Eigen::MatrixXd info = Gw.transpose() * Gw;
    Eigen::MatrixXd V = Eigen::MatrixXd::Identity(Ls, Ls);
    if (info.rows() > 0) V += Gs * info.completeOrthogonalDecomposition().pseudoInverse() * Gs.transpose();
    const Eigen::VectorXd es = e.head(Ls);
    const double S = es.dot(V.ldlt().solve(es));
    seg.statistic = ar.innovation_sigma > 0.0 ? S / (ar.innovation_sigma * ar.innovation_sigma) : kNaN;
    seg.p_value = std::isfinite(seg.statistic) ? chi2_tail(seg.statistic, static_cast<double>(L)) : 1.0;
    seg.failed = seg.p_value < check.level;
    // The first run of failing segments, bridging single passing ones (see refine.h).
    if (!run_ended && seg.failed) {
      if (check.leading_failures == 0) first_failing = k;
      check.leading_failures = k;
      passes_in_a_row = 0;
    } else if (!run_ended && check.leading_failures > 0 && ++passes_in_a_row >= 2) {
      run_ended = true;
    }
    fits[k] = std::move(f);
    residuals[k] = r;
    ars[k] = ar;
    check.segments.push_back(seg);
  }
  const std::size_t ks = check.leading_failures;
  if (ks == 0) {
    check.reason = "a free decay from the first sample: the fit from each later start predicts the half period before "
                   "it (every segment's p >= " + fmt(check.level) + ")";
    for (const auto& g : check.segments) {
      if (g.fit_failed) check.reason += "; the fit from after " + fmt(g.t_end, 4) + " s failed, so that segment is untested";
    }
    say("free-decay check: " + check.reason);
    return;
  }
  // The envelope over the excluded segments and the window's first, about the window fit's offset.
  const core::FitResult& wf = *fits[ks];
  const double offset = wf.values()[static_cast<std::size_t>(offset_index)];
  for (std::size_t k = 0; k <= ks && k < check.segments.size(); ++k) {
    double peak = 0.0;
    for (std::size_t i = k * L; i < std::min(n_, (k + 1) * L); ++i) peak = std::max(peak, std::fabs(y[i] - offset));
    check.segments[k].peak = peak;
  }
  double growth = -std::numeric_limits<double>::infinity(), low = check.segments[0].peak;
  const std::size_t peaks = std::min(ks + 1, check.segments.size());
  for (std::size_t k = 1; k < peaks; ++k) {
    growth = std::max(growth, check.segments[k].peak - low);
    low = std::min(low, check.segments[k].peak);
  }
  const double sigma_m = wf.metrics.rmse;
  const double z = boost::math::quantile(boost::math::normal(), 1.0 - o_.alpha / static_cast<double>(peaks));
  check.envelope_growth = peaks > 1 ? growth : 0.0;
  check.growth_threshold = z * std::sqrt(2.0) * sigma_m;
  const std::string unit = cur.fit.output_unit;
  check.grows = check.envelope_growth > check.growth_threshold;
  if (first_failing > 2 && !check.grows) {
    check.reason = "a free decay from the first sample: the first " + std::to_string(first_failing - 1) +
                   " half periods are predicted by the later fits and the envelope does not grow over them; the "
                   "failures from t = " + fmt(check.segments[first_failing - 1].t_start, 4) +
                   " s on are not a start (listed; an effect or the noise model must account for them)";
    say("free-decay check: " + check.reason);
    return;
  }
  {
    // Parameter stability (Chow's second test): is the whole-record fit as good on the window as the
    // window's own fit? D = (Σ ẽ²(whole-record fit) − Σ ẽ²(window fit)) / σ_e² over the window's
    // backward innovations ~ χ²(free parameters) when the early rows follow the same free decay.
    std::vector<double> rf = cur.fit.residuals;
    if (rf.size() == n_) {
      for (std::size_t i = 0; i < ds_.row_sigma.size(); ++i) rf[i] /= ds_.row_sigma[i];
      const std::size_t s1 = ks * L;
      double sw = 0.0, sf = 0.0;
      for (double v : backward_innovations(residuals[ks], ars[ks].ar, s1)) sw += v * v;
      for (double v : backward_innovations(rf, ars[ks].ar, s1)) sf += v * v;
      const double var = sw / static_cast<double>(std::max<std::size_t>(1, n_ - s1 - free_cols.size()));
      check.stability_statistic = var > 0.0 ? (sf - sw) / var : kNaN;
      check.stability_p = std::isfinite(check.stability_statistic)
                              ? chi2_tail(check.stability_statistic, static_cast<double>(free_cols.size()))
                              : 1.0;
    }
  }
  if (!(check.stability_p < o_.alpha)) {
    check.reason = "a free decay from the first sample as far as the fit can tell: the fit from t = " + fmt(t[ks * L], 4) +
                   " s on does not predict the half period before it (p = " + fmt(check.segments[ks - 1].p_value) +
                   "), but the whole-record fit is as good on that window as the window's own fit (stability p = " +
                   fmt(check.stability_p) + " >= " + fmt(o_.alpha) + "): dropping the start would change nothing";
    say("free-decay check: " + check.reason);
    return;
  }
  if (!check.grows) {
    // Without growth, is the misfit before the start the model's own oscillation with another
    // amplitude or phase (see refine.h)? Per excluded segment, the window fit's misfit there is
    // projected onto its oscillation v, its quadrature (the central difference of v) and both times
    // the centred time: a local change of amplitude and phase and their drift within the half period.
    const std::vector<double>& rw = residuals[ks];
    const std::size_t s1 = ks * L;
    const auto sigma_of = [&](std::size_t i) { return ds_.row_sigma.empty() ? 1.0 : ds_.row_sigma[i]; };
    double window_var = 0.0;
    for (std::size_t i = s1; i < n_; ++i) window_var += rw[i] * rw[i];
    window_var /= static_cast<double>(n_ - s1);
    std::vector<double> v(std::min(n_, s1 + 1));
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = y[i] + rw[i] * sigma_of(i) - offset;
    constexpr Eigen::Index kModulationColumns = 4;
    double total = 0.0, captured = 0.0;
    for (std::size_t k = 0; k < ks; ++k) {
      const std::size_t s0 = k * L;
      Eigen::MatrixXd X(static_cast<Eigen::Index>(L), kModulationColumns);
      Eigen::VectorXd misfit(static_cast<Eigen::Index>(L));
      for (std::size_t i = s0; i < s0 + L; ++i) {
        const std::size_t lo = i > 0 ? i - 1 : i, hi = std::min(i + 1, v.size() - 1);
        const double w = 1.0 / sigma_of(i), tau = (static_cast<double>(i - s0) - 0.5 * static_cast<double>(L - 1)) /
                                                     static_cast<double>(L);
        const double dv = (v[hi] - v[lo]) / static_cast<double>(hi - lo);
        const auto row = static_cast<Eigen::Index>(i - s0);
        X.row(row) << w * v[i], w * dv, w * tau * v[i], w * tau * dv;
        misfit(row) = -rw[i];
      }
      const Eigen::VectorXd fitted = X * X.colPivHouseholderQr().solve(misfit);
      total += misfit.squaredNorm();
      captured += fitted.squaredNorm();
    }
    const double excess = total - static_cast<double>(s1) * window_var;
    const double captured_excess = captured - static_cast<double>(ks * kModulationColumns) * window_var;
    check.oscillation_share = excess > 0.0 ? std::clamp(captured_excess / excess, 0.0, 1.0) : kNaN;
    if (check.oscillation_share >= kOscillationShare) {
      check.departs = true;
      check.departs_until_s = t[s1 - 1];
      check.reason = "a free decay from the first sample whose oscillation departs from the model's: the fit from t = " +
                     fmt(t[s1], 4) + " s on does not predict the half period before it (p = " +
                     fmt(check.segments[ks - 1].p_value) + " < " + fmt(check.level) +
                     "), but the envelope does not grow there (largest growth " + fmt(check.envelope_growth, 3) + " " +
                     unit + " <= " + fmt(check.growth_threshold, 3) + " " + unit + ") and " +
                     fmt(100.0 * check.oscillation_share, 3) +
                     "% of the excess misfit before it is the model's own oscillation with another amplitude or phase "
                     "(a frequency or damping that changes along the record, for an effect to account for), not a burst "
                     "the oscillator cannot carry: no start is claimed";
      say("free-decay check: " + check.reason);
      return;
    }
  }
  check.rows_excluded = ks * L;
  check.start_s = t[ks * L];
  check.excluded_from_s = t[0];
  check.excluded_to_s = t[ks * L - 1];
  window_rows.resize(n_ - ks * L);
  std::iota(window_rows.begin(), window_rows.end(), ks * L);
  double before = 0.0;
  for (std::size_t i : window_rows) before += cur.fit.residuals[i] * cur.fit.residuals[i];
  check.rmse_window_before = std::sqrt(before / static_cast<double>(window_rows.size()));
  check.rmse_window_after = wf.metrics.rmse;
  {
    // Dropping the rows as a model: one free value per excluded row (each fitted exactly), so that
    // its BIC change compares with an effect's on the whole record.
    const double m = static_cast<double>(check.rows_excluded), n = static_cast<double>(n_);
    check.window_delta_bic = deviance_drop(wf.metrics, cur.fit.metrics) + m * std::log(n);
  }
  window_fit = wf;
  const std::string window_numbers = "rows " + fmt(check.excluded_from_s, 4) + " to " + fmt(check.excluded_to_s, 4) + " s (" +
                                     std::to_string(check.rows_excluded) + " samples) are excluded; on the window the rmse falls from " +
                                     fmt(*check.rmse_window_before, 4) + " to " + fmt(*check.rmse_window_after, 4) + " " + unit;
  const std::string failing = "the fit from t = " + fmt(t[ks * L], 4) + " s on does not predict the half period before it (p = " +
                              fmt(check.segments[ks - 1].p_value) + " < " + fmt(check.level) +
                              ") and the whole-record fit is worse on that window than the window's own (stability p = " +
                              fmt(check.stability_p) + " < " + fmt(o_.alpha) + ")";
  if (!check.grows) {
    check.reason = "not a free decay before t = " + fmt(check.start_s, 4) + " s: " + failing +
                   "; the envelope does not grow there (largest growth " + fmt(check.envelope_growth, 3) + " " + unit +
                   " <= " + fmt(check.growth_threshold, 3) + " " + unit +
                   ", the noise's reach) and " +
                   (std::isfinite(check.oscillation_share) ? "only " + fmt(100.0 * check.oscillation_share, 3) + "%"
                                                           : std::string("none")) +
                   " of the excess misfit before it is the model's own oscillation with another amplitude or phase (a "
                   "burst the oscillator cannot carry), so the effects are tried on the whole record first, and the "
                   "window is adopted "
                   "only if none of them carries the start: " + window_numbers;
    say("free-decay check: " + check.reason);
    return;
  }
  check.adopted = true;
  check.reason = "not a free decay before t = " + fmt(check.start_s, 4) + " s: " + failing +
                 ", and the envelope grows there by " + fmt(check.envelope_growth, 3) + " " + unit + " (> " +
                 fmt(check.growth_threshold, 3) + " " + unit +
                 ", beyond the noise's reach): energy was put in, which no passive effect can do. " + window_numbers;
  say("free-decay check: " + check.reason);
}

ScoreWork Refiner::score(const Current& cur, const Effect& e) const {
  ScoreWork w;
  std::vector<const Effect*> effects = cur.effects;
  effects.push_back(&e);
  const Model ext = models::compose(base_, effects);
  const std::size_t Pc = cur.table.size(), q = e.num_parameters();
  std::vector<double> theta = cur.fit.values();
  const std::vector<double> null = e.null_values();
  theta.insert(theta.end(), null.begin(), null.end());

  const Linearization lin = linearize(ext, ds_, theta);
  if (!lin.finite) {
    w.fallback = true;
    w.test.method = "fallback: fitted (the score is undefined: non-finite derivative at the null)";
    w.starts = fallback_starts(e);
    return w;
  }
  // Orthonormal basis of the current model's free columns.
  std::vector<Eigen::Index> free_cols;
  for (std::size_t k = 0; k < Pc; ++k) {
    if (!cur.table[k].fixed) free_cols.push_back(static_cast<Eigen::Index>(k));
  }
  Eigen::MatrixXd Jc(lin.J.rows(), static_cast<Eigen::Index>(free_cols.size()));
  for (std::size_t k = 0; k < free_cols.size(); ++k) Jc.col(static_cast<Eigen::Index>(k)) = lin.J.col(free_cols[k]);
  Eigen::MatrixXd Q;
  if (Jc.cols() > 0) {
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Jc);
    const Eigen::Index rank = qr.rank();
    Q = qr.householderQ() * Eigen::MatrixXd::Identity(Jc.rows(), rank);
  } else {
    Q.resize(lin.J.rows(), 0);
  }
  const std::size_t k_c = cur.table.num_free();
  const double sigma2 = !ds_.row_sigma.empty() ? 1.0
                       : ds_.output_sigma   ? *ds_.output_sigma * *ds_.output_sigma
                                            : lin.r.squaredNorm() / static_cast<double>(std::max<std::size_t>(1, n_ - k_c));

  std::vector<std::size_t> nuisance;
  for (std::size_t k = 0; k < q; ++k) {
    const double norm = lin.J.col(static_cast<Eigen::Index>(Pc + k)).norm();
    (norm > 0.0 ? w.identified : nuisance).push_back(k);
  }
  if (w.identified.empty()) {
    w.fallback = true;
    w.test.method = "fallback: fitted (every direction of the effect vanishes at its null)";
    w.starts = fallback_starts(e);
    return w;
  }
  for (std::size_t k : nuisance) {
    const auto& ps = e.spec.parameters[k];
    if (!std::isfinite(ps.lower) || !std::isfinite(ps.upper)) {
      w.fallback = true;
      w.test.method = "fallback: fitted (the direction of " + ps.name + " vanishes at the null and it has no finite bounds for a grid)";
      w.starts = fallback_starts(e);
      return w;
    }
  }

  // One test at the current nuisance values: statistic, p-value and start.
  struct Point {
    double lm = 0.0, p = 1.0;
    std::vector<double> start;
  };
  const auto test_at = [&](const Linearization& l, const std::vector<double>& effect_values) {
    Eigen::MatrixXd E(l.J.rows(), static_cast<Eigen::Index>(w.identified.size()));
    for (std::size_t j = 0; j < w.identified.size(); ++j) {
      E.col(static_cast<Eigen::Index>(j)) = l.J.col(static_cast<Eigen::Index>(Pc + w.identified[j]));
    }
    const Projection pr = project(Q, E, lin.r);
    Point pt;
    pt.start = effect_values;
    for (std::size_t j = 0; j < w.identified.size(); ++j) {
      const auto& ps = e.spec.parameters[w.identified[j]];
      pt.start[w.identified[j]] = clip(effect_values[w.identified[j]] + pr.step(static_cast<Eigen::Index>(j)), ps.lower, ps.upper);
    }
    pt.lm = pr.lm_times_sigma2 / sigma2;
    if (w.identified.size() == 1) {
      const auto& ps = e.spec.parameters[w.identified[0]];
      const double step = pr.step(0);
      const bool at_lower = ps.default_initial <= ps.lower, at_upper = ps.default_initial >= ps.upper;
      if ((at_lower && step <= 0.0) || (at_upper && step >= 0.0)) {
        pt.lm = 0.0;
        pt.p = 1.0;
      } else {
        pt.p = (at_lower || at_upper) ? 0.5 * chi2_tail(pt.lm, 1.0) : chi2_tail(pt.lm, 1.0);
      }
    } else {
      pt.p = chi2_tail(pt.lm, static_cast<double>(w.identified.size()));
    }
    return pt;
  };

  w.test.dof = w.identified.size();
  if (nuisance.empty()) {
    const Point pt = test_at(lin, null);
    w.test.method = "score";
    w.test.statistic = pt.lm;
    w.test.p_value = pt.p;
    w.test.start = pt.start;
    w.starts.push_back(pt.start);
    return w;
  }

  // Sup-score over a grid of the nuisance parameters (the identified ones stay at their null). Only
  // the candidate's own term depends on its parameters, so the identified columns come from its rows
  // alone, one column at a time with forward-mode Jets seeded on that parameter (models::ColumnJet);
  // for an additive effect from its change alone (models::EffectRows::change: the base model's
  // residual, constant in the effect's parameters, adds nothing to the columns and is not evaluated).
  const std::unique_ptr<models::EffectRows> effect_rows = e.make_rows(ds_.data);
  const std::vector<double> theta_c = cur.fit.values();
  std::vector<models::ColumnJet> base_jets(base_.num_parameters());
  for (std::size_t k = 0; k < base_jets.size(); ++k) base_jets[k] = models::ColumnJet(theta_c[k]);
  std::vector<models::ColumnJet> effect_jets(q), out(n_);
  // The innovations filter is linear in the residual and, at the current fit, does not depend on the
  // effect's parameters: the effect columns are the filtered columns of the effect's own rows (under
  // ambient forcing the filter at the current zeta, omega and lambda, its gains computed once).
  std::optional<core::AmbientLinearFilter> ambient_filter;
  if (ds_.noise.ambient()) {
    const auto [zi, oi] = core::oscillator_indices(cur.model);
    assert(zi >= 0 && oi >= 0 && "ambient forcing on a model without zeta and omega");
    try {
      ambient_filter.emplace(ds_.data.variable(base_.spec.inputs.front().name), theta_c[static_cast<std::size_t>(zi)],
                             theta_c[static_cast<std::size_t>(oi)], ds_.noise.lambda);
    } catch (const std::invalid_argument&) {
      // the current fit's filter breaks down: no finite score anywhere (handled as a fallback below)
    }
  }
  const auto columns_at = [&](const std::vector<double>& values, Linearization& l) {
    l.J.setZero(static_cast<Eigen::Index>(n_), static_cast<Eigen::Index>(Pc + q));
    l.finite = true;
    for (std::size_t j = 0; j < w.identified.size() && l.finite; ++j) {
      for (std::size_t k = 0; k < q; ++k) effect_jets[k] = models::ColumnJet(values[k]);
      effect_jets[w.identified[j]].v[0] = 1.0;
      l.finite = effect_rows->has_change() ? effect_rows->change(base_jets.data(), effect_jets.data(), out.data())
                                           : effect_rows->evaluate(base_jets.data(), effect_jets.data(), out.data());
      for (std::size_t i = 0; i < n_ && l.finite; ++i) {
        l.J(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(Pc + w.identified[j])) = out[i].v[0];
      }
    }
    if (l.finite && ds_.noise.ambient() && !ambient_filter) l.finite = false;
    if (l.finite && !ds_.noise.white()) {  // the columns of the innovations, as linearize gives them
      const auto& t = ds_.data.variable(base_.spec.inputs.front().name);
      std::vector<double> column(n_);
      for (std::size_t j = 0; j < w.identified.size(); ++j) {
        const auto c = static_cast<Eigen::Index>(Pc + w.identified[j]);
        for (std::size_t i = 0; i < n_; ++i) column[i] = l.J(static_cast<Eigen::Index>(i), c);
        if (ambient_filter) {
          ambient_filter->apply(column);
        } else {
          core::apply_innovations_filter(ds_.noise, t, column);
        }
        for (std::size_t i = 0; i < n_; ++i) l.J(static_cast<Eigen::Index>(i), c) = column[i];
      }
    }
    l.finite = l.finite && l.J.allFinite();
  };
  const std::size_t g = std::max<std::size_t>(2, o_.score_grid_points);
  std::size_t total = 1;
  for (std::size_t i = 0; i < nuisance.size(); ++i) total *= g;
  std::vector<std::pair<Point, std::vector<std::size_t>>> points;
  points.reserve(total);
  std::vector<std::size_t> index(nuisance.size(), 0);
  for (std::size_t flat = 0; flat < total; ++flat) {
    std::size_t rest = flat;
    std::vector<double> values = null;
    for (std::size_t a = 0; a < nuisance.size(); ++a) {
      index[a] = rest % g;
      rest /= g;
      const auto& ps = e.spec.parameters[nuisance[a]];
      values[nuisance[a]] = ps.lower + (ps.upper - ps.lower) * static_cast<double>(index[a]) / static_cast<double>(g - 1);
    }
    Linearization l;
    columns_at(values, l);
    if (!l.finite) continue;
    points.emplace_back(test_at(l, values), index);
  }
  std::stable_sort(points.begin(), points.end(), [](const auto& a, const auto& b) { return a.first.lm > b.first.lm; });
  w.grid_size = total;
  std::string names;
  for (std::size_t k : nuisance) names += (names.empty() ? "" : ", ") + e.spec.parameters[k].name;
  w.test.method = "sup-score over a " + std::to_string(total) + "-point grid of " + names;
  if (points.empty()) {
    w.fallback = true;
    w.test.method = "fallback: fitted (the score is undefined on the whole grid)";
    w.starts = fallback_starts(e);
    return w;
  }
  w.test.statistic = points.front().first.lm;
  w.test.p_value = std::min(1.0, points.front().first.p * static_cast<double>(total));
  w.test.start = points.front().first.start;
  // Distinct starts for the global stage: skip grid points next to one already chosen.
  std::vector<std::vector<std::size_t>> chosen;
  for (const auto& [pt, idx] : points) {
    if (w.starts.size() >= std::max<std::size_t>(1, o_.global_starts)) break;
    bool near = false;
    for (const auto& c : chosen) {
      bool all_close = true;
      for (std::size_t a = 0; a < idx.size(); ++a) {
        const std::size_t d = idx[a] > c[a] ? idx[a] - c[a] : c[a] - idx[a];
        all_close = all_close && d <= 1;
      }
      near = near || all_close;
    }
    if (near) continue;
    chosen.push_back(idx);
    w.starts.push_back(pt.start);
  }
  return w;
}

void Refiner::evaluate(const Current& cur, const Effect& e, const ScoreWork& work, std::size_t m, Candidate& c,
                       core::ParameterTable& fitted_table) const {
  std::vector<const Effect*> effects = cur.effects;
  effects.push_back(&e);
  const Model ext = models::compose(base_, effects);
  const core::ParameterTable extended = extend_table(cur.table, {&e}, ds_.data);
  const std::size_t Pc = cur.table.size();

  // Local fits from each start (one for ordinary effects; the global stage's starts for multimodal ones).
  std::optional<core::FitResult> best;
  core::ParameterTable best_table;
  // Also from the null itself (the current fit): a fit can then end no worse than the current model,
  // even where the one-step estimate lands in another basin.
  std::vector<std::vector<double>> starts(work.starts.begin(),
                                          work.starts.begin() + ((e.spec.multimodal || work.fallback) ? work.starts.size() : 1));
  if (!work.fallback && starts.front() != e.null_values()) starts.push_back(e.null_values());
  for (std::size_t s = 0; s < starts.size(); ++s) {
    core::ParameterTable t = extended;
    for (std::size_t k = 0; k < e.num_parameters(); ++k) {
      t[Pc + k].initial = t[Pc + k].value = clip(starts[s][k], t[Pc + k].lower, t[Pc + k].upper);
      t[Pc + k].initial_source = starts[s] == e.null_values() ? "null"
                                 : work.fallback                 ? "example"
                                 : e.spec.multimodal             ? "global"
                                                                 : "score";
    }
    core::FitResult f = core::fit(ext, ds_, t, o_.fit);
    const bool better = !best || (f.converged() && !best->converged()) ||
                        (f.converged() == best->converged() && f.metrics.chi2 < best->metrics.chi2);
    if (better) {
      best = std::move(f);
      best_table = t;
    }
  }
  c.fitted = true;
  c.fit = *best;
  const core::FitResult& f = *best;
  for (std::size_t k = 0; k < e.num_parameters(); ++k) c.parameters.push_back(f.parameters[Pc + k].parameter.value);
  c.rmse = f.metrics.rmse;
  fitted_table = table_at(best_table, f.values());

  const auto& fc = cur.fit.metrics;
  const double lr = deviance_drop(fc, f.metrics);
  const std::size_t dof = std::max<std::size_t>(1, work.identified.empty() ? e.num_parameters() : work.identified.size());
  // χ²(dof) tail, halved for a one-sided single parameter, times the grid size of a sup-score.
  const auto lr_p_value = [&](double statistic) {
    double pv = chi2_tail(statistic, static_cast<double>(dof));
    if (dof == 1 && !work.identified.empty()) {
      const auto& ps = e.spec.parameters[work.identified[0]];
      if (ps.default_initial <= ps.lower || ps.default_initial >= ps.upper) pv *= 0.5;
    }
    return std::min(1.0, pv * static_cast<double>(work.grid_size));
  };
  const double p = lr_p_value(lr);
  c.lr_statistic = lr;
  c.lr_p_value = p;
  c.delta_aicc = f.metrics.aicc - fc.aicc;
  c.delta_bic = f.metrics.bic - fc.bic;
  if (work.fallback) {
    c.score.statistic = lr;
    c.score.p_value = p;
    c.score.dof = dof;
  }

  const double level = o_.alpha / static_cast<double>(std::max<std::size_t>(1, m));
  std::vector<std::string> failed;
  if (!f.converged()) failed.push_back("its fit did not converge (" + std::string(core::to_string(f.status)) + ")");
  if (!(p < level)) failed.push_back("LR p = " + fmt(p) + " >= " + fmt(level) + " (not significant after Bonferroni over " + std::to_string(m) + ")");
  if (!(*c.delta_aicc < 0)) failed.push_back("AICc does not fall (" + fmt(*c.delta_aicc, 4) + ")");
  if (!(*c.delta_bic < 0)) failed.push_back("BIC does not fall (" + fmt(*c.delta_bic, 4) + ")");
  if (failed.empty()) {
    // A better optimum of the current model (refine.h): the current model alone, refitted from this
    // fit's values of its parameters. The LR test is repeated against it when it lowers the cost.
    const std::vector<double> values = f.values();
    core::FitResult g = core::fit(cur.model, ds_, table_at(cur.table, std::vector<double>(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(Pc))), o_.fit);
    const double gain = deviance_drop(fc, g.metrics);
    if (g.converged() && gain > kBetterOptimumGain) {
      const double lr_g = deviance_drop(g.metrics, f.metrics);
      const double p_g = lr_p_value(std::max(0.0, lr_g));
      if (!(p_g < level)) {
        failed.push_back("the current model alone, refitted from this fit's values, lowers its own -2 ln L by " + fmt(gain, 4) +
                         " (a better optimum of the current model), and against that LR p = " + fmt(p_g) + " >= " + fmt(level));
      }
      c.current_refit = std::move(g);
    }
  }
  if (failed.empty()) {
    // The attribution guards (refine.h): a fit that needs a bound, leaves the data's range, or is
    // larger than the physics allows is not the explanation, however well it fits.
    const std::vector<double> values = f.values();
    const auto guard = [&](const std::string& why) {
      if (c.guard.empty()) c.guard = why;
      failed.push_back("guard: " + why);
    };
    for (std::size_t k = 0; k < f.parameters.size(); ++k) {
      const auto& est = f.parameters[k];
      if (est.parameter.fixed || !est.at_bound || ext.spec.parameters[k].periodic) continue;
      guard(est.parameter.name + " ends at its bound (" + with_unit(est.parameter.value, est.parameter.unit) + ")");
    }
    const auto& y = ds_.data.variable(base_.spec.output.name);
    if (!y.empty()) {
      const auto [lo, hi] = std::minmax_element(y.begin(), y.end());
      for (std::size_t k = 0; k < base_.spec.parameters.size(); ++k) {
        if (!base_.spec.parameters[k].output_level) continue;
        if (values[k] < *lo || values[k] > *hi) {
          guard(base_.spec.parameters[k].name + " moves outside the range of the data (" + fmt(values[k], 4) + " not in [" +
                fmt(*lo, 4) + ", " + fmt(*hi, 4) + "] " + cur.fit.output_unit + ")");
        }
      }
    }
    if (e.implausible) {
      const std::vector<double> base_values(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(base_.num_parameters()));
      const std::string why = e.implausible(base_values, c.parameters, ds_.data);
      if (!why.empty()) guard(why);
    }
  }

  if (failed.empty()) {
    // Held-out error and the share of the excess: only for candidates that passed the cheaper tests.
    c.heldout_rmse = heldout_rmse(ext, ds_, fitted_table, o_.folds, o_.fit);
    c.heldout_rmse_current = cur.heldout;
    if (!(*c.heldout_rmse < cur.heldout)) {
      failed.push_back("held-out rmse does not fall (" + fmt(*c.heldout_rmse, 4) + " vs " + fmt(cur.heldout, 4) + " " +
                       cur.fit.output_unit + ")");
    }
    // Sums of squares in the units of noise_variance: χ² with per-row sigmas, the SSR otherwise.
    const double ssr_current = ds_.row_sigma.empty() ? fc.ssr : fc.chi2;
    const double ssr_candidate = ds_.row_sigma.empty() ? f.metrics.ssr : f.metrics.chi2;
    const double excess = ds_.noise.white()
                              ? ssr_current - static_cast<double>(n_ - cur.table.num_free()) * noise_variance(cur)
                              : kNaN;
    c.explained_fraction = excess > 0 ? (ssr_current - ssr_candidate) / excess : kNaN;
    if (!ds_.noise.white()) {
      // Under a coloured noise model the innovations are already at the noise level: the effect has
      // been compared with the noise model directly (LR, AICc, BIC, held-out innovations, the noise
      // coefficients refitted with it), and there is no excess to share out.
    } else if (!(excess > 0)) {
      failed.push_back("the current residual shows no excess over the noise level to explain");
    } else if (!(*c.explained_fraction >= o_.min_explained)) {
      failed.push_back("it explains only " + fmt(100 * *c.explained_fraction, 2) + "% of the excess residual (needs " +
                       fmt(100 * o_.min_explained, 2) + "%): a partial surrogate, not the explanation");
    }
  }
  c.accepted = failed.empty();
  if (c.accepted) {
    c.reason = "accepted: LR p = " + fmt(p) + " < " + fmt(level) + ", AICc " + fmt(*c.delta_aicc, 4) + ", BIC " +
               fmt(*c.delta_bic, 4) + ", held-out rmse " + fmt(*c.heldout_rmse, 4) + " < " + fmt(cur.heldout, 4) + " " +
               cur.fit.output_unit +
               (ds_.noise.white() ? ", explains " + fmt(100 * *c.explained_fraction, 3) + "% of the excess"
                                  : " (innovations under " + noise_phrase() + ", its coefficients refitted)");
  } else {
    c.reason = "rejected: ";
    for (std::size_t k = 0; k < failed.size(); ++k) c.reason += (k ? "; " : "") + failed[k];
  }
}

void Refiner::noise_candidate(const Current& cur, std::size_t round, core::NoiseKind kind, Candidate& c,
                              core::Dataset& adopted) const {
  const std::size_t max_order = o_.max_noise_order;
  const bool ambient = kind == core::NoiseKind::kAmbientForcing;
  c.round = round;
  c.noise_model = true;
  c.score.method = ambient ? "noise model: ambient forcing (Kalman-filter innovations), intensity fitted with the model"
                           : "noise model: AR order by BIC over 1.." + std::to_string(max_order) +
                                 ", coefficients fitted with the model (prediction error)";
  core::Dataset trial = ds_;
  trial.noise.kind = kind;
  trial.noise.choose_order_up_to = ambient ? 0 : max_order;
  trial.noise.source = "refine";
  if (trial.output_sigma) trial.card_sigma = trial.output_sigma;
  trial.output_sigma.reset();
  say("round " + std::to_string(round) + ": noise model: " +
      (ambient ? std::string("ambient forcing") : "AR(1.." + std::to_string(max_order) + ")") + " against white");
  // Ambient forcing starts from lambda = 1 (the forced variance a quarter of the measurement noise's
  // over zeta); AR from the least-squares fit of the residual (core::fit).
  trial.noise.lambda = 1.0;
  core::FitResult f = core::fit(cur.model, trial, cur.table, o_.fit);
  c.effect = "noise " + (f.noise ? f.noise->model.name() : ambient ? std::string("ambient forcing") : std::string("AR"));
  c.fitted = true;
  const auto& w = cur.fit.metrics;
  const double n = static_cast<double>(n_);
  // Both likelihoods with the variance estimated (−2 ln L = n ln(SSR/n) + const; the card's sigma is
  // the marginal std. dev. of the noise and does not enter): the white residual's against the
  // innovations'.
  const double d_white = n * std::log(w.ssr / n), d_ar = n * std::log(f.metrics.ssr / n);
  const double q = f.noise ? static_cast<double>(f.noise->model.num_parameters()) : 1.0;
  const double k_white = static_cast<double>(w.k), k_ar = k_white + q;
  const auto aicc = [&](double d, double k) { return d + 2 * k + (n - k - 1 > 0 ? 2 * k * (k + 1) / (n - k - 1) : kNaN); };
  const double lr = d_white - d_ar;
  // AR: Bonferroni over the orders tried. Ambient forcing: its null lambda = 0 is on the boundary, so
  // the LR statistic follows the mixture ½χ²₀ + ½χ²₁ (Self and Liang 1987): p = ½ P(χ²₁ > LR).
  const double p = ambient ? (lr > 0 ? 0.5 * chi2_tail(lr, 1.0) : 1.0)
                           : std::min(1.0, chi2_tail(lr, q) * static_cast<double>(max_order));
  c.lr_statistic = lr;
  c.lr_p_value = p;
  c.score.statistic = lr;
  c.score.dof = static_cast<std::size_t>(q);
  c.score.p_value = p;
  c.delta_aicc = aicc(d_ar, k_ar) - aicc(d_white, k_white);
  c.delta_bic = (d_ar + k_ar * std::log(n)) - (d_white + k_white * std::log(n));
  c.rmse = f.metrics.rmse;
  std::vector<std::string> failed;
  if (!f.converged() || !f.noise) failed.push_back("its fit did not converge (" + std::string(core::to_string(f.status)) + ")");
  if (!(p < o_.alpha)) failed.push_back("LR p = " + fmt(p) + " >= " + fmt(o_.alpha));
  if (ambient && f.noise && !f.noise->coefficients.empty() && f.noise->coefficients.front().at_bound) {
    failed.push_back("its intensity ended at a bound");
  }
  if (!(*c.delta_aicc < 0)) failed.push_back("AICc does not fall (" + fmt(*c.delta_aicc, 4) + ")");
  if (!(*c.delta_bic < 0)) failed.push_back("BIC does not fall (" + fmt(*c.delta_bic, 4) + ")");
  if (!ambient && f.noise && !(f.noise->root_modulus < 1.0)) failed.push_back("the fitted AR model is not stationary");
  adopted = trial;
  if (f.noise) {
    adopted.noise = f.noise->model;
    adopted.noise.choose_order_up_to = 0;
    adopted.noise.fixed = false;
  }
  const core::ParameterTable fitted_table = table_at(cur.table, f.values());
  if (failed.empty()) {
    // One-step prediction error on held-out blocks at the model's fitted values: the residual itself
    // (white noise predicts nothing from the past) against the innovations under noise parameters
    // fitted on the other blocks only. (Refitting the model in each fold as for an effect would judge
    // the model's extrapolation into the held-out block, which a noise filter amplifies or damps.)
    const double white_error = std::sqrt(cur.fit.metrics.ssr / n);
    c.heldout_rmse = heldout_noise_error(cur.model, adopted, fitted_table, o_.folds, o_.fit);
    c.heldout_rmse_current = white_error;
    if (!(*c.heldout_rmse < white_error)) {
      failed.push_back("held-out one-step error does not fall (" + fmt(*c.heldout_rmse, 4) + " vs " + fmt(white_error, 4) +
                       " " + cur.fit.output_unit + ")");
    }
  }
  c.accepted = failed.empty();
  if (c.accepted) {
    c.reason = "accepted: LR p = " + fmt(p) + " < " + fmt(o_.alpha) +
               (ambient ? std::string(" (boundary mixture)") : " (Bonferroni over " + std::to_string(max_order) + " orders)") +
               ", AICc " + fmt(*c.delta_aicc, 4) + ", BIC " + fmt(*c.delta_bic, 4) + ", held-out one-step error " +
               fmt(*c.heldout_rmse, 4) + " < " + fmt(*c.heldout_rmse_current, 4) + " " + cur.fit.output_unit + "; innovations " +
               (f.diagnostics && f.diagnostics->white ? "white" : "still structured");
  } else {
    c.reason = "rejected: ";
    for (std::size_t k = 0; k < failed.size(); ++k) c.reason += (k ? "; " : "") + failed[k];
  }
  c.fit = std::move(f);
  say("round " + std::to_string(round) + ": " + c.effect + ": " + c.reason);
}

ErrorSummary Refiner::summary(const Current& cur) const {
  ErrorSummary s;
  const auto& m = cur.fit.metrics;
  s.rmse = m.rmse;
  s.max_abs_error = m.max_abs_error;
  s.r2 = m.r2;
  s.aicc = m.aicc;
  s.bic = m.bic;
  s.heldout_rmse = cur.heldout;
  const auto& d = cur.diagnosis;
  s.runs_p = d.runs.applicable ? d.runs.p_value : kNaN;
  s.ljung_box_p = d.ljung_box.applicable ? d.ljung_box.p_value : kNaN;
  s.spectral_peak_p = d.spectral_peak.applicable ? d.spectral_peak.p_value : kNaN;
  s.white = d.white;
  s.diagnosis = d.verdict;
  s.autocorrelation = d.autocorrelation;
  return s;
}

void Refiner::prune_effects(Current& cur, RefineResult& out, std::size_t round) {
  while (!cur.effects.empty()) {
    const std::size_t m = cur.effects.size();
    const double level = o_.alpha / static_cast<double>(m);
    // The current model without each effect in turn, refitted under the adopted noise model.
    struct Trial {
      std::size_t index = 0;
      double p = 1.0, delta_bic = 0.0;
      core::FitResult fit;
      core::ParameterTable table;
    };
    std::optional<Trial> weakest;
    std::size_t offset = base_.num_parameters();
    for (std::size_t j = 0; j < m; ++j) {
      const Effect& e = *cur.effects[j];
      const std::size_t q = e.num_parameters();
      std::vector<const Effect*> kept = cur.effects;
      kept.erase(kept.begin() + static_cast<std::ptrdiff_t>(j));
      core::ParameterTable t = cur.table;
      t.rows().erase(t.rows().begin() + static_cast<std::ptrdiff_t>(offset),
                     t.rows().begin() + static_cast<std::ptrdiff_t>(offset + q));
      offset += q;
      const Model reduced = kept.empty() ? base_ : models::compose(base_, kept);
      core::FitResult g = core::fit(reduced, ds_, t, o_.fit);
      if (!g.converged()) continue;  // no fit without it: it stays
      const auto& fc = cur.fit.metrics;
      const double lr = deviance_drop(g.metrics, fc);
      // χ²(q), halved for one parameter whose null is at its bound (as when it was added).
      double p = std::min(1.0, chi2_tail(std::max(0.0, lr), static_cast<double>(q)));
      if (q == 1 && (e.spec.parameters[0].default_initial <= e.spec.parameters[0].lower ||
                     e.spec.parameters[0].default_initial >= e.spec.parameters[0].upper)) {
        p *= 0.5;
      }
      const double delta_bic = fc.bic - g.metrics.bic;  // the BIC change of keeping it
      if (p < level && delta_bic < 0) {  // still needed
        say("kept " + e.spec.name + " under " + noise_phrase() + ": LR p = " + fmt(p) + " < " + fmt(level) +
            " against the model without it, BIC change of keeping it " + fmt(delta_bic, 4));
        continue;
      }
      if (!weakest || p > weakest->p) weakest = Trial{j, p, delta_bic, std::move(g), t};
    }
    if (!weakest) return;
    const std::string name = cur.effects[weakest->index]->spec.name;
    for (auto it = out.candidates.rbegin(); it != out.candidates.rend(); ++it) {
      if (it->effect == name && it->added && !it->removed_in_round) {
        it->removed_in_round = round;
        it->reason += "; removed in round " + std::to_string(round) + ": under " + noise_phrase() +
                      " it is no longer needed (LR p = " + fmt(weakest->p) + " against the model without it, level " +
                      fmt(level) + "; BIC change of keeping it " + fmt(weakest->delta_bic, 4) + ")";
        break;
      }
    }
    out.effects_added.erase(std::find(out.effects_added.begin(), out.effects_added.end(), name));
    std::vector<const Effect*> kept = cur.effects;
    kept.erase(kept.begin() + static_cast<std::ptrdiff_t>(weakest->index));
    const Model reduced = kept.empty() ? base_ : models::compose(base_, kept);
    const double h = heldout_rmse(reduced, ds_, table_at(weakest->table, weakest->fit.values()), o_.folds, o_.fit);
    cur = make_current(kept, weakest->table, std::move(weakest->fit), h);
    if (cur.fit.noise) ds_.noise.ar = cur.fit.noise->model.ar;
    say("removed " + name + ": under " + noise_phrase() + " it is no longer needed (LR p = " + fmt(weakest->p) + ")");
  }
}

RefineResult Refiner::run() {
  RefineResult out;
  out.model = base_.spec.name;
  out.options = o_;
  say("baseline fit of " + base_.spec.name);
  core::FitResult baseline = core::fit(base_, ds_, table_, o_.fit);
  const core::ParameterTable base_table = table_at(table_, baseline.values());
  const auto all = o_.candidates.empty() ? models::Registry::instance().effects_for(base_.spec.name) : o_.candidates;
  // The held-out error judges candidates against the current model: with none to judge, its K refits
  // are skipped (refine.h, ErrorSummary::heldout_rmse). A free-decay window computes its own.
  const bool judges_candidates = !all.empty() || noise_applicable();
  const double base_heldout = judges_candidates ? heldout_rmse(base_, ds_, base_table, o_.folds, o_.fit) : kNaN;
  Current cur = make_current({}, table_, std::move(baseline), base_heldout);
  out.baseline = cur.fit;
  out.before = summary(cur);
  say("baseline rmse " + fmt(cur.fit.metrics.rmse, 4) + " " + cur.fit.output_unit + ", residual " + cur.diagnosis.verdict);

  if (cur.fit.noise) {
    // The card's noise model: an order chosen by BIC stays that order in every later fit, and free
    // coefficients start from the baseline's.
    ds_.noise = cur.fit.noise->model;
    ds_.noise.choose_order_up_to = 0;
  }
  std::vector<std::size_t> window_rows;
  std::optional<core::FitResult> window_fit;
  check_free_decay(cur, out.free_decay, window_rows, window_fit);
  // Every step after the window's adoption works on the free decay alone.
  const auto adopt_window = [&] {
    out.free_decay.adopted = true;
    ds_ = subset(ds_, window_rows);
    n_ = ds_.size();
    const double h = heldout_rmse(base_, ds_, table_at(table_, window_fit->values()), o_.folds, o_.fit);
    cur = make_current({}, table_, std::move(*window_fit), h);
    say("window fit rmse " + fmt(cur.fit.metrics.rmse, 4) + " " + cur.fit.output_unit + ", residual " + cur.diagnosis.verdict);
  };
  if (out.free_decay.adopted) adopt_window();
  // A start the later free decay does not predict, without growth of the envelope: the effects of
  // round 1 may carry it; the window is adopted only if none is accepted.
  bool window_pending = window_fit.has_value() && !out.free_decay.adopted;
  std::size_t optimum_restarts = 0;
  if (cur.fit.converged()) {
    // The noise model competes with the effects in every round until one is adopted; it does not
    // count against max_effects.
    for (std::size_t round = 1; cur.effects.size() < o_.max_effects; ++round) {
      std::vector<const Effect*> remaining;
      for (const Effect* e : all) {
        if (std::find(cur.effects.begin(), cur.effects.end(), e) == cur.effects.end()) remaining.push_back(e);
      }
      // Noise models are tried only where the residual is not white: there is nothing for them to describe
      // otherwise (and the omnibus tests that found it white are the same on the innovations).
      const bool try_noise = noise_applicable() && !cur.diagnosis.white;
      if (remaining.empty() && !try_noise) break;
      const std::size_t m = remaining.size();
      std::vector<std::pair<Candidate, ScoreWork>> round_candidates;
      for (const Effect* e : remaining) {
        Candidate c;
        c.effect = e->spec.name;
        c.round = round;
        ScoreWork w = score(cur, *e);
        c.score = w.test;
        say("round " + std::to_string(round) + ": " + e->spec.name + ": " + w.test.method +
            (w.fallback ? "" : ", statistic " + fmt(w.test.statistic, 4) + ", p " + fmt(w.test.p_value)));
        round_candidates.emplace_back(std::move(c), std::move(w));
      }
      // Rank: fallbacks (no score) first, then by p-value, then by statistic.
      std::stable_sort(round_candidates.begin(), round_candidates.end(), [](const auto& a, const auto& b) {
        if (a.second.fallback != b.second.fallback) return a.second.fallback;
        if (a.first.score.p_value != b.first.score.p_value) return a.first.score.p_value < b.first.score.p_value;
        return a.first.score.statistic > b.first.score.statistic;
      });
      std::size_t fitted = 0;
      std::optional<std::size_t> chosen;
      std::vector<core::ParameterTable> tables(round_candidates.size());
      for (std::size_t i = 0; i < round_candidates.size(); ++i) {
        auto& [c, w] = round_candidates[i];
        const Effect* e = find(all, c.effect);
        const bool screened = w.fallback || c.score.p_value < o_.screen_alpha;
        if (!screened) {
          c.reason = "not fitted: score p = " + fmt(c.score.p_value) + " >= " + fmt(o_.screen_alpha) + " (nothing for it to explain)";
          continue;
        }
        if (!w.fallback && fitted >= o_.max_fitted) {
          c.reason = "not fitted: ranked below the " + std::to_string(o_.max_fitted) + " candidates fitted in this round";
          continue;
        }
        if (!w.fallback) ++fitted;
        say("round " + std::to_string(round) + ": fitting " + c.effect +
            (e->spec.multimodal ? " (global stage: " + std::to_string(w.starts.size()) + " starts)" : ""));
        evaluate(cur, *e, w, m, c, tables[i]);
        say("round " + std::to_string(round) + ": " + c.effect + ": " + c.reason);
        if (c.accepted && (!chosen || *c.delta_bic < *round_candidates[*chosen].first.delta_bic)) chosen = i;
      }
      // A better optimum of the current model (refine.h): the round is run again from the lowest.
      const Candidate* refit_from = nullptr;
      for (const auto& rc : round_candidates) {
        const Candidate& c = rc.first;
        if (c.current_refit && (!refit_from || c.current_refit->metrics.chi2 < refit_from->current_refit->metrics.chi2)) {
          refit_from = &c;
        }
      }
      if (refit_from && optimum_restarts < kMaxOptimumRestarts) {
        ++optimum_restarts;
        core::FitResult better = *refit_from->current_refit;
        const std::string from = refit_from->effect;
        for (auto& rc : round_candidates) {
          rc.first.reason += "; the round is run again from a better optimum of the current model (found from " + from + "'s fit)";
          out.candidates.push_back(rc.first);
        }
        const double h = heldout_rmse(cur.model, ds_, table_at(cur.table, better.values()), o_.folds, o_.fit);
        cur = make_current(cur.effects, cur.table, std::move(better), h);
        if (cur.fit.noise) ds_.noise.ar = cur.fit.noise->model.ar;
        say("a better optimum of the current model, found from " + from + "'s fit: rmse " + fmt(cur.fit.metrics.rmse, 4) + " " +
            cur.fit.output_unit + ", residual " + cur.diagnosis.verdict + "; the round is run again");
        const bool noise_added = std::any_of(out.candidates.begin(), out.candidates.end(),
                                             [](const Candidate& c) { return c.noise_model && c.added; });
        if (cur.effects.empty() && !out.free_decay.adopted && !noise_added) {
          out.baseline = cur.fit;  // still the base model on every row: its better fit is the baseline
          out.before = summary(cur);
        }
        continue;
      }
      if (window_pending) {
        window_pending = false;
        // An effect that fits the whole record better than dropping the start does (lower BIC, no
        // guard against it) also speaks against a start, even when it is not accepted.
        const Candidate* better = nullptr;
        for (const auto& rc : round_candidates) {
          const Candidate& c = rc.first;
          if (c.fitted && c.fit && c.fit->converged() && c.guard.empty() && c.delta_bic &&
              *c.delta_bic < out.free_decay.window_delta_bic && (!better || *c.delta_bic < *better->delta_bic)) {
            better = &c;
          }
        }
        if (chosen) {
          out.free_decay.reason += ". Not adopted: " + round_candidates[*chosen].first.effect +
                                   " carries the start on the whole record";
        } else if (better) {
          out.free_decay.reason += ". Not adopted: " + better->effect + " fits the whole record better than dropping the start (BIC " +
                                   fmt(*better->delta_bic, 4) + " against " + fmt(out.free_decay.window_delta_bic, 4) +
                                   " for the window, one parameter per excluded row), though it is not accepted";
        } else {
          // No effect carries the start: the record is fitted from the free decay on, and the round
          // is run again there (a noise model, being stationary, must not absorb a start).
          for (auto& rc : round_candidates) {
            rc.first.reason += "; the round is run again on the free decay from t = " + fmt(out.free_decay.start_s, 4) + " s";
            out.candidates.push_back(rc.first);
          }
          out.free_decay.reason += ". Adopted: no effect carries the start";
          say("free-decay check: adopted, no effect carries the start");
          adopt_window();
          continue;
        }
      }
      // The noise models' candidates (AR; ambient forcing for an oscillator): the better accepted one is
      // adopted instead of the best effect when its BIC falls further.
      Candidate noise;
      core::Dataset noise_dataset;
      std::vector<Candidate> other_noise;
      if (try_noise) {
        noise_candidate(cur, round, core::NoiseKind::kAutoregressive, noise, noise_dataset);
        const auto [zi, oi] = core::oscillator_indices(cur.model);
        if (zi >= 0 && oi >= 0) {
          Candidate amb;
          core::Dataset amb_dataset;
          noise_candidate(cur, round, core::NoiseKind::kAmbientForcing, amb, amb_dataset);
          const bool better = amb.accepted && (!noise.accepted || *amb.delta_bic < *noise.delta_bic);
          if (better) {
            std::swap(noise, amb);
            std::swap(noise_dataset, amb_dataset);
          }
          if (amb.accepted && noise.accepted) amb.reason += "; but " + noise.effect + " lowers the BIC further";
          other_noise.push_back(std::move(amb));
        }
      }
      if (try_noise && noise.accepted && (!chosen || *noise.delta_bic < *round_candidates[*chosen].first.delta_bic)) {
        noise.added = true;
        if (chosen) {
          noise.reason += "; preferred to " + round_candidates[*chosen].first.effect + " (BIC " +
                          fmt(*round_candidates[*chosen].first.delta_bic, 4) + ")";
          round_candidates[*chosen].first.reason += "; but the " + noise.effect.substr(6) +
                                                    " noise model lowers the BIC further (" + fmt(*noise.delta_bic, 4) +
                                                    "): tried again under it in the next round";
        }
        for (auto& rc : round_candidates) out.candidates.push_back(rc.first);
        ds_ = noise_dataset;
        {
          // Later effects are judged against the held-out innovations of the current model refitted
          // in each fold under the adopted noise model, as theirs will be.
          const double h = heldout_rmse(cur.model, ds_, table_at(cur.table, noise.fit->values()), o_.folds, o_.fit);
          cur = make_current(cur.effects, cur.table, *noise.fit, h);
        }
        out.candidates.push_back(std::move(noise));
        for (auto& o : other_noise) out.candidates.push_back(std::move(o));
        say("adopted " + noise_phrase() + ": innovations " + cur.diagnosis.verdict);
        prune_effects(cur, out, round);
        if (cur.diagnosis.white && remaining.empty()) break;
        continue;
      }
      if (try_noise && noise.accepted && chosen) {
        noise.reason += "; but " + round_candidates[*chosen].first.effect + " lowers the BIC further";
      }
      if (chosen) {
        auto& best = round_candidates[*chosen].first;
        best.added = true;
        // Say so when another accepted effect fits nearly as well: the data cannot tell them apart.
        for (const auto& rc : round_candidates) {
          const Candidate& other = rc.first;
          if (&other == &best || !other.accepted) continue;
          const double gap = *other.delta_bic - *best.delta_bic;
          if (gap < kIndistinguishableBic) {
            best.reason += "; but " + other.effect + " fits almost as well (BIC higher by only " + fmt(gap, 2) +
                           "): the data hardly tell them apart";
            ambiguous_.push_back(best.effect + " or " + other.effect);
          }
        }
      }
      for (auto& rc : round_candidates) out.candidates.push_back(rc.first);
      if (try_noise) out.candidates.push_back(std::move(noise));
      for (auto& o : other_noise) out.candidates.push_back(std::move(o));
      if (!chosen) break;
      const Candidate& added = round_candidates[*chosen].first;
      std::vector<const Effect*> effects = cur.effects;
      effects.push_back(find(all, added.effect));
      cur = make_current(effects, tables[*chosen], *added.fit, *added.heldout_rmse);
      if (cur.fit.noise) ds_.noise.ar = cur.fit.noise->model.ar;  // later tests whiten with the current coefficients
      out.effects_added.push_back(added.effect);
      say("added " + added.effect + ": rmse " + fmt(cur.fit.metrics.rmse, 4) + " " + cur.fit.output_unit + ", residual " +
          cur.diagnosis.verdict);
      if (cur.diagnosis.white) break;
    }
  }
  out.final_fit = cur.fit;
  out.final_model = cur.model;
  out.noise = ds_.noise;
  out.noise_level = noise_level_source();
  const bool noise_adopted = std::any_of(out.candidates.begin(), out.candidates.end(),
                                         [](const Candidate& c) { return c.noise_model && c.added; });
  out.after = summary(cur);

  for (std::size_t k = 0; k < base_.num_parameters(); ++k) {
    const auto& b = out.baseline.parameters[k];
    const auto& a = out.final_fit.parameters[k];
    BiasEntry entry;
    entry.name = b.parameter.name;
    entry.unit = b.parameter.unit;
    entry.before = b.parameter.value;
    entry.after = a.parameter.value;
    entry.before_low = b.ci95_low;
    entry.before_high = b.ci95_high;
    entry.after_low = a.ci95_low;
    entry.after_high = a.ci95_high;
    if (a.stderr_value && *a.stderr_value > 0) entry.shift_in_stderr = (entry.before - entry.after) / *a.stderr_value;
    out.bias.push_back(entry);
  }

  // The verdict.
  std::string tried;
  for (const auto& c : out.candidates) {
    if (c.fitted && !c.added) tried += (tried.empty() ? "" : "; ") + c.effect + " (" + c.reason + ")";
  }
  if (!out.baseline.converged()) {
    out.verdict = "unexplained";
    out.verdict_detail = "the baseline fit did not converge (" + std::string(core::to_string(out.baseline.status)) +
                         ": " + out.baseline.solver_message + "), so nothing was traced";
  } else if (out.effects_added.empty()) {
    if (out.free_decay.departs) {
      // The free-decay check located a departure of the model's own oscillation that no effect
      // carries: a stationary noise model cannot be told from the deterministic cause there.
      out.verdict = "unexplained";
      out.verdict_detail = "up to t = " + fmt(out.free_decay.departs_until_s, 4) +
                           " s the record departs from the model's own oscillation (the later free decay does not "
                           "predict it and " + fmt(100.0 * out.free_decay.oscillation_share, 3) +
                           "% of the misfit there is that oscillation with another amplitude or phase; the envelope does "
                           "not grow, so it is not a push): a frequency or damping that changes along the record, which "
                           "no candidate effect carries; " +
                           (noise_adopted ? "under " + noise_phrase() + " the innovations are " + out.after.diagnosis +
                                                ", but a stationary noise model is not the explanation of a departure "
                                                "located at the start"
                                          : std::string(ds_.noise.white() ? "the residual is " : "the innovations are ") +
                                                out.after.diagnosis) +
                           (tried.empty() ? "" : ": " + tried);
    } else if (out.after.white && noise_adopted) {
      out.verdict = "white";
      out.verdict_detail = std::string(ds_.noise.ambient() ? "the residual is the response to random ambient forcing"
                                                            : "the residual is coloured noise") +
                           ": under " + noise_phrase() + " the innovations are white (" + out.after.diagnosis +
                           ") and no candidate effect is supported" + (tried.empty() ? "" : ": " + tried);
    } else if (out.after.white) {
      out.verdict = "white";
      out.verdict_detail = (ds_.noise.white() ? std::string("the baseline residual is")
                                              : "the innovations under " + noise_phrase() + " are") +
                           " consistent with noise (" + out.after.diagnosis + ") and no candidate effect is supported" +
                           (tried.empty() ? "" : ": " + tried);
    } else {
      out.verdict = "unexplained";
      out.verdict_detail = (ds_.noise.white() ? std::string("the residual is")
                                              : "the innovations under " + noise_phrase() + " are") +
                           " " + out.after.diagnosis + "; no known effect explains it" +
                           (tried.empty() ? " (no candidate's score test is significant)" : ": " + tried);
    }
  } else {
    std::string list;
    for (const auto& e : out.effects_added) list += (list.empty() ? "" : " + ") + e;
    if (out.after.white) {
      out.verdict = "explained";
      out.verdict_detail = "adding " + list + " lowers the rmse from " + fmt(out.before.rmse, 4) + " to " +
                           fmt(out.after.rmse, 4) + " " + out.final_fit.output_unit + " and leaves " +
                           (ds_.noise.white() ? "a white residual (" : "white innovations under " + noise_phrase() + " (") +
                           out.after.diagnosis + ")";
      for (const auto& a : ambiguous_) out.verdict_detail += "; note: the data hardly distinguish " + a;
    } else {
      out.verdict = "unexplained";
      out.verdict_detail = "after adding " + list + " (rmse " + fmt(out.before.rmse, 4) + " -> " + fmt(out.after.rmse, 4) +
                           " " + out.final_fit.output_unit + ") the " +
                           (ds_.noise.white() ? "residual" : "innovations under " + noise_phrase() + "") +
                           " still " + (ds_.noise.white() ? "is " : "are ") + out.after.diagnosis +
                           "; no further known effect explains it" + (tried.empty() ? "" : ": " + tried);
    }
  }
  out.baseline_warning = baseline_warning(out.baseline);
  if (!out.baseline_warning.empty()) out.verdict_detail = out.baseline_warning + "; " + out.verdict_detail;
  if (out.free_decay.adopted) {
    out.verdict_detail = "on the free decay from t = " + fmt(out.free_decay.start_s, 4) + " s (the " +
                         std::to_string(out.free_decay.rows_excluded) +
                         " samples before it are not a free decay: " +
                         (out.free_decay.grows ? std::string("the envelope grows there")
                                               : std::string("the later free decay does not predict them and no effect carries them")) +
                         "; rmse on the window " +
                         fmt(*out.free_decay.rmse_window_before, 4) + " -> " + fmt(*out.free_decay.rmse_window_after, 4) +
                         " " + out.final_fit.output_unit + " from the whole-record fit to the window fit): " +
                         out.verdict_detail;
  }
  out.provenance = out.baseline.provenance;
  if (rank_reported_) {
    core::attach_experiments(base_, input_, out.baseline);  // the base model on every row
    core::attach_experiments(cur.model, ds_, out.final_fit);
  }
  return out;
}

}  // namespace

json RefineOptions::to_json() const {
  return {{"max_effects", max_effects},       {"alpha", alpha},
          {"screen_alpha", screen_alpha},     {"max_fitted", max_fitted},
          {"min_explained", min_explained},   {"folds", folds},
          {"score_grid_points", score_grid_points}, {"global_starts", global_starts},
          {"noise_models", noise_models},     {"max_noise_order", max_noise_order},
          {"free_decay_check", free_decay_check},
          {"candidates", [this] {
             json names = json::array();
             for (const auto* e : candidates) names.push_back(e->spec.name);
             return names;
           }()},
          {"solver", fit.to_json()}};
}

core::ParameterTable extend_table(const core::ParameterTable& base_table, const std::vector<const Effect*>& effects,
                                  const models::Observations& data) {
  core::ParameterTable t = base_table;
  for (const Effect* e : effects) {
    for (const auto& ps : e->spec.parameters) {
      core::Parameter p;
      p.name = ps.name;
      p.unit = core::resolve_unit(ps.unit, data);
      p.description = e->spec.name + ": " + ps.description;
      p.initial = p.value = ps.default_initial;
      p.lower = ps.lower;
      p.upper = ps.upper;
      p.initial_source = "null";
      t.rows().push_back(p);
    }
  }
  return t;
}

std::vector<std::size_t> cv_folds(const Model& model, const models::Observations& data, std::size_t folds) {
  const std::size_t n = data.size();
  const std::size_t K = std::min(std::max<std::size_t>(2, folds), n);
  const auto& x = data.variable(model.spec.inputs.front().name);
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  std::vector<std::size_t> fold_of(n);
  const std::size_t blocks = std::max(K, std::min(K * kCvBlocksPerFold, n / kCvMinBlockSamples));
  for (std::size_t j = 0; j < n; ++j) fold_of[order[j]] = model.spec.time_series ? ((j * blocks) / n) % K : j % K;
  return fold_of;
}

double heldout_rmse(const Model& model, const core::Dataset& ds, const core::ParameterTable& table, std::size_t folds,
                    const core::FitOptions& options) {
  const std::size_t n = ds.size();
  if (n < 2) return kNaN;
  const std::vector<std::size_t> fold_of = cv_folds(model, ds.data, folds);
  const std::size_t K = *std::max_element(fold_of.begin(), fold_of.end()) + 1;
  std::unique_ptr<ceres::CostFunction> all_rows(model.make_batch_cost(ds.data));
  std::vector<double> r(n);
  double sum = 0.0;
  const std::size_t k_free = table.num_free();
  for (std::size_t f = 0; f < K; ++f) {
    std::vector<std::size_t> train, test;
    for (std::size_t i = 0; i < n; ++i) (fold_of[i] == f ? test : train).push_back(i);
    if (train.size() <= k_free || test.empty()) return kNaN;
    core::FitOptions fold_options = options;
    fold_options.diagnose_and_derive = false;  // only the fitted values are used
    const core::FitResult fr = core::fit(model, subset(ds, train), table, fold_options);
    if (fr.status == core::FitStatus::kFailed) return kNaN;
    const std::vector<double> p = fr.values();
    const double* blocks[] = {p.data()};
    if (fr.noise) {  // the held-out innovations, under the fold's own noise coefficients
      std::unique_ptr<ceres::CostFunction> innovations(core::make_innovation_cost(model, ds.data, fr.noise->model));
      if (!innovations->Evaluate(blocks, r.data(), nullptr)) return kNaN;
    } else if (!all_rows->Evaluate(blocks, r.data(), nullptr)) {
      return kNaN;
    }
    // Prediction − observation on the held-out rows; standardised (r_i/σ_i) with per-row sigmas.
    for (std::size_t i : test) {
      const double ri = ds.row_sigma.empty() ? r[i] : r[i] / ds.row_sigma[i];
      sum += ri * ri;
    }
  }
  return std::sqrt(sum / static_cast<double>(n));
}

RefineResult refine(const Model& model, const core::Dataset& dataset, const core::ParameterTable& table,
                    const RefineOptions& options) {
  RefineOptions trial = options;
  trial.fit.rank_experiments = false;
  RefineResult r = Refiner(model, dataset, table, trial, options.fit.diagnose_and_derive && options.fit.rank_experiments).run();
  r.options = options;
  return r;
}

json FreeDecayCheck::to_json() const {
  json segs = json::array();
  for (const auto& g : segments) {
    segs.push_back({{"t_start_s", g.t_start},
                    {"t_end_s", g.t_end},
                    {"samples", g.samples},
                    {"statistic", number_or_null(g.statistic)},
                    {"dof", g.samples},
                    {"p_value", number_or_null(g.p_value)},
                    {"failed", g.failed},
                    {"fit_failed", g.fit_failed},
                    {"peak", number_or_null(g.peak)}});
  }
  json j = {{"checked", checked}, {"adopted", adopted}, {"reason", checked ? reason : skipped}};
  if (!checked) return j;
  j["segment"] = {{"value", half_period_s}, {"unit", "s"}, {"samples", segment_samples}};
  j["level"] = level;
  j["segments"] = segs;
  j["leading_failures"] = leading_failures;
  j["envelope_growth"] = number_or_null(envelope_growth);
  j["stability"] = {{"statistic", number_or_null(stability_statistic)}, {"p_value", number_or_null(stability_p)}};
  j["window_delta_bic"] = number_or_null(window_delta_bic);
  j["growth_threshold"] = number_or_null(growth_threshold);
  j["oscillation_share"] = number_or_null(oscillation_share);
  j["departs"] = departs ? json{{"until", departs_until_s}, {"unit", "s"}} : json(nullptr);
  j["start"] = {{"value", start_s}, {"unit", "s"}};
  j["excluded"] = adopted ? json{{"from", excluded_from_s}, {"to", excluded_to_s}, {"unit", "s"}, {"rows", rows_excluded}}
                          : json(nullptr);
  j["rmse_window_before"] = optional_number(rmse_window_before);
  j["rmse_window_after"] = optional_number(rmse_window_after);
  return j;
}

json RefineResult::to_json() const {
  const auto summary_json = [](const ErrorSummary& s, const std::string& unit) {
    return json{{"rmse", number_or_null(s.rmse)},
                {"max_abs_error", number_or_null(s.max_abs_error)},
                {"unit", unit},
                {"r2", number_or_null(s.r2)},
                {"aicc", number_or_null(s.aicc)},
                {"bic", number_or_null(s.bic)},
                {"heldout_rmse", number_or_null(s.heldout_rmse)},
                {"whiteness", {{"runs_p", number_or_null(s.runs_p)},
                               {"ljung_box_p", number_or_null(s.ljung_box_p)},
                               {"spectral_peak_p", number_or_null(s.spectral_peak_p)},
                               {"white", s.white},
                               {"diagnosis", s.diagnosis}}}};
  };
  json j;
  stamp_schema(j, kRefineSchema);
  j["model"] = model;
  j["final_model"] = final_model.spec.name;
  j["verdict"] = verdict;
  j["verdict_detail"] = verdict_detail;
  j["effects_added"] = effects_added;
  j["noise"] = noise.to_json();
  j["noise"]["name"] = noise.name();
  if (final_fit.noise) {
    j["noise"]["coefficients"] = final_fit.to_json()["noise"]["coefficients"];
    j["noise"]["innovation_sigma"] = {{"value", number_or_null(final_fit.noise->innovation_sigma)},
                                      {"unit", final_fit.output_unit},
                                      {"known", final_fit.noise->innovation_sigma_known}};
  }
  j["noise_level"] = noise_level;
  j["free_decay"] = free_decay.to_json();
  j["baseline_warning"] = baseline_warning.empty() ? json(nullptr) : json(baseline_warning);
  j["before"] = summary_json(before, baseline.output_unit);
  j["after"] = summary_json(after, final_fit.output_unit);
  json bias_json = json::array();
  for (const auto& b : bias) {
    const auto interval = [](const std::optional<double>& lo, const std::optional<double>& hi) {
      return lo && hi ? json{*lo, *hi} : json(nullptr);
    };
    bias_json.push_back({{"parameter", b.name},
                         {"unit", b.unit},
                         {"before", number_or_null(b.before)},
                         {"before_ci95", interval(b.before_low, b.before_high)},
                         {"after", number_or_null(b.after)},
                         {"after_ci95", interval(b.after_low, b.after_high)},
                         {"shift_in_stderr", optional_number(b.shift_in_stderr)}});
  }
  j["bias"] = bias_json;
  json cands = json::array();
  for (const auto& c : candidates) {
    json params = nullptr;
    if (c.fitted && c.fit) {
      params = json::object();
      for (std::size_t k = 0; k < c.parameters.size(); ++k) {
        const auto& est = c.fit->parameters[c.fit->parameters.size() - c.parameters.size() + k];
        json ci = nullptr;
        if (est.ci95_low && est.ci95_high) ci = {*est.ci95_low, *est.ci95_high};
        params[est.parameter.name] = {{"value", number_or_null(c.parameters[k])},
                                              {"stderr", optional_number(est.stderr_value)},
                                              {"ci95", ci},
                                              {"unit", est.parameter.unit}};
      }
    }
    cands.push_back({{"effect", c.effect},
                     {"kind", c.noise_model ? "noise_model" : "effect"},
                     {"round", c.round},
                     {"score", {{"method", c.score.method},
                                {"statistic", number_or_null(c.score.statistic)},
                                {"dof", c.score.dof},
                                {"p_value", number_or_null(c.score.p_value)}}},
                     {"fitted", c.fitted},
                     {"parameters", params},
                     {"rmse", optional_number(c.rmse)},
                     {"lr_statistic", optional_number(c.lr_statistic)},
                     {"lr_p_value", optional_number(c.lr_p_value)},
                     {"delta_aicc", optional_number(c.delta_aicc)},
                     {"delta_bic", optional_number(c.delta_bic)},
                     {"heldout_rmse", optional_number(c.heldout_rmse)},
                     {"heldout_rmse_current", optional_number(c.heldout_rmse_current)},
                     {"explained_fraction", optional_number(c.explained_fraction)},
                     {"accepted", c.accepted},
                     {"guard", c.guard.empty() ? json(nullptr) : json(c.guard)},
                     {"added", c.added},
                     {"removed_in_round", c.removed_in_round ? json(*c.removed_in_round) : json(nullptr)},
                     {"reason", c.reason}});
  }
  j["candidates"] = cands;
  j["baseline"] = baseline.to_json();
  j["final"] = final_fit.to_json();
  j["settings"] = options.to_json();
  j["provenance"] = provenance;
  return j;
}

std::string RefineResult::report() const {
  std::ostringstream o;
  const std::string& unit = baseline.output_unit;
  o << "fitbench refine: model " << model << " -> " << final_model.spec.name << "\n";
  o << "  verdict  " << verdict << ": " << verdict_detail << "\n\n";
  o << "                 before          after\n";
  const auto row = [&](const char* name, double b, double a, const std::string& u) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "  %-14s %-15s %-15s %s\n", name, fmt(b, 6).c_str(), fmt(a, 6).c_str(), u.c_str());
    o << buf;
  };
  row("rmse", before.rmse, after.rmse, unit);
  row("max |error|", before.max_abs_error, after.max_abs_error, unit);
  row("R^2", before.r2, after.r2, "");
  row("AICc", before.aicc, after.aicc, "");
  row("BIC", before.bic, after.bic, "");
  row("held-out rmse", before.heldout_rmse, after.heldout_rmse, unit);
  row("runs p", before.runs_p, after.runs_p, "");
  row("Ljung-Box p", before.ljung_box_p, after.ljung_box_p, "");
  row("spectral p", before.spectral_peak_p, after.spectral_peak_p, "");
  o << "  residual before: " << before.diagnosis << "\n  residual after:  " << after.diagnosis << "\n\n";
  o << "Free decay: " << (free_decay.checked ? free_decay.reason : "not checked: " + free_decay.skipped) << "\n\n";
  o << "Candidates (per round, best-ranked first)\n";
  for (const auto& c : candidates) {
    o << "  [" << c.round << "] " << c.effect << ": " << c.score.method;
    if (c.score.method.rfind("fallback", 0) != 0) o << ", statistic " << fmt(c.score.statistic, 4) << ", p " << fmt(c.score.p_value);
    o << "\n      " << (c.added ? (c.removed_in_round ? "ADDED (removed in round " + std::to_string(*c.removed_in_round) + "), " : std::string("ADDED, ")) : "")
      << c.reason << "\n";
  }
  o << "\nBase parameters before -> after (95% intervals)\n";
  for (const auto& b : bias) {
    const auto interval = [](const std::optional<double>& lo, const std::optional<double>& hi) {
      return lo && hi ? "[" + fmt(*lo, 6) + ", " + fmt(*hi, 6) + "]" : std::string("-");
    };
    o << "  " << b.name << ": " << fmt(b.before, 7) << " " << interval(b.before_low, b.before_high) << " -> "
      << fmt(b.after, 7) << " " << interval(b.after_low, b.after_high) << " " << b.unit;
    if (b.shift_in_stderr) o << "  (shift " << fmt(*b.shift_in_stderr, 3) << " stderr)";
    o << "\n";
  }
  return o.str();
}

}  // namespace fitbench::refine
