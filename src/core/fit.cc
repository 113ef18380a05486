#include "fitbench/json_number.h"
#include "fitbench/core/fit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include <ceres/ceres.h>

#include "fitbench/core/ambient.h"
#include "fitbench/core/experiment_design.h"
#include "fitbench/errors.h"
#include "fitbench/version.h"
#include "fit_white.h"

namespace fitbench::core {

std::vector<double> FitResult::values() const {
  std::vector<double> v;
  for (const auto& e : parameters) v.push_back(e.parameter.value);
  return v;
}

namespace {

using detail::fit_white;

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
  FitResult result = fit_white(w, ds, extended, options, noise.fixed ? 0 : p);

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
  FitResult result = ds.noise.white()                  ? fit_white(model, ds, table, options)
                     : ds.noise.choose_order_up_to > 0 ? fit_choosing_order(model, ds, table, options)
                                                       : fit_under_noise(model, ds, table, options);
  // The experiments that would identify what the data leave free or weak (experiment_design.h).
  if (options.diagnose_and_derive && options.rank_experiments) attach_experiments(model, ds, result);
  return result;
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
