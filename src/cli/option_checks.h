#pragma once
// Internal to src/cli: checks of command-line values that CLI11 would otherwise convert silently
// (it wraps "-5" into a huge unsigned count, saturates a seed beyond 64 bits, and lets "nan" through a
// CLI::Range), and the one-line form of CLI11's own errors.
#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

namespace fitbench::cli {

// A whole number in [lo, hi], digits only (no sign, no exponent), checked on the text before
// conversion. Its message reads "'-5' is not a whole number from 2 to 100000000".
CLI::Validator whole_number(std::uint64_t lo, std::uint64_t hi);

// A finite decimal number (not "nan", "inf" or out of double's range).
CLI::Validator finite_number();

// Throws InputError("<command> <option>", "the path is empty: give a file name") when an option
// that names a file or folder (-o, --plot, --report, --plots, --card, --from, DATA, ...) was given
// as "" in any parsed (sub)command: an empty path would otherwise read as "not given".
void refuse_empty_paths(const CLI::App& app);

// CLI11's error `e` as fitbench prints errors: "fitbench: error: <what> (see fitbench <command> --help)",
// one line. `command` is the subcommand on the command line, empty if none.
std::string parse_error_line(const CLI::ParseError& e, const std::string& command);

}  // namespace fitbench::cli
