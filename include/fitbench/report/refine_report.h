#pragma once
// The human outputs of `fitbench refine`: a Markdown report and three SVG plots (gnuplot, as plot.h).
//
// refine_markdown(): sections, in this order (all but Plots always present; empty ones say so):
//   # title with the base model and the dataset label
//   **Verdict: <verdict>** — <verdict_detail>
//   ## Before / after        error measures, information criteria, held-out rmse and the whiteness
//                            p-values of the baseline and the final fit (units from
//                            baseline.output_unit in the first column)
//   ## Effects added         in order; each effect's fitted parameters (the final fit's parameters
//                            that are not base-model parameters) with stderr, 95% interval and unit
//   ## Effect on the base parameters   the bias table (RefineResult::bias)
//   ## Candidates            one row per candidate of every round
//   ## Residual diagnostics  ErrorSummary::diagnosis before and after
//   ## Plots                 `![...](file)` for each of plot_files (paths as given; none: no section)
//   settings line
// Parameter units still holding the output's placeholder ("{y}/s") show it resolved ("m/s").
// Numbers: 4 significant digits; parameter values and interval ends to 2 significant digits of their
// standard error (6 significant digits without one), stderr 2; AICc/BIC with one decimal;
// p-values with 2 significant digits in scientific notation below 1e-3 ("3.2e-12"), "< 1e-300" when
// a p-value underflows (0 or below 1e-300), never "0"; NaN or absent: "–" (U+2013). The output is a
// pure function of the arguments (same input, same bytes). Nothing here throws.
//
// plot_refine_svgs(): three SVG files, each rendered by gnuplot to the temporary path given (the
// caller renames them into place once every output of the run succeeded):
//   fit              the data, the baseline model curve and the final model curve on a dense grid
//                    over the data's input range (400 points; for a time series max(400, 2n) up to
//                    20000, so that a long record of oscillations is not aliased); the legend names
//                    both models; with no effect added, one curve
//   residuals        prediction − observation against the input, before (top) and after (bottom),
//                    rmse and unit in the legends, the ±σ band when the card gave the sigma
//   autocorrelation  the residual autocorrelation before and after as impulses against lag (from
//                    lag 1; ρ₀ = 1 is not drawn), with the ±1.96/√n white-noise band
// Throws fitbench::InputError(path, ...) when gnuplot is missing or fails (the failed file is
// removed), or when the base model has other than one input variable (before anything is drawn).
#include <string>
#include <vector>

#include "fitbench/core/dataset.h"
#include "fitbench/refine/refine.h"

namespace fitbench::report {

// The Markdown report of a refine run; `data_label` names the dataset in the title (e.g. the card's
// title or the data file), `plot_files` are embedded as images in the order given.
std::string refine_markdown(const refine::RefineResult& r, const std::string& data_label,
                            const std::vector<std::string>& plot_files);

struct RefinePlotPaths {
  std::string fit, residuals, autocorrelation;
};

// Renders the three plots of `r` (fitted to `dataset`) to `temporary_paths`, in the order fit,
// residuals, autocorrelation; the first failure throws (files already written stay for the caller
// to remove, as it removes every temporary file of a failed run).
void plot_refine_svgs(const core::Dataset& dataset, const refine::RefineResult& r,
                      const RefinePlotPaths& temporary_paths);

}  // namespace fitbench::report
