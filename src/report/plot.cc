#include "fitbench/constants.h"
#include "fitbench/report/plot.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

#include "fitbench/errors.h"
#include "fitbench/io/files.h"
#include "gnuplot_script.h"

namespace fitbench::report {
namespace {

constexpr std::size_t kCurvePoints = 400;

using detail::number;
using detail::quoted;
using detail::quoted_title;

std::string short_number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}


// The plot of a model whose channels include a logarithmic one (a Bode magnitude and phase): one panel
// per channel, a logarithmic channel as a level in dB re 1 of its unit and an angle channel [rad] in
// degrees, unwrapped along the curve (the data drawn on the curve's branch: their residuals are wrapped);
// the residuals below, standardised (r_i/σ_i) when the card gave sigmas; the input on a logarithmic
// axis when it spans two decades or more.
std::string channel_panels_script(const models::Model& model, const core::Dataset& ds, const core::FitResult& result,
                                  const std::string& path) {
  const auto& spec = model.spec;
  const std::string& xname = spec.inputs[0].name;
  const std::string xunit = ds.data.units.count(xname) ? ds.data.units.at(xname) : spec.inputs[0].si_unit;
  const auto& x = ds.data.variable(xname);
  const auto& y = ds.data.variable(spec.output.name);
  const auto& channel = ds.data.variable(spec.channel_variable);
  const models::Observations grid = detail::curve_grid(spec, ds.data, kCurvePoints);
  const auto& gx = grid.variable(xname);
  const auto& gchannel = grid.variable(spec.channel_variable);
  const std::vector<double> p = result.values();
  const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
  const bool log_x = *lo > 0.0 && *hi / *lo >= 100.0;

  std::ostringstream g;
  const std::size_t panels = spec.channels.size() + 1;
  g << "set terminal svg size 900," << 260 * panels + 60 << " dynamic noenhanced font 'sans,12' background rgb 'white'\n";
  g << "set output " << quoted(path) << "\n";
  g << "set encoding utf8\nset grid\nset key top right\nset format y '%g'\n";
  if (log_x) g << "set logscale x\n";
  g << "set multiplot layout " << panels << ",1 title "
    << quoted_title("fitbench: " + spec.name + " — " + (result.title.empty() ? ds.card.data_path : result.title)) << "\n";
  g << "set xlabel " << quoted(xname + " [" + xunit + "]") << "\n";
  for (std::size_t c = 0; c < spec.channels.size(); ++c) {
    const models::VariableSpec& ch = spec.channels[c];
    const bool angle = !ch.logarithmic && ch.si_unit == "rad";
    const auto shown = [&](double v) { return ch.logarithmic ? 20.0 * std::log10(v) : angle ? v * 180.0 / kPi : v; };
    const std::string unit = ch.logarithmic ? "dB re 1 " + ch.si_unit : angle ? "deg" : ch.si_unit;
    // The curve of this channel, unwrapped when it is an angle.
    std::vector<double> cx, cy;
    for (std::size_t i = 0; i < gx.size(); ++i) {
      if (gchannel[i] != static_cast<double>(c + 1) || !std::isfinite(gx[i])) continue;
      double v = model.predict(grid, i, p);
      if (angle && !cy.empty()) v += 2.0 * kPi * std::round((cy.back() - v) / (2.0 * kPi));
      cx.push_back(gx[i]);
      cy.push_back(v);
    }
    g << "set ylabel " << quoted(ch.name + " [" + unit + "]") << "\n";
    g << "plot '-' using 1:2 with points pt 7 ps 0.5 lc rgb '#1f77b4' title 'data', "
         "'-' using 1:2 with lines lw 2 lc rgb '#d62728' title 'fit ("
      << core::to_string(result.status) << ")'\n";
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (channel[i] != static_cast<double>(c + 1)) continue;
      double v = y[i];
      if (angle && !cx.empty()) {  // onto the curve's branch, nearest the curve at x_i
        const auto k = static_cast<std::size_t>(std::lower_bound(cx.begin(), cx.end(), x[i]) - cx.begin());
        const double curve = cy[std::min(k, cy.size() - 1)];
        v += 2.0 * kPi * std::round((curve - v) / (2.0 * kPi));
      }
      g << number(x[i]) << " " << number(shown(v)) << "\n";
    }
    g << "e\n";
    for (std::size_t i = 0; i < cx.size(); ++i) {
      if (std::isfinite(cy[i])) g << number(cx[i]) << " " << number(shown(cy[i])) << "\n";
    }
    g << "e\n";
  }
  const bool standardised = ds.weighted();
  g << "set ylabel " << quoted(standardised ? "residual / σ" : "residual [" + result.output_unit + "]") << "\n";
  g << "plot ";
  for (std::size_t c = 0; c < spec.channels.size(); ++c) {
    g << (c ? ", " : "") << "'-' using 1:2 with points pt " << 7 + 2 * c << " ps 0.5 title "
      << quoted(spec.channels[c].name + (standardised ? " (prediction − observation)/σ" : ""));
  }
  g << ", 0 with lines lc rgb 'black' notitle\n";
  for (std::size_t c = 0; c < spec.channels.size(); ++c) {
    for (std::size_t i = 0; i < x.size() && i < result.residuals.size(); ++i) {
      if (channel[i] != static_cast<double>(c + 1)) continue;
      g << number(x[i]) << " " << number(result.residuals[i] * (standardised ? ds.sqrt_weight(i) : 1.0)) << "\n";
    }
    g << "e\n";
  }
  g << "unset multiplot\n";
  return g.str();
}

// The plot of a model with several inputs (e.g. swimmer's d, a, w): its LAST input on the x axis,
// one series per combination of the others (swimmer: one per amplitude setting), one panel per channel
// the data hold; the fitted values at the data's own rows, joined along x (no curve between them:
// each is a solve of its own), and the residuals below, standardised (r_i/σ_i) when the card gave sigmas.
std::string operating_points_script(const models::Model& model, const core::Dataset& ds, const core::FitResult& result,
                                    const std::string& path) {
  const auto& spec = model.spec;
  const std::string& xname = spec.inputs.back().name;
  const std::string xunit = ds.data.units.count(xname) ? ds.data.units.at(xname) : spec.inputs.back().si_unit;
  const auto& x = ds.data.variable(xname);
  const auto& y = ds.data.variable(spec.output.name);
  const std::size_t n = std::min(x.size(), result.residuals.size());
  std::vector<double> channel(n, 1.0);
  if (!spec.channels.empty()) channel.assign(ds.data.variable(spec.channel_variable).begin(), ds.data.variable(spec.channel_variable).begin() + n);
  std::vector<double> channels(channel.begin(), channel.end());
  std::sort(channels.begin(), channels.end());
  channels.erase(std::unique(channels.begin(), channels.end()), channels.end());
  // The series: the other inputs' values, as a label.
  std::vector<std::string> label(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k + 1 < spec.inputs.size(); ++k) {
      label[i] += (k ? ", " : "") + spec.inputs[k].name + " = " + short_number(ds.data.variable(spec.inputs[k].name)[i]);
    }
  }
  std::vector<std::string> series(label);
  std::sort(series.begin(), series.end());
  series.erase(std::unique(series.begin(), series.end()), series.end());
  const auto rows_of = [&](double c, const std::string& s) {
    std::vector<std::size_t> rows;
    for (std::size_t i = 0; i < n; ++i) {
      if (channel[i] == c && label[i] == s) rows.push_back(i);
    }
    std::sort(rows.begin(), rows.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
    return rows;
  };
  std::ostringstream g;
  const std::size_t panels = channels.size() + 1;
  g << "set terminal svg size 900," << 260 * panels + 60 << " dynamic noenhanced font 'sans,12' background rgb 'white'\n";
  g << "set output " << quoted(path) << "\n";
  g << "set encoding utf8\nset grid\nset key top left\nset format y '%g'\n";
  g << "set multiplot layout " << panels << ",1 title "
    << quoted_title("fitbench: " + spec.name + " — " + (result.title.empty() ? ds.card.data_path : result.title)) << "\n";
  g << "set xlabel " << quoted(xname + " [" + xunit + "]") << "\n";
  for (const double c : channels) {
    const models::VariableSpec& ch = spec.channels.empty() ? spec.output : spec.channels[static_cast<std::size_t>(c) - 1];
    const std::string unit = spec.channels.empty() ? result.output_unit : ch.si_unit;
    g << "set ylabel " << quoted(ch.name + " [" + unit + "]") << "\nplot ";
    for (std::size_t k = 0; k < series.size(); ++k) {
      g << (k ? ", " : "") << "'-' using 1:2 with points pt " << 7 + 2 * k << " ps 0.6 lc " << k + 1 << " title "
        << quoted("data, " + series[k]) << ", '-' using 1:2 with linespoints pt 1 lw 1.5 lc " << k + 1 << " title "
        << quoted("fit (" + std::string(core::to_string(result.status)) + ")");
    }
    g << "\n";
    for (const std::string& sname : series) {
      const auto rows = rows_of(c, sname);
      for (const std::size_t i : rows) g << number(x[i]) << " " << number(y[i]) << "\n";
      g << "e\n";
      for (const std::size_t i : rows) g << number(x[i]) << " " << number(y[i] + result.residuals[i]) << "\n";
      g << "e\n";
    }
  }
  const bool standardised = ds.weighted();
  g << "set ylabel " << quoted(standardised ? "residual / σ" : "residual [" + result.output_unit + "]") << "\nplot ";
  for (std::size_t k = 0; k < channels.size(); ++k) {
    const std::string name = spec.channels.empty() ? spec.output.name : spec.channels[static_cast<std::size_t>(channels[k]) - 1].name;
    g << (k ? ", " : "") << "'-' using 1:2 with points pt " << 7 + 2 * k << " ps 0.6 title " << quoted(name);
  }
  g << ", 0 with lines lc rgb 'black' notitle\n";
  for (const double c : channels) {
    for (std::size_t i = 0; i < n; ++i) {
      if (channel[i] == c) g << number(x[i]) << " " << number(result.residuals[i] * (standardised ? ds.sqrt_weight(i) : 1.0)) << "\n";
    }
    g << "e\n";
  }
  g << "unset multiplot\n";
  return g.str();
}

}  // namespace

bool gnuplot_available() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }

void plot_fit_svg(const models::Model& model, const core::Dataset& ds, const core::FitResult& result,
                  const std::string& path) {
  const auto& spec = model.spec;
  if (!gnuplot_available()) throw InputError(path, "gnuplot not found: install it (Debian: apt-get install gnuplot-nox)");
  if (spec.inputs.size() > 1) {
    detail::run_gnuplot(operating_points_script(model, ds, result, path), path);
    return;
  }
  const bool has_log_channel = std::any_of(spec.channels.begin(), spec.channels.end(),
                                           [](const models::VariableSpec& c) { return c.logarithmic; });
  if (has_log_channel) {
    detail::run_gnuplot(channel_panels_script(model, ds, result, path), path);
    return;
  }
  const std::string& xname = spec.inputs[0].name;
  const std::string& yname = spec.output.name;
  const auto& x = ds.data.variable(xname);
  const auto& y = ds.data.variable(yname);
  const std::string xunit = ds.data.units.count(xname) ? ds.data.units.at(xname) : spec.inputs[0].si_unit;
  const std::string yunit = result.output_unit;

  // The fitted curve on a dense grid over the data's input range.
  const models::Observations grid = detail::curve_grid(spec, ds.data, kCurvePoints);
  const auto& gx = grid.variable(xname);
  const std::vector<double> p = result.values();

  std::ostringstream g;
  g << "set terminal svg size 900,720 dynamic noenhanced font 'sans,12' background rgb 'white'\n";
  g << "set output " << quoted(path) << "\n";
  g << "set encoding utf8\nset grid\nset key top right\nset format y '%g'\n";
  g << "set multiplot layout 2,1 title " << quoted_title("fitbench: " + spec.name + " — " +
                                                         (result.title.empty() ? ds.card.data_path : result.title))
    << "\n";
  g << "set xlabel " << quoted(xname + " [" + xunit + "]") << "\n";
  g << "set ylabel " << quoted(yname + " [" + yunit + "]") << "\n";
  g << "plot '-' using 1:2 with points pt 7 ps 0.5 lc rgb '#1f77b4' title 'data', "
       "'-' using 1:2 with lines lw 2 lc rgb '#d62728' title 'fit (" << core::to_string(result.status) << ")'\n";
  for (std::size_t i = 0; i < x.size(); ++i) g << number(x[i]) << " " << number(y[i]) << "\n";
  g << "e\n";
  for (std::size_t i = 0; i < gx.size(); ++i) {
    const double yv = model.predict(grid, i, p);
    if (std::isfinite(gx[i]) && std::isfinite(yv)) {
      g << number(gx[i]) << " " << number(yv) << "\n";
    } else {
      g << "\n";  // a break in the line (between channels, or where the model is undefined)
    }
  }
  g << "e\n";
  g << "set ylabel " << quoted("residual [" + yunit + "]") << "\n";
  g << "plot '-' using 1:2 with points pt 7 ps 0.4 lc rgb '#1f77b4' title "
    << quoted("prediction − observation, rmse " + short_number(result.metrics.rmse) + " " + yunit)
    << ", 0 with lines lc rgb 'black' notitle\n";
  for (std::size_t i = 0; i < x.size() && i < result.residuals.size(); ++i) {
    g << number(x[i]) << " " << number(result.residuals[i]) << "\n";
  }
  g << "e\nunset multiplot\n";

  detail::run_gnuplot(g.str(), path);
}

namespace detail {

std::string quoted(const std::string& s) {
  // A line break would end gnuplot's command and start another (a card's title could run a shell
  // command through gnuplot's system()): control characters become spaces.
  std::string out = "'";
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    out += (c == '\'') ? std::string("''") : (u < 0x20 || u == 0x7f) ? std::string(" ") : std::string(1, c);
  }
  return out + "'";
}

std::string quoted_title(const std::string& s) {
  const auto characters = [](const std::string& text) {
    std::size_t n = 0;
    for (char c : text) n += (static_cast<unsigned char>(c) & 0xC0) != 0x80;  // not a continuation byte
    return n;
  };
  std::vector<std::string> lines{""};
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t end = std::min(s.find(' ', start), s.size());
    const std::string word = s.substr(start, end - start);
    std::string& line = lines.back();
    if (!line.empty() && characters(line) + 1 + characters(word) > kTitleLineCharacters) {
      lines.push_back(word);
    } else {
      line += (line.empty() ? "" : " ") + word;
    }
    start = end + 1;
  }
  std::string out;
  for (std::size_t k = 0; k < lines.size(); ++k) out += std::string(k ? ".\"\\n\"." : "") + detail::quoted(lines[k]);
  return out;
}

std::string number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

models::Observations curve_grid(const models::ModelSpec& spec, const models::Observations& data, std::size_t points) {
  models::Observations grid;
  grid.constants = data.constants;
  grid.units = data.units;
  const std::string& xname = spec.inputs.front().name;
  const auto& x = data.variable(xname);
  const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
  auto& gx = grid.variables[xname];
  const std::size_t channels = spec.channels.empty() ? 1 : spec.channels.size();
  std::vector<double> channel;
  for (std::size_t c = 0; c < channels; ++c) {
    if (c > 0) {
      gx.push_back(std::numeric_limits<double>::quiet_NaN());
      channel.push_back(static_cast<double>(c));
    }
    for (std::size_t i = 0; i < points; ++i) {
      gx.push_back(*lo + (*hi - *lo) * static_cast<double>(i) / static_cast<double>(points - 1));
      channel.push_back(static_cast<double>(c + 1));
    }
  }
  if (!spec.channels.empty()) grid.variables[spec.channel_variable] = channel;
  auto& gy = grid.variables[spec.output.name];
  gy.assign(gx.size(), 0.0);
  for (std::size_t i = 0; i < gy.size(); ++i) {
    const double c = spec.channels.empty() ? 0.0 : channel[i];
    if (c >= 1 && spec.channels[static_cast<std::size_t>(c) - 1].logarithmic) gy[i] = 1.0;  // predict() needs a positive placeholder
  }
  return grid;
}

void run_gnuplot(const std::string& script, const std::string& path) {
  // gnuplot's own messages (warnings, errors) go to a scratch file, not to the user's terminal: on
  // failure the first of them becomes part of the error; on success they are dropped.
  // A temporary never committed: removed on return and on SIGINT/SIGTERM (io/files.h).
  std::error_code ec;
  const std::filesystem::path scratch_folder = std::filesystem::temp_directory_path(ec);
  const io::TemporaryFile messages(((ec ? std::filesystem::path("/tmp") : scratch_folder) / "fitbench-gnuplot").string());
  const std::string& messages_path = messages.path();
  std::string quoted = "'";
  for (char c : messages_path) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  quoted += "'";
  FILE* pipe = popen(("gnuplot > /dev/null 2>" + quoted).c_str(), "w");
  if (!pipe) throw InputError(path, "cannot start gnuplot");
  std::fwrite(script.data(), 1, script.size(), pipe);
  const int status = pclose(pipe);
  std::string first_message;
  if (status != 0) {
    std::ifstream in(messages_path);
    std::string line;
    while (first_message.empty() && std::getline(in, line)) {
      for (char c : line) {
        if (static_cast<unsigned char>(c) >= 0x20 && c != 0x7f) first_message += c;
      }
      first_message.erase(0, first_message.find_first_not_of(" ^"));
    }
  }
  if (status != 0) {
    std::remove(path.c_str());
    throw InputError(path, "gnuplot failed (exit status " + std::to_string(WEXITSTATUS(status)) + ")" +
                               (first_message.empty() ? "" : ": " + first_message));
  }
}

}  // namespace detail
}  // namespace fitbench::report
