// SVG plots of a fit through gnuplot (src/report/plot.cc).
#include "fitbench/report/plot.h"

#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "fitbench/core/synth.h"
#include "fitbench/errors.h"
#include "fitbench/models/registry.h"

#include "../../src/report/gnuplot_script.h"
#include "../support/example_data.h"
#include "../support/shipped_fit.h"
#include "../support/common.h"

namespace fitbench::report {
namespace {

namespace fs = std::filesystem;

using testing_support::model;

using fitbench::testing_support::read_bytes;

using fitbench::testing_support::entries;

using testing_support::contains;

// The model's example grid with seeded noise, fitted.
struct Fitted {
  core::Dataset dataset;
  core::FitResult result;
};

Fitted fitted_example(const std::string& name, double sigma, const std::string& title) {
  const auto& m = model(name);
  Fitted f;
  f.dataset = testing_support::example_dataset(m, sigma, 7, false);
  core::Dataset& ds = f.dataset;
  ds.card.path = "memory.json";
  ds.card.data_path = "memory.csv";
  ds.card.title = title;
  f.result = core::fit(m, ds, core::make_parameter_table(m, ds));
  return f;
}

class PlotTest : public fitbench::testing_support::ScratchFolderTest {
 protected:
  void SetUp() override {
    if (!gnuplot_available()) {
      GTEST_SKIP() << "gnuplot is not installed (Debian: apt-get install gnuplot-nox): plot tests SKIPPED";
    }
    ScratchFolderTest::SetUp();
  }
};

TEST(GnuplotAvailable, AgreesWithTheShell) {
  const bool on_path = std::system("command -v gnuplot > /dev/null 2>&1") == 0;
  EXPECT_EQ(gnuplot_available(), on_path);
  if (!on_path) std::printf("[   NOTE   ] gnuplot is not installed: the PlotTest cases are skipped\n");
}

TEST_F(PlotTest, DragFitIsAnSvgWithLabelledAxesAndTitle) {
  const Fitted f = fitted_example("drag", 1e-4, "Drag of prototype B");
  ASSERT_TRUE(f.result.converged());
  const fs::path out = dir_ / "drag.svg.tmp";
  plot_fit_svg(model("drag"), f.dataset, f.result, out.string());
  ASSERT_TRUE(fs::is_regular_file(out));
  EXPECT_EQ(entries(dir_), (std::set<std::string>{"drag.svg.tmp"}));
  const std::string svg = read_bytes(out);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u) << svg.substr(0, 200);
  EXPECT_CONTAINS(svg, "<svg");
  EXPECT_CONTAINS(svg, "</svg>");
  EXPECT_CONTAINS(svg, "U [m/s]");
  EXPECT_CONTAINS(svg, "F [N]");
  EXPECT_CONTAINS(svg, "residual [N]");
  EXPECT_CONTAINS(svg, "fitbench: drag \xE2\x80\x94 Drag of prototype B");  // U+2014 em dash
  EXPECT_CONTAINS(svg, "fit (converged)");
}

// A Bode fit (channels with a logarithmic magnitude): a panel per channel, the level in dB re 1 m/V and
// the phase in degrees over a logarithmic frequency axis, then the residuals in units of their sigma;
// every data row drawn twice (its channel's panel, the residual panel).
TEST_F(PlotTest, BodeFitHasLevelPhaseAndStandardisedResidualPanels) {
  const auto fitted = testing_support::fit_shipped("ipmc_000_tail1");
  ASSERT_TRUE(fitted.result.converged());
  const fs::path out = dir_ / "bode.svg";
  plot_fit_svg(model("ipmc_fin"), fitted.dataset, fitted.result, out.string());
  const std::string svg = read_bytes(out);
  EXPECT_CONTAINS(svg, "mag [dB re 1 m/V]");
  EXPECT_CONTAINS(svg, "phase [deg]");
  EXPECT_CONTAINS(svg, "residual / \xCF\x83");  // U+03C3 sigma
  EXPECT_CONTAINS(svg, "f [Hz]");
  std::size_t points = 0;
  for (auto at = svg.find("xlink:href='#gpPt"); at != std::string::npos; at = svg.find("xlink:href='#gpPt", at + 1)) {
    ++points;
  }
  EXPECT_GE(points, 2 * fitted.dataset.size()) << "data and residual points";
}

// Underscores are drawn as written (noenhanced: ipmc_fin is not "ipmcfin" with a subscript f), and a
// title longer than a line is broken at spaces into lines of at most kTitleLineCharacters, each word
// kept whole, so it stays on the canvas.
TEST_F(PlotTest, TitlesKeepUnderscoresAndLongOnesAreBrokenIntoLines) {
  std::string long_title = "Ring_down of strip_A";
  for (int k = 0; k < 12; ++k) long_title += " with a long_description of the rig number " + std::to_string(k);
  const Fitted f = fitted_example("decay", 5e-6, long_title);
  ASSERT_TRUE(f.result.converged());
  const fs::path out = dir_ / "long.svg";
  plot_fit_svg(model("decay"), f.dataset, f.result, out.string());
  const std::string svg = read_bytes(out);
  EXPECT_CONTAINS(svg, "fitbench: decay \xE2\x80\x94 Ring_down of strip_A");
  // Every word of the title is drawn, and no text line of the title is longer than a line.
  std::size_t lines = 0;
  for (std::size_t at = svg.find("<text>"); at != std::string::npos; at = svg.find("<text>", at + 1)) {
    const std::size_t end = svg.find("</text>", at);
    const std::string text = svg.substr(at + 6, end - at - 6);
    if (text.find("long_description") == std::string::npos) continue;
    ++lines;
    EXPECT_LE(text.size(), report::detail::kTitleLineCharacters + 2) << text;  // + the em dash's two extra bytes
  }
  EXPECT_GE(lines, 5u);
  EXPECT_CONTAINS(svg, "of the rig number 11");
}

TEST(QuotedTitle, BreaksAtSpacesAndQuotesEachLine) {
  EXPECT_EQ(report::detail::quoted_title("a_b c"), "'a_b c'");
  const std::string word(60, 'x');
  EXPECT_EQ(report::detail::quoted_title(word + " " + word + " it's"),
            "'" + word + "'.\"\\n\".'" + word + " it''s'");
  const std::string longer(130, 'y');
  EXPECT_EQ(report::detail::quoted_title("z " + longer), "'z'.\"\\n\".'" + longer + "'");
}

TEST_F(PlotTest, WithoutATitleTheDataFileNamesThePlot) {
  const Fitted f = fitted_example("drag", 1e-4, "");
  const fs::path out = dir_ / "untitled.svg";
  plot_fit_svg(model("drag"), f.dataset, f.result, out.string());
  const std::string svg = read_bytes(out);
  EXPECT_CONTAINS(svg, "fitbench: drag \xE2\x80\x94 memory.csv");
}

TEST_F(PlotTest, DecayFitUsesTheUnitsOfItsVariables) {
  const Fitted f = fitted_example("decay", 5e-6, "Ring-down");
  ASSERT_TRUE(f.result.converged());
  const fs::path out = dir_ / "decay.svg";
  plot_fit_svg(model("decay"), f.dataset, f.result, out.string());
  const std::string svg = read_bytes(out);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_CONTAINS(svg, "t [s]");
  EXPECT_CONTAINS(svg, "y [m]");
  EXPECT_CONTAINS(svg, "residual [m]");
  EXPECT_CONTAINS(svg, "fitbench: decay \xE2\x80\x94 Ring-down");
}

TEST_F(PlotTest, ModelWithTwoInputsIsDrawnAgainstItsLastInput) {
  // A copy of drag with a second input V stands in for a model with several inputs (swimmer: d, a, w):
  // x is the last input, one series per value of the others.
  models::Model two = model("drag");
  two.spec.inputs.push_back({"V", "m/s", "second speed"});
  Fitted f = fitted_example("drag", 1e-4, "");
  f.dataset.data.variables["V"] = f.dataset.data.variable("U");
  f.dataset.data.units["V"] = "m/s";
  const fs::path out = dir_ / "two.svg";
  plot_fit_svg(two, f.dataset, f.result, out.string());
  const std::string svg = read_bytes(out);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_CONTAINS(svg, "V [m/s]");
  EXPECT_CONTAINS(svg, "data, U = ");
  EXPECT_CONTAINS(svg, "residual [N]");
}

TEST_F(PlotTest, PathInAMissingFolderMakesGnuplotFail) {
  const Fitted f = fitted_example("drag", 1e-4, "");
  const std::string path = (dir_ / "no_such_folder" / "drag.svg").string();
  bool threw_input_error = false;
  std::string where, problem;
  std::fflush(stdout);
  testing::internal::CaptureStdout();  // gnuplot's fallback output, see the next test
  try {
    plot_fit_svg(model("drag"), f.dataset, f.result, path);
  } catch (const InputError& e) {
    threw_input_error = true;
    where = e.where();
    problem = e.problem();
  } catch (...) {
  }
  std::fflush(stdout);
  testing::internal::GetCapturedStdout();
  ASSERT_TRUE(threw_input_error) << "expected fitbench::InputError";
  EXPECT_EQ(where, path);
  EXPECT_EQ(problem.rfind("gnuplot failed (exit status ", 0), 0u) << problem;
  EXPECT_NE(problem, "gnuplot failed (exit status 0)");
  EXPECT_FALSE(fs::exists(dir_ / "no_such_folder"));
  EXPECT_TRUE(entries(dir_).empty());
}

TEST_F(PlotTest, FailedPlotWritesNothingToStdout) {
  // When gnuplot cannot open the output file it keeps going and renders the SVG to ITS stdout,
  // which is fitbench's stdout: a failed plot must not dump the drawing onto the terminal.
  const Fitted f = fitted_example("drag", 1e-4, "");
  const std::string path = (dir_ / "no_such_folder" / "drag.svg").string();
  std::fflush(stdout);
  testing::internal::CaptureStdout();
  EXPECT_THROW(plot_fit_svg(model("drag"), f.dataset, f.result, path), InputError);
  std::fflush(stdout);
  const std::string printed = testing::internal::GetCapturedStdout();
  EXPECT_EQ(printed.size(), 0u) << "stdout received " << printed.size() << " bytes, starting with\n"
                                << printed.substr(0, 120);
}

}  // namespace
}  // namespace fitbench::report
