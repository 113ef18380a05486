#pragma once
// Reading a delimited data file (CSV, TSV, ...) into numeric columns.
//
// Layout of a file:
//   - `skip_rows` raw lines are skipped first (preambles such as a data logger's "Voltage, ChA, Run #2");
//   - then blank lines and comment lines (first non-blank character '#') are skipped anywhere;
//   - the first remaining line is the header: one name per column, trimmed, surrounding double
//     quotes removed;
//   - every following non-blank, non-comment line is a data row with exactly as many cells as the header.
// Line endings may be LF or CRLF (or a lone CR at the end of a line). A UTF-8 byte-order mark is ignored.
// Cells are decimal numbers in C locale ("1.5", "-6.104E-5", "  2 "), surrounding whitespace ignored.
//
// Errors: fitbench::InputError whose where() is "<path>" or "<path>:<line>" (1-based line in the
// file), with problems such as
//   "cannot open file", "file is empty", "no data rows after the header",
//   "non-numeric cell 'abc' in column 'F' (column 2)", "empty cell in column 'F' (column 2)",
//   "NaN or Inf cell 'nan' in column 'F' (column 2): remove the row or give a number",
//   "ragged row: 3 cells, the header has 2", "duplicate column name 'U' (columns 1 and 3)",
//   "empty column name (column 2)".
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace fitbench::io {

struct CsvOptions {
  // Cell delimiter. '\0' means automatic: tab if the header line contains a tab, else ',' if it
  // contains a comma, else ';' if it contains one, else runs of spaces.
  // ' ' means runs of whitespace (spaces or tabs).
  char delimiter = '\0';
  // Raw lines to skip before looking for the header line.
  int skip_rows = 0;
};

struct Table {
  std::string path;
  std::vector<std::string> headers;
  std::vector<std::vector<double>> columns;  // columns[j][i]: column j, data row i
  std::vector<int> line_numbers;             // 1-based file line of data row i
  int header_line = 0;                       // 1-based file line of the header
  std::string sha256;                        // of the file's bytes as read (io/files.h)

  std::size_t rows() const { return line_numbers.size(); }
  // Index of the column named `name` (exact match after trimming), or -1.
  int column_index(const std::string& name) const;
};

// Reads `path` (io::read_input_file: a regular file, at most kMaxDataFileBytes) and parses it; throws
// InputError as documented above.
Table read_table(const std::string& path, const CsvOptions& options = {});

// Parses `content` as the file `path` (named in messages); `sha256` is left empty. What read_table does
// after reading, and what the fuzzer (tests/fuzz) calls.
Table parse_table(std::string_view content, const std::string& path, const CsvOptions& options = {});

// Parses a delimiter given in a card: ",", ";", "\t" (or "tab", "\\t"), " " (or "whitespace").
// Throws InputError(where, ...) for anything else.
char parse_delimiter(const std::string& text, const std::string& where);

}  // namespace fitbench::io
