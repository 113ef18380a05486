#pragma once
// Reading a NIST StRD nonlinear-regression problem file (the 27 `.dat` files of the NIST
// Statistical Reference Datasets, https://www.itl.nist.gov/div898/strd/nls/nls_main.shtml).
//
// The format (ASCII, CRLF line ends as distributed; LF works too), by example (Misra1a.dat):
//
//    1  NIST/ITL StRD
//    2  Dataset Name:  Misra1a           (Misra1a.dat)
//    4  File Format:   ASCII
//    5                 Starting Values   (lines 41 to 42)
//    6                 Certified Values  (lines 41 to 47)
//    7                 Data              (lines 61 to 74)
//       ...            Procedure, Description, Reference (free text)
//   25  Data:          1 Response Variable  (y = volume)
//   26                 1 Predictor Variable (x = pressure)      ("2 Predictors (x1 = ...; x2 = ...)")
//   27                 14 Observations
//   28                 Lower Level of Difficulty
//   31  Model:         Exponential Class
//   32                 2 Parameters (b1 and b2)
//   34                 y = b1*(1-exp[-b2*x])  +  e             (the equation, possibly several lines)
//   38            Starting values                  Certified Values
//   40          Start 1     Start 2           Parameter     Standard Deviation
//   41    b1 =   500         250           2.3894212918E+02  2.7070075241E+00
//   42    b2 =     0.0001      0.0005      5.5015643181E-04  7.2668688436E-06
//   44  Residual Sum of Squares:                    1.2455138894E-01
//   45  Residual Standard Deviation:                1.0187876330E-01
//   46  Degrees of Freedom:                                12
//   47  Number of Observations:                            14
//   60  Data:   y               x                              (column names: y, then x or x1 x2 ...)
//   61        10.07E0      77.6E0                              (one row per observation, to the end)
//
// The reader locates each part by its label, not by fixed line numbers, and cross-checks what the
// file says about itself: the parameter lines b1..bk (k from "k Parameters"), each with exactly four
// numbers (start 1, start 2, certified value, certified standard deviation); the data rows start on
// the line after the 'Data:   y   x' header and each holds 1 + (number of predictors) numbers; the
// row count equals "Number of Observations" and the "n Observations" of the description, and
// exceeds k; when the "File Format" block gives line ranges, the parameter and data lines are
// exactly there. The degrees of freedom are recorded as given, unchecked: NIST's own Rat43.dat
// says 9 where n − k = 11.
//
// Errors: fitbench::InputError whose where() is "<path>" (cannot open, missing part) or
// "<path>:<line>" (1-based line in the file), e.g.
//   "Misra1a.dat:42: parameter line b2 needs 4 numbers (start 1, start 2, certified value,
//    standard deviation), got 3".
#include <cstddef>
#include <string>
#include <vector>

namespace fitbench::io {

struct NistParameter {
  std::string name;         // "b1", "b2", ...
  double start1 = 0.0;      // NIST starting value 1 (far from the solution)
  double start2 = 0.0;      // NIST starting value 2 (closer)
  double certified = 0.0;   // certified value
  double certified_sd = 0.0;  // its certified standard deviation
  int line = 0;             // 1-based file line
};

struct NistProblem {
  std::string path;         // the file read
  std::string name;         // "Misra1a" (from "Dataset Name:")
  std::string difficulty;   // "Lower", "Average" or "Higher" (empty when the file does not say)
  // The "Model:" block: every line from "Model:" (label removed) up to the starting values header,
  // trimmed, blank lines dropped, joined with '\n', e.g.
  //   "Exponential Class\n2 Parameters (b1 and b2)\ny = b1*(1-exp[-b2*x])  +  e"
  std::string model_text;
  std::size_t num_parameters = 0;
  std::vector<NistParameter> parameters;  // b1..bk in order
  double certified_ssr = 0.0;             // certified residual sum of squares
  double residual_sd = 0.0;               // certified residual standard deviation
  int degrees_of_freedom = 0;
  std::size_t num_observations = 0;

  std::string response = "y";             // name of the response column
  std::vector<std::string> predictors;    // column names after y: {"x"} or {"x1", "x2"}
  std::vector<double> y;                  // response, row i
  std::vector<std::vector<double>> x;     // x[j][i]: predictor j (order of `predictors`), row i
  std::vector<int> data_lines;            // 1-based file line of row i

  // Starting values 1 or 2 (parameter order); `which` must be 1 or 2.
  std::vector<double> start(int which) const;
  std::vector<double> certified_values() const;
};

// Reads and checks the file at `path`. Throws InputError (see above).
NistProblem read_nist(const std::string& path);

// The same from the file's contents; `path` is used in messages and recorded in the result.
NistProblem parse_nist(const std::string& text, const std::string& path);

}  // namespace fitbench::io
