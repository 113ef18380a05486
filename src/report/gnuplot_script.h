#pragma once
// Internal to src/report: what every gnuplot plot of fitbench needs to write its script and run it.
#include <cstddef>
#include <string>

#include "fitbench/models/model.h"

namespace fitbench::report::detail {

// A string as a gnuplot single-quoted literal ('' inside; control characters, which could end the
// command, become spaces).
std::string quoted(const std::string& s);
// A number for inline data, with 10 significant digits.
std::string number(double v);
// Feeds `script` to gnuplot (its stdout discarded: gnuplot prints the drawing there when it cannot
// open the output file). On failure removes `path` and throws InputError(path, ...).
void run_gnuplot(const std::string& script, const std::string& path);

// Rows on which to draw a model's curve: `points` inputs evenly over the data's range of the first
// input (constants and units copied, output zeros). A multi-output model gets them once per channel,
// channel after channel, with a separator row between channels whose input is NaN (its prediction is
// NaN: the plotting code breaks the line there).
models::Observations curve_grid(const models::ModelSpec& spec, const models::Observations& data, std::size_t points);

}  // namespace fitbench::report::detail
