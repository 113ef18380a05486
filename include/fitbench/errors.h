#pragma once
// The three kinds of error in fitbench (see DEVELOPERS.md, "How the code should feel" §6):
//
//  1. Programmer bugs (a broken invariant inside fitbench) are caught by assert(), compiled in and
//     run by the instrumented stage of tools/test.sh (Release builds define NDEBUG); the registry's
//     rules, which hold for the whole program, are checked in every build (std::logic_error,
//     models/registry.h).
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

// `text` safe to show on a terminal: control characters (ESC, CR, ..., the C1 controls), bidirectional
// overrides and bytes that are not valid UTF-8 become \xNN escapes; everything else, including valid
// multi-byte UTF-8, is kept. Messages that
// quote a file's contents (a cell, a header, a unit) pass them through here.
inline std::string printable(const std::string& text) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  const auto escape = [&](unsigned char c) {
    out += "\\x";
    out += hex[c >> 4];
    out += hex[c & 15];
  };
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x80) {
      if (c < 0x20 || c == 0x7f) {
        escape(c);
      } else {
        out += static_cast<char>(c);
      }
      ++i;
      continue;
    }
    // The length of a well-formed sequence and the range of its second byte (RFC 3629, table 3-7 of Unicode).
    std::size_t length = 0;
    unsigned char lo = 0x80, hi = 0xbf;
    if (c >= 0xc2 && c <= 0xdf) length = 2;
    else if (c == 0xe0) length = 3, lo = 0xa0;
    else if (c >= 0xe1 && c <= 0xec) length = 3;
    else if (c == 0xed) length = 3, hi = 0x9f;
    else if (c >= 0xee && c <= 0xef) length = 3;
    else if (c == 0xf0) length = 4, lo = 0x90;
    else if (c >= 0xf1 && c <= 0xf3) length = 4;
    else if (c == 0xf4) length = 4, hi = 0x8f;
    bool ok = length > 0 && i + length <= n;
    for (std::size_t k = 1; ok && k < length; ++k) {
      const auto b = static_cast<unsigned char>(text[i + k]);
      ok = k == 1 ? (b >= lo && b <= hi) : (b >= 0x80 && b <= 0xbf);
    }
    // C1 controls (U+0080..U+009F, e.g. U+009B, a one-byte CSI) and the bidirectional overrides and
    // isolates (U+202A..U+202E, U+2066..U+2069) can also rewrite what a terminal shows.
    const auto b1 = ok && length > 1 ? static_cast<unsigned char>(text[i + 1]) : 0;
    const auto b2 = ok && length > 2 ? static_cast<unsigned char>(text[i + 2]) : 0;
    const bool c1 = ok && c == 0xc2 && b1 <= 0x9f;
    const bool bidi = ok && c == 0xe2 && ((b1 == 0x80 && b2 >= 0xaa && b2 <= 0xae) || (b1 == 0x81 && b2 >= 0xa6 && b2 <= 0xa9));
    if (ok && !c1 && !bidi) {
      out.append(text, i, length);
      i += length;
    } else if (c1 || bidi) {
      for (std::size_t k = 0; k < length; ++k) escape(static_cast<unsigned char>(text[i + k]));
      i += length;
    } else {
      escape(c);
      ++i;
    }
  }
  return out;
}

// A number as error messages show it: 12 significant digits, "inf" and "nan" as such.
inline std::string format_number(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

}  // namespace fitbench
