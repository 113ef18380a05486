#pragma once
// Internal to src/report: what every gnuplot plot of fitbench needs to write its script and run it.
#include <string>

namespace fitbench::report::detail {

// A string as a gnuplot single-quoted literal ('' inside).
std::string quoted(const std::string& s);
// A number for inline data, with 10 significant digits.
std::string number(double v);
// Feeds `script` to gnuplot (its stdout discarded: gnuplot prints the drawing there when it cannot
// open the output file). On failure removes `path` and throws InputError(path, ...).
void run_gnuplot(const std::string& script, const std::string& path);

}  // namespace fitbench::report::detail
