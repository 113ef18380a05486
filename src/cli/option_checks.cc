#include "option_checks.h"

#include <charconv>
#include <cmath>
#include <set>
#include <system_error>

#include "fitbench/errors.h"

namespace fitbench::cli {

CLI::Validator whole_number(std::uint64_t lo, std::uint64_t hi) {
  const std::string range = std::to_string(lo) + " to " + std::to_string(hi);
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        std::uint64_t v = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, v);
        if (text.empty() || ptr != end || (ec != std::errc() && ec != std::errc::result_out_of_range)) {
          return "'" + text + "' is not a whole number from " + range;
        }
        if (ec == std::errc::result_out_of_range || v < lo || v > hi) return "'" + text + "' is outside " + range;
        return std::string();
      },
      "INT in " + range);
}

CLI::Validator finite_number() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double v = 0.0;
        const char* begin = text.data();
        const char* end = begin + text.size();
        if (begin != end && *begin == '+') ++begin;  // from_chars takes no '+'
        const auto [ptr, ec] = std::from_chars(begin, end, v);
        if (text.empty() || ptr != end || ec != std::errc() || !std::isfinite(v)) {
          return "'" + text + "' is not a finite number";
        }
        return std::string();
      },
      "NUMBER");
}

void refuse_empty_paths(const CLI::App& app) {
  static const std::set<std::string> kPathOptions = {"--output", "--plot",  "--report", "--plots",    "--card",
                                                     "--from",   "--joint", "--truth",  "--drag",     "--nist",
                                                     "--datasets", "DATA", "DIR",      "FIT"};
  for (const CLI::App* sub : app.get_subcommands()) {
    for (const CLI::Option* option : sub->get_options()) {
      if (option->count() == 0 || kPathOptions.count(option->get_name()) == 0) continue;
      for (const auto& given : option->results()) {
        if (given.empty()) {
          throw InputError(sub->get_name() + " " + option->get_name(), "the path is empty: give a file or folder name");
        }
      }
    }
    refuse_empty_paths(*sub);
  }
}

std::string parse_error_line(const CLI::ParseError& e, const std::string& command) {
  std::string what = e.what();
  for (char& c : what) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  while (!what.empty() && what.back() == ' ') what.pop_back();
  return "fitbench: error: " + what + " (see fitbench " + (command.empty() ? "" : command + " ") + "--help)";
}

}  // namespace fitbench::cli
