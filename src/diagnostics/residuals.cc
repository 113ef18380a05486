#include "fitbench/json_number.h"
#include "fitbench/diagnostics/residuals.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "residual_tests.h"

namespace fitbench::diagnostics {

using namespace detail;

namespace {

std::vector<std::size_t> input_order(const std::vector<double>& input) {
  std::vector<std::size_t> order(input.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  if (!std::is_sorted(input.begin(), input.end())) {
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return input[a] < input[b]; });
  }
  return order;
}

[[maybe_unused]] bool all_finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}


}  // namespace

ResidualDiagnostics diagnose(const std::vector<double>& residual, const std::vector<double>& input,
                             const std::vector<double>& fitted, bool time_series, const DiagnosticsOptions& options) {
  assert(residual.size() == input.size() && residual.size() == fitted.size());
  assert(all_finite(residual) && all_finite(input) && all_finite(fitted));
  assert(options.alpha > 0.0 && options.alpha < 1.0);
  assert(options.max_points >= kMinRowsCorrelation);
  const std::size_t n = residual.size();
  ResidualDiagnostics d;
  d.n = n;
  d.time_series = time_series;

  // Rows ordered by input; copies only when the input is not sorted already.
  const bool sorted = std::is_sorted(input.begin(), input.end());
  std::vector<double> r_sorted, t_sorted;
  if (!sorted) {
    for (std::size_t i : input_order(input)) {
      r_sorted.push_back(residual[i]);
      t_sorted.push_back(input[i]);
    }
  }
  const std::vector<double>& r = sorted ? residual : r_sorted;
  const std::vector<double>& t = sorted ? input : t_sorted;
  const bool zero = std::all_of(r.begin(), r.end(), [](double v) { return v == 0.0; });
  const bool constant = n == 0 || constant_to_rounding(r);
  const double mean = n > 0 ? std::accumulate(r.begin(), r.end(), 0.0) / static_cast<double>(n) : 0.0;
  double ss = 0.0;
  for (double v : r) ss += (v - mean) * (v - mean);

  std::size_t h = options.max_lag > 0 ? options.max_lag : std::max<std::size_t>(1, std::min<std::size_t>(10, n / 5));
  h = std::min(h, n > 1 ? n - 1 : 1);
  if (n >= 2 && !constant && ss > 0.0) {
    d.autocorrelation = autocorrelations(r, mean, ss, std::min(std::max(h, std::size_t{20}), n - 1));
  }

  Outcome runs = runs_test(r);
  Outcome ljung_box = ljung_box_test(d.autocorrelation, n, h);
  Outcome durbin_watson = durbin_watson_test(r);
  Outcome normality = normality_test(r, mean);
  Outcome het_input = breusch_pagan_test("heteroscedasticity_input", residual, input, "input");
  Outcome het_fitted = breusch_pagan_test("heteroscedasticity_fitted", residual, fitted, "fitted value");
  Outcome spectral = time_series ? spectral_test(t, r, mean, ss, constant, options.max_points, &d.dominant_frequency_hz,
                                                 &d.dominant_power_fraction)
                                 : skip("spectral_peak", "not a time series");

  std::vector<Outcome*> structure{&runs, &ljung_box};
  if (time_series) structure.push_back(&spectral);
  for (const Outcome* o : structure) d.structure_tests += o->result.applicable ? 1 : 0;
  const double structure_level = options.alpha / static_cast<double>(std::max<std::size_t>(1, d.structure_tests));
  auto judge = [](Outcome& o, double level) {
    if (!o.result.applicable) return;
    o.result.level = level;
    o.result.rejects = o.result.p_value < level;
    if (o.result.rejects) o.result.detail += ": " + o.meaning;
  };
  for (Outcome* o : structure) judge(*o, structure_level);
  for (Outcome* o : {&durbin_watson, &normality, &het_input, &het_fitted}) judge(*o, options.alpha);

  std::string found, checked;
  for (const Outcome* o : structure) {
    if (!o->result.applicable) continue;
    if (o->result.rejects) found += (found.empty() ? "" : ", ") + o->phrase;
    const std::string label = o == &runs ? "runs" : (o == &ljung_box ? "Ljung-Box" : "spectral");
    checked += (checked.empty() ? "" : ", ") + label + " " + p_text(o->result.p_value);
  }
  d.white = found.empty();
  if (!d.white) {
    d.verdict = "structured: " + found;
  } else if (n > 0 && zero) {
    d.verdict = "white: the residual is exactly zero (a perfect fit: no test applies)";
  } else if (d.structure_tests == 0) {
    d.verdict = "white: no structure test applies (runs: " + runs.result.detail +
                "; Ljung-Box: " + ljung_box.result.detail + ")";
  } else {
    d.verdict = "white: " + checked + " (each judged at " + format("%.2g", structure_level) + ")";
  }
  std::string remarks;
  for (const Outcome* o : {&het_input, &het_fitted, &normality}) {
    if (o->result.rejects) remarks += (remarks.empty() ? "" : "; ") + o->phrase;
  }
  d.noise_remarks = remarks.empty() ? "none" : remarks;

  d.runs = runs.result;
  d.ljung_box = ljung_box.result;
  d.durbin_watson = durbin_watson.result;
  d.normality = normality.result;
  d.heteroscedasticity_input = het_input.result;
  d.heteroscedasticity_fitted = het_fitted.result;
  d.spectral_peak = spectral.result;
  return d;
}

nlohmann::json ResidualDiagnostics::to_json() const {
  nlohmann::json tests = nlohmann::json::object();
  for (const TestResult* t : {&runs, &ljung_box, &durbin_watson, &normality, &heteroscedasticity_input,
                              &heteroscedasticity_fitted, &spectral_peak}) {
    tests[t->name] = {{"statistic", number_or_null(t->statistic)}, {"p_value", number_or_null(t->p_value)},
                      {"level", number_or_null(t->level)},         {"rejects", t->rejects},
                      {"applicable", t->applicable},               {"detail", t->detail}};
  }
  nlohmann::json acf = nlohmann::json::array();
  for (double v : autocorrelation) acf.push_back(number_or_null(v));
  return {{"n", n},
          {"time_series", time_series},
          {"tests", tests},
          {"structure_tests", structure_tests},
          {"white", white},
          {"verdict", verdict},
          {"noise_remarks", noise_remarks},
          {"dominant_frequency_hz", number_or_null(dominant_frequency_hz)},
          {"dominant_power_fraction", number_or_null(dominant_power_fraction)},
          {"autocorrelation", acf}};
}

ResidualDiagnostics ResidualDiagnostics::from_json(const json_read::Field& diagnostics) {
  diagnostics.object();
  ResidualDiagnostics d;
  d.n = diagnostics["n"].count();
  d.time_series = diagnostics["time_series"].boolean();
  const json_read::Field tests = diagnostics["tests"].object();
  const std::pair<const char*, TestResult*> named[] = {
      {"runs", &d.runs},
      {"ljung_box", &d.ljung_box},
      {"durbin_watson", &d.durbin_watson},
      {"normality", &d.normality},
      {"heteroscedasticity_input", &d.heteroscedasticity_input},
      {"heteroscedasticity_fitted", &d.heteroscedasticity_fitted},
      {"spectral_peak", &d.spectral_peak}};
  for (const auto& [name, t] : named) {
    const json_read::Field test = tests[name].object();
    t->name = name;
    t->statistic = test["statistic"].number_or_nan();
    t->p_value = test["p_value"].number_or_nan();
    t->level = test["level"].number_or_nan();
    t->rejects = test["rejects"].boolean();
    t->applicable = test["applicable"].boolean();
    t->detail = test["detail"].string();
  }
  d.structure_tests = diagnostics["structure_tests"].count();
  d.white = diagnostics["white"].boolean();
  d.verdict = diagnostics["verdict"].string();
  d.noise_remarks = diagnostics["noise_remarks"].string();
  d.dominant_frequency_hz = diagnostics["dominant_frequency_hz"].number_or_nan();
  d.dominant_power_fraction = diagnostics["dominant_power_fraction"].number_or_nan();
  for (const json_read::Field& rho : diagnostics["autocorrelation"].elements()) d.autocorrelation.push_back(rho.number_or_nan());
  return d;
}

std::string ResidualDiagnostics::report() const {
  std::string out =
      "residual diagnostics: " + std::to_string(n) + " rows" + (time_series ? ", time series" : "") + "\n";
  char line[512];
  std::snprintf(line, sizeof line, "  %-26s %11s %10s %8s  %-8s %s\n", "test", "statistic", "p", "level", "result",
                "detail");
  out += line;
  for (const TestResult* t : {&runs, &ljung_box, &durbin_watson, &normality, &heteroscedasticity_input,
                              &heteroscedasticity_fitted, &spectral_peak}) {
    const std::string statistic = t->applicable ? format("%.4g", t->statistic) : "-";
    const std::string p = t->applicable ? format("%.2g", t->p_value) : "-";
    const std::string level = t->applicable ? format("%.2g", t->level) : "-";
    const char* result = !t->applicable ? "n/a" : (t->rejects ? "REJECTS" : "ok");
    std::snprintf(line, sizeof line, "  %-26s %11s %10s %8s  %-8s ", t->name.c_str(), statistic.c_str(), p.c_str(),
                  level.c_str(), result);
    out += line + t->detail + "\n";
  }
  out += "  verdict: " + verdict + "\n";
  out += "  noise:   " + noise_remarks + "\n";
  return out;
}

double difference_noise_sigma(const std::vector<double>& residual, const std::vector<double>& input) {
  assert(residual.size() == input.size());
  assert(all_finite(residual) && all_finite(input));
  const std::size_t n = residual.size();
  if (n < 3) return kNaN;
  const std::vector<std::size_t> order = input_order(input);
  double sum = 0.0;
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double x0 = input[order[i - 1]], x1 = input[order[i]], x2 = input[order[i + 1]];
    const double width = x2 - x0;
    const double a = width > 0.0 ? (x2 - x1) / width : 0.5;
    const double b = width > 0.0 ? (x1 - x0) / width : 0.5;
    const double e = a * residual[order[i - 1]] + b * residual[order[i + 1]] - residual[order[i]];
    sum += e * e / (a * a + b * b + 1.0);
  }
  return std::sqrt(sum / static_cast<double>(n - 2));
}

}  // namespace fitbench::diagnostics
