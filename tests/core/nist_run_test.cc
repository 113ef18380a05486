// The NIST StRD nonlinear-regression suite, fitted with the default options of `fitbench fit`
// from both NIST starting points: every problem must reach 6 certified digits (LRE >= 6) in every
// parameter and in the residual sum of squares. The files are read in place from ../shared/nist
// (relative to the repository root); the tests are skipped, with a message, where it is absent.
#include "fitbench/core/nist_run.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

#include "fitbench/errors.h"
#include "fitbench/models/nist.h"

namespace fitbench::core {
namespace {

const std::filesystem::path kNistDir = std::filesystem::path(FITBENCH_SOURCE_DIR) / ".." / "shared" / "nist";

#define SKIP_WITHOUT_NIST()                                                                            \
  do {                                                                                                 \
    if (!std::filesystem::is_directory(kNistDir)) {                                                    \
      GTEST_SKIP() << "NIST StRD files not found in " << kNistDir.string() << ": skipping the NIST suite"; \
    }                                                                                                  \
  } while (0)

TEST(LogRelativeError, FollowsItsDefinition) {
  EXPECT_DOUBLE_EQ(log_relative_error(1.0, 1.0), 11.0);
  EXPECT_NEAR(log_relative_error(1.001, 1.0), 3.0, 1e-9);
  EXPECT_NEAR(log_relative_error(-2.0 * (1 + 1e-7), -2.0), 7.0, 1e-6);
  EXPECT_DOUBLE_EQ(log_relative_error(1.0 + 1e-14, 1.0), 11.0);  // capped
  EXPECT_DOUBLE_EQ(log_relative_error(5.0, 1.0), 0.0);           // no digit right
  EXPECT_DOUBLE_EQ(log_relative_error(std::nan(""), 1.0), 0.0);
  EXPECT_NEAR(log_relative_error(1e-5, 0.0), 5.0, 1e-9);
}

TEST(NistRun, BuildsTheDatasetAndTableFromTheFile) {
  SKIP_WITHOUT_NIST();
  const auto problem = io::read_nist((kNistDir / "Nelson.dat").string());
  const auto& model = *models::find_nist_model("Nelson");
  const Dataset ds = nist_dataset(problem, model);
  EXPECT_EQ(ds.size(), 128u);
  EXPECT_EQ(ds.data.variable("x1").size(), 128u);
  EXPECT_EQ(ds.data.variable("x2")[0], 180.0);
  EXPECT_EQ(ds.card.data_path, problem.path);
  EXPECT_EQ(ds.line_numbers.front(), 61);
  const ParameterTable t2 = nist_parameter_table(problem, model, 2);
  ASSERT_EQ(t2.size(), 3u);
  EXPECT_EQ(t2[1].name, "b2");
  EXPECT_EQ(t2[1].initial, 0.000000005);
  EXPECT_FALSE(std::isfinite(t2[1].lower));
  EXPECT_THROW(nist_parameter_table(problem, model, 3), InputError);
}

TEST(NistRun, OutcomeJsonHasTheDocumentedKeys) {
  SKIP_WITHOUT_NIST();
  const auto problem = io::read_nist((kNistDir / "Misra1a.dat").string());
  const NistOutcome o = run_nist(problem, 2);
  const auto j = to_json(o);
  for (const char* key : {"name", "start", "parameters", "ssr", "certified_ssr", "lre_params", "lre_ssr", "status",
                          "evaluations", "seconds"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["name"], "Misra1a");
  EXPECT_EQ(j["start"], 2);
  ASSERT_EQ(j["parameters"].size(), 2u);
  EXPECT_EQ(j["parameters"][0]["name"], "b1");
  EXPECT_EQ(j["parameters"][0]["certified"], 2.3894212918E+02);
  EXPECT_EQ(j["status"], "converged");
  EXPECT_GT(o.evaluations, 0);
  EXPECT_GE(o.seconds, 0.0);
}

TEST(NistRun, UnknownDatasetNameIsAnInputError) {
  io::NistProblem p;
  p.path = "Nope.dat";
  p.name = "Nope";
  EXPECT_THROW(run_nist(p, 1), InputError);
}

// Fits all 27 problems from both starts with `options`; appends one line per problem-start to
// `table`.
std::vector<NistOutcome> run_suite(const FitOptions& options, const std::string& title, std::ostringstream& table) {
  std::vector<NistOutcome> outcomes;
  table << "NIST StRD, " << title << "\n";
  table << "problem     start  LRE params  LRE ssr  evaluations  runs  status         seconds\n";
  for (const auto& model : models::nist_models()) {
    const auto path = kNistDir / (model.spec.name + ".dat");
    if (!std::filesystem::exists(path)) {
      ADD_FAILURE() << path.string() << " is missing from the NIST folder";
      continue;
    }
    const auto problem = io::read_nist(path.string());
    for (int start : {1, 2}) {
      NistOutcome o = run_nist(problem, start, options);
      char line[200];
      std::snprintf(line, sizeof line, "%-10s  %5d  %10.1f  %7.1f  %11d  %4d  %-13s  %7.3f\n", o.name.c_str(), start,
                    o.lre_params, o.lre_ssr, o.evaluations, o.result.runs, to_string(o.status), o.seconds);
      table << line;
      if (std::getenv("FITBENCH_NIST_VERBOSE")) table << "    " << o.result.solver_message << "\n";
      outcomes.push_back(std::move(o));
    }
  }
  return outcomes;
}

// Lanczos1's certified SSR (1.4e-25) is at the level of rounding of its data: its parameters are
// scored, its SSR is not.
bool scores_ssr(const NistOutcome& o) { return o.name != "Lanczos1"; }

// The whole suite, default settings, both starts.
TEST(NistSuite, DefaultFitReachesSixCertifiedDigitsFromBothStarts) {
  SKIP_WITHOUT_NIST();
  std::ostringstream table;
  const auto outcomes = run_suite(FitOptions{}, "default fit options (fitbench fit)", table);
  int below = 0;
  for (const auto& o : outcomes) {
    const bool ok = o.lre_params >= 6.0 && (!scores_ssr(o) || o.lre_ssr >= 6.0);
    if (!ok) ++below;
    EXPECT_GE(o.lre_params, 6.0) << o.name << " start " << o.start << ": " << to_json(o).dump() << "\n"
                                 << o.result.solver_message;
    if (scores_ssr(o)) {
      EXPECT_GE(o.lre_ssr, 6.0) << o.name << " start " << o.start << ": " << to_json(o).dump();
    }
    EXPECT_EQ(o.status, FitStatus::kConverged) << o.name << " start " << o.start << ": " << o.result.solver_message;
  }
  EXPECT_EQ(outcomes.size(), 54u);
  table << below << " of " << outcomes.size() << " problem-starts below 6 digits\n";
  std::cout << table.str();
}

// The normal-equations step (--linear-solver cholesky, for long records) keeps the same bar.
TEST(NistSuite, CholeskyStepReachesSixCertifiedDigitsFromBothStarts) {
  SKIP_WITHOUT_NIST();
  std::ostringstream table;
  FitOptions cholesky;
  cholesky.linear_solver = kLinearSolverCholesky;
  const auto outcomes = run_suite(cholesky, "linear_solver cholesky", table);
  for (const auto& o : outcomes) {
    EXPECT_GE(o.lre_params, 6.0) << o.name << " start " << o.start << ": " << to_json(o).dump();
    if (scores_ssr(o)) EXPECT_GE(o.lre_ssr, 6.0) << o.name << " start " << o.start << ": " << to_json(o).dump();
    EXPECT_EQ(o.status, FitStatus::kConverged) << o.name << " start " << o.start << ": " << o.result.solver_message;
  }
  EXPECT_EQ(outcomes.size(), 54u);
  std::cout << table.str();
}

// For comparison only (nothing asserted): the options fitbench used before the NIST tuning
// (tolerances 1e-14 / 1e-16 / 1e-12 on cost / gradient / step, no restarts).
TEST(NistSuite, FormerDefaultsForComparison) {
  SKIP_WITHOUT_NIST();
  FitOptions former;
  former.function_tolerance = 1e-14;
  former.gradient_tolerance = 1e-16;
  former.parameter_tolerance = 1e-12;
  former.max_restarts = 0;
  std::ostringstream table;
  const auto outcomes = run_suite(former, "former defaults, for comparison", table);
  int below = 0;
  for (const auto& o : outcomes) below += (o.lre_params < 6.0 || (scores_ssr(o) && o.lre_ssr < 6.0)) ? 1 : 0;
  table << below << " of " << outcomes.size() << " problem-starts below 6 digits\n";
  std::cout << table.str();
}

// The restarts that the suite needs, one of each kind (fit.h, "Restarts").
TEST(NistSuite, PlateauRestartRescuesBoxBodFromStartOne) {
  SKIP_WITHOUT_NIST();
  const auto problem = io::read_nist((kNistDir / "BoxBOD.dat").string());
  // Without restarts, LM's first long step throws b2 out to where exp(-b2 x) = 0 for every x:
  // Ceres converges there (the gradient vanishes), and the fit says it stopped on a plateau.
  FitOptions none;
  none.max_restarts = 0;
  const NistOutcome stuck = run_nist(problem, 1, none);
  EXPECT_EQ(stuck.status, FitStatus::kConverged);
  EXPECT_LT(stuck.lre_params, 1.0);
  EXPECT_EQ(stuck.result.runs, 1);
  bool warned = false;
  for (const auto& w : stuck.result.warnings) warned = warned || w.find("plateau: b2 has no influence") != std::string::npos;
  EXPECT_TRUE(warned) << testing::PrintToString(stuck.result.warnings);
  // With the default restarts, b2 is reset to its initial value and the second run converges.
  const NistOutcome o = run_nist(problem, 1);
  EXPECT_EQ(o.status, FitStatus::kConverged);
  EXPECT_GE(o.lre_params, 6.0);
  EXPECT_EQ(o.result.runs, 2);
  EXPECT_NE(o.result.solver_message.find("converged on a plateau where b2 had no influence"), std::string::npos)
      << o.result.solver_message;
  for (const auto& w : o.result.warnings) EXPECT_EQ(w.find("plateau"), std::string::npos) << w;
  EXPECT_GT(o.result.total_iterations, o.result.iterations);
}

TEST(NistSuite, BudgetRestartFinishesMgh17FromStartOne) {
  SKIP_WITHOUT_NIST();
  const auto problem = io::read_nist((kNistDir / "MGH17.dat").string());
  FitOptions none;
  none.max_restarts = 0;
  const NistOutcome stopped = run_nist(problem, 1, none);
  EXPECT_EQ(stopped.status, FitStatus::kNotConverged);  // 500 iterations along a flat valley
  const NistOutcome o = run_nist(problem, 1);
  EXPECT_EQ(o.status, FitStatus::kConverged);
  EXPECT_GE(o.result.runs, 2);
  EXPECT_NE(o.result.solver_message.find("ended without converging (iteration budget): continued from its last iterate"),
            std::string::npos)
      << o.result.solver_message;
  EXPECT_GE(o.lre_params, 6.0);
  EXPECT_LE(o.result.iterations, FitOptions{}.max_iterations);
}

}  // namespace
}  // namespace fitbench::core
