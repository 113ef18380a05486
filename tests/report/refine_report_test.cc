// The Markdown report and the SVG plots of `fitbench refine` (src/report/refine_report.cc), on a
// RefineResult built by hand from real fits: a noisy decay with a sensor drift, fitted by the base
// model (baseline) and by decay+drift (final).
#include "fitbench/report/refine_report.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fitbench/core/fit.h"
#include "fitbench/errors.h"
#include "fitbench/models/effect.h"
#include "fitbench/models/registry.h"
#include "fitbench/report/plot.h"

#include "../support/example_data.h"
#include "../support/common.h"

namespace fitbench::report {
namespace {

namespace fs = std::filesystem;
using testing_support::read_bytes;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using testing_support::contains;

// The line of `text` that starts with `prefix` (empty if none).
std::string line_starting(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(prefix, 0) == 0) return line;
  }
  return "";
}

std::vector<double> autocorrelation(const std::vector<double>& r, std::size_t lags) {
  double mean = 0.0;
  for (double v : r) mean += v / static_cast<double>(r.size());
  double denom = 0.0;
  for (double v : r) denom += (v - mean) * (v - mean);
  std::vector<double> rho;
  for (std::size_t k = 0; k <= lags; ++k) {
    double s = 0.0;
    for (std::size_t i = k; i < r.size(); ++i) s += (r[i] - mean) * (r[i - k] - mean);
    rho.push_back(s / denom);
  }
  return rho;
}

refine::ErrorSummary summary(const core::FitResult& f, double heldout, double runs_p, double ljung_box_p,
                             double spectral_p, bool white, const std::string& diagnosis) {
  refine::ErrorSummary s;
  s.rmse = f.metrics.rmse;
  s.max_abs_error = f.metrics.max_abs_error;
  s.r2 = f.metrics.r2;
  s.aicc = f.metrics.aicc;
  s.bic = f.metrics.bic;
  s.heldout_rmse = heldout;
  s.runs_p = runs_p;
  s.ljung_box_p = ljung_box_p;
  s.spectral_peak_p = spectral_p;
  s.white = white;
  s.diagnosis = diagnosis;
  s.autocorrelation = autocorrelation(f.residuals, 20);
  return s;
}

struct Scenario {
  core::Dataset dataset;
  refine::RefineResult result;
};

Scenario drift_scenario() {
  const auto& registry = models::Registry::instance();
  const models::Model& decay = *registry.find("decay");
  const models::Effect* drift = registry.find_effect("decay", "drift");
  EXPECT_NE(drift, nullptr);
  const models::Model composed = models::compose(decay, {drift});

  Scenario s;
  s.dataset = testing_support::example_dataset(composed, 5e-6, 11, true);
  s.dataset.card.title = "Ring-down with drift";
  auto& r = s.result;
  r.model = "decay";
  r.baseline = core::fit(decay, s.dataset, core::make_parameter_table(decay, s.dataset));
  r.final_fit = core::fit(composed, s.dataset, core::make_parameter_table(composed, s.dataset));
  r.final_model = composed;
  r.effects_added = {"drift"};
  r.before = summary(r.baseline, 2.9e-5, 0.0, 3.2e-12, kNaN, false,
                     "structured: autocorrelated (Ljung-Box p = 3.2e-12, lag-1 autocorrelation 0.9)");
  r.after = summary(r.final_fit, 5.1e-6, 0.41, 0.27, 0.63, true, "white: runs p = 0.41, Ljung-Box p = 0.27");

  // The bias of each base parameter.
  for (std::size_t k = 0; k < r.baseline.parameters.size(); ++k) {
    const auto& b = r.baseline.parameters[k];
    const auto& a = r.final_fit.parameters[k];
    refine::BiasEntry e;
    e.name = b.parameter.name;
    e.unit = b.parameter.unit;
    e.before = b.parameter.value;
    e.after = a.parameter.value;
    e.before_low = b.ci95_low;
    e.before_high = b.ci95_high;
    e.after_low = a.ci95_low;
    e.after_high = a.ci95_high;
    if (a.stderr_value) e.shift_in_stderr = (e.before - e.after) / *a.stderr_value;
    r.bias.push_back(e);
  }

  refine::Candidate added;
  added.effect = "drift";
  added.round = 1;
  added.score = {"score", 512.25, 1, 0.0, {4.9e-5}};
  added.fitted = true;
  added.lr_statistic = 530.0;
  added.lr_p_value = 1.5e-117;
  added.delta_aicc = r.final_fit.metrics.aicc - r.baseline.metrics.aicc;
  added.delta_bic = r.final_fit.metrics.bic - r.baseline.metrics.bic;
  added.heldout_rmse = 5.1e-6;
  added.heldout_rmse_current = 2.9e-5;
  added.explained_fraction = 0.97;
  added.rmse = r.final_fit.metrics.rmse;
  added.parameters = {r.final_fit.parameters.back().parameter.value};
  added.accepted = true;
  added.added = true;
  added.reason = "accepted: LR p = 1.5e-117 < 0.01/2 | AICc, BIC and held-out rmse fall; explains 97%";
  r.candidates.push_back(added);

  refine::Candidate mode;
  mode.effect = "second_mode";
  mode.round = 1;
  mode.score = {"sup-score over a 4096-point grid of zeta2, omega2, phi2", 3.1, 3, 0.21, {}};
  mode.reason = "score p = 0.21 >= screening level 0.05";
  r.candidates.push_back(mode);

  refine::Candidate late = mode;
  late.round = 2;
  late.score.p_value = 0.64;
  late.score.statistic = 1.7;
  late.reason = "score p = 0.64 >= screening level 0.05 (round 2)";
  r.candidates.push_back(late);

  r.verdict = "explained";
  r.verdict_detail = "Added drift; the final residual is white.";
  r.provenance = {{"fitbench_version", "0.1.0"}};
  return s;
}

// A noise-only decay where nothing is added: final == baseline.
Scenario white_scenario() {
  const models::Model& decay = *models::Registry::instance().find("decay");
  Scenario s;
  s.dataset = testing_support::example_dataset(decay, 5e-6, 3, false);
  auto& r = s.result;
  r.model = "decay";
  r.baseline = core::fit(decay, s.dataset, core::make_parameter_table(decay, s.dataset));
  r.final_fit = r.baseline;
  r.final_model = decay;
  r.before = summary(r.baseline, 5.0e-6, 0.5, 0.3, 0.7, true, "white: runs p = 0.5");
  r.after = r.before;
  r.verdict = "white";
  r.verdict_detail = "The baseline residual is white; no candidate passed the screen.";
  return s;
}

TEST(RefineReportMarkdown, HasTheVerdictTablesEffectsAndCandidates) {
  const Scenario s = drift_scenario();
  const auto& r = s.result;
  ASSERT_TRUE(r.baseline.converged());
  ASSERT_TRUE(r.final_fit.converged());
  const std::string md = refine_markdown(r, "Ring-down with drift", {"refine_fit.svg", "plots/refine residuals.svg"});

  EXPECT_EQ(md.rfind("# fitbench refine: `decay` \xE2\x80\x94 Ring-down with drift\n", 0), 0u) << md;
  EXPECT_CONTAINS(md, "**Verdict: explained** \xE2\x80\x94 Added drift; the final residual is white.\n");

  for (const char* h : {"## Before / after", "## Effects added", "## Effect on the base parameters", "## Candidates",
                        "## Residual diagnostics", "## Plots"}) {
    EXPECT_CONTAINS(md, std::string("\n") + h + "\n");
  }
  // Before / after, with the output unit.
  EXPECT_CONTAINS(md, "| | before: `decay` | after: `decay+drift` | change |");
  EXPECT_CONTAINS(md, "| rmse [m] |");
  EXPECT_CONTAINS(md, "| max \\|error\\| [m] |");
  EXPECT_CONTAINS(md, "| held-out rmse [m] (5-fold) | 2.9e-5 | 5.1e-6 | -82% |");
  EXPECT_CONTAINS(md, "| AICc |");
  EXPECT_CONTAINS(md, "| BIC |");
  EXPECT_CONTAINS(md, "| R\xC2\xB2 |");

  // The added effect with its parameter, resolved unit and interval.
  EXPECT_CONTAINS(md, "### 1. `drift` \xE2\x80\x94 Linear sensor drift");
  const std::string d_row = line_starting(md, "| `d` |");
  ASSERT_FALSE(d_row.empty()) << md;
  EXPECT_CONTAINS(d_row, "| m/s |");
  EXPECT_CONTAINS(d_row, "[");
  EXPECT_FALSE(contains(md, "{y}")) << "placeholders resolved";
  EXPECT_CONTAINS(md, "Added in round 1: LR p = 1.5e-117");
  // Only the effect's parameters are listed under the effect (not the base model's).
  const std::string effects = md.substr(md.find("## Effects added"), md.find("## Effect on the base") - md.find("## Effects added"));
  EXPECT_FALSE(contains(effects, "| `omega` |")) << effects;

  // The bias table: before and after intervals for each base parameter.
  EXPECT_CONTAINS(md, "| parameter | unit | before | 95% interval before | after | 95% interval after | shift [stderr] |");
  for (const auto& b : r.bias) {
    const std::string row = line_starting(md, "| `" + b.name + "` | " + b.unit + " |");
    ASSERT_FALSE(row.empty()) << b.name << "\n" << md;
    std::size_t brackets = 0;
    for (char c : row) brackets += (c == '[');
    EXPECT_EQ(brackets, 2u) << row;
  }

  // Candidates: one row each, names and reasons (pipes escaped).
  EXPECT_CONTAINS(md, "| round | effect | score (dof) | score p | score method | fitted | LR p |");
  EXPECT_CONTAINS(md, "held-out rmse [m]: current \xE2\x86\x92 with effect | explained | outcome | reason |");
  EXPECT_CONTAINS(md, "| 1 | `drift` | 512.2 (1) | < 1e-300 | score | yes | 1.5e-117 |");
  EXPECT_CONTAINS(md, "| 2.9e-5 \xE2\x86\x92 5.1e-6 | 97% | **added** |");
  EXPECT_CONTAINS(md, "accepted: LR p = 1.5e-117 < 0.01/2 \\| AICc, BIC and held-out rmse fall; explains 97% |");
  EXPECT_CONTAINS(md, "| 1 | `second_mode` | 3.1 (3) | 0.21 | sup-score over a 4096-point grid of zeta2, omega2, phi2 | no |");
  EXPECT_CONTAINS(md, "| not fitted | score p = 0.21 >= screening level 0.05 |");
  EXPECT_CONTAINS(md, "| 2 | `second_mode` |");
  EXPECT_CONTAINS(md, "score p = 0.64 >= screening level 0.05 (round 2) |");

  // Diagnostics and plots.
  EXPECT_CONTAINS(md, "- **Before** (`decay`): structured: autocorrelated (Ljung-Box p = 3.2e-12");
  EXPECT_CONTAINS(md, "- **After** (`decay+drift`): white: runs p = 0.41");
  EXPECT_CONTAINS(md, "![refine_fit](refine_fit.svg)\n");
  EXPECT_CONTAINS(md, "![refine residuals](<plots/refine residuals.svg>)\n");
  EXPECT_CONTAINS(md, "fitbench 0.1.0.");
}

TEST(RefineReportMarkdown, FormatsPValuesNeverAsZero) {
  const Scenario s = drift_scenario();
  const std::string md = refine_markdown(s.result, "x", {});
  // runs p = 0 (underflow), Ljung-Box 3.2e-12 (scientific), spectral NaN (not applicable).
  EXPECT_CONTAINS(md, "| runs test p | < 1e-300 | 0.41 | |");
  EXPECT_CONTAINS(md, "| Ljung\xE2\x80\x93" "Box p | 3.2e-12 | 0.27 | |");
  EXPECT_CONTAINS(md, "| spectral peak p | \xE2\x80\x93 | 0.63 | |");
  EXPECT_FALSE(contains(md, "| 0 |")) << md;
  EXPECT_FALSE(contains(md, "nan")) << md;
  EXPECT_FALSE(contains(md, "## Plots")) << "no plots given: no Plots section";
}

TEST(RefineReportMarkdown, SameInputSameBytes) {
  const Scenario s = drift_scenario();
  const std::vector<std::string> plots = {"fit.svg", "residuals.svg", "autocorrelation.svg"};
  EXPECT_EQ(refine_markdown(s.result, "label", plots), refine_markdown(s.result, "label", plots));
  const Scenario again = drift_scenario();
  EXPECT_EQ(refine_markdown(s.result, "label", plots), refine_markdown(again.result, "label", plots));
}

TEST(RefineReportMarkdown, WhiteResidualSaysNoEffectAdded) {
  const Scenario s = white_scenario();
  const std::string md = refine_markdown(s.result, "noise only", {});
  EXPECT_CONTAINS(md, "**Verdict: white** \xE2\x80\x94 The baseline residual is white");
  EXPECT_CONTAINS(md, "None: the final model is the base model `decay`.");
  EXPECT_CONTAINS(md, "No candidate effects were tried");
  EXPECT_CONTAINS(md, "| | before: `decay` | after: `decay` | change |");
  EXPECT_CONTAINS(md, "| rmse [m] |");
}

class RefineReportPlots : public testing_support::ScratchFolderTest {
 protected:
  void SetUp() override {
    if (!gnuplot_available()) {
      GTEST_SKIP() << "gnuplot is not installed (Debian: apt-get install gnuplot-nox): refine plot tests SKIPPED";
    }
    ScratchFolderTest::SetUp();
  }
  RefinePlotPaths paths() const {
    return {(dir_ / "fit.svg.tmp").string(), (dir_ / "residuals.svg.tmp").string(),
            (dir_ / "autocorrelation.svg.tmp").string()};
  }
};

void expect_svg(const std::string& path) {
  ASSERT_TRUE(fs::is_regular_file(path)) << path;
  const std::string svg = read_bytes(path);
  EXPECT_TRUE(svg.rfind("<?xml", 0) == 0 || contains(svg, "<svg")) << svg.substr(0, 200);
  EXPECT_CONTAINS(svg, "</svg>");
}

TEST_F(RefineReportPlots, ThreeSvgsWithLegendsAndUnits) {
  const Scenario s = drift_scenario();
  const RefinePlotPaths p = paths();
  plot_refine_svgs(s.dataset, s.result, p);
  EXPECT_EQ(testing_support::entries(dir_),
            (std::set<std::string>{"fit.svg.tmp", "residuals.svg.tmp", "autocorrelation.svg.tmp"}));
  for (const auto& path : {p.fit, p.residuals, p.autocorrelation}) expect_svg(path);

  const std::string fit = read_bytes(p.fit);
  EXPECT_CONTAINS(fit, "fitbench refine: decay \xE2\x80\x94 Ring-down with drift");
  EXPECT_CONTAINS(fit, "baseline: decay, rmse");
  EXPECT_CONTAINS(fit, "final: decay+drift, rmse");
  EXPECT_CONTAINS(fit, "t [s]");
  EXPECT_CONTAINS(fit, "y [m]");

  const std::string res = read_bytes(p.residuals);
  EXPECT_CONTAINS(res, "before: decay, rmse");
  EXPECT_CONTAINS(res, "after: decay+drift, rmse");
  EXPECT_CONTAINS(res, "residual [m]");
  EXPECT_CONTAINS(res, "\xC2\xB1\xCF\x83 = 5e-6 m (card)");  // the card gave the sigma

  const std::string acf = read_bytes(p.autocorrelation);
  EXPECT_CONTAINS(acf, "before: decay");
  EXPECT_CONTAINS(acf, "after: decay+drift");
  EXPECT_CONTAINS(acf, "white-noise band (n = 600)");
  EXPECT_CONTAINS(acf, "lag [samples]");
}

TEST_F(RefineReportPlots, NothingAddedDrawsOneCurveAndNoSigmaBand) {
  const Scenario s = white_scenario();
  const RefinePlotPaths p = paths();
  plot_refine_svgs(s.dataset, s.result, p);
  for (const auto& path : {p.fit, p.residuals, p.autocorrelation}) expect_svg(path);
  const std::string fit = read_bytes(p.fit);
  EXPECT_CONTAINS(fit, "decay (no effect added), rmse");
  EXPECT_FALSE(contains(fit, "final:"));
  EXPECT_FALSE(contains(read_bytes(p.residuals), "(card)")) << "no sigma given: no band";
}

TEST(RefineReportPlotErrors, UnknownBaseModelIsAnInputErrorNamingTheFitPlot) {
  Scenario s = white_scenario();
  s.result.model = "no_such_model";
  const RefinePlotPaths p{"/nonexistent/fit.svg", "/nonexistent/res.svg", "/nonexistent/acf.svg"};
  try {
    plot_refine_svgs(s.dataset, s.result, p);
    FAIL() << "expected fitbench::InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), p.fit);
    EXPECT_CONTAINS(e.problem(), "no_such_model");
  }
}

}  // namespace
}  // namespace fitbench::report
