#pragma once
// The three kinds of error in fitbench (see DEVELOPERS.md, "How the code should feel" §6):
//
//  1. Programmer bugs (a broken invariant inside fitbench) are caught by assert().
//  2. Bad data or configuration (a malformed file, a card field that breaks a rule, a unit of the
//     wrong dimension, ...) throw fitbench::InputError. Its message names where the problem is (file
//     and line, or card field), the offending value and the rule broken, and when possible a remedy.
//     The CLI maps it to exit code 2 and writes nothing.
//  3. The solver's outcome (converged / not converged / failed) is never an exception: it is a status
//     in the FitResult. The CLI maps a fit that did not converge to exit code 1.
#include <sstream>
#include <stdexcept>
#include <string>

namespace fitbench {

// Exit codes of the `fitbench` command line.
inline constexpr int kExitSuccess = 0;
inline constexpr int kExitFitFailed = 1;   // the fit ran but failed or did not converge
inline constexpr int kExitBadInput = 2;    // bad input, configuration or usage
inline constexpr int kExitInternal = 3;    // an unexpected internal error (a bug: please report it)

// Bad data or configuration. `where` locates the problem, e.g. "data.csv:12" or
// "card data.json: columns.U.unit"; `problem` says what is wrong and how to fix it.
// what() is "<where>: <problem>".
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& where, const std::string& problem)
      : std::runtime_error(where.empty() ? problem : where + ": " + problem),
        where_(where),
        problem_(problem) {}
  const std::string& where() const { return where_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string where_;
  std::string problem_;
};

// A number as error messages show it: 12 significant digits, "inf" and "nan" as such.
inline std::string format_number(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

}  // namespace fitbench
