// The plot of a profile likelihood (report/plot.h, plot_profile_svg).
#include <cmath>
#include <cstdio>
#include <sstream>

#include "fitbench/core/profile.h"
#include "fitbench/errors.h"
#include "fitbench/report/plot.h"
#include "gnuplot_script.h"

namespace fitbench::report {

void plot_profile_svg(const core::ProfileResult& profile, const std::string& path) {
  using detail::number;
  using detail::quoted;
  if (!gnuplot_available()) throw InputError(path, "gnuplot not found: install it (Debian: apt-get install gnuplot-nox)");
  const std::string unit = profile.unit == "1" ? "" : " [" + profile.unit + "]";
  std::ostringstream g;
  g << "set terminal svg size 900,560 dynamic noenhanced font 'sans,12' background rgb 'white'\n";
  g << "set output " << quoted(path) << "\n";
  g << "set encoding utf8\nset grid\nset key top center\nset format y '%g'\n";
  if (profile.spacing == "log") g << "set logscale x\n";
  g << "set title " << detail::quoted_title("fitbench profile: " + profile.parameter + " of " + profile.model + " — " + profile.message)
    << "\n";
  g << "set xlabel " << quoted(profile.parameter + unit) << "\n";
  g << "set ylabel " << quoted("delta = 2 (cost - cost_min) / sigma_hat^2") << "\n";
  const auto vertical = [&](double x, const char* colour) {
    g << "set arrow from " << number(x) << ", graph 0 to " << number(x) << ", graph 1 nohead dt 3 lc rgb '" << colour << "'\n";
  };
  vertical(profile.estimate, "#2ca02c");
  if (profile.low) vertical(*profile.low, "#d62728");
  if (profile.high) vertical(*profile.high, "#d62728");
  char level[32];
  std::snprintf(level, sizeof level, "%.3g", profile.threshold);
  g << "plot '-' using 1:2 with linespoints pt 7 ps 0.6 lc rgb '#1f77b4' title 'profile (re-fitted)', " << number(profile.threshold)
    << " with lines dt 2 lc rgb '#d62728' title " << quoted(std::string("95% level (") + level + ")") << "\n";
  for (const auto& p : profile.points) {
    if (p.status != core::FitStatus::kFailed && std::isfinite(p.delta)) g << number(p.value) << " " << number(p.delta) << "\n";
  }
  g << "e\n";
  detail::run_gnuplot(g.str(), path);
}

}  // namespace fitbench::report
