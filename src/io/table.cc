// Reading delimited numeric tables (see table.h for the accepted layout and the errors).
#include "fitbench/io/table.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "fitbench/errors.h"
#include "fitbench/io/files.h"

namespace fitbench::io {
namespace {

bool is_blank_char(char c) { return c == ' ' || c == '\t' || c == '\f' || c == '\v'; }

std::string_view trim(std::string_view text) {
  while (!text.empty() && is_blank_char(text.front())) text.remove_prefix(1);
  while (!text.empty() && is_blank_char(text.back())) text.remove_suffix(1);
  return text;
}

std::string lower(std::string_view text) {
  std::string result(text);
  for (char& c : result) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return result;
}

std::string single_quoted(std::string_view text) { return "'" + printable(std::string(text)) + "'"; }

std::string at_line(const std::string& path, int line) { return path + ":" + std::to_string(line); }

// A line of the file with its 1-based line number.
struct Line {
  int number;
  std::string_view text;
};

// The lines of `content` in order, each with its 1-based number, without building a list of them
// (a data file may hold millions). "\n", "\r\n" and a lone "\r" each end a line; a last line
// without terminator counts, an empty remainder after the last terminator does not.
class LineReader {
 public:
  explicit LineReader(std::string_view content) : content_(content) {}

  bool next(Line& line) {
    if (start_ >= content_.size()) return false;
    std::size_t i = start_;
    while (i < content_.size() && content_[i] != '\n' && content_[i] != '\r') ++i;
    line = {number_++, content_.substr(start_, i - start_)};
    if (i < content_.size() && content_[i] == '\r' && i + 1 < content_.size() && content_[i + 1] == '\n') ++i;
    start_ = i + 1;
    return true;
  }

  // Lines still to come, about: the "\n" in what is left (or the "\r", in a file of lone "\r").
  std::size_t lines_left() const {
    const std::string_view rest = content_.substr(std::min(start_, content_.size()));
    const auto newlines = static_cast<std::size_t>(std::count(rest.begin(), rest.end(), '\n'));
    return newlines > 0 ? newlines + 1 : static_cast<std::size_t>(std::count(rest.begin(), rest.end(), '\r')) + 1;
  }

 private:
  std::string_view content_;
  std::size_t start_ = 0;
  int number_ = 1;
};

bool is_blank_or_comment(std::string_view line) {
  const std::string_view t = trim(line);
  return t.empty() || t.front() == '#';
}

// Splits a line into `cells` (untrimmed; the vector is reused from row to row). delimiter ' ' means runs of spaces/tabs, with leading and
// trailing whitespace ignored; any other delimiter separates cells one by one, so "1,,2" has an
// empty middle cell and "1,2," has three cells.
void split_cells(std::string_view line, char delimiter, std::vector<std::string_view>& cells) {
  cells.clear();
  if (delimiter == ' ') {
    std::size_t i = 0;
    while (true) {
      while (i < line.size() && is_blank_char(line[i])) ++i;
      if (i == line.size()) break;
      const std::size_t start = i;
      while (i < line.size() && !is_blank_char(line[i])) ++i;
      cells.push_back(line.substr(start, i - start));
    }
    return;
  }
  std::size_t start = 0;
  while (true) {
    const std::size_t end = line.find(delimiter, start);
    if (end == std::string_view::npos) {
      cells.push_back(line.substr(start));
      return;
    }
    cells.push_back(line.substr(start, end - start));
    start = end + 1;
  }
}

char detect_delimiter(std::string_view header) {
  if (header.find('\t') != std::string_view::npos) return '\t';
  if (header.find(',') != std::string_view::npos) return ',';
  if (header.find(';') != std::string_view::npos) return ';';
  return ' ';
}

std::string header_name(std::string_view cell) {
  std::string_view name = trim(cell);
  if (name.size() >= 2 && name.front() == '"' && name.back() == '"') {
    name = trim(name.substr(1, name.size() - 2));
  }
  return std::string(name);
}

// For a decimal number that std::from_chars reported out of range: true if its magnitude is too
// large (overflow to infinity), false if too small (underflow to zero). Works on the decimal order
// of magnitude: position of the first non-zero digit relative to the point, plus the exponent.
bool overflows(std::string_view text) {
  if (!text.empty() && (text.front() == '+' || text.front() == '-')) text.remove_prefix(1);
  const std::size_t e = text.find_first_of("eE");
  const std::string_view mantissa = text.substr(0, e);
  long exponent = 0;
  if (e != std::string_view::npos) {
    std::string_view digits = text.substr(e + 1);
    const bool negative = !digits.empty() && digits.front() == '-';
    if (!digits.empty() && (digits.front() == '+' || digits.front() == '-'))
      digits.remove_prefix(1);
    for (char c : digits) exponent = std::min(exponent * 10 + (c - '0'), 100000L);
    if (negative) exponent = -exponent;
  }
  const std::size_t point = std::min(mantissa.find('.'), mantissa.size());
  const std::size_t first_nonzero = mantissa.find_first_of("123456789");
  if (first_nonzero == std::string_view::npos) return false;  // zero: cannot overflow
  // order = floor(log10 |mantissa|)
  const long order = first_nonzero < point ? static_cast<long>(point - first_nonzero) - 1
                                           : -static_cast<long>(first_nonzero - point);
  return order + exponent > 0;
}

enum class CellStatus { kOk, kEmpty, kNonNumeric, kNonFinite };

// Strict decimal parsing of a trimmed cell with std::from_chars (locale-independent, so always the
// C locale's '.'): the whole text must be consumed, hexadecimal is not accepted, and an optional
// leading '+' is, although from_chars alone does not. "nan", "inf", "infinity" (any case, signed)
// and numbers that overflow a double are kNonFinite; numbers that underflow become 0, as in strtod.
CellStatus parse_cell(std::string_view text, double& value) {
  if (text.empty()) return CellStatus::kEmpty;
  std::string_view number = text;
  if (number.front() == '+') {
    number.remove_prefix(1);
    if (number.empty() || number.front() == '+' || number.front() == '-') {
      return CellStatus::kNonNumeric;
    }
  }
  const char* const end = number.data() + number.size();
  const auto [ptr, ec] = std::from_chars(number.data(), end, value, std::chars_format::general);
  if (ptr != end) return CellStatus::kNonNumeric;
  if (ec == std::errc::result_out_of_range) {
    if (overflows(number)) return CellStatus::kNonFinite;  // strtod would give +-HUGE_VAL
    value = number.front() == '-' ? -0.0 : 0.0;            // underflow: strtod gives 0
    return CellStatus::kOk;
  }
  if (ec != std::errc()) return CellStatus::kNonNumeric;
  return std::isfinite(value) ? CellStatus::kOk : CellStatus::kNonFinite;
}

}  // namespace

int Table::column_index(const std::string& name) const {
  const std::string_view wanted = trim(name);
  for (std::size_t j = 0; j < headers.size(); ++j) {
    if (headers[j] == wanted) return static_cast<int>(j);
  }
  return -1;
}

Table read_table(const std::string& path, const CsvOptions& options) {
  if (options.skip_rows < 0) {
    throw InputError(path,
                     "skip_rows must be 0 or more (got " + std::to_string(options.skip_rows) + ")");
  }
  const InputFile file = read_input_file(path, "data file", kMaxDataFileBytes);
  Table table = parse_table(file.bytes, path, options);
  table.sha256 = file.sha256;
  return table;
}

Table parse_table(std::string_view content, const std::string& path, const CsvOptions& options) {
  if (options.skip_rows < 0) {
    throw InputError(path,
                     "skip_rows must be 0 or more (got " + std::to_string(options.skip_rows) + ")");
  }
  std::string_view view = content;
  if (view.substr(0, 3) == "\xEF\xBB\xBF") view.remove_prefix(3);  // UTF-8 byte-order mark
  if (view.empty()) throw InputError(path, "file is empty");

  LineReader reader(view);
  Line header{0, {}};
  int skipped = 0;
  bool found = false;
  while (reader.next(header)) {
    if (skipped < options.skip_rows) {
      ++skipped;
      continue;
    }
    if (!is_blank_or_comment(header.text)) {
      found = true;
      break;
    }
  }
  if (!found) {
    throw InputError(path, "no header line: after skip_rows (" + std::to_string(options.skip_rows) +
                               ") the file has only blank lines and comments");
  }

  Table table;
  table.path = path;
  table.header_line = header.number;
  const std::string header_where = at_line(path, header.number);
  const char delimiter =
      options.delimiter == '\0' ? detect_delimiter(header.text) : options.delimiter;
  std::vector<std::string_view> cells;
  split_cells(header.text, delimiter, cells);
  for (std::string_view cell : cells) table.headers.push_back(header_name(cell));
  for (std::size_t j = 0; j < table.headers.size(); ++j) {
    const std::string& name = table.headers[j];
    if (name.empty()) {
      throw InputError(header_where, "empty column name (column " + std::to_string(j + 1) + ")");
    }
    for (std::size_t k = 0; k < j; ++k) {
      if (table.headers[k] == name) {
        throw InputError(header_where, "duplicate column name " + single_quoted(name) +
                                           " (columns " + std::to_string(k + 1) + " and " +
                                           std::to_string(j + 1) + ")");
      }
    }
  }

  const std::size_t width = table.headers.size();
  table.columns.assign(width, {});
  // Room for a row per line left, so that the columns do not move while they grow.
  const std::size_t capacity = reader.lines_left();
  for (auto& column : table.columns) column.reserve(capacity);
  table.line_numbers.reserve(capacity);
  Line line{0, {}};
  while (reader.next(line)) {
    if (is_blank_or_comment(line.text)) continue;
    split_cells(line.text, delimiter, cells);
    if (cells.size() != width) {
      throw InputError(at_line(path, line.number), "ragged row: " + std::to_string(cells.size()) +
                                                      (cells.size() == 1 ? " cell" : " cells") + ", the header has " +
                                                      std::to_string(width));
    }
    for (std::size_t j = 0; j < width; ++j) {
      const std::string_view cell = trim(cells[j]);
      double value = 0.0;
      const CellStatus status = parse_cell(cell, value);
      if (status == CellStatus::kOk) {
        table.columns[j].push_back(value);
        continue;
      }
      const std::string where = at_line(path, line.number);
      const std::string column =
          "column " + single_quoted(table.headers[j]) + " (column " + std::to_string(j + 1) + ")";
      switch (status) {
        case CellStatus::kEmpty:
          throw InputError(where, "empty cell in " + column);
        case CellStatus::kNonNumeric:
          throw InputError(where, "non-numeric cell " + single_quoted(cell) + " in " + column);
        default:
          throw InputError(where, "NaN or Inf cell " + single_quoted(cell) + " in " + column +
                                      ": remove the row or give a number");
      }
    }
    table.line_numbers.push_back(line.number);
  }
  if (table.line_numbers.empty()) throw InputError(header_where, "no data rows after the header");
  return table;
}

char parse_delimiter(const std::string& text, const std::string& where) {
  if (text == ",") return ',';
  if (text == ";") return ';';
  if (text == "\t" || text == "\\t") return '\t';
  if (text == " ") return ' ';
  const std::string word = lower(trim(text));
  if (word == "tab") return '\t';
  if (word == "whitespace") return ' ';
  throw InputError(where, "unsupported delimiter " + single_quoted(text) +
                              ": use \",\", \";\", \"\\t\" (or \"tab\") or \" \" (or "
                              "\"whitespace\")");
}

}  // namespace fitbench::io
