#include "fitbench/io/nist.h"

#include <cassert>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iterator>
#include <optional>
#include <sstream>

#include "fitbench/errors.h"
#include "fitbench/io/files.h"

namespace fitbench::io {
namespace {

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool starts_with(const std::string& s, const std::string& prefix) { return s.compare(0, prefix.size(), prefix) == 0; }

std::vector<std::string> tokens(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  std::string t;
  while (in >> t) out.push_back(t);
  return out;
}

// Splits on LF; a CR before the LF (or a lone CR at the very end) is dropped.
std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t begin = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(begin, end - begin);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
    begin = end + 1;
  }
  return lines;
}

std::optional<double> parse_number(const std::string& token) {
  if (token.empty()) return std::nullopt;
  const char* begin = token.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (end != begin + token.size() || errno == ERANGE || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<long> parse_integer(const std::string& token) {
  const auto v = parse_number(token);
  if (!v || *v != std::floor(*v) || std::abs(*v) > 1e15) return std::nullopt;
  return static_cast<long>(*v);
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

class Parser {
 public:
  Parser(const std::string& text, const std::string& path) : path_(path), lines_(split_lines(text)) {}

  NistProblem parse() {
    NistProblem p;
    p.path = path_;
    bool blank = true;
    for (const auto& line : lines_) blank = blank && trim(line).empty();
    if (blank) throw InputError(path_, "file is empty");
    if (!starts_with(trim(lines_[0]), "NIST/ITL StRD")) {
      throw InputError(at(0), "not a NIST StRD file: the first line should be 'NIST/ITL StRD', got " +
                                  quoted(trim(lines_[0])));
    }
    parse_name(p);
    parse_file_format();
    parse_description(p);
    const std::size_t starting_header = parse_model(p);
    const std::size_t after_parameters = parse_parameters(p, starting_header);
    const std::size_t observations_line = parse_statistics(p, after_parameters);
    parse_data(p, observations_line);
    check_consistency(p, observations_line);
    return p;
  }

 private:
  struct Range {
    int first = 0, last = 0;  // 1-based file lines
    std::size_t line = 0;     // 0-based index of the "File Format" line giving it
  };

  std::string at(std::size_t index) const { return path_ + ":" + std::to_string(index + 1); }

  // Index of the first line at or after `from` whose trimmed text starts with `label`.
  std::optional<std::size_t> find(const std::string& label, std::size_t from = 0) const {
    for (std::size_t i = from; i < lines_.size(); ++i) {
      if (starts_with(trim(lines_[i]), label)) return i;
    }
    return std::nullopt;
  }

  std::size_t require(const std::string& label, std::size_t from, const std::string& what) const {
    const auto i = find(label, from);
    if (!i) throw InputError(path_, "no " + quoted(label) + " line (" + what + ")");
    return *i;
  }

  void parse_name(NistProblem& p) {
    const std::size_t i = require("Dataset Name:", 0, "the dataset name");
    const auto t = tokens(trim(lines_[i]).substr(std::string("Dataset Name:").size()));
    if (t.empty()) throw InputError(at(i), "'Dataset Name:' without a name");
    p.name = t[0];
  }

  // Optional "File Format:" block with "(lines a to b)" ranges.
  void parse_file_format() {
    const auto start = find("File Format:");
    if (!start) return;
    for (std::size_t i = *start; i < lines_.size() && i < *start + 6; ++i) {
      const std::string& line = lines_[i];
      const std::size_t paren = line.find("(lines");
      if (paren == std::string::npos) continue;
      Range r;
      r.line = i;
      if (std::sscanf(line.c_str() + paren, "(lines %d to %d)", &r.first, &r.last) != 2 || r.first <= 0 ||
          r.last < r.first) {
        throw InputError(at(i), "cannot read the line range " + quoted(trim(line.substr(paren))) +
                                    " (expected '(lines A to B)')");
      }
      const std::string what = trim(line.substr(0, paren));
      if (what.find("Starting Values") != std::string::npos) starting_range_ = r;
      else if (what.find("Certified Values") != std::string::npos) certified_range_ = r;
      else if (what.find("Data") != std::string::npos) data_range_ = r;
    }
  }

  // "Data:  1 Response ...", "k Predictor(s) ...", "n Observations", "<Level> Level of Difficulty".
  void parse_description(NistProblem& p) {
    std::optional<std::size_t> start;
    for (std::size_t i = 0; i < lines_.size() && !start; ++i) {
      const std::string t = trim(lines_[i]);
      if (!starts_with(t, "Data:")) continue;
      const auto tk = tokens(t.substr(5));
      if (!tk.empty() && parse_integer(tk[0])) start = i;
    }
    if (!start) throw InputError(path_, "no 'Data:' description block ('Data:  1 Response ...')");
    std::optional<long> responses, predictors, observations;
    for (std::size_t i = *start; i < lines_.size(); ++i) {
      std::string t = trim(lines_[i]);
      if (t.empty()) break;
      if (i == *start) t = t.substr(5);
      const auto tk = tokens(t);
      if (tk.size() >= 2 && parse_integer(tk[0])) {
        if (starts_with(tk[1], "Response")) responses = parse_integer(tk[0]);
        else if (starts_with(tk[1], "Predictor")) { predictors = parse_integer(tk[0]); predictors_line_ = i; }
        else if (starts_with(tk[1], "Observation")) { observations = parse_integer(tk[0]); description_obs_line_ = i; }
      }
      if (tk.size() >= 2 && t.find("Level of Difficulty") != std::string::npos) p.difficulty = tk[0];
    }
    if (!responses || *responses != 1) {
      throw InputError(at(*start), "the description must declare exactly 1 response ('1 Response')");
    }
    if (!predictors || *predictors < 1) {
      throw InputError(at(*start), "the description does not give the number of predictors ('1 Predictor')");
    }
    if (!observations || *observations < 1) {
      throw InputError(at(*start), "the description does not give the number of observations ('14 Observations')");
    }
    num_predictors_ = static_cast<std::size_t>(*predictors);
    description_observations_ = static_cast<std::size_t>(*observations);
  }

  // Returns the index of the "Starting values ... Certified Values" header line.
  std::size_t parse_model(NistProblem& p) {
    const std::size_t start = require("Model:", 0, "the model block");
    std::optional<std::size_t> end;
    for (std::size_t i = start + 1; i < lines_.size(); ++i) {
      if (lower(lines_[i]).find("starting values") != std::string::npos) {
        end = i;
        break;
      }
    }
    if (!end) throw InputError(at(start), "the model block is not followed by a 'Starting values' header");
    std::optional<long> k;
    for (std::size_t i = start; i < *end; ++i) {
      std::string t = trim(lines_[i]);
      if (i == start) t = trim(t.substr(6));
      if (t.empty()) continue;
      p.model_text += (p.model_text.empty() ? "" : "\n") + t;
      const auto tk = tokens(t);
      if (!k && tk.size() >= 2 && starts_with(tk[1], "Parameter")) k = parse_integer(tk[0]);
    }
    if (!k || *k < 1) {
      throw InputError(at(start), "the model block does not give the number of parameters ('2 Parameters (b1 and b2)')");
    }
    p.num_parameters = static_cast<std::size_t>(*k);
    return *end;
  }

  // Returns the index of the line after the last parameter line.
  std::size_t parse_parameters(NistProblem& p, std::size_t header) {
    const auto is_parameter_line = [](const std::string& t) {
      return t.size() >= 2 && t[0] == 'b' && std::isdigit(static_cast<unsigned char>(t[1])) &&
             t.find('=') != std::string::npos;
    };
    std::size_t i = header + 1;
    while (i < lines_.size() && !is_parameter_line(trim(lines_[i]))) ++i;
    if (i == lines_.size()) throw InputError(at(header), "no parameter lines ('b1 = ...') after this header");
    for (std::size_t k = 0; k < p.num_parameters; ++k, ++i) {
      const std::string expected = "b" + std::to_string(k + 1);
      if (i >= lines_.size()) throw InputError(path_, "the file ends before parameter line " + expected);
      const std::string t = trim(lines_[i]);
      const std::size_t eq = t.find('=');
      if (eq == std::string::npos || trim(t.substr(0, eq)) != expected) {
        throw InputError(at(i), "expected parameter line " + expected + " (the model declares " +
                                    std::to_string(p.num_parameters) + " parameters), got " + quoted(t));
      }
      const auto tk = tokens(t.substr(eq + 1));
      if (tk.size() != 4) {
        throw InputError(at(i), "parameter line " + expected +
                                    " needs 4 numbers (start 1, start 2, certified value, standard deviation), got " +
                                    std::to_string(tk.size()));
      }
      double v[4];
      for (int c = 0; c < 4; ++c) {
        const auto n = parse_number(tk[static_cast<std::size_t>(c)]);
        if (!n) throw InputError(at(i), "parameter line " + expected + ": not a number: " + quoted(tk[c]));
        v[c] = *n;
      }
      p.parameters.push_back({expected, v[0], v[1], v[2], v[3], static_cast<int>(i + 1)});
    }
    if (i < lines_.size() && is_parameter_line(trim(lines_[i]))) {
      throw InputError(at(i), "more parameter lines than the " + std::to_string(p.num_parameters) +
                                  " the model declares: " + quoted(trim(lines_[i])));
    }
    return i;
  }

  // The number after `label` on its line.
  std::pair<double, std::size_t> statistic(const std::string& label, std::size_t from) const {
    const std::size_t i = require(label, from, "after the parameter lines");
    const auto tk = tokens(trim(lines_[i]).substr(label.size()));
    const auto v = tk.size() == 1 ? parse_number(tk[0]) : std::nullopt;
    if (!v) throw InputError(at(i), quoted(label) + " must be followed by one number");
    return {*v, i};
  }

  // Returns the index of the "Number of Observations:" line.
  std::size_t parse_statistics(NistProblem& p, std::size_t from) {
    p.certified_ssr = statistic("Residual Sum of Squares:", from).first;
    p.residual_sd = statistic("Residual Standard Deviation:", from).first;
    const auto [dof, dof_line] = statistic("Degrees of Freedom:", from);
    const auto [n, n_line] = statistic("Number of Observations:", from);
    // Bounded by what a file within the size limit can hold (found by the fuzzer: 1.8e128 made the
    // conversion to int undefined).
    constexpr double kMaxCount = 1e9;
    if (dof != std::floor(dof) || dof < 1 || dof > kMaxCount) {
      throw InputError(at(dof_line), "degrees of freedom must be a positive integer up to 1e9");
    }
    if (n != std::floor(n) || n < 1 || n > kMaxCount) {
      throw InputError(at(n_line), "number of observations must be a positive integer up to 1e9");
    }
    p.degrees_of_freedom = static_cast<int>(dof);
    p.num_observations = static_cast<std::size_t>(n);
    return n_line;
  }

  void parse_data(NistProblem& p, std::size_t from) {
    std::optional<std::size_t> header;
    for (std::size_t i = from + 1; i < lines_.size() && !header; ++i) {
      const std::string t = trim(lines_[i]);
      if (!starts_with(t, "Data:")) continue;
      const auto tk = tokens(t.substr(5));
      if (!tk.empty() && !parse_number(tk[0])) header = i;
    }
    if (!header) throw InputError(path_, "no data header line ('Data:   y   x') after the certified values");
    const auto names = tokens(trim(lines_[*header]).substr(5));
    if (names[0] != "y") throw InputError(at(*header), "the first data column must be the response 'y', got " + quoted(names[0]));
    if (names.size() != 1 + num_predictors_) {
      throw InputError(at(*header), "the data header names " + std::to_string(names.size() - 1) +
                                        " predictor column(s), the description (line " +
                                        std::to_string(predictors_line_ + 1) + ") declares " +
                                        std::to_string(num_predictors_));
    }
    p.response = names[0];
    p.predictors.assign(names.begin() + 1, names.end());
    p.x.assign(num_predictors_, {});
    data_header_ = *header;
    for (std::size_t i = *header + 1; i < lines_.size(); ++i) {
      const auto tk = tokens(lines_[i]);
      if (tk.empty()) continue;
      if (tk.size() != names.size()) {
        throw InputError(at(i), "data row has " + std::to_string(tk.size()) + " numbers, expected " +
                                    std::to_string(names.size()) + " (columns y" +
                                    (num_predictors_ == 1 ? std::string(" x") : std::string(" x1 ... xk")) + ")");
      }
      for (std::size_t c = 0; c < tk.size(); ++c) {
        const auto v = parse_number(tk[c]);
        if (!v) throw InputError(at(i), "not a number in column " + quoted(names[c]) + ": " + quoted(tk[c]));
        if (c == 0) p.y.push_back(*v); else p.x[c - 1].push_back(*v);
      }
      p.data_lines.push_back(static_cast<int>(i + 1));
    }
    if (p.y.empty()) throw InputError(at(*header), "no data rows after the data header");
  }

  void check_consistency(const NistProblem& p, std::size_t observations_line) const {
    const std::size_t n = p.y.size();
    const std::string rows = std::to_string(n) + " data rows (lines " + std::to_string(p.data_lines.front()) +
                             " to " + std::to_string(p.data_lines.back()) + ")";
    if (n != p.num_observations) {
      throw InputError(at(observations_line), "says " + std::to_string(p.num_observations) +
                                                  " observations, the data block has " + rows);
    }
    if (n != description_observations_) {
      throw InputError(at(description_obs_line_), "says " + std::to_string(description_observations_) +
                                                      " observations, the data block has " + rows);
    }
    if (n <= p.num_parameters) {
      throw InputError(at(observations_line), std::to_string(n) + " observations cannot determine " +
                                                  std::to_string(p.num_parameters) + " parameters");
    }
    // The degrees of freedom are recorded as the file gives them, not checked against n − k: NIST's
    // own Rat43.dat says 9 where n − k = 11.
    const auto check = [&](const std::optional<Range>& r, int first, int last, const std::string& what) {
      if (!r) return;
      if (r->first != first || r->last != last) {
        throw InputError(at(r->line), "the file format gives lines " + std::to_string(r->first) + " to " +
                                          std::to_string(r->last) + " for the " + what + ", they are on lines " +
                                          std::to_string(first) + " to " + std::to_string(last));
      }
    };
    check(starting_range_, p.parameters.front().line, p.parameters.back().line, "starting values");
    check(certified_range_, p.parameters.front().line, static_cast<int>(observations_line + 1), "certified values");
    const bool contiguous = p.data_lines.back() - p.data_lines.front() + 1 == static_cast<int>(n);
    if (data_range_ && !contiguous) {
      throw InputError(at(data_range_->line), "the data block has blank lines between rows");
    }
    check(data_range_, p.data_lines.front(), p.data_lines.back(), "data");
    if (data_range_ && static_cast<std::size_t>(p.data_lines.front()) != data_header_ + 2) {
      throw InputError(at(data_header_ + 1), "blank line between the data header and the first row");
    }
  }

  std::string path_;
  std::vector<std::string> lines_;
  std::optional<Range> starting_range_, certified_range_, data_range_;
  std::size_t num_predictors_ = 0, description_observations_ = 0;
  std::size_t predictors_line_ = 0, description_obs_line_ = 0, data_header_ = 0;
};

}  // namespace

std::vector<double> NistProblem::start(int which) const {
  assert(which == 1 || which == 2);
  std::vector<double> v;
  for (const auto& b : parameters) v.push_back(which == 1 ? b.start1 : b.start2);
  return v;
}

std::vector<double> NistProblem::certified_values() const {
  std::vector<double> v;
  for (const auto& b : parameters) v.push_back(b.certified);
  return v;
}

NistProblem parse_nist(const std::string& text, const std::string& path) { return Parser(text, path).parse(); }

NistProblem read_nist(const std::string& path) {
  return parse_nist(read_input_file(path, "NIST .dat file", kMaxDataFileBytes).bytes, path);
}

}  // namespace fitbench::io
