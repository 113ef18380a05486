#include "fitbench/report/refine_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include <sys/wait.h>

#include <ceres/cost_function.h>

#include "fitbench/errors.h"
#include "fitbench/models/registry.h"
#include "fitbench/report/plot.h"
#include "gnuplot_script.h"

namespace fitbench::report {
namespace {

const char* const kDash = "\xE2\x80\x93";  // U+2013 en dash: NaN or absent
constexpr std::size_t kCurvePoints = 400;
constexpr std::size_t kMaxCurvePoints = 20000;

// ---------------------------------------------------------------------------------------------
// Number formatting (Markdown and plot legends).

// "1.2e-05" -> "1.2e-5", "3e+04" -> "3e4".
std::string tidy_exponent(const std::string& s) {
  const auto e = s.find('e');
  if (e == std::string::npos) return s;
  std::string mantissa = s.substr(0, e), exponent = s.substr(e + 1);
  std::string sign;
  if (!exponent.empty() && (exponent[0] == '+' || exponent[0] == '-')) {
    if (exponent[0] == '-') sign = "-";
    exponent.erase(0, 1);
  }
  const auto nz = exponent.find_first_not_of('0');
  exponent = nz == std::string::npos ? "0" : exponent.substr(nz);
  return mantissa + "e" + sign + exponent;
}

std::string printf_number(const char* format, int digits, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, digits, v);
  return tidy_exponent(buf);
}

// Significant digits; "–" for NaN.
std::string num(double v, int digits = 4) {
  if (std::isnan(v)) return kDash;
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return printf_number("%.*g", digits, v);
}

std::string num(const std::optional<double>& v, int digits = 4) { return v ? num(*v, digits) : kDash; }

// Fixed decimals (AICc, BIC: their differences are what matter).
std::string fixed(double v, int decimals = 1, bool sign = false) {
  if (std::isnan(v)) return kDash;
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return printf_number(sign ? "%+.*f" : "%.*f", decimals, v);
}

std::string fixed(const std::optional<double>& v, int decimals = 1, bool sign = false) {
  return v ? fixed(*v, decimals, sign) : kDash;
}

// p-values: 2 significant digits, scientific below 1e-3, "< 1e-300" on underflow, never "0".
std::string pval(double p) {
  if (std::isnan(p)) return kDash;
  if (p < 1e-300) return "< 1e-300";
  if (p < 1e-3) return printf_number("%.*e", 1, p);
  return printf_number("%.*g", 2, p);
}

std::string pval(const std::optional<double>& p) { return p ? pval(*p) : kDash; }

// `value` to two significant digits of `scale` (its standard error), 6 significant digits without one.
std::string num_at(double value, std::optional<double> scale) {
  int digits = 6;
  if (scale && std::isfinite(*scale) && *scale > 0 && std::isfinite(value) && value != 0) {
    const double d = std::floor(std::log10(std::fabs(value))) - std::floor(std::log10(*scale)) + 2;
    digits = static_cast<int>(std::clamp(d, 2.0, 10.0));
  }
  return num(value, digits);
}

std::string interval(const std::optional<double>& lo, const std::optional<double>& hi, std::optional<double> scale) {
  if (!lo || !hi) return kDash;
  return "[" + num_at(*lo, scale) + ", " + num_at(*hi, scale) + "]";
}

// The interval column of a parameter: "not identified" for one the fit's identifiability analysis
// does not identify (it has no interval: core/identifiability.h).
std::string interval_of(const core::ParameterEstimate& e) {
  if (e.identified == false) return "not identified";
  return interval(e.ci95_low, e.ci95_high, e.stderr_value);
}

// Whether the fit identifies parameter `name` (true when it has no verdict).
bool identified_in(const core::FitResult& fit, const std::string& name) {
  for (const auto& e : fit.parameters) {
    if (e.parameter.name == name) return e.identified != false;
  }
  return true;
}

// About the standard error, from a 95% interval.
std::optional<double> scale_of(const std::optional<double>& lo, const std::optional<double>& hi) {
  if (!lo || !hi) return std::nullopt;
  return (*hi - *lo) / 4.0;
}

std::string percent_change(double before, double after) {
  if (!std::isfinite(before) || !std::isfinite(after) || before == 0) return kDash;
  return printf_number("%+.*f", 0, 100.0 * (after - before) / before) + "%";
}

// A Markdown table cell: no line breaks, pipes escaped.
std::string cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') {
      out += "\\|";
    } else if (c == '\n' || c == '\r') {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out.empty() ? std::string(kDash) : out;
}

std::string code(const std::string& s) { return "`" + s + "`"; }

std::string one_line(const std::string& s) {
  std::string out = s;
  std::replace(out.begin(), out.end(), '\n', ' ');
  std::replace(out.begin(), out.end(), '\r', ' ');
  return out;
}

std::string with_unit(const std::string& label, const std::string& unit) {
  return unit.empty() ? label : label + " [" + unit + "]";
}

std::string yes_no(bool b) { return b ? "yes" : "no"; }

// A parameter unit with "{y}" placeholders of the output variable replaced by its SI unit, where
// the fit left them (core::resolve_unit resolves a whole "{y}" only, not "{y}/s").
std::string display_unit(const std::string& unit, const refine::RefineResult& r) {
  const std::string& var = r.baseline.output_variable;
  const std::string& si = r.baseline.output_unit;
  if (var.empty() || si.empty()) return unit;
  const std::string placeholder = "{" + var + "}";
  std::string out = unit;
  for (auto at = out.find(placeholder); at != std::string::npos; at = out.find(placeholder, at + si.size())) {
    out.replace(at, placeholder.size(), si);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Markdown sections.

void before_after(std::ostringstream& md, const refine::RefineResult& r) {
  const auto& b = r.before;
  const auto& a = r.after;
  const std::string& unit = r.baseline.output_unit;
  std::size_t folds = r.options.folds;
  if (r.baseline.metrics.n > 0) folds = std::min(folds, r.baseline.metrics.n);
  md << "## Before / after\n\n";
  md << "| | before: " << code(r.model) << " | after: " << code(r.final_model.spec.name) << " | change |\n";
  md << "|---|---:|---:|---:|\n";
  md << "| " << with_unit("rmse", unit) << " | " << num(b.rmse) << " | " << num(a.rmse) << " | "
     << percent_change(b.rmse, a.rmse) << " |\n";
  md << "| " << with_unit("max \\|error\\|", unit) << " | " << num(b.max_abs_error) << " | " << num(a.max_abs_error)
     << " | " << percent_change(b.max_abs_error, a.max_abs_error) << " |\n";
  md << "| R\xC2\xB2 | " << fixed(b.r2, 6) << " | " << fixed(a.r2, 6) << " | |\n";
  md << "| AICc | " << fixed(b.aicc) << " | " << fixed(a.aicc) << " | " << fixed(a.aicc - b.aicc, 1, true) << " |\n";
  md << "| BIC | " << fixed(b.bic) << " | " << fixed(a.bic) << " | " << fixed(a.bic - b.bic, 1, true) << " |\n";
  md << "| " << with_unit("held-out rmse", unit) << " (" << folds << "-fold) | " << num(b.heldout_rmse) << " | "
     << num(a.heldout_rmse) << " | "
     << (std::isnan(b.heldout_rmse) && r.candidates.empty() ? "not computed: no candidate to judge"
                                                          : percent_change(b.heldout_rmse, a.heldout_rmse))
     << " |\n";
  md << "| runs test p | " << pval(b.runs_p) << " | " << pval(a.runs_p) << " | |\n";
  md << "| Ljung\xE2\x80\x93" "Box p | " << pval(b.ljung_box_p) << " | " << pval(a.ljung_box_p) << " | |\n";
  md << "| spectral peak p | " << pval(b.spectral_peak_p) << " | " << pval(a.spectral_peak_p) << " | |\n";
  md << "| residual white | " << yes_no(b.white) << " | " << yes_no(a.white) << " | |\n";
  md << "| free parameters | " << r.baseline.metrics.k << " | " << r.final_fit.metrics.k << " | |\n";
  md << "| fit status | " << core::to_string(r.baseline.status) << " | " << core::to_string(r.final_fit.status)
     << " | |\n\n";
}

const refine::Candidate* added_candidate(const refine::RefineResult& r, const std::string& effect) {
  for (const auto& c : r.candidates) {
    if (c.added && !c.removed_in_round && c.effect == effect) return &c;
  }
  return nullptr;
}

void parameter_table(std::ostringstream& md, const refine::RefineResult& r,
                     const std::vector<const core::ParameterEstimate*>& rows) {
  md << "| parameter | value | stderr | 95% interval | unit | description |\n";
  md << "|---|---:|---:|---|---|---|\n";
  for (const auto* e : rows) {
    const auto& p = e->parameter;
    std::string value = num_at(p.value, e->stderr_value);
    if (e->at_bound) value += " (at bound)";
    const std::string se = p.fixed ? std::string("fixed") : num(e->stderr_value, 2);
    md << "| " << code(p.name) << " | " << value << " | " << se << " | " << interval_of(*e)
       << " | " << cell(display_unit(p.unit, r)) << " | " << cell(p.description) << " |\n";
  }
  md << "\n";
}

void effects_added(std::ostringstream& md, const refine::RefineResult& r) {
  md << "## Effects added\n\n";
  if (r.effects_added.empty()) {
    md << "None: the final model is the base model " << code(r.model) << ".\n\n";
    return;
  }
  std::set<std::string> base_names;
  for (const auto& e : r.baseline.parameters) base_names.insert(e.parameter.name);
  std::set<std::string> claimed;
  const auto& registry = models::Registry::instance();
  for (std::size_t i = 0; i < r.effects_added.size(); ++i) {
    const std::string& name = r.effects_added[i];
    const models::Effect* effect = registry.find_effect(r.model, name);
    md << "### " << (i + 1) << ". " << code(name);
    if (effect && !effect->spec.title.empty()) md << " \xE2\x80\x94 " << one_line(effect->spec.title);
    md << "\n\n";
    if (effect) {
      if (!effect->spec.equation.empty()) md << "Equation: " << code(effect->spec.equation) << ". ";
      if (!effect->spec.physics.empty()) md << "Physics: " << one_line(effect->spec.physics) << ".";
      md << "\n\n";
    }
    if (const auto* c = added_candidate(r, name)) {
      const std::string p_text = pval(c->lr_p_value);
      md << "Added in round " << c->round << ": LR p " << (p_text.rfind("<", 0) == 0 ? "" : "= ") << p_text
         << ", \xCE\x94" "AICc = "
         << fixed(c->delta_aicc, 1, true) << ", \xCE\x94" "BIC = " << fixed(c->delta_bic, 1, true)
         << ", explains " << (c->explained_fraction ? fixed(100.0 * *c->explained_fraction, 0) + "%" : kDash)
         << " of the excess residual.\n\n";
    }
    std::vector<const core::ParameterEstimate*> rows;
    for (const auto& e : r.final_fit.parameters) {
      const std::string& p = e.parameter.name;
      if (base_names.count(p) || claimed.count(p)) continue;
      bool mine = false;
      if (effect) {
        for (const auto& ps : effect->spec.parameters) mine = mine || ps.name == p;
      }
      if (mine) {
        rows.push_back(&e);
        claimed.insert(p);
      }
    }
    if (rows.empty()) {
      md << "(its parameters are not in the final fit)\n\n";
    } else {
      parameter_table(md, r, rows);
    }
  }
  // Parameters of the final fit that neither the base model nor a known effect declares.
  std::vector<const core::ParameterEstimate*> others;
  for (const auto& e : r.final_fit.parameters) {
    if (!base_names.count(e.parameter.name) && !claimed.count(e.parameter.name)) others.push_back(&e);
  }
  if (!others.empty()) {
    md << "### Other parameters of the final model\n\n";
    parameter_table(md, r, others);
  }
}

void bias_table(std::ostringstream& md, const refine::RefineResult& r) {
  md << "## Effect on the base parameters\n\n";
  if (r.bias.empty()) {
    md << "No base parameters to compare.\n\n";
    return;
  }
  md << "Shift = (before \xE2\x88\x92 after) / stderr(after): how far the missing effect had moved each base "
        "parameter, in units of its final standard error.\n\n";
  md << "| parameter | unit | before | 95% interval before | after | 95% interval after | shift [stderr] |\n";
  md << "|---|---|---:|---|---:|---|---:|\n";
  for (const auto& b : r.bias) {
    const auto before = scale_of(b.before_low, b.before_high), after = scale_of(b.after_low, b.after_high);
    md << "| " << code(b.name) << " | " << cell(display_unit(b.unit, r)) << " | " << num_at(b.before, before) << " | "
       << (identified_in(r.baseline, b.name) ? interval(b.before_low, b.before_high, before) : "not identified") << " | "
       << num_at(b.after, after) << " | "
       << (identified_in(r.final_fit, b.name) ? interval(b.after_low, b.after_high, after) : "not identified") << " | "
       << (b.shift_in_stderr ? printf_number("%+.*g", 3, *b.shift_in_stderr) : std::string(kDash)) << " |\n";
  }
  md << "\n";
}

void candidates_table(std::ostringstream& md, const refine::RefineResult& r) {
  md << "## Candidates\n\n";
  if (r.candidates.empty()) {
    md << "No candidate effects were tried (the model " << code(r.model) << " has none).\n\n";
    return;
  }
  const std::string& unit = r.baseline.output_unit;
  md << "| round | effect | score (dof) | score p | score method | fitted | LR p | \xCE\x94" "AICc | \xCE\x94" "BIC | "
     << with_unit("held-out rmse", unit) << ": current \xE2\x86\x92 with effect | explained | outcome | reason |\n";
  md << "|---:|---|---:|---:|---|---|---:|---:|---:|---|---:|---|---|\n";
  for (const auto& c : r.candidates) {
    std::string heldout = kDash;
    if (c.heldout_rmse || c.heldout_rmse_current) {
      heldout = num(c.heldout_rmse_current) + " \xE2\x86\x92 " + num(c.heldout_rmse);
    }
    const std::string outcome = c.added ? (c.removed_in_round ? "**added**, removed in round " + std::to_string(*c.removed_in_round) : "**added**")
                                : c.accepted ? "accepted"
                                : c.fitted   ? "rejected"
                                             : "not fitted";
    md << "| " << c.round << " | " << code(c.effect) << " | " << num(c.score.statistic) << " (" << c.score.dof << ") | "
       << pval(c.score.p_value) << " | " << cell(c.score.method) << " | " << yes_no(c.fitted) << " | "
       << pval(c.lr_p_value) << " | " << fixed(c.delta_aicc, 1, true) << " | " << fixed(c.delta_bic, 1, true) << " | "
       << heldout << " | "
       << (c.explained_fraction ? fixed(100.0 * *c.explained_fraction, 0) + "%" : std::string(kDash)) << " | "
       << outcome << " | " << cell(c.reason) << " |\n";
  }
  md << "\n";
}

void diagnostics(std::ostringstream& md, const refine::RefineResult& r) {
  md << "## Residual diagnostics\n\n";
  const auto line = [](const refine::ErrorSummary& s) {
    return s.diagnosis.empty() ? std::string(kDash) : one_line(s.diagnosis);
  };
  md << "- **Before** (" << code(r.model) << "): " << line(r.before) << "\n";
  md << "- **After** (" << code(r.final_model.spec.name) << "): " << line(r.after) << "\n\n";
}

std::string image_alt(const std::string& file) {
  std::string name = file.substr(file.find_last_of('/') == std::string::npos ? 0 : file.find_last_of('/') + 1);
  const auto dot = name.find('.');
  if (dot != std::string::npos && dot > 0) name = name.substr(0, dot);
  std::string out;
  for (char c : name) {
    if (c != '[' && c != ']') out += c;
  }
  return out.empty() ? "plot" : out;
}

std::string image_target(const std::string& file) {
  const bool plain = file.find_first_of(" ()<>") == std::string::npos;
  return plain ? file : "<" + file + ">";
}

void settings(std::ostringstream& md, const refine::RefineResult& r) {
  const auto& o = r.options;
  md << "Settings: at most " << o.max_effects << " effects; acceptance level " << num(o.alpha)
     << " per round (Bonferroni over the candidates fitted); screening level " << num(o.screen_alpha)
     << "; at most " << o.max_fitted << " candidates fitted per round; an effect must explain at least "
     << fixed(100.0 * o.min_explained, 0) << "% of the excess residual; " << o.folds << "-fold cross-validation; "
     << o.score_grid_points << " grid points per nuisance parameter; " << o.global_starts
     << " global starts for multimodal effects.";
  const auto v = r.provenance.find("fitbench_version");
  if (v != r.provenance.end() && v->is_string()) md << " fitbench " << v->get<std::string>() << ".";
  md << "\n";
}

// ---------------------------------------------------------------------------------------------
// gnuplot (shared helpers: gnuplot_script.h).

using detail::quoted;
using detail::quoted_title;
using detail::run_gnuplot;
std::string data_number(double v) { return detail::number(v); }

std::string preamble(const std::string& path, int height) {
  std::ostringstream g;
  // noenhanced: model and effect names hold underscores, which enhanced text would subscript.
  g << "set terminal svg size 900," << height << " dynamic noenhanced font 'sans,12' background rgb 'white'\n";
  g << "set output " << quoted(path) << "\n";
  g << "set encoding utf8\nset grid\nset key top right\nset format y '%g'\n";
  return g.str();
}

// Predictions of `model` at every row of `grid` (whose output column holds zeros): NaN where the
// model cannot be evaluated.
std::vector<double> predictions(const models::Model& model, const models::Observations& grid,
                                const std::vector<double>& p) {
  const std::size_t n = grid.size();
  std::vector<double> out(n, std::numeric_limits<double>::quiet_NaN());
  if (p.size() != model.num_parameters() || n == 0) return out;
  std::unique_ptr<ceres::CostFunction> cost(model.make_batch_cost(grid));
  const double* blocks[] = {p.data()};
  std::vector<double> residual(n, 0.0);
  if (cost && cost->Evaluate(blocks, residual.data(), nullptr)) {
    const auto& y = grid.variable(model.spec.output.name);
    for (std::size_t i = 0; i < n; ++i) out[i] = residual[i] + y[i];
  }
  return out;
}

// x/y pairs as inline data; non-finite points break the line (blank line).
void inline_data(std::ostringstream& g, const std::vector<double>& x, const std::vector<double>& y, double dx = 0.0) {
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (std::isfinite(x[i]) && std::isfinite(y[i])) {
      g << data_number(x[i] + dx) << " " << data_number(y[i]) << "\n";
    } else {
      g << "\n";
    }
  }
  g << "e\n";
}

struct PlotContext {
  const models::Model* base = nullptr;
  std::string xname, yname, xunit, yunit, label;
};

std::string legend_rmse(const std::string& what, double rmse, const std::string& unit) {
  return what + ", rmse " + num(rmse, 3) + (unit.empty() ? "" : " " + unit);
}

void plot_fit(const core::Dataset& ds, const refine::RefineResult& r, const PlotContext& c, const std::string& path) {
  const auto& x = ds.data.variable(c.xname);
  const auto& y = ds.data.variable(c.yname);
  std::size_t points = kCurvePoints;
  if (c.base->spec.time_series) points = std::clamp<std::size_t>(2 * x.size(), kCurvePoints, kMaxCurvePoints);
  const models::Observations grid = detail::curve_grid(c.base->spec, ds.data, points);
  const auto& gx = grid.variable(c.xname);
  const bool refined = !r.effects_added.empty();

  std::ostringstream g;
  g << preamble(path, 600);
  g << "set title " << quoted_title("fitbench refine: " + r.model + " \xE2\x80\x94 " + c.label) << "\n";
  g << "set xlabel " << quoted(with_unit(c.xname, c.xunit)) << "\n";
  g << "set ylabel " << quoted(with_unit(c.yname, c.yunit)) << "\n";
  g << "plot '-' using 1:2 with points pt 7 ps 0.5 lc rgb '#1f77b4' title 'data'";
  if (refined) {
    g << ", '-' using 1:2 with lines lw 2 dt 2 lc rgb '#7f7f7f' title "
      << quoted(legend_rmse("baseline: " + r.model, r.before.rmse, c.yunit));
    g << ", '-' using 1:2 with lines lw 2 lc rgb '#d62728' title "
      << quoted(legend_rmse("final: " + r.final_model.spec.name, r.after.rmse, c.yunit)) << "\n";
  } else {
    g << ", '-' using 1:2 with lines lw 2 lc rgb '#d62728' title "
      << quoted(legend_rmse(r.model + " (no effect added)", r.before.rmse, c.yunit)) << "\n";
  }
  inline_data(g, x, y);
  inline_data(g, gx, predictions(*c.base, grid, r.baseline.values()));
  if (refined) inline_data(g, gx, predictions(r.final_model, grid, r.final_fit.values()));
  run_gnuplot(g.str(), path);
}

void plot_residuals(const core::Dataset& ds, const refine::RefineResult& r, const PlotContext& c,
                    const std::string& path) {
  const auto& x = ds.data.variable(c.xname);
  const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
  std::ostringstream g;
  g << preamble(path, 720);
  g << "set multiplot layout 2,1 title "
    << quoted_title("fitbench refine: " + r.model + " \xE2\x80\x94 " + c.label + ": prediction \xE2\x88\x92 observation")
    << "\n";
  if (*hi > *lo) g << "set xrange [" << data_number(*lo) << ":" << data_number(*hi) << "]\n";
  g << "set xlabel " << quoted(with_unit(c.xname, c.xunit)) << "\n";
  g << "set ylabel " << quoted(with_unit("residual", c.yunit)) << "\n";
  const auto panel = [&](const std::string& title, const std::vector<double>& residual, const char* colour,
                         std::optional<double> sigma, const std::string& sigma_label) {
    g << "plot ";
    if (sigma && *hi > *lo) {
      const std::string s = data_number(*sigma);
      g << "'+' using 1:(-" << s << "):(" << s << ") with filledcurves fc rgb '#e5e5e5' fs solid noborder title "
        << quoted("\xC2\xB1\xCF\x83 = " + num(*sigma, 3) + (c.yunit.empty() ? "" : " " + c.yunit) + " (" + sigma_label + ")")
        << ", ";
    }
    g << "'-' using 1:2 with points pt 7 ps 0.4 lc rgb '" << colour << "' title " << quoted(title)
      << ", 0 with lines lc rgb 'black' notitle\n";
    inline_data(g, x, residual);
  };
  const std::optional<double> card_sigma = ds.noise.white() ? ds.output_sigma : ds.card_sigma;
  panel(legend_rmse("before: " + r.model, r.before.rmse, c.yunit), r.baseline.residuals, "#7f7f7f", card_sigma, "card");
  if (r.final_fit.noise && r.final_fit.innovations.size() == x.size()) {
    // Under a noise model the tests judge the innovations: draw those, with their sigma.
    panel(legend_rmse("after: " + r.final_model.spec.name + ", innovations under " + r.final_fit.noise->model.name() + " noise",
                      r.final_fit.noise->innovation_rmse, c.yunit),
          r.final_fit.innovations, "#d62728", r.final_fit.noise->innovation_sigma, "innovations");
  } else {
    panel(legend_rmse("after: " + r.final_model.spec.name, r.after.rmse, c.yunit), r.final_fit.residuals, "#d62728",
          card_sigma, "card");
  }
  g << "unset multiplot\n";
  run_gnuplot(g.str(), path);
}

void plot_autocorrelation(const core::Dataset& ds, const refine::RefineResult& r, const PlotContext& c,
                          const std::string& path) {
  std::size_t n = r.baseline.residuals.size();
  if (n == 0) n = ds.size();
  const std::size_t lags =
      std::max<std::size_t>({r.before.autocorrelation.size(), r.after.autocorrelation.size(), 2}) - 1;
  const double band = n > 0 ? 1.96 / std::sqrt(static_cast<double>(n)) : 0.0;
  std::ostringstream g;
  g << preamble(path, 540);
  g << "set title " << quoted_title("fitbench refine: " + r.model + " \xE2\x80\x94 " + c.label + ": residual autocorrelation")
    << "\n";
  g << "set xlabel " << quoted(c.base->spec.time_series ? "lag [samples]" : "lag [rows, in input order]") << "\n";
  g << "set ylabel 'autocorrelation [1]'\n";
  g << "set xrange [0.5:" << data_number(static_cast<double>(lags) + 0.5) << "]\n";
  g << "set xzeroaxis lt -1\n";
  const auto series = [](const std::vector<double>& rho, double dx, std::vector<double>& lx, std::vector<double>& ly) {
    for (std::size_t k = 1; k < rho.size(); ++k) {
      lx.push_back(static_cast<double>(k) + dx);
      ly.push_back(rho[k]);
    }
  };
  std::vector<double> bx, by, ax, ay;
  series(r.before.autocorrelation, -0.15, bx, by);
  series(r.after.autocorrelation, 0.15, ax, ay);
  g << "plot " << data_number(band) << " with lines dt 2 lw 1.5 lc rgb '#2ca02c' title "
    << quoted("\xC2\xB1" "1.96/\xE2\x88\x9An white-noise band (n = " + std::to_string(n) + ")") << ", -"
    << data_number(band) << " with lines dt 2 lw 1.5 lc rgb '#2ca02c' notitle";
  if (!bx.empty()) {
    g << ", '-' using 1:2 with impulses lw 3 lc rgb '#7f7f7f' title " << quoted("before: " + r.model);
  }
  if (!ax.empty()) {
    g << ", '-' using 1:2 with impulses lw 3 lc rgb '#d62728' title " << quoted("after: " + r.final_model.spec.name);
  }
  g << "\n";
  if (!bx.empty()) inline_data(g, bx, by);
  if (!ax.empty()) inline_data(g, ax, ay);
  run_gnuplot(g.str(), path);
}

// Where the free decay begins: the check's outcome and, when it ran, its segment tests.
void free_decay_section(std::ostringstream& md, const refine::RefineResult& r) {
  const auto& f = r.free_decay;
  md << "## Where the free decay begins\n\n";
  if (!f.checked) {
    md << "Not checked: " << one_line(f.skipped) << ".\n\n";
    return;
  }
  md << (f.adopted ? "**Window adopted.** " : "") << one_line(f.reason) << ".\n\n";
  const std::string& unit = r.baseline.output_unit;
  md << "Each segment is the half period (" << num(f.half_period_s) << " s, " << f.segment_samples
     << " samples) before a candidate start; S is the sum of its squared backward innovations under the fit from "
        "the next segment on, over their variance, \xCF\x87\xC2\xB2(" << f.segment_samples
     << ") if the free decay already holds there; a segment fails at p < " << num(f.level)
     << " (alpha over the candidates). Peak: the largest |y \xE2\x88\x92 offset| in the segment";
  if (f.leading_failures > 0) {
    md << "; envelope growth " << num(f.envelope_growth) << " " << unit << " against the noise's reach "
       << num(f.growth_threshold) << " " << unit;
  }
  md << ".\n\n| segment | from [s] | to [s] | S | p | fails | " << with_unit("peak", unit) << " |\n";
  md << "|---:|---:|---:|---:|---:|---|---:|\n";
  for (std::size_t k = 0; k < f.segments.size(); ++k) {
    const auto& g = f.segments[k];
    md << "| " << (k + 1) << " | " << num(g.t_start) << " | " << num(g.t_end) << " | "
       << (g.fit_failed ? std::string("fit failed") : num(g.statistic)) << " | " << num(g.p_value) << " | "
       << yes_no(g.failed) << " | " << (k <= f.leading_failures && f.leading_failures > 0 ? num(g.peak) : std::string(kDash))
       << " |\n";
  }
  md << "\n";
}

// The noise model the verdict rests on, and how the noise level was judged.
void noise_section(std::ostringstream& md, const refine::RefineResult& r) {
  md << "## Noise model\n\n";
  md << "Verdict under **" << r.noise.name() << "** measurement noise";
  if (!r.noise.source.empty()) md << " (" << one_line(r.noise.source) << ")";
  md << ". Noise level for the excess test: " << one_line(r.noise_level) << ".\n\n";
  if (r.final_fit.noise) {
    const auto& nz = *r.final_fit.noise;
    const std::string& unit = r.final_fit.output_unit;
    md << "n_t = \xCE\xA3 a_j n_(t\xE2\x88\x92j) + e_t; innovation \xCF\x83 = " << num(nz.innovation_sigma) << " " << unit
       << (nz.innovation_sigma_known ? " (known)" : " (estimated)") << ", innovation rmse " << num(nz.innovation_rmse) << " "
       << unit;
    if (nz.card_sigma) md << ", card \xCF\x83 " << num(*nz.card_sigma) << " " << unit << " (marginal, not a weight)";
    md << "; largest root modulus " << num(nz.root_modulus) << (nz.root_modulus < 1.0 ? " (stationary)" : " (not stationary)")
       << ". The after column's AICc, BIC, held-out error and whiteness tests are of the innovations.\n\n";
    md << "| coefficient | value | stderr | 95% interval |\n|---|---:|---:|---|\n";
    for (const auto& c : nz.coefficients) {
      md << "| " << code(c.parameter.name) << " | " << num(c.parameter.value) << " | "
         << (c.parameter.fixed ? std::string("held") : num(c.stderr_value, 2)) << " | "
         << interval(c.ci95_low, c.ci95_high, c.stderr_value) << " |\n";
    }
    md << "\n";
  }
}

}  // namespace

std::string refine_markdown(const refine::RefineResult& r, const std::string& data_label,
                            const std::vector<std::string>& plot_files) {
  std::ostringstream md;
  md << "# fitbench refine: " << code(r.model) << " \xE2\x80\x94 " << one_line(data_label) << "\n\n";
  md << "**Verdict: " << (r.verdict.empty() ? std::string(kDash) : r.verdict) << "** \xE2\x80\x94 "
     << one_line(r.verdict_detail) << "\n\n";
  md << "Base model " << code(r.model) << ", final model " << code(r.final_model.spec.name) << "; "
     << r.baseline.metrics.n << " rows; "
     << (r.baseline.metrics.weighted ? "weighted by the card's sigma" : "unweighted (sigma estimated from the residual)")
     << "; output unit " << (r.baseline.output_unit.empty() ? std::string(kDash) : r.baseline.output_unit) << ".\n\n";
  free_decay_section(md, r);
  noise_section(md, r);
  before_after(md, r);
  effects_added(md, r);
  bias_table(md, r);
  candidates_table(md, r);
  diagnostics(md, r);
  if (!plot_files.empty()) {
    md << "## Plots\n\n";
    for (const auto& f : plot_files) md << "![" << image_alt(f) << "](" << image_target(f) << ")\n\n";
  }
  settings(md, r);
  return md.str();
}

void plot_refine_svgs(const core::Dataset& dataset, const refine::RefineResult& r, const RefinePlotPaths& paths) {
  PlotContext c;
  c.base = models::Registry::instance().find(r.model);
  if (!c.base) throw InputError(paths.fit, "unknown base model '" + r.model + "'");
  const auto& spec = c.base->spec;
  if (spec.inputs.size() != 1) throw InputError(paths.fit, "plots support models with one input variable");
  if (!gnuplot_available()) {
    throw InputError(paths.fit, "gnuplot not found: install it (Debian: apt-get install gnuplot-nox)");
  }
  c.xname = spec.inputs[0].name;
  c.yname = spec.output.name;
  c.xunit = dataset.data.units.count(c.xname) ? dataset.data.units.at(c.xname) : spec.inputs[0].si_unit;
  c.yunit = r.baseline.output_unit;
  c.label = r.baseline.title.empty() ? dataset.card.data_path : r.baseline.title;
  if (dataset.size() == 0) throw InputError(paths.fit, "no rows to plot");
  plot_fit(dataset, r, c, paths.fit);
  plot_residuals(dataset, r, c, paths.residuals);
  plot_autocorrelation(dataset, r, c, paths.autocorrelation);
}

}  // namespace fitbench::report
