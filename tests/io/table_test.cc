#include "fitbench/io/table.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fitbench/errors.h"

namespace fitbench::io {
namespace {

namespace fs = std::filesystem;

// Each test gets a fresh directory for its files, removed afterwards.
class TableTest : public testing::Test {
 protected:
  void SetUp() override {
    const auto* info = testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(testing::TempDir()) /
           ("fitbench_table_test_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // Writes `content` byte for byte to a file `name` in the test directory; returns its path.
  std::string write(const std::string& name, const std::string& content) {
    const std::string path = (dir_ / name).string();
    std::ofstream out(path, std::ios::binary);
    out << content;
    out.close();
    EXPECT_TRUE(out) << "cannot write " << path;
    return path;
  }

  // Expects read_table(file with `content`) to throw InputError at `line` (0: the path alone)
  // with exactly `problem`.
  void expect_error(const std::string& content, int line, const std::string& problem,
                    const CsvOptions& options = {}) {
    const std::string path = write("bad.csv", content);
    const std::string where = line == 0 ? path : path + ":" + std::to_string(line);
    try {
      read_table(path, options);
      ADD_FAILURE() << "no exception; expected " << where << ": " << problem;
    } catch (const InputError& e) {
      EXPECT_EQ(e.where(), where);
      EXPECT_EQ(e.problem(), problem);
      EXPECT_EQ(std::string(e.what()), where + ": " + problem);
    }
  }

  fs::path dir_;
};

TEST_F(TableTest, SimpleCsv) {
  const std::string path = write("a.csv", "t,U\n0,1.5\n1,-6.104E-5\n2.5,  3 \n");
  const Table table = read_table(path);
  EXPECT_EQ(table.path, path);
  EXPECT_EQ(table.headers, (std::vector<std::string>{"t", "U"}));
  EXPECT_EQ(table.header_line, 1);
  ASSERT_EQ(table.rows(), 3u);
  EXPECT_EQ(table.line_numbers, (std::vector<int>{2, 3, 4}));
  ASSERT_EQ(table.columns.size(), 2u);
  EXPECT_EQ(table.columns[0], (std::vector<double>{0.0, 1.0, 2.5}));
  EXPECT_EQ(table.columns[1], (std::vector<double>{1.5, -6.104e-5, 3.0}));
}

TEST_F(TableTest, LastLineWithoutNewline) {
  const Table table = read_table(write("a.csv", "t,U\n0,1\n1,2"));
  EXPECT_EQ(table.line_numbers, (std::vector<int>{2, 3}));
  EXPECT_EQ(table.columns[1], (std::vector<double>{1.0, 2.0}));
}

TEST_F(TableTest, CrlfLineEndings) {
  const Table table = read_table(write("a.csv", "t,U\r\n0,1.25\r\n\r\n1,2\r\n"));
  EXPECT_EQ(table.headers, (std::vector<std::string>{"t", "U"}));
  EXPECT_EQ(table.line_numbers, (std::vector<int>{2, 4}));
  EXPECT_EQ(table.columns[0], (std::vector<double>{0.0, 1.0}));
  EXPECT_EQ(table.columns[1], (std::vector<double>{1.25, 2.0}));
}

TEST_F(TableTest, LoneCrLineEndings) {
  const Table table = read_table(write("a.csv", "t,U\r0,1\r1,2\r"));
  EXPECT_EQ(table.headers, (std::vector<std::string>{"t", "U"}));
  EXPECT_EQ(table.line_numbers, (std::vector<int>{2, 3}));
  EXPECT_EQ(table.columns[1], (std::vector<double>{1.0, 2.0}));
}

// The layout of a PASCO data-logger export: a preamble line, a tab-separated header with the units
// in the names, CRLF endings.
const char* const kLoggerFile =
    "Voltage, ChA, Run #2\r\n"
    "Time ( s )\tVoltage ( V )\r\n"
    "0.0000\t-0.077\r\n"
    "0.1000\t-0.103\r\n"
    "0.9000\t6.104E-5\r\n";

TEST_F(TableTest, DataLoggerFileWithOnePreambleLine) {
  CsvOptions options;
  options.skip_rows = 1;
  const Table table = read_table(write("run2.txt", kLoggerFile), options);
  EXPECT_EQ(table.headers, (std::vector<std::string>{"Time ( s )", "Voltage ( V )"}));
  EXPECT_EQ(table.header_line, 2);
  EXPECT_EQ(table.line_numbers, (std::vector<int>{3, 4, 5}));
  EXPECT_EQ(table.columns[0], (std::vector<double>{0.0, 0.1, 0.9}));
  EXPECT_EQ(table.columns[1], (std::vector<double>{-0.077, -0.103, 6.104e-5}));
  EXPECT_EQ(table.column_index("Time ( s )"), 0);
  EXPECT_EQ(table.column_index("Voltage ( V )"), 1);
  EXPECT_EQ(table.column_index("  Voltage ( V )\t"), 1);  // the query is trimmed too
  EXPECT_EQ(table.column_index("Voltage"), -1);
  EXPECT_EQ(table.column_index("Voltage (V)"), -1);
  EXPECT_EQ(table.column_index(""), -1);
}

TEST_F(TableTest, DataLoggerFileWithTwoPreambleLines) {
  CsvOptions options;
  options.skip_rows = 2;
  const Table table = read_table(
      write("run2.txt", std::string("Voltage, ChA, Run #2\r\nSensor: CI-6503\r\n") +
                            (kLoggerFile + std::string("Voltage, ChA, Run #2\r\n").size())),
      options);
  EXPECT_EQ(table.headers, (std::vector<std::string>{"Time ( s )", "Voltage ( V )"}));
  EXPECT_EQ(table.header_line, 3);
  EXPECT_EQ(table.line_numbers, (std::vector<int>{4, 5, 6}));
  EXPECT_EQ(table.columns[1].back(), 6.104e-5);
}

TEST_F(TableTest, DataLoggerFileWithoutSkipRowsFailsOnTheSecondLine) {
  // The preamble is taken as a 3-column comma-separated header; the real header is then a row.
  expect_error(kLoggerFile, 2, "ragged row: 1 cell, the header has 3");
}

TEST_F(TableTest, SkippedRowsAreRawLines) {
  // Skipped lines are not inspected: blank, comment or garbage, each counts as one line.
  CsvOptions options;
  options.skip_rows = 3;
  const Table table = read_table(write("a.csv", "\n# c\ngarbage;;\nt,U\n1,2\n"), options);
  EXPECT_EQ(table.header_line, 4);
  EXPECT_EQ(table.line_numbers, (std::vector<int>{5}));
}

TEST_F(TableTest, CommentsAndBlankLinesAnywhere) {
  const Table table = read_table(
      write("a.csv",
            "# made by hand\n\n   # indented comment\nx;y\n# middle\n1;2\n\n \t \n3;4\n# end\n"));
  EXPECT_EQ(table.headers, (std::vector<std::string>{"x", "y"}));
  EXPECT_EQ(table.header_line, 4);
  EXPECT_EQ(table.line_numbers, (std::vector<int>{6, 9}));
  EXPECT_EQ(table.columns[0], (std::vector<double>{1.0, 3.0}));
  EXPECT_EQ(table.columns[1], (std::vector<double>{2.0, 4.0}));
}

TEST_F(TableTest, ByteOrderMarkIsIgnored) {
  const Table table = read_table(write("a.csv", "\xEF\xBB\xBFt,U\r\n1,2\r\n"));
  EXPECT_EQ(table.headers, (std::vector<std::string>{"t", "U"}));
  EXPECT_EQ(table.column_index("t"), 0);
  EXPECT_EQ(table.line_numbers, (std::vector<int>{2}));
}

TEST_F(TableTest, ByteOrderMarkBeforeSkippedRows) {
  CsvOptions options;
  options.skip_rows = 1;
  const Table table = read_table(write("a.csv", "\xEF\xBB\xBFpreamble\nt,U\n1,2\n"), options);
  EXPECT_EQ(table.headers, (std::vector<std::string>{"t", "U"}));
  EXPECT_EQ(table.header_line, 2);
}

TEST_F(TableTest, HeaderNamesAreTrimmedAndUnquoted) {
  const Table table = read_table(write("a.csv", " \"t\" ,\" U \",  F (N)  \n1,2,3\t\n"));
  EXPECT_EQ(table.headers, (std::vector<std::string>{"t", "U", "F (N)"}));
  EXPECT_EQ(table.column_index("F (N)"), 2);
}

TEST_F(TableTest, AutoDetectPrefersTabThenCommaThenSemicolon) {
  // Tab wins over commas in the names.
  Table table = read_table(write("a.tsv", "a,b\tc;d\n1\t2\n"));
  EXPECT_EQ(table.headers, (std::vector<std::string>{"a,b", "c;d"}));
  // Comma wins over semicolon.
  table = read_table(write("b.csv", "a;b,c\n1,2\n"));
  EXPECT_EQ(table.headers, (std::vector<std::string>{"a;b", "c"}));
  // Semicolon (a decimal-comma locale's CSV would still fail on "1,5", see NonNumericCells).
  table = read_table(write("c.csv", "a;b\n1;2\n"));
  EXPECT_EQ(table.headers, (std::vector<std::string>{"a", "b"}));
}

TEST_F(TableTest, WhitespaceDelimitedAutoDetected) {
  const Table table = read_table(write("a.dat", "  t    U  \n  1 \t 2  \n3 4\n"));
  EXPECT_EQ(table.headers, (std::vector<std::string>{"t", "U"}));
  EXPECT_EQ(table.columns[0], (std::vector<double>{1.0, 3.0}));
  EXPECT_EQ(table.columns[1], (std::vector<double>{2.0, 4.0}));
}

TEST_F(TableTest, ExplicitWhitespaceDelimiterAcceptsTabsAndSpaces) {
  CsvOptions options;
  options.delimiter = ' ';
  const Table table = read_table(write("a.dat", "t\tU\n1  \t  2\n"), options);
  EXPECT_EQ(table.headers, (std::vector<std::string>{"t", "U"}));
  EXPECT_EQ(table.columns[1], (std::vector<double>{2.0}));
}

TEST_F(TableTest, ExplicitDelimiterOverridesDetection) {
  CsvOptions options;
  options.delimiter = ';';
  const Table table = read_table(write("a.csv", "a,b;c\n1;2\n"), options);
  EXPECT_EQ(table.headers, (std::vector<std::string>{"a,b", "c"}));
}

TEST_F(TableTest, SingleColumn) {
  const Table table = read_table(write("a.csv", "U\n1\n2\n"));
  EXPECT_EQ(table.headers, (std::vector<std::string>{"U"}));
  EXPECT_EQ(table.columns[0], (std::vector<double>{1.0, 2.0}));
}

TEST_F(TableTest, NumberSyntaxAccepted) {
  const Table table =
      read_table(write("a.csv", "x\n+1.5\n.5\n5.\n-0\n1e3\n2E+2\n-6.104E-05\n1e-400\n"));
  EXPECT_EQ(table.columns[0],
            (std::vector<double>{1.5, 0.5, 5.0, 0.0, 1000.0, 200.0, -6.104e-5, 0.0}));
}

TEST_F(TableTest, OutOfRangeNumbersWithoutExponent) {
  // Underflow gives 0 (as strtod does); overflow is an infinity and rejected.
  const Table table = read_table(write("a.csv", "x\n-0." + std::string(400, '0') + "1\n"));
  EXPECT_EQ(table.columns[0], (std::vector<double>{0.0}));
  const std::string huge = "1" + std::string(400, '0') + ".5";
  expect_error(
      "x\n" + huge + "\n", 2,
      "NaN or Inf cell '" + huge + "' in column 'x' (column 1): remove the row or give a number");
}

TEST_F(TableTest, CannotOpenFile) {
  const std::string path = (dir_ / "missing.csv").string();
  try {
    read_table(path);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), path);
    EXPECT_EQ(e.problem(), "cannot open the data file: No such file or directory");
    EXPECT_EQ(std::string(e.what()), path + ": cannot open the data file: No such file or directory");
  }
}

TEST_F(TableTest, DirectoryCannotBeOpened) {
  const std::string path = dir_.string();
  try {
    read_table(path);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), path);
    EXPECT_EQ(e.problem(), "is a folder, not a data file");
  }
}

TEST_F(TableTest, EmptyFile) {
  expect_error("", 0, "file is empty");
  expect_error("\xEF\xBB\xBF", 0, "file is empty");
}

TEST_F(TableTest, NoHeaderLine) {
  expect_error("# only a comment\n\n  \n", 0,
               "no header line: after skip_rows (0) the file has only blank lines and comments");
  CsvOptions options;
  options.skip_rows = 5;
  expect_error("t,U\n1,2\n", 0,
               "no header line: after skip_rows (5) the file has only blank lines and comments",
               options);
}

TEST_F(TableTest, NegativeSkipRows) {
  CsvOptions options;
  options.skip_rows = -1;
  expect_error("t,U\n1,2\n", 0, "skip_rows must be 0 or more (got -1)", options);
}

TEST_F(TableTest, HeaderOnly) {
  expect_error("t,U\n", 1, "no data rows after the header");
  expect_error("# c\nt,U\r\n# nothing yet\r\n\r\n", 2, "no data rows after the header");
}

TEST_F(TableTest, NonNumericCells) {
  expect_error("t,F\n1,2\n3,abc\n", 3, "non-numeric cell 'abc' in column 'F' (column 2)");
  expect_error("t\tF\n1,5\t2\n", 2, "non-numeric cell '1,5' in column 't' (column 1)");
  expect_error("t,F\n1, 0x10 \n", 2, "non-numeric cell '0x10' in column 'F' (column 2)");
  expect_error("t,F\n1,1.5.2\n", 2, "non-numeric cell '1.5.2' in column 'F' (column 2)");
  expect_error("t,F\n1,1e\n", 2, "non-numeric cell '1e' in column 'F' (column 2)");
  expect_error("t,F\n1,+-1\n", 2, "non-numeric cell '+-1' in column 'F' (column 2)");
  expect_error("t,F\n1,--1\n", 2, "non-numeric cell '--1' in column 'F' (column 2)");
  expect_error("t,F\n1,+\n", 2, "non-numeric cell '+' in column 'F' (column 2)");
  expect_error("t,F\n1,\"2\"\n", 2, "non-numeric cell '\"2\"' in column 'F' (column 2)");
  expect_error("t,F\n1,2 # note\n", 2, "non-numeric cell '2 # note' in column 'F' (column 2)");
  expect_error("t,F\n1,N/A\n", 2, "non-numeric cell 'N/A' in column 'F' (column 2)");
}

TEST_F(TableTest, EmptyCells) {
  expect_error("t,F\n1,\n", 2, "empty cell in column 'F' (column 2)");
  expect_error("t,F\n1,2\n  ,2\n", 3, "empty cell in column 't' (column 1)");
  expect_error("t;F\r\n1; \t\r\n", 2, "empty cell in column 'F' (column 2)");
}

TEST_F(TableTest, NanAndInfCells) {
  for (const std::string cell : {"nan", "NaN", "-nan", "inf", "-Inf", "+inf", "Infinity",
                                 "nan(0x1)", "1e999", "-1e400", "1000e306"}) {
    expect_error(
        "t,F\n1,2\n3, " + cell + " \n", 3,
        "NaN or Inf cell '" + cell + "' in column 'F' (column 2): remove the row or give a number");
  }
}

TEST_F(TableTest, RaggedRows) {
  expect_error("t,F\n1,2,3\n", 2, "ragged row: 3 cells, the header has 2");
  expect_error("t,F\n1,2\n\n1\n", 4, "ragged row: 1 cell, the header has 2");
  expect_error("t,F\n1,2,\n", 2, "ragged row: 3 cells, the header has 2");
  expect_error("t F\n1 2 3\n", 2, "ragged row: 3 cells, the header has 2");
}

TEST_F(TableTest, DuplicateColumnNames) {
  expect_error("U,t,U\n1,2,3\n", 1, "duplicate column name 'U' (columns 1 and 3)");
  // Compared after trimming and unquoting.
  expect_error("t, \"U\" ,U \n1,2,3\n", 1, "duplicate column name 'U' (columns 2 and 3)");
  CsvOptions options;
  options.skip_rows = 1;
  expect_error("preamble\r\nx\tx\r\n1\t2\r\n", 2, "duplicate column name 'x' (columns 1 and 2)",
               options);
}

TEST_F(TableTest, EmptyColumnNames) {
  expect_error("t,,F\n1,2,3\n", 1, "empty column name (column 2)");
  expect_error("t,\"\"\n1,2\n", 1, "empty column name (column 2)");
  expect_error("t,F,\n1,2,3\n", 1, "empty column name (column 3)");
}

TEST_F(TableTest, ErrorLineNumbersCountEveryPhysicalLine) {
  CsvOptions options;
  options.skip_rows = 2;
  expect_error("pre 1\r\npre 2\r\n# c\r\n\r\nt,F\r\n1,2\r\n# c\r\n\r\n3,x\r\n", 9,
               "non-numeric cell 'x' in column 'F' (column 2)", options);
}

TEST(ParseDelimiterTest, AcceptedSpellings) {
  EXPECT_EQ(parse_delimiter(",", "w"), ',');
  EXPECT_EQ(parse_delimiter(";", "w"), ';');
  EXPECT_EQ(parse_delimiter("\t", "w"), '\t');
  EXPECT_EQ(parse_delimiter("\\t", "w"), '\t');
  EXPECT_EQ(parse_delimiter("tab", "w"), '\t');
  EXPECT_EQ(parse_delimiter("TAB", "w"), '\t');
  EXPECT_EQ(parse_delimiter(" ", "w"), ' ');
  EXPECT_EQ(parse_delimiter("whitespace", "w"), ' ');
}

TEST(ParseDelimiterTest, Rejected) {
  for (const std::string text : {"|", "", ",,", "comma", "t"}) {
    try {
      parse_delimiter(text, "card d.json: data.delimiter");
      ADD_FAILURE() << "no exception for '" << text << "'";
    } catch (const InputError& e) {
      EXPECT_EQ(e.where(), "card d.json: data.delimiter");
      EXPECT_EQ(e.problem(), "unsupported delimiter '" + text +
                                 "': use \",\", \";\", \"\\t\" (or \"tab\") or \" \" (or "
                                 "\"whitespace\")");
    }
  }
}

TEST(RealDataTest, SeismometerDecayQ20) {
  const std::string path = "/work/shared/realdata/seismometer_decay/Q2_20.txt";
  if (!fs::exists(path)) GTEST_SKIP() << "real data file " << path << " is absent: test skipped";
  CsvOptions options;
  options.skip_rows = 1;
  const Table table = read_table(path, options);
  EXPECT_EQ(table.headers, (std::vector<std::string>{"Time ( s )", "Voltage ( V )"}));
  EXPECT_EQ(table.header_line, 2);
  ASSERT_EQ(table.rows(), 527u);
  EXPECT_EQ(table.line_numbers.front(), 3);
  EXPECT_EQ(table.line_numbers.back(), 529);
  EXPECT_EQ(table.columns[0].front(), 0.0);
  EXPECT_EQ(table.columns[1].front(), -0.077);
  EXPECT_EQ(table.columns[0][21], 2.1);
  EXPECT_EQ(table.columns[1][21], -6.104e-5);
  EXPECT_EQ(table.columns[0].back(), 52.6);
  EXPECT_EQ(table.columns[1].back(), 7.324e-4);
}

}  // namespace
}  // namespace fitbench::io
