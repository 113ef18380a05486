// The NIST StRD reader (io/nist.h): a small file in the NIST layout written here (LF and CRLF),
// malformed variants of it (each an InputError naming file and line), and all 27 NIST files in
// place in ../shared/nist (relative to the repository root; skipped, with a message, when absent).
#include "fitbench/io/nist.h"

#include <cctype>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "fitbench/errors.h"
#include "fitbench/models/nist.h"

#include "../support/example_data.h"

namespace fitbench::io {
namespace {

const std::filesystem::path kNistDir = std::filesystem::path(FITBENCH_SOURCE_DIR) / ".." / "shared" / "nist";

// A made-up problem in the NIST layout (LF line ends; line numbers on the right are the file's).
const std::string kToy =
    "NIST/ITL StRD\n"                                                             // 1
    "Dataset Name:  Toy1              (Toy1.dat)\n"                               // 2
    "\n"                                                                          // 3
    "File Format:   ASCII\n"                                                      // 4
    "               Starting Values   (lines 21 to 22)\n"                         // 5
    "               Certified Values  (lines 21 to 27)\n"                         // 6
    "               Data              (lines 30 to 32)\n"                         // 7
    "\n"                                                                          // 8
    "Procedure:     Nonlinear Least Squares Regression\n"                         // 9
    "\n"                                                                          // 10
    "Data:          1 Response  (y = volume)\n"                                   // 11
    "               1 Predictor (x = pressure)\n"                                 // 12
    "               3 Observations\n"                                             // 13
    "               Lower Level of Difficulty\n"                                  // 14
    "               Generated Data\n"                                             // 15
    "\n"                                                                          // 16
    "Model:         Exponential Class\n"                                          // 17
    "               2 Parameters (b1 and b2)\n"                                   // 18
    "               y = b1*(1-exp[-b2*x])  +  e\n"                                // 19
    "          Starting values                  Certified Values\n"               // 20
    "  b1 =   1.0         2           1.5000000000E+00  1.0E-01\n"                // 21
    "  b2 =   0.1         .2          2.5000000000E-01  1.0E-02\n"                // 22
    "\n"                                                                          // 23
    "Residual Sum of Squares:                    1.0000000000E-02\n"              // 24
    "Residual Standard Deviation:                1.0000000000E-01\n"              // 25
    "Degrees of Freedom:                                1\n"                      // 26
    "Number of Observations:                            3\n"                      // 27
    "\n"                                                                          // 28
    "Data:   y               x\n"                                                 // 29
    "      0.33E0      1.0E0\n"                                                   // 30
    "      0.59E0      2.0E0\n"                                                   // 31
    "      0.79E0      3.0E0\n";                                                  // 32

std::string crlf(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '\n') out += '\r';
    out += c;
  }
  return out;
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// Without whitespace.
std::string squeeze(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (!std::isspace(static_cast<unsigned char>(c))) out += c;
  }
  return out;
}

// The InputError's where() for a malformed variant of the toy file.
std::string error_where(const std::string& text, std::string* problem = nullptr) {
  try {
    parse_nist(text, "toy.dat");
  } catch (const InputError& e) {
    if (problem) *problem = e.problem();
    return e.where();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

TEST(NistReader, ReadsEveryPart) {
  const NistProblem p = parse_nist(kToy, "toy.dat");
  EXPECT_EQ(p.path, "toy.dat");
  EXPECT_EQ(p.name, "Toy1");
  EXPECT_EQ(p.difficulty, "Lower");
  EXPECT_EQ(p.model_text, "Exponential Class\n2 Parameters (b1 and b2)\ny = b1*(1-exp[-b2*x])  +  e");
  ASSERT_EQ(p.num_parameters, 2u);
  ASSERT_EQ(p.parameters.size(), 2u);
  EXPECT_EQ(p.parameters[0].name, "b1");
  EXPECT_EQ(p.parameters[1].name, "b2");
  EXPECT_EQ(p.parameters[1].line, 22);
  EXPECT_EQ(p.start(1), (std::vector<double>{1.0, 0.1}));
  EXPECT_EQ(p.start(2), (std::vector<double>{2.0, 0.2}));
  EXPECT_EQ(p.certified_values(), (std::vector<double>{1.5, 0.25}));
  EXPECT_EQ(p.parameters[0].certified_sd, 0.1);
  EXPECT_EQ(p.certified_ssr, 0.01);
  EXPECT_EQ(p.residual_sd, 0.1);
  EXPECT_EQ(p.degrees_of_freedom, 1);
  EXPECT_EQ(p.num_observations, 3u);
  EXPECT_EQ(p.response, "y");
  EXPECT_EQ(p.predictors, (std::vector<std::string>{"x"}));
  EXPECT_EQ(p.y, (std::vector<double>{0.33, 0.59, 0.79}));
  ASSERT_EQ(p.x.size(), 1u);
  EXPECT_EQ(p.x[0], (std::vector<double>{1.0, 2.0, 3.0}));
  EXPECT_EQ(p.data_lines, (std::vector<int>{30, 31, 32}));
}

TEST(NistReader, CrlfAndLfGiveTheSameProblem) {
  const NistProblem lf = parse_nist(kToy, "toy.dat");
  const NistProblem cr = parse_nist(crlf(kToy), "toy.dat");
  EXPECT_EQ(cr.name, lf.name);
  EXPECT_EQ(cr.model_text, lf.model_text);
  EXPECT_EQ(cr.certified_values(), lf.certified_values());
  EXPECT_EQ(cr.y, lf.y);
  EXPECT_EQ(cr.x, lf.x);
  EXPECT_EQ(cr.data_lines, lf.data_lines);
  // Trailing blank lines are fine.
  EXPECT_EQ(parse_nist(crlf(kToy) + "\r\n\r\n", "toy.dat").y, lf.y);
}

TEST(NistReader, TwoPredictorColumns) {
  std::string text = replace(kToy, "1 Predictor (x = pressure)", "2 Predictors (x1 = time; x2 = temperature)");
  text = replace(text, "Data:   y               x\n", "Data:   y       x1      x2\n");
  text = replace(text, "0.33E0      1.0E0\n", "0.33E0      1.0E0   180\n");
  text = replace(text, "0.59E0      2.0E0\n", "0.59E0      2.0E0   225\n");
  text = replace(text, "0.79E0      3.0E0\n", "0.79E0      3.0E0   250\n");
  const NistProblem p = parse_nist(text, "toy.dat");
  EXPECT_EQ(p.predictors, (std::vector<std::string>{"x1", "x2"}));
  ASSERT_EQ(p.x.size(), 2u);
  EXPECT_EQ(p.x[0], (std::vector<double>{1.0, 2.0, 3.0}));
  EXPECT_EQ(p.x[1], (std::vector<double>{180.0, 225.0, 250.0}));
}

TEST(NistReader, MalformedFilesNameFileAndLine) {
  std::string problem;
  EXPECT_EQ(error_where("", &problem), "toy.dat");
  EXPECT_EQ(problem, "file is empty");
  EXPECT_EQ(error_where("x,y\n1,2\n", &problem), "toy.dat:1");
  EXPECT_NE(problem.find("not a NIST StRD file"), std::string::npos) << problem;
  // A parameter line with a number missing.
  EXPECT_EQ(error_where(replace(kToy, "0.1         .2  ", "0.1             "), &problem), "toy.dat:22");
  EXPECT_NE(problem.find("b2 needs 4 numbers"), std::string::npos) << problem;
  EXPECT_NE(problem.find("got 3"), std::string::npos) << problem;
  // A non-numeric starting value.
  EXPECT_EQ(error_where(replace(kToy, "1.0         2  ", "1.0         two"), &problem), "toy.dat:21");
  EXPECT_NE(problem.find("'two'"), std::string::npos) << problem;
  // Fewer parameter lines than the model declares.
  EXPECT_EQ(error_where(replace(kToy, "2 Parameters (b1 and b2)", "3 Parameters (b1 to b3)"), &problem), "toy.dat:23");
  EXPECT_NE(problem.find("expected parameter line b3"), std::string::npos) << problem;
  // More.
  EXPECT_EQ(error_where(replace(kToy, "2 Parameters (b1 and b2)", "1 Parameter  (b1)"), &problem), "toy.dat:22");
  EXPECT_NE(problem.find("more parameter lines"), std::string::npos) << problem;
  // A data row with a stray cell, and one with a non-number.
  EXPECT_EQ(error_where(replace(kToy, "0.59E0      2.0E0", "0.59E0      2.0E0  7"), &problem), "toy.dat:31");
  EXPECT_NE(problem.find("data row has 3 numbers, expected 2"), std::string::npos) << problem;
  EXPECT_EQ(error_where(replace(kToy, "0.79E0      3.0E0", "0.79E0      3.0x0"), &problem), "toy.dat:32");
  EXPECT_NE(problem.find("'3.0x0'"), std::string::npos) << problem;
  EXPECT_EQ(error_where(replace(kToy, "0.79E0      3.0E0", "nan      3.0E0"), &problem), "toy.dat:32");
  // A row missing: the count says 3.
  EXPECT_EQ(error_where(replace(kToy, "      0.79E0      3.0E0\n", ""), &problem), "toy.dat:27");
  EXPECT_NE(problem.find("says 3 observations, the data block has 2 data rows"), std::string::npos) << problem;
  // The description disagrees with the count.
  EXPECT_EQ(error_where(replace(kToy, "  3 Observations", "  4 Observations"), &problem), "toy.dat:13");
  // The file format's line ranges disagree with where the parts are.
  EXPECT_EQ(error_where(replace(kToy, "(lines 30 to 32)", "(lines 30 to 33)"), &problem), "toy.dat:7");
  EXPECT_NE(problem.find("for the data, they are on lines 30 to 32"), std::string::npos) << problem;
  EXPECT_EQ(error_where(replace(kToy, "(lines 21 to 22)", "(lines 41 to 42)"), &problem), "toy.dat:5");
  EXPECT_EQ(error_where(replace(kToy, "(lines 21 to 27)", "(lines 21 to)"), &problem), "toy.dat:6");
  // A data header naming two predictors where the description declares one.
  EXPECT_EQ(error_where(replace(kToy, "Data:   y               x\n", "Data:   y   x1   x2\n"), &problem), "toy.dat:29");
  EXPECT_NE(problem.find("names 2 predictor column(s)"), std::string::npos) << problem;
  // Missing parts.
  EXPECT_EQ(error_where(replace(kToy, "Residual Sum of Squares:", "Residual Sum:"), &problem), "toy.dat");
  EXPECT_NE(problem.find("Residual Sum of Squares:"), std::string::npos) << problem;
  EXPECT_EQ(error_where(replace(kToy, "Data:   y               x\n", "\n"), &problem), "toy.dat");
  EXPECT_NE(problem.find("no data header line"), std::string::npos) << problem;
  EXPECT_EQ(error_where(replace(kToy, "Dataset Name:  Toy1              (Toy1.dat)", "Name: Toy1"), &problem), "toy.dat");
  EXPECT_EQ(error_where(replace(kToy, "Degrees of Freedom:                                1",
                                "Degrees of Freedom:                                1.5"),
                        &problem),
            "toy.dat:26");
  // Found by the fuzzer (tests/fuzz/nist_fuzz.cc): a count beyond int made the conversion undefined.
  EXPECT_EQ(error_where(replace(kToy, "Degrees of Freedom:                                1",
                                "Degrees of Freedom:                                1.77778e128"),
                        &problem),
            "toy.dat:26");
  EXPECT_EQ(problem, "degrees of freedom must be a positive integer up to 1e9");
  EXPECT_EQ(error_where(replace(kToy, "Number of Observations:                            3",
                                "Number of Observations:                            1e300"),
                        &problem),
            "toy.dat:27");
}

TEST(NistReader, MissingFileIsAnInputError) {
  try {
    read_nist("/nonexistent/Misra1a.dat");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "/nonexistent/Misra1a.dat");
    EXPECT_EQ(e.problem(), "cannot open the NIST .dat file: No such file or directory");
  }
}

class NistReaderFiles : public testing_support::ScratchFolderTest {};

TEST_F(NistReaderFiles, ReadsFromDiskLikeFromMemory) {
  const auto path = dir_ / "Toy1.dat";
  testing_support::write_bytes(path, crlf(kToy));
  const NistProblem p = read_nist(path.string());
  EXPECT_EQ(p.path, path.string());
  EXPECT_EQ(p.y, parse_nist(kToy, "toy.dat").y);
  testing_support::write_bytes(path, replace(crlf(kToy), "0.59E0", "0.59E0 0.1"));
  try {
    read_nist(path.string());
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), path.string() + ":31");
  }
}

// The 27 NIST files themselves.
TEST(NistReader, ReadsAllTwentySevenNistFiles) {
  if (!std::filesystem::is_directory(kNistDir)) {
    GTEST_SKIP() << "NIST StRD files not found in " << kNistDir.string() << ": skipping the NIST reader check";
  }
  int files = 0;
  for (const auto& model : models::nist_models()) {
    SCOPED_TRACE(model.spec.name);
    const NistProblem p = read_nist((kNistDir / (model.spec.name + ".dat")).string());
    ++files;
    EXPECT_EQ(p.name, model.spec.name);
    EXPECT_EQ(p.num_parameters, model.num_parameters());
    EXPECT_EQ(p.parameters.size(), model.num_parameters());
    EXPECT_EQ(p.y.size(), p.num_observations);
    EXPECT_EQ(p.data_lines.front(), 61);  // every NIST file: data on lines 61 onwards
    EXPECT_EQ(p.parameters.front().line, 41);
    // The model's equation is the file's, up to spacing and line breaks (Roszman1's notes on pi
    // after the equation aside).
    std::string equation = squeeze(model.spec.equation);
    equation = equation.substr(0, equation.find("(pi="));
    EXPECT_NE(squeeze(p.model_text).find(equation + "+e"), std::string::npos)
        << p.model_text << "\nvs " << model.spec.equation;
    EXPECT_TRUE(p.difficulty == "Lower" || p.difficulty == "Average" || p.difficulty == "Higher") << p.difficulty;
    EXPECT_NE(model.spec.title.find(p.difficulty == "Lower" ? "lower" : p.difficulty == "Average" ? "average" : "higher"),
              std::string::npos)
        << model.spec.title;
    std::vector<std::string> inputs;
    for (const auto& v : model.spec.inputs) inputs.push_back(v.name);
    EXPECT_EQ(p.predictors, inputs);
  }
  EXPECT_EQ(files, 27);

  // Spot checks against the files.
  const NistProblem misra = read_nist((kNistDir / "Misra1a.dat").string());
  EXPECT_EQ(misra.model_text, "Exponential Class\n2 Parameters (b1 and b2)\ny = b1*(1-exp[-b2*x])  +  e");
  EXPECT_EQ(misra.start(1), (std::vector<double>{500, 0.0001}));
  EXPECT_EQ(misra.start(2), (std::vector<double>{250, 0.0005}));
  EXPECT_EQ(misra.certified_values(), (std::vector<double>{2.3894212918E+02, 5.5015643181E-04}));
  EXPECT_EQ(misra.parameters[1].certified_sd, 7.2668688436E-06);
  EXPECT_EQ(misra.certified_ssr, 1.2455138894E-01);
  EXPECT_EQ(misra.residual_sd, 1.0187876330E-01);
  EXPECT_EQ(misra.degrees_of_freedom, 12);
  EXPECT_EQ(misra.num_observations, 14u);
  EXPECT_EQ(misra.y.front(), 10.07);
  EXPECT_EQ(misra.x[0].front(), 77.6);
  EXPECT_EQ(misra.y.back(), 81.78);
  EXPECT_EQ(misra.x[0].back(), 760.0);
  EXPECT_EQ(misra.data_lines.back(), 74);

  const NistProblem nelson = read_nist((kNistDir / "Nelson.dat").string());
  EXPECT_EQ(nelson.predictors, (std::vector<std::string>{"x1", "x2"}));
  EXPECT_EQ(nelson.y.size(), 128u);
  EXPECT_EQ(nelson.x[1].front(), 180.0);
  EXPECT_EQ(nelson.parameters[1].start2, 0.000000005);
  EXPECT_NE(nelson.model_text.find("log[y] = b1 - b2*x1 * exp[-b3*x2]"), std::string::npos);

  const NistProblem roszman = read_nist((kNistDir / "Roszman1.dat").string());
  EXPECT_NE(roszman.model_text.find("pi = 3.141592653589793238462643383279E0"), std::string::npos);
  EXPECT_EQ(roszman.parameters[0].certified, 2.0196866396E-01);  // NIST's own file (principal arctan)

  // NIST's Rat43.dat says 9 degrees of freedom (n − k = 11): recorded as given.
  const NistProblem rat43 = read_nist((kNistDir / "Rat43.dat").string());
  EXPECT_EQ(rat43.degrees_of_freedom, 9);
  EXPECT_EQ(rat43.num_observations, 15u);

  const NistProblem lanczos1 = read_nist((kNistDir / "Lanczos1.dat").string());
  EXPECT_EQ(lanczos1.certified_ssr, 1.4307867721E-25);
}

}  // namespace
}  // namespace fitbench::io
