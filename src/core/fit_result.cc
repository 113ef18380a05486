// The fit result's writers: the parameter JSON (FitResult::to_json, with the status and the solver
// settings it shows) and the human report. The JSON's reader is fit_result_reader.cc.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "fitbench/json_number.h"
#include "fitbench/schema.h"
#include "fitbench/core/fit.h"

namespace fitbench::core {
namespace {

using nlohmann::json;


std::string fmt(double v, int digits = 6) {
  if (!std::isfinite(v)) return std::isnan(v) ? "-" : (v > 0 ? "inf" : "-inf");
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string pad(const std::string& s, std::size_t width) {
  return s.size() >= width ? s + " " : s + std::string(width - s.size(), ' ');
}

// The identifiability block (core/identifiability.h): `identifiability` of the fit document.
json identifiability_json(const Identifiability& a) {
  json parameters = json::object();
  for (const auto& e : a.parameters) {
    parameters[e.name] = {{"scale", e.scale},
                          {"size", number_or_null(e.size)},
                          {"half_width", optional_number(e.half_width)},
                          {"identified", e.identified}};
  }
  json combinations = json::array();
  for (const auto& c : a.combinations) {
    json coefficients = json::object();
    for (std::size_t k = 0; k < a.scaled.size() && k < c.coefficients.size(); ++k) {
      coefficients[a.scaled[k]] = number_or_null(c.coefficients[k]);
    }
    combinations.push_back({{"coefficients", coefficients},
                            {"expression", c.expression},
                            {"singular_value", number_or_null(c.singular_value)},
                            {"value", number_or_null(c.value)},
                            {"stderr", optional_number(c.stderr_value)},
                            {"half_width", optional_number(c.half_width)},
                            {"identified", c.identified}});
  }
  json singular_values = json::array();
  for (double s : a.singular_values) singular_values.push_back(number_or_null(s));
  json j = {{"rule", kIdentifiabilityRule},
            {"sigma_hat", number_or_null(a.sigma_hat)},
            {"quantile", number_or_null(a.quantile)},
            {"threshold", number_or_null(a.threshold)},
            {"weak_threshold", number_or_null(a.weak_threshold)},
            {"rank_tolerance", number_or_null(a.rank_tolerance)},
            {"numerical_rank", a.numerical_rank},
            {"scaled", a.scaled},
            {"singular_values", singular_values},
            {"parameters", parameters},
            {"combinations", combinations},
            {"identified_combinations", a.identified_combinations()},
            {"not_identified", a.not_identified},
            {"held", a.held},
            {"summary", a.summary()}};
  if (a.experiments_ranked) {
    json experiments = json::array();
    for (const auto& x : a.experiments) {
      experiments.push_back({{"name", x.name},
                             {"description", x.description},
                             {"rows", x.rows},
                             {"identifies", x.identifies},
                             {"log_det_gain", number_or_null(x.log_det_gain)},
                             {"identified_combinations_before", x.identified_combinations_before},
                             {"identified_combinations_after", x.identified_combinations_after},
                             {"identified_parameters_before", x.identified_parameters_before},
                             {"identified_parameters_after", x.identified_parameters_after},
                             {"worst_half_width_before", optional_number(x.worst_half_width_before)},
                             {"worst_half_width_after", optional_number(x.worst_half_width_after)}});
    }
    j["experiments"] = experiments;
  }
  return j;
}

}  // namespace

const char* to_string(FitStatus status) {
  switch (status) {
    case FitStatus::kConverged: return "converged";
    case FitStatus::kNotConverged: return "not_converged";
    case FitStatus::kFailed: return "failed";
  }
  return "failed";
}

json FitOptions::to_json() const {
  const std::string step = linear_solver == kLinearSolverCholesky ? "dense normal equations (Cholesky)"
                           : linear_solver == kLinearSolverQr     ? "dense QR"
                                                                  : "dense QR up to " + std::to_string(kQrMaxRows) +
                                                                        " rows, normal equations (Cholesky) above";
  return {{"method", "ceres trust region, Levenberg-Marquardt, " + step +
                         ", Jacobi scaling; restarts from the last iterate after a budget stop, a failure or a "
                         "plateau, keeping the lowest cost"},
          {"linear_solver", linear_solver},
          {"max_iterations", max_iterations},
          {"function_tolerance", function_tolerance},
          {"gradient_tolerance", gradient_tolerance},
          {"parameter_tolerance", parameter_tolerance},
          {"initial_trust_region_radius", initial_trust_region_radius},
          {"max_restarts", max_restarts}};
}

json FitResult::to_json() const {
  json j = extra.is_object() ? extra : json::object();  // its own members below replace any of the same name
  stamp_schema(j, kFitSchema);
  j["fitbench_version"] = provenance.value("fitbench_version", "");
  j["model"] = model;
  j["title"] = title;
  j["status"] = to_string(status);
  j["solver"] = {{"message", solver_message},
                 {"iterations", iterations},
                 {"residual_evaluations", residual_evaluations},
                 {"jacobian_evaluations", jacobian_evaluations},
                 {"settings", options.to_json()}};
  json params = json::object();
  for (const auto& e : parameters) {
    const auto& p = e.parameter;
    json ci = nullptr;
    if (e.ci95_low && e.ci95_high) ci = {*e.ci95_low, *e.ci95_high};
    params[p.name] = {{"value", number_or_null(p.value)},
                      {"stderr", optional_number(e.stderr_value)},
                      {"ci95", ci},
                      {"unit", p.unit},
                      {"fixed", p.fixed},
                      {"at_bound", e.at_bound},
                      {"initial", number_or_null(p.initial)},
                      {"initial_source", p.initial_source},
                      {"min", number_or_null(p.lower)},
                      {"max", number_or_null(p.upper)},
                      {"description", p.description}};
    if (e.identified) params[p.name]["identified"] = *e.identified;
  }
  j["parameters"] = params;
  if (identifiability) j["identifiability"] = identifiability_json(*identifiability);
  json cov = {{"available", covariance_available},
              {"parameters", free_names},
              {"reciprocal_condition", number_or_null(reciprocal_condition)},
              {"not_identifiable", not_identifiable},
              {"message", covariance_message}};
  if (covariance_available) {
    json c = json::array(), r = json::array();
    for (Eigen::Index a = 0; a < covariance.rows(); ++a) {
      json crow = json::array(), rrow = json::array();
      for (Eigen::Index b = 0; b < covariance.cols(); ++b) {
        crow.push_back(covariance(a, b));
        rrow.push_back(correlation(a, b));
      }
      c.push_back(crow);
      r.push_back(rrow);
    }
    cov["covariance"] = c;
    cov["correlation"] = r;
  } else {
    cov["covariance"] = nullptr;
    cov["correlation"] = nullptr;
  }
  j["covariance"] = cov;
  j["metrics"] = {{"n", metrics.n},
                  {"k", metrics.k},
                  {"dof", metrics.dof},
                  {"ssr", number_or_null(metrics.ssr)},
                  {"chi2", number_or_null(metrics.chi2)},
                  {"rmse", number_or_null(metrics.rmse)},
                  {"max_abs_error", number_or_null(metrics.max_abs_error)},
                  {"r2", number_or_null(metrics.r2)},
                  {"reduced_chi2", number_or_null(metrics.reduced_chi2)},
                  {"aic", number_or_null(metrics.aic)},
                  {"aicc", number_or_null(metrics.aicc)},
                  {"bic", number_or_null(metrics.bic)},
                  {"weighted", metrics.weighted},
                  {"output", output_variable},
                  {"unit", output_unit}};
  if (!metrics.channels.empty()) {
    json by_channel = json::array();
    for (const auto& c : metrics.channels) {
      by_channel.push_back({{"name", c.name},
                            {"unit", c.unit},
                            {"n", c.n},
                            {"rmse", number_or_null(c.rmse)},
                            {"max_abs_error", number_or_null(c.max_abs_error)}});
    }
    j["metrics"]["channels"] = by_channel;
  }
  json derived_json = json::object();
  for (const auto& d : derived) {
    derived_json[d.name] = {{"value", number_or_null(d.value)},
                            {"stderr", optional_number(d.stderr_value)},
                            {"unit", d.unit},
                            {"description", d.description}};
  }
  j["derived"] = derived_json;
  json constants_json = json::object();
  for (const auto& [name, c] : constants) constants_json[name] = {{"value", number_or_null(c.value)}, {"unit", c.unit}};
  j["constants"] = constants_json;
  if (noise) {
    json coefficients = json::object();
    for (const auto& e : noise->coefficients) {
      json ci = nullptr;
      if (e.ci95_low && e.ci95_high) ci = {*e.ci95_low, *e.ci95_high};
      coefficients[e.parameter.name] = {{"value", number_or_null(e.parameter.value)},
                                        {"stderr", optional_number(e.stderr_value)},
                                        {"ci95", ci},
                                        {"unit", "1"},
                                        {"fixed", e.parameter.fixed},
                                        {"at_bound", e.at_bound}};
    }
    const bool ambient = noise->model.ambient();
    j["noise"] = {{"model", ambient ? "ambient_forcing" : "ar"},
                  {"name", noise->model.name()},
                  {"order", noise->model.order()},
                  {"equation", ambient ? "x'' + 2 zeta omega x' + omega^2 x = w(t), E[w(t)w(t')] = q delta(t - t'), plus white "
                                         "measurement noise (sigma = innovation_sigma); lambda = q/(sigma^2 omega^3)"
                                       : "n_t = sum_j a_j n_(t-j) + e_t (n: the noise part of the residual; e: white innovations)"},
                  {"coefficients", coefficients},
                  {"fixed", noise->model.fixed},
                  {"innovation_sigma", {{"value", number_or_null(noise->innovation_sigma)},
                                        {"unit", output_unit},
                                        {"known", noise->innovation_sigma_known}}},
                  {"innovation_rmse", {{"value", number_or_null(noise->innovation_rmse)}, {"unit", output_unit}}},
                  {"card_sigma", noise->card_sigma ? json{{"value", *noise->card_sigma}, {"unit", output_unit}} : json(nullptr)},
                  {"root_modulus", number_or_null(noise->root_modulus)},
                  {"stationary", noise->root_modulus < 1.0},
                  {"source", noise->model.source}};
    if (ambient) {
      j["noise"].erase("root_modulus");
      j["noise"].erase("stationary");
      j["noise"].erase("order");
      j["noise"]["q"] = {{"value", optional_number(noise->q)},
                         {"stderr", optional_number(noise->q_stderr)},
                         {"unit", output_unit.empty() || output_unit == "1" ? std::string("1/s^3") : "(" + output_unit + ")^2/s^3"},
                         {"description", "two-sided PSD of the ambient acceleration forcing"}};
      j["noise"]["forced_variance"] = {{"value", optional_number(noise->forced_variance)},
                                       {"unit", output_unit.empty() || output_unit == "1" ? std::string("1") : "(" + output_unit + ")^2"},
                                       {"description", "stationary variance q/(4 zeta omega^3) of the forced response"}};
    }
  } else {
    j["noise"] = {{"model", "white"}, {"name", "white"}};
  }
  j["diagnostics"] = diagnostics ? diagnostics->to_json() : json(nullptr);
  j["warnings"] = warnings;
  j["provenance"] = provenance;
  return j;
}

std::string FitResult::report() const {
  std::ostringstream o;
  o << "fitbench fit: model " << model << (title.empty() ? "" : "  (" + title + ")") << "\n";
  const std::size_t channels = provenance.value("channels", std::size_t{1});
  o << "  data   " << provenance.value("dataset", "") << "  (";
  if (channels > 1) {
    o << metrics.n << " rows: " << metrics.n / channels << " of " << provenance.value("rows_in_file", 0) << " file rows x "
      << channels << " channels)\n";
  } else {
    o << metrics.n << " of " << provenance.value("rows_in_file", 0) << " rows used)\n";
  }
  o << "  card   " << provenance.value("card", "") << "\n";
  o << "  status " << to_string(status) << " after " << iterations << " iterations, " << residual_evaluations
    << " residual / " << jacobian_evaluations << " Jacobian evaluations\n";
  o << "         " << solver_message << "\n\n";

  o << "Parameters (SI)" << (covariance_available ? "" : "  [no uncertainties: see warnings]") << "\n";
  // Names wider than 8 characters (a joint fit's Gamma2_re[ipmc_000_tail1]) widen the name column.
  std::size_t name_width = 10;
  for (const auto& e : parameters) name_width = std::max(name_width, e.parameter.name.size() + 2);
  o << "  " << pad("name", name_width) << pad("value", 17) << pad("stderr", 13) << pad("95% interval", 30)
    << pad("unit", 10) << "note\n";
  for (const auto& e : parameters) {
    const auto& p = e.parameter;
    std::string interval = (e.ci95_low && e.ci95_high) ? "[" + fmt(*e.ci95_low) + ", " + fmt(*e.ci95_high) + "]"
                           : e.identified == false           ? "not identified"
                                                             : "-";
    std::string note = p.fixed ? "fixed" : (e.at_bound ? "AT BOUND" : "start " + fmt(p.initial, 4) + " (" + p.initial_source + ")");
    o << "  " << pad(p.name, name_width) << pad(fmt(p.value, 9), 17)
      << pad(e.stderr_value ? fmt(*e.stderr_value, 3) : "-", 13) << pad(interval, 30) << pad(p.unit, 10) << note
      << "\n";
  }
  if (covariance_available && free_names.size() > 1) {
    std::size_t column_width = 9;
    for (const auto& n : free_names) column_width = std::max(column_width, n.size() + 1);
    o << "\nCorrelations\n  " << pad("", name_width);
    for (const auto& n : free_names) o << pad(n, column_width);
    o << "\n";
    for (Eigen::Index a = 0; a < correlation.rows(); ++a) {
      o << "  " << pad(free_names[static_cast<std::size_t>(a)], name_width);
      for (Eigen::Index b = 0; b < correlation.cols(); ++b) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%+.3f", correlation(a, b));
        o << pad(buf, column_width);
      }
      o << "\n";
    }
  }
  if (identifiability) o << identifiability->report();
  if (!derived.empty()) {
    o << "\nDerived quantities (delta method)\n";
    std::size_t derived_width = 10;
    for (const auto& d : derived) derived_width = std::max(derived_width, d.name.size() + 2);
    for (const auto& d : derived) {
      o << "  " << pad(d.name, derived_width) << pad(fmt(d.value, 6), 15) << pad(d.stderr_value ? "± " + fmt(*d.stderr_value, 3) : "", 13)
        << pad(d.unit, 10) << d.description << "\n";
    }
  }
  o << "\nStatistics\n";
  o << "  n " << metrics.n << ", free parameters " << metrics.k << ", dof " << metrics.dof
    << (metrics.weighted ? ", weighted by the card's sigma" : ", unweighted (covariance scaled by the residual variance)")
    << "\n";
  if (output_unit.empty() && !metrics.channels.empty()) {  // the channels' units differ: no overall rmse
    o << "  R^2 " << fmt(metrics.r2, 8) << ", reduced chi^2 " << fmt(metrics.reduced_chi2) << "\n";
  } else {
    o << "  rmse " << fmt(metrics.rmse) << " " << output_unit << ", max |error| " << fmt(metrics.max_abs_error) << " "
      << output_unit << ", R^2 " << fmt(metrics.r2, 8) << ", reduced chi^2 " << fmt(metrics.reduced_chi2) << "\n";
  }
  for (const auto& c : metrics.channels) {
    o << "  channel " << c.name << ": " << c.n << " rows, rmse " << fmt(c.rmse) << " " << c.unit << ", max |error| "
      << fmt(c.max_abs_error) << " " << c.unit << "\n";
  }
  o << "  AICc " << fmt(metrics.aicc, 8) << ", BIC " << fmt(metrics.bic, 8) << "\n";
  if (noise) {
    o << "\nNoise model " << noise->model.name() << (noise->model.source.empty() ? "" : "  (" + noise->model.source + ")")
      << "\n";
    if (noise->model.ambient()) {
      o << "  x'' + 2 zeta omega x' + omega^2 x = w(t), white w of two-sided PSD q, plus white measurement noise\n"
        << "  q " << (noise->q ? fmt(*noise->q, 4) : "-") << " +- " << (noise->q_stderr ? fmt(*noise->q_stderr, 3) : "-")
        << " (" << output_unit << ")^2/s^3, forced response std. dev. "
        << (noise->forced_variance ? fmt(std::sqrt(*noise->forced_variance), 4) : "-") << " " << output_unit
        << ", measurement noise sigma " << fmt(noise->innovation_sigma, 4) << " " << output_unit << "\n";
    } else {
      o << "  n_t = sum_j a_j n_(t-j) + e_t; innovation sigma " << fmt(noise->innovation_sigma, 4) << " " << output_unit
        << (noise->innovation_sigma_known ? " (known)" : " (estimated)") << ", innovation rmse "
        << fmt(noise->innovation_rmse, 4) << " " << output_unit;
      if (noise->card_sigma) o << ", card sigma " << fmt(*noise->card_sigma, 4) << " " << output_unit << " (not a weight)";
      o << "\n  largest root modulus " << fmt(noise->root_modulus, 4)
        << (noise->root_modulus < 1.0 ? " (stationary)" : " (NOT stationary)") << "\n";
    }
    for (const auto& e : noise->coefficients) {
      const std::string interval =
          (e.ci95_low && e.ci95_high) ? "[" + fmt(*e.ci95_low, 4) + ", " + fmt(*e.ci95_high, 4) + "]" : "-";
      o << "  " << pad(e.parameter.name, 8) << pad(fmt(e.parameter.value, 6), 14)
        << pad(e.stderr_value ? fmt(*e.stderr_value, 3) : "-", 12) << pad(interval, 24) << (e.parameter.fixed ? "held" : "")
        << "\n";
    }
    o << "  the statistics above (chi^2, AICc, BIC) and the diagnostics below are of the innovations; rmse and R^2 of the residuals\n";
  }
  if (diagnostics) o << "\nResidual diagnostics" << (noise ? " (innovations)" : "") << "\n" << diagnostics->report();
  if (!warnings.empty()) {
    o << "\nWarnings\n";
    for (const auto& w : warnings) o << "  - " << w << "\n";
  }
  return o.str();
}

}  // namespace fitbench::core
