// The profile likelihood of one parameter (rules: include/fitbench/core/profile.h).
#include "fitbench/core/profile.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "fitbench/errors.h"
#include "fitbench/json_number.h"
#include "fitbench/schema.h"

namespace fitbench::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t kMaxProfilePoints = 10000;
constexpr double kLogSpan = 10.0;           // a positive range spanning this factor gets a log grid
constexpr double kLowerCostFraction = 1e-3;  // Δ below −this·q²: a lower cost than the fit

std::string fmt(double v, int digits = 6) {
  if (!std::isfinite(v)) return std::isnan(v) ? "-" : (v > 0 ? "inf" : "-inf");
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

bool usable(const ProfilePoint& p) { return p.status != FitStatus::kFailed && std::isfinite(p.delta); }

// The grid's range and where it came from (profile.h, "Grid").
struct Range {
  double low, high;
  std::string source;
};

Range grid_range(const Parameter& p, const ParameterEstimate& e, const ProfileOptions& options) {
  const bool sign_definite = p.lower >= 0.0 || p.upper <= 0.0;
  const double v = e.parameter.value;
  if (options.low || options.high) {
    if (!options.low || !options.high || !std::isfinite(*options.low) || !std::isfinite(*options.high) ||
        !(*options.low < *options.high)) {
      throw InputError("profile.range", "must be two finite numbers LO < HI (SI), got [" + fmt(options.low.value_or(kNaN)) +
                                            ", " + fmt(options.high.value_or(kNaN)) + "]");
    }
    if (*options.low < p.lower || *options.high > p.upper) {
      throw InputError("profile.range", "[" + fmt(*options.low) + ", " + fmt(*options.high) + "] leaves the bounds of " +
                                            p.name + " [" + fmt(p.lower) + ", " + fmt(p.upper) + "]");
    }
    return {*options.low, *options.high, "range"};
  }
  if (e.identified != false && e.stderr_value && std::isfinite(*e.stderr_value) && *e.stderr_value > 0.0) {
    const double se = *e.stderr_value;
    double low = std::max(p.lower, v - kProfileStderrs * se), high = std::min(p.upper, v + kProfileStderrs * se);
    if (sign_definite && v != 0.0 && (low * high <= 0.0 || high / low >= kLogSpan)) {
      const double factor = std::exp(kProfileStderrs * se / std::abs(v));
      low = std::max(p.lower, std::min(v / factor, v * factor));
      high = std::min(p.upper, std::max(v / factor, v * factor));
    }
    return {low, high, "stderr"};
  }
  if (std::isfinite(p.lower) && std::isfinite(p.upper)) return {p.lower, p.upper, "bounds"};
  if (sign_definite && v != 0.0 && std::isfinite(v)) {
    const double factor = std::pow(10.0, kProfileDecades);
    return {std::max(p.lower, std::min(v / factor, v * factor)), std::min(p.upper, std::max(v / factor, v * factor)),
            "decades"};
  }
  throw InputError("profile.range", p.name + " has no standard error" +
                                        std::string(e.identified == false ? " worth an interval (not identified)" : "") +
                                        " and no finite bounds, so no natural range: give one (--range LO HI, SI)");
}

// The crossing of Δ = level between bracket points i (inside) and j (outside), on the parabola through
// them and `m` (profile.h, "Interval"), in the grid coordinate u.
double crossing(const std::vector<double>& u, const std::vector<ProfilePoint>& pts, std::size_t m, std::size_t i,
                std::size_t j, double level) {
  const double x0 = u[m], x1 = u[i], x2 = u[j];
  const double y0 = pts[m].delta, y1 = pts[i].delta, y2 = pts[j].delta;
  // Newton's form: y = y0 + d1 (x − x0) + d2 (x − x0)(x − x1).
  const double d01 = (y1 - y0) / (x1 - x0), d12 = (y2 - y1) / (x2 - x1);
  const double d2 = (d12 - d01) / (x2 - x0);
  const double a = d2, b = d01 - d2 * (x0 + x1), c = y0 - d01 * x0 + d2 * x0 * x1 - level;
  const double lo = std::min(x1, x2), hi = std::max(x1, x2);
  if (a != 0.0) {
    const double disc = b * b - 4.0 * a * c;
    if (disc >= 0.0) {
      const double root = std::sqrt(disc);
      const double q = -0.5 * (b + (b >= 0.0 ? root : -root));  // the stable pair of roots
      for (double r : {q / a, q != 0.0 ? c / q : kNaN}) {
        if (r >= lo && r <= hi) return r;
      }
    }
  } else if (b != 0.0) {
    const double r = -c / b;
    if (r >= lo && r <= hi) return r;
  }
  return x1 + (level - y1) * (x2 - x1) / (y2 - y1);  // linear: the parabola has no root in the bracket
}

}  // namespace

ProfileResult profile_likelihood(const models::Model& model, const Dataset& ds, const ParameterTable& table,
                                 const FitResult& fit_result, const std::string& parameter, const ProfileOptions& options,
                                 const FitOptions& fit_options) {
  ProfileResult r;
  r.model = fit_result.model;
  r.parameter = parameter;
  int k = -1;
  std::string names;
  for (std::size_t j = 0; j < table.size(); ++j) {
    r.names.push_back(table[j].name);
    names += (names.empty() ? "" : ", ") + table[j].name;
    if (table[j].name == parameter) k = static_cast<int>(j);
  }
  if (k < 0) {
    throw InputError("profile.parameter", "'" + printable(parameter) + "' is not a parameter of model " + model.spec.name +
                                              " (its parameters: " + names + ")");
  }
  const std::size_t kk = static_cast<std::size_t>(k);
  // The fit's estimates in the table's order (a fit read back from its JSON lists them by name).
  std::vector<const ParameterEstimate*> estimates;
  for (std::size_t j = 0; j < table.size(); ++j) {
    const auto it = std::find_if(fit_result.parameters.begin(), fit_result.parameters.end(),
                                 [&](const ParameterEstimate& x) { return x.parameter.name == table[j].name; });
    if (it == fit_result.parameters.end()) {
      throw InputError("profile.parameter", "the fit has no parameter " + table[j].name + " of model " + model.spec.name);
    }
    estimates.push_back(&*it);
  }
  std::vector<double> fit_values;
  for (const ParameterEstimate* x : estimates) fit_values.push_back(x->parameter.value);
  const ParameterEstimate& e = *estimates[kk];
  if (table[kk].fixed || e.parameter.fixed) {
    throw InputError("profile.parameter", parameter + " is held fixed in the fit: there is nothing to profile (free it "
                                                      "in the card to profile it)");
  }
  if (options.points < 3 || options.points > kMaxProfilePoints) {
    throw InputError("profile.points", "must be from 3 to " + std::to_string(kMaxProfilePoints) + ", got " +
                                           std::to_string(options.points));
  }
  const FitMetrics& m = fit_result.metrics;
  const double sigma2 = noise_variance(m);
  r.quantile = ci95_quantile(m.weighted, m.dof);
  if (!(sigma2 > 0.0) || !std::isfinite(sigma2) || !std::isfinite(r.quantile)) {
    throw InputError("profile", "the fit has no noise scale (no sigma in the card and no degrees of freedom left): a "
                                "profile needs one");
  }
  r.sigma_hat = std::sqrt(sigma2);
  r.threshold = r.quantile * r.quantile;
  r.unit = e.parameter.unit;
  r.estimate = e.parameter.value;
  r.stderr_value = e.stderr_value;
  r.identified = e.identified;
  if (e.stderr_value) {
    r.wald_low = r.estimate - r.quantile * *e.stderr_value;
    r.wald_high = r.estimate + r.quantile * *e.stderr_value;
  }

  // The grid, with the estimate among its points.
  const Range range = grid_range(table[kk], e, options);
  r.range_low = range.low;
  r.range_high = range.high;
  r.range_source = range.source;
  const bool log_grid = range.low > 0.0 && range.high / range.low >= kLogSpan;
  r.spacing = log_grid ? "log" : "linear";
  std::vector<double> values;
  const double n1 = static_cast<double>(options.points - 1);
  for (std::size_t i = 0; i < options.points; ++i) {
    const double t = static_cast<double>(i) / n1;
    values.push_back(i + 1 == options.points ? range.high
                     : log_grid              ? range.low * std::pow(range.high / range.low, t)
                                             : range.low + (range.high - range.low) * t);
  }
  const bool on_grid = std::any_of(values.begin(), values.end(), [&](double v) {
    return std::abs(v - r.estimate) <= 1e-12 * std::max(std::abs(v), std::abs(r.estimate));
  });
  if (!on_grid && r.estimate >= range.low && r.estimate <= range.high) values.push_back(r.estimate);
  std::sort(values.begin(), values.end());
  // The point the sweep starts at: the estimate (or the grid value nearest to it).
  std::size_t anchor = 0;
  for (std::size_t i = 1; i < values.size(); ++i) {
    if (std::abs(values[i] - r.estimate) < std::abs(values[anchor] - r.estimate)) anchor = i;
  }

  // The optimum fitted again: cost_min, and the start of the sweep.
  FitOptions quiet = fit_options;
  quiet.diagnose_and_derive = false;
  ParameterTable start = table;
  for (std::size_t j = 0; j < start.size(); ++j) {
    if (start[j].fixed) continue;
    start[j].initial = start[j].value = std::clamp(fit_values[j], start[j].lower, start[j].upper);
  }
  const FitResult reference = fit(model, ds, start, quiet);
  const bool reference_usable = reference.status != FitStatus::kFailed && std::isfinite(reference.metrics.chi2);
  r.cost_min = 0.5 * (reference_usable ? reference.metrics.chi2 : m.chi2);
  const std::vector<double> optimum = reference_usable ? reference.values() : fit_values;

  r.points.resize(values.size());
  const auto refit = [&](std::size_t i, const std::vector<double>& from) {
    ParameterTable t = table;
    for (std::size_t j = 0; j < t.size(); ++j) {
      if (!t[j].fixed) t[j].initial = t[j].value = std::clamp(from[j], t[j].lower, t[j].upper);
    }
    t[kk].fixed = true;
    t[kk].initial = t[kk].value = values[i];
    const FitResult f = fit(model, ds, t, quiet);
    ProfilePoint& p = r.points[i];
    p.value = values[i];
    p.status = f.status;
    p.cost = 0.5 * f.metrics.chi2;
    p.delta = f.status == FitStatus::kFailed ? kNaN : 2.0 * (p.cost - r.cost_min) / sigma2;
    p.parameters = f.values();
    return usable(p) ? p.parameters : from;
  };
  const std::vector<double> at_anchor = refit(anchor, optimum);
  std::vector<double> from = at_anchor;
  for (std::size_t i = anchor; i-- > 0;) from = refit(i, from);
  from = at_anchor;
  for (std::size_t i = anchor + 1; i < values.size(); ++i) from = refit(i, from);

  // The crossings, outwards from the anchor.
  std::vector<double> u(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) u[i] = log_grid ? std::log(values[i]) : values[i];
  const auto find_end = [&](int step) -> std::optional<double> {
    std::optional<std::size_t> inside, inner;
    if (usable(r.points[anchor])) inside = anchor;
    for (std::size_t i = anchor; step > 0 ? i + 1 < values.size() : i > 0;) {
      i = step > 0 ? i + 1 : i - 1;
      if (!usable(r.points[i])) continue;
      if (r.points[i].delta > r.threshold) {
        if (!inside) return std::nullopt;  // nothing usable inside to bracket with
        // The third point: inward of `inside`, else the anchor's other neighbour, else outward of i.
        std::optional<std::size_t> third = inner;
        if (!third && *inside == anchor) {
          const std::size_t other = step > 0 ? anchor - 1 : anchor + 1;
          if ((step > 0 ? anchor > 0 : anchor + 1 < values.size()) && usable(r.points[other])) third = other;
        }
        if (!third) {
          const std::size_t outer = step > 0 ? i + 1 : i - 1;
          if ((step > 0 ? i + 1 < values.size() : i > 0) && usable(r.points[outer])) third = outer;
        }
        const double x = third ? crossing(u, r.points, *third, *inside, i, r.threshold)
                               : u[*inside] + (r.threshold - r.points[*inside].delta) * (u[i] - u[*inside]) /
                                                  (r.points[i].delta - r.points[*inside].delta);
        return log_grid ? std::exp(x) : x;
      }
      inner = inside;
      inside = i;
    }
    return std::nullopt;
  };
  r.low = find_end(-1);
  r.high = find_end(+1);
  r.shape = r.low && r.high ? "closed" : r.high ? "open_left" : r.low ? "open_right" : "flat";
  double lowest = -kLowerCostFraction * r.threshold;
  for (const auto& p : r.points) {
    if (usable(p) && p.delta < lowest) {
      lowest = p.delta;
      r.lower_minimum = p.value;
    }
  }

  const std::string unit = r.unit == "1" ? "" : " " + r.unit;
  const std::string level = fmt(r.threshold, 3);
  std::ostringstream msg;
  if (r.shape == "closed") {
    msg << "95% profile interval of " << parameter << ": [" << fmt(*r.low) << ", " << fmt(*r.high) << "]" << unit;
    if (r.wald_low) msg << " (linearised: [" << fmt(*r.wald_low) << ", " << fmt(*r.wald_high) << "])";
  } else if (r.shape == "flat") {
    msg << parameter << " is not identified: the profile stays within " << level << " of its minimum over ["
        << fmt(range.low) << ", " << fmt(range.high) << "]" << unit;
  } else if (r.shape == "open_left") {
    msg << parameter << " is bounded above only: the profile stays within " << level
        << " of its minimum down to the grid's lower end " << fmt(range.low) << unit << " (open on the left); upper end "
        << fmt(*r.high) << unit;
  } else {
    msg << parameter << " is bounded below only: the profile stays within " << level
        << " of its minimum up to the grid's upper end " << fmt(range.high) << unit << " (open on the right); lower end "
        << fmt(*r.low) << unit;
  }
  if (r.lower_minimum) {
    msg << ". The profile found a lower cost than the fit at " << parameter << " = " << fmt(*r.lower_minimum) << unit
        << " (delta " << fmt(lowest, 3) << "): the fit is not the minimum along " << parameter;
  }
  r.message = msg.str();
  return r;
}

nlohmann::json ProfileResult::to_json() const {
  using nlohmann::json;
  json pts = json::array();
  for (const auto& p : points) {
    json params = json::object();
    for (std::size_t j = 0; j < names.size() && j < p.parameters.size(); ++j) params[names[j]] = number_or_null(p.parameters[j]);
    pts.push_back({{"value", number_or_null(p.value)},
                   {"status", to_string(p.status)},
                   {"cost", number_or_null(p.cost)},
                   {"delta", number_or_null(p.delta)},
                   {"parameters", params}});
  }
  json j;
  stamp_schema(j, kProfileSchema);
  j["model"] = model;
  j["parameter"] = parameter;
  j["unit"] = unit;
  j["estimate"] = number_or_null(estimate);
  j["stderr"] = optional_number(stderr_value);
  j["wald_ci95"] = wald_low && wald_high ? json{number_or_null(*wald_low), number_or_null(*wald_high)} : json(nullptr);
  j["identified"] = identified ? json(*identified) : json(nullptr);
  j["sigma_hat"] = number_or_null(sigma_hat);
  j["quantile"] = number_or_null(quantile);
  j["threshold"] = number_or_null(threshold);
  j["cost_min"] = number_or_null(cost_min);
  j["grid"] = {{"spacing", spacing}, {"source", range_source}, {"low", number_or_null(range_low)},
               {"high", number_or_null(range_high)}, {"points", points.size()}};
  j["points"] = pts;
  j["interval"] = {{"low", optional_number(low)}, {"high", optional_number(high)}, {"shape", shape}};
  j["lower_minimum"] = optional_number(lower_minimum);
  j["message"] = message;
  return j;
}

std::string ProfileResult::report() const {
  std::ostringstream o;
  o << "fitbench profile: " << parameter << " of model " << model << "\n";
  o << "  estimate " << fmt(estimate, 9) << (unit == "1" ? "" : " " + unit) << ", stderr "
    << (stderr_value ? fmt(*stderr_value, 3) : "-") << (identified == false ? " (not identified by the fit)" : "") << "\n";
  o << "  delta = 2 (cost - cost_min) / sigma_hat^2, sigma_hat " << fmt(sigma_hat, 4) << "; 95% where delta <= "
    << fmt(threshold, 4) << " (q = " << fmt(quantile, 4) << ")\n";
  o << "  grid: " << points.size() << " points, " << spacing << " over [" << fmt(range_low) << ", " << fmt(range_high)
    << "] (" << range_source << ")\n\n";
  o << "  value            delta        status\n";
  for (const auto& p : points) {
    std::string v = fmt(p.value, 9), d = fmt(p.delta, 4);
    v.resize(std::max<std::size_t>(v.size() + 1, 17), ' ');
    d.resize(std::max<std::size_t>(d.size() + 1, 13), ' ');
    o << "  " << v << d << to_string(p.status) << "\n";
  }
  o << "\n" << message << "\n";
  return o.str();
}

}  // namespace fitbench::core
