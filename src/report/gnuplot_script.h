#pragma once
// Internal to src/report: what every gnuplot plot of fitbench needs to write its script and run it.
#include <cstddef>
#include <string>

#include "fitbench/models/model.h"

namespace fitbench::report::detail {

// A string as a gnuplot single-quoted literal ('' inside; control characters, which could end the
// command, become spaces).
std::string quoted(const std::string& s);
// A plot title as a gnuplot string expression: quoted() lines of at most kTitleLineCharacters
// characters (UTF-8 code points), broken at spaces (a word longer than a line stays whole), joined
// by "\n", so that a long card title stays on the canvas. With `noenhanced` terminals (every fitbench
// plot) the text is drawn as written: no underscore becomes a subscript (ipmc_fin).
inline constexpr std::size_t kTitleLineCharacters = 100;
std::string quoted_title(const std::string& s);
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
