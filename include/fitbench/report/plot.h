#pragma once
// Plots of a fit, drawn by gnuplot (Debian package gnuplot-nox) as SVG: the data with the fitted
// model on top, the residuals (prediction − observation) below, axes labelled with SI units.
#include <string>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/core/profile.h"
#include "fitbench/models/model.h"

namespace fitbench::report {

// True if a `gnuplot` executable is on the PATH.
bool gnuplot_available();

// Renders the plot to `temporary_path` (which the caller renames into place once every output of
// the run succeeded, so a failed run leaves nothing behind). Throws InputError(path, ...) if gnuplot
// is missing or fails. A model with several inputs (swimmer: d, a, w) is drawn against its last input,
// one series per combination of the others, one panel per channel the data hold, its fitted values at
// the data's rows joined along x.
void plot_fit_svg(const models::Model& model, const core::Dataset& dataset, const core::FitResult& result,
                  const std::string& temporary_path);

// The profile likelihood of core/profile.h: delta against the parameter's value, the 95% level, the
// estimate and the interval's ends; a logarithmic axis for a log-spaced grid. Rendered to
// `temporary_path` as above; throws InputError(path, ...) if gnuplot is missing or fails.
void plot_profile_svg(const core::ProfileResult& profile, const std::string& temporary_path);

}  // namespace fitbench::report
