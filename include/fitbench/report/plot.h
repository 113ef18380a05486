#pragma once
// Plots of a fit, drawn by gnuplot (Debian package gnuplot-nox) as SVG: the data with the fitted
// model on top, the residuals (prediction − observation) below, axes labelled with SI units.
#include <string>

#include "fitbench/core/dataset.h"
#include "fitbench/core/fit.h"
#include "fitbench/models/model.h"

namespace fitbench::report {

// True if a `gnuplot` executable is on the PATH.
bool gnuplot_available();

// Renders the plot to `temporary_path` (which the caller renames into place once every output of
// the run succeeded, so a failed run leaves nothing behind). Throws InputError(path, ...) if gnuplot
// is missing or fails. Models with one input only; for others it throws InputError.
void plot_fit_svg(const models::Model& model, const core::Dataset& dataset, const core::FitResult& result,
                  const std::string& temporary_path);

}  // namespace fitbench::report
