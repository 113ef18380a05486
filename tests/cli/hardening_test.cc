// The command line against a hostile user (issue 18): no crash, no hang, no input clobbered, no file
// replaced that was not fitbench's, no hash of other bytes, no run-dependent text, no bad value taken.
// Each test runs the real binary (tests/support/cli_fixture.h) and checks the exit code, the one-line
// message and that the folder is unchanged.
#include <sys/stat.h>

#include <filesystem>
#include <map>
#include <sstream>
#include <tuple>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../support/cli_fixture.h"
#include "../support/example_fit_json.h"
#include "fitbench/models/ipmc.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using fitbench::cli_testing::CliTest;
using fitbench::cli_testing::RunResult;
using fitbench::testing_support::contains;
using fitbench::testing_support::read_bytes;

const char* const kDragData = "U,F\n0.5,0.1\n1,0.27\n1.5,0.13\n2,0.4\n";

class Hardening : public CliTest {
 protected:
  // Runs `args` and expects exit 2, a one-line "fitbench: error: <message>..." on stderr, nothing on
  // stdout saying it wrote, and the folder exactly as before (same names, same bytes).
  RunResult expect_refused(const std::vector<std::string>& args, const std::string& message) {
    const std::map<std::string, std::string> before = snapshot();
    const RunResult r = run(args);
    EXPECT_EQ(r.exit_code, 2) << r;
    EXPECT_EQ(r.err.rfind("fitbench: error: ", 0), 0u) << r;
    EXPECT_CONTAINS(r.err, message);
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "not one line:\n" << r.err;
    EXPECT_FALSE(contains(r.out, "wrote")) << r;
    EXPECT_EQ(snapshot(), before) << "the command changed the folder";
    return r;
  }
  // Every regular file under work_ with its bytes (links and special files by their kind).
  std::map<std::string, std::string> snapshot() const {
    std::map<std::string, std::string> s;
    for (const auto& e : fs::recursive_directory_iterator(work_)) {
      const std::string name = fs::relative(e.path(), work_).string();
      if (fs::is_symlink(e.symlink_status())) {
        s[name] = "link to " + fs::read_symlink(e.path()).string();
      } else if (e.is_regular_file()) {
        s[name] = read_bytes(e.path());
      } else {
        s[name] = e.is_directory() ? "folder" : "special file";
      }
    }
    return s;
  }
  // The shipped drag card with `data` as d.csv and the card as d.json.
  template <typename Edit>
  void drag(Edit edit, const std::string& data = kDragData) {
    json card = shipped_card("drag_000_table1");
    edit(card);
    write_json("d.json", card);
    write("d.csv", data);
  }
  void drag() {
    drag([](json&) {});
  }
  // Tests of --plot and --plots need gnuplot (fitbench refuses them without it, before any other check).
  static bool have_gnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }
};

// ------------------------------------------------------------------ 1. crashes

TEST_F(Hardening, DeeplyNestedCardsAreRefusedNotACrash) {
  std::string objects;
  for (int k = 0; k < 100000; ++k) objects += "{\"a\":";
  objects += "1" + std::string(100000, '}');
  const std::string card = read_bytes(kSourceDir / "datasets" / "drag_000_table1.json");
  const std::string head = card.substr(0, card.rfind('}'));
  write("d.csv", kDragData);
  for (const std::string& notes : {objects, std::string(1000000, '[') + std::string(1000000, ']')}) {
    write("d.json", head + ", \"notes\": " + notes + "}\n");
    expect_refused({"fit", "d.csv", "-o", "out.json"}, "card d.json: nested deeper than 64 levels of objects and arrays");
  }
  std::string provenance = card;
  provenance.replace(provenance.find("\"provenance\": {") + 15, 0, "\"deep\": " + objects + ", ");
  write("d.json", provenance);
  expect_refused({"fit", "d.csv", "-o", "out.json"}, "card d.json: nested deeper than 64 levels");
}

TEST_F(Hardening, ACardBeyondSixteenMebibytesIsRefusedBeforeItIsRead) {
  // A 50-million-element provenance array was copied into the result (577 MB of output).
  std::string card = read_bytes(kSourceDir / "datasets" / "drag_000_table1.json");
  std::string big = "[0";
  big.reserve(17u << 20);
  while (big.size() < (17u << 20)) big += ",0";
  big += "]";
  card.replace(card.find("\"provenance\": {") + 15, 0, "\"bulk\": " + big + ", ");
  write("d.json", card);
  write("d.csv", kDragData);
  expect_refused({"fit", "d.csv", "-o", "out.json"},
                 "card d.json: the card is " + std::to_string(card.size()) + " bytes, more than the limit of 16777216 bytes");
}

// ------------------------------------------------------------------ 2. hangs and unbounded memory

TEST_F(Hardening, FifosAndEndlessDevicesAreNeverRead) {
  drag();
  ASSERT_EQ(::mkfifo(path("pipe.csv").c_str(), 0600), 0);
  // No writer ever comes: opening the FIFO to read would block for ever.
  expect_refused({"fit", "pipe.csv", "--card", "d.json", "-o", "out.json"},
                 "pipe.csv: is not a regular file (a FIFO): fitbench reads a data file only from a regular file");
  expect_refused({"fit", "d.csv", "--card", "pipe.csv", "-o", "out.json"}, "is not a regular file (a FIFO)");
  expect_refused({"fit", "d.csv", "--card", "/dev/zero", "-o", "out.json"},
                 "card /dev/zero: is not a regular file (a character device): fitbench reads a card only from a regular file");
  drag([](json& c) { c["data"] = "/dev/urandom"; });
  expect_refused({"fit", "d.json", "-o", "out.json"}, "/dev/urandom: is not a regular file (a character device)");
  expect_refused({"predict", "/dev/zero", "--frequency", "1"}, "/dev/zero: is not a regular file (a character device)");
}

TEST_F(Hardening, AbsurdCountsAreRefused) {
  fitbench::testing_support::write_bytes(path("fit.json"), fitbench::testing_support::example_fit_json<fitbench::models::Ipmc>().dump());
  expect_refused({"predict", "fit.json", "--range", "1", "10", "--points", "2000000000"},
                 "--points: '2000000000' is outside 2 to 1000000");
  expect_refused({"synth", "drag", "-o", "s.csv", "--points", "-5"}, "--points: '-5' is not a whole number from 2 to 100000000");
  expect_refused({"synth", "drag", "-o", "s.csv", "--points", "1e12"}, "--points: '1e12' is not a whole number");
  expect_refused({"synth", "drag", "-o", "s.csv", "--points", "0"}, "--points: '0' is outside 2 to 100000000");
}

// ------------------------------------------------------------------ 3. input errors, not internal ones

TEST_F(Hardening, UnreadableSystemFilesAndUnwritablePlotFoldersAreInputErrors) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed (Debian: apt-get install gnuplot-nox)";
  drag([](json& c) { c["data"] = "/proc/self/mem"; });
  expect_refused({"fit", "d.json", "-o", "out.json"}, "/proc/self/mem: cannot read the data file: Input/output error");
  // The plots folder cannot be created (its parent is a file): exit 2 as for -o and --report.
  copy_dataset("decay_100");
  write("afile", "a file, not a folder");
  expect_refused({"refine", "decay_100.csv", "--plots", "afile/plots", "-q"}, "cannot create folder afile/plots: Not a directory");
}

// ------------------------------------------------------------------ 4. inputs never overwritten

TEST_F(Hardening, NoOutputOfFitMayOverwriteAnInputOrAnotherOutput) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed (Debian: apt-get install gnuplot-nox)";
  drag();
  fs::create_directories(path("sub"));
  expect_refused({"fit", "d.csv", "-o", "d.csv"}, "d.csv: -o would overwrite the data file d.csv, an input of this command");
  expect_refused({"fit", "d.csv", "-o", "d.json"}, "d.json: -o would overwrite the card d.json, an input of this command");
  expect_refused({"fit", "d.csv", "-o", "sub/../d.csv"}, "-o would overwrite the data file d.csv");
  expect_refused({"fit", "d.csv", "--plot", "d.csv"}, "--plot would overwrite the data file d.csv");
  expect_refused({"fit", "d.csv", "--plot", "x.json", "-o", "x.json"}, "x.json: -o and --plot name the same file");
  fs::create_hard_link(path("d.csv"), path("alias.csv"));
  expect_refused({"fit", "d.csv", "-o", "alias.csv"}, "-o would overwrite the data file d.csv");
}

TEST_F(Hardening, NoOutputOfPredictRefineRunOrSynthMayOverwriteAnInput) {
  fitbench::testing_support::write_bytes(path("fit.json"), fitbench::testing_support::example_fit_json<fitbench::models::Ipmc>().dump());
  expect_refused({"predict", "fit.json", "--frequency", "1", "-o", "fit.json"}, "-o would overwrite the fit JSON fit.json");
  copy_dataset("decay_100");
  expect_refused({"refine", "decay_100.csv", "-o", "decay_100.csv"}, "-o would overwrite the data file decay_100.csv");
  expect_refused({"refine", "decay_100.csv", "--report", "decay_100.json"}, "--report would overwrite the card decay_100.json");
  copy_dataset("drag_000_table1", path("ds"));
  expect_refused({"run", "ds", "-o", "ds"}, "ds: -o is the datasets folder ds: the fit JSONs would replace the cards");
  expect_refused({"run", "ds", "-o", "ds/fits"}, "-o is inside the datasets folder ds");
  expect_refused({"run", "ds/", "-o", "./ds/sub/.."}, "-o is the datasets folder");
  expect_refused({"synth", "drag", "-o", "s.json"}, "s.json: -o and the card name the same file");
}

// ------------------------------------------------------------------ 5. special files are written through

TEST_F(Hardening, DevicesLinksToStreamsAndDashAreWrittenThroughNotReplaced) {
  drag();
  // The test's own node like /dev/null: a broken build can only replace it, never the system's.
  const fs::path null = io_ / "null";
  if (fitbench::testing_support::make_character_device(null, 1, 3)) {
    const RunResult r = run({"fit", "d.csv", "-o", null.string(), "-q"});
    EXPECT_EQ(r.exit_code, 0) << r;
    EXPECT_TRUE(fs::is_character_file(null));
  }
  {
    // A link to standard output (as /dev/stdout is): the JSON goes to the stream and the link stays.
    fs::create_symlink("/dev/stdout", path("out"));
    const RunResult r = run({"fit", "d.csv", "-o", "out", "-q"});
    EXPECT_EQ(r.exit_code, 0) << r;
    EXPECT_TRUE(fs::is_symlink(path("out")));
    EXPECT_EQ(json::parse(r.out).at("model"), "drag");
    EXPECT_TRUE(fs::is_symlink("/dev/stdout"));
    fs::remove(path("out"));
  }
  {
    // "-": the JSON alone on stdout, the report on stderr.
    const RunResult r = run({"fit", "d.csv", "-o", "-"});
    EXPECT_EQ(r.exit_code, 0) << r;
    EXPECT_EQ(json::parse(r.out).at("model"), "drag");
    EXPECT_CONTAINS(r.err, "fitbench fit: model drag");
  }
  EXPECT_EQ(files(), (std::set<std::string>{"d.csv", "d.json"}));
}

TEST_F(Hardening, AFullDiskSaysWhy) {
  // A node like /dev/full (every write fails with ENOSPC), the test's own.
  const fs::path full = io_ / "full";
  if (!fitbench::testing_support::make_character_device(full, 1, 7)) GTEST_SKIP() << "cannot make a device node here (not root)";
  drag();
  expect_refused({"fit", "d.csv", "-o", full.string(), "-q"}, full.string() + ": write failed: No space left on device");
  EXPECT_TRUE(fs::is_character_file(full));
}

// ------------------------------------------------------------------ 8. no run-dependent text

TEST_F(Hardening, MinEqualToMaxIsRefusedWithARemedyAndNoAddress) {
  drag([](json& c) { c["parameters"] = {{"C_D", {{"min", 0.2}, {"max", 0.2}}}}; });
  const RunResult r = expect_refused({"fit", "d.csv", "-o", "out.json"},
                                     "card d.json: parameters.C_D: min = max = 0.2 leaves one value: hold it with "
                                     "\"fixed\": true and \"initial\": 0.2, or widen the bounds");
  EXPECT_FALSE(contains(r.err, "0x")) << r.err;
}

TEST_F(Hardening, ALevelBeyondADoubleIsRefusedWhereItIs) {
  // 1e20 dB is finite in the file but 10^(1e20/20) is not: the data-driven start was inf.
  copy_dataset("ipmc_000_alone");
  std::string data = read_bytes(path("ipmc_000_alone.csv"));
  data.replace(data.find("-2.016142048"), 12, "1e20");
  write("ipmc_000_alone.csv", data);
  expect_refused({"fit", "ipmc_000_alone.csv", "-o", "out.json"},
                 "ipmc_000_alone.csv:4: column 'mag_dB' (mag): 1e+20 dB(mm/V) is beyond the range of a double once converted to m/V");
}

// ------------------------------------------------------------------ 9. bad input that was accepted

TEST_F(Hardening, TwoVariablesCannotShareAColumn) {
  drag([](json& c) { c["columns"]["F"]["column"] = "U"; });
  expect_refused({"fit", "d.csv", "-o", "out.json"}, "card d.json: columns.");
  const RunResult r = run({"fit", "d.csv", "-o", "out.json"});
  EXPECT_CONTAINS(r.err, "column 'U' is already mapped to ");
}

TEST_F(Hardening, ATimeSeriesMustBeInTimeOrder) {
  copy_dataset("decay_100");
  const std::string original = read_bytes(path("decay_100.csv"));
  // Lines 1-2 are comments, 3 the header, then samples at 0, 0.001, ...: swap the second and third.
  std::vector<std::string> lines;
  std::istringstream in(original);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::swap(lines[4], lines[5]);
  std::string swapped;
  for (const auto& l : lines) swapped += l + "\n";
  write("decay_100.csv", swapped);
  expect_refused({"fit", "decay_100.csv", "-o", "out.json"},
                 "decay_100.csv:6: column 't_s' (t) is 0.001 s, not after 0.002 on line 5: the rows of a time series must be "
                 "in time order, each time once (sort them by time)");
  // Reversed: refused at the first pair.
  std::string reversed = lines[0] + "\n" + lines[1] + "\n" + lines[2] + "\n";
  for (std::size_t k = lines.size(); k-- > 3;) reversed += lines[k] + "\n";
  write("decay_100.csv", reversed);
  expect_refused({"fit", "decay_100.csv", "-o", "out.json"}, "decay_100.csv:5: column 't_s' (t) is ");
}

TEST_F(Hardening, AUnitMayNotFlipTheSign) {
  drag([](json& c) { c["columns"]["F"]["unit"] = "-1 mN"; });
  expect_refused({"fit", "d.csv", "-o", "out.json"},
                 "card d.json: columns.F.unit: unit '-1 mN' has a scale that is not positive (1 -1 mN = -0.001 N)");
}

TEST_F(Hardening, FixedWithoutAValueIsRefused) {
  drag([](json& c) { c["parameters"] = {{"C_D", {{"fixed", true}}}}; });
  expect_refused({"fit", "d.csv", "-o", "out.json"},
                 "card d.json: parameters.C_D.fixed: true without a value: give \"initial\", the value to hold C_D at (dimensionless)");
}

TEST_F(Hardening, PathsThatAreEmptyOrHoldANulAreRefused) {
  drag([](json& c) { c["data"] = std::string("d\0.csv", 6); });
  expect_refused({"fit", "d.json", "-o", "out.json"}, "card d.json: data: contains a NUL character");
  drag();
  expect_refused({"fit", "d.csv", "-o", ""}, "fit --output: the path is empty: give a file or folder name");
  expect_refused({"fit", "d.csv", "--plot", ""}, "fit --plot: the path is empty");
  expect_refused({"fit", "", "-o", "out.json"}, "fit DATA: the path is empty");
}

TEST_F(Hardening, RefineAlphaMustBeFinite) {
  copy_dataset("decay_100");
  expect_refused({"refine", "decay_100.csv", "--alpha", "nan"}, "--alpha: 'nan' is not a finite number");
}

TEST_F(Hardening, PredictRefusesUnknownParametersInTheFitJson) {
  json fit = fitbench::testing_support::example_fit_json<fitbench::models::Ipmc>();
  fit["parameters"]["bogus"] = fit["parameters"]["alpha0"];  // a whole parameter entry, of a name ipmc lacks
  write_json("fit.json", fit);
  expect_refused({"predict", "fit.json", "--frequency", "1"}, "fit.json: parameters.bogus: not a parameter of model ipmc");
}

TEST_F(Hardening, SynthRefusesValuesThatCannotMakeAValidDataset) {
  expect_refused({"synth", "drag", "-o", "s.csv", "--range", "2", "1"}, "synth: --range: must be MIN MAX, finite, with MIN < MAX (got 2 1)");
  expect_refused({"synth", "drag", "-o", "s.csv", "--range", "1", "1"}, "synth: --range: must be MIN MAX");
  expect_refused({"synth", "drag", "-o", "s.csv", "--range", "nan", "1"}, "--range: 'nan' is not a finite number");
  expect_refused({"synth", "drag", "-o", "s.csv", "--range", "0", "inf"}, "--range: 'inf' is not a finite number");
  expect_refused({"synth", "drag", "-o", "s.csv", "--noise", "nan"}, "--noise: 'nan' is not a finite number");
  expect_refused({"synth", "drag", "-o", "s.csv", "--param", "C_D=nan"}, "--param C_D=nan: the value 'nan' is not a finite number");
  expect_refused({"synth", "drag", "-o", "s.csv", "--param", "C_D=-1"}, "synth: --param C_D: = -1 is outside the model's bounds");
  expect_refused({"synth", "drag", "-o", "s.csv", "--param", "C_D=0.1", "--param", "C_D=0.2"},
                 "--param C_D=0.2: the parameter is given twice");
  expect_refused({"synth", "drag", "-o", "s.csv", "--const", "rho=-1000"}, "synth: --const rho: must be > 0 (got -1000)");
  expect_refused({"synth", "drag", "-o", "s.csv", "--seed", "18446744073709551616"},
                 "--seed: '18446744073709551616' is outside 0 to 18446744073709551615");
  expect_refused({"simulate", "decay_100", "-o", "s.csv", "--seed", "99999999999999999999"}, "--seed: '99999999999999999999' is outside");
  expect_refused({"synth", "drag", "-o", "s.csv", "--seed", "-1"}, "--seed: '-1' is not a whole number");
}

// ------------------------------------------------------------------ 10. minor

TEST_F(Hardening, CommandLineErrorsAreOneLineWithThePrefix) {
  const RunResult r = expect_refused({"fit", "d.csv", "--no-such-option"}, "fitbench: error: The following argument was not expected: --no-such-option");
  EXPECT_CONTAINS(r.err, "(see fitbench fit --help)\n");
}

TEST_F(Hardening, NotesMustBeTextAndCellsAreShownEscaped) {
  drag([](json& c) { c["notes"] = 5; });
  expect_refused({"fit", "d.csv", "-o", "out.json"}, "card d.json: notes: must be a string or an array of strings (got number)");
  drag([](json& c) { c["notes"] = {"line one", "line two"}; });
  EXPECT_EQ(run({"fit", "d.csv", "-q"}).exit_code, 0);
  // A cell with a terminal escape sequence and one with a byte that is not UTF-8.
  drag([](json&) {}, "U,F\n0.5,\x1b[2J\n1,0.27\n");
  RunResult r = expect_refused({"fit", "d.csv", "-o", "out.json"}, "d.csv:2: non-numeric cell '\\x1b[2J' in column 'F'");
  EXPECT_EQ(r.err.find('\x1b'), std::string::npos);
  drag([](json&) {}, "U,F\n0.5,0.1\n1,\xff\xfe\n");
  r = expect_refused({"fit", "d.csv", "-o", "out.json"}, "d.csv:3: non-numeric cell '\\xff\\xfe' in column 'F'");
  // Valid UTF-8 is shown as it is.
  drag([](json&) {}, "U,F\n0.5,0.1\n1,\xc2\xb5m\n");
  expect_refused({"fit", "d.csv", "-o", "out.json"}, "non-numeric cell '\xc2\xb5m' in column 'F'");
}

TEST_F(Hardening, GnuplotsOwnMessagesStayOffTheTerminal) {
  // A gnuplot that writes the SVG and a warning, then one that fails: the warning is dropped, the
  // failure's first message is in fitbench's one-line error.
  drag();
  fs::create_directories(path("bin"));
  write("bin/gnuplot",
        "#!/bin/sh\nout=$(sed -n \"s/^set output '\\(.*\\)'$/\\1/p\")\necho '<svg/>' > \"$out\"\n"
        "echo 'warning: something gnuplot says' >&2\n");
  fs::permissions(path("bin/gnuplot"), fs::perms::owner_all);
  const std::string command = "PATH=" + path("bin").string() + ":$PATH";
  const auto run_with_fake = [&](const std::string& extra) {
    const fs::path out = io_ / "o", err = io_ / "e";
    const std::string line = "cd " + fitbench::cli_testing::shell_quote(work_.string()) + " && " + command + " " +
                             fitbench::cli_testing::shell_quote(fitbench::cli_testing::kExecutable.string()) +
                             " fit d.csv --plot p.svg -q" + extra + " >" + out.string() + " 2>" + err.string();
    const int status = std::system(line.c_str());
    return std::make_pair(WEXITSTATUS(status), read_bytes(err));
  };
  auto [code, err] = run_with_fake("");
  EXPECT_EQ(code, 0) << err;
  EXPECT_FALSE(contains(err, "something gnuplot says")) << err;
  EXPECT_EQ(read_bytes(path("p.svg")), "<svg/>\n");
  write("bin/gnuplot", "#!/bin/sh\ncat >/dev/null\necho '         line 7: unknown terminal type' >&2\nexit 1\n");
  std::tie(code, err) = run_with_fake("");
  EXPECT_EQ(code, 2) << err;
  EXPECT_CONTAINS(err, "fitbench: error: p.svg: gnuplot failed (exit status 1): line 7: unknown terminal type\n");
}

TEST_F(Hardening, OneCorruptedNistFileDoesNotStopTheOthers) {
  const fs::path nist = kSourceDir / ".." / "shared" / "nist" / "Misra1a.dat";
  if (!fs::exists(nist)) GTEST_SKIP() << "../shared/nist/Misra1a.dat is not on this machine";
  fs::create_directories(path("nist"));
  fs::copy_file(nist, path("nist/Misra1a.dat"));
  write("nist/Broken.dat", "not a NIST file\n");
  const RunResult r = run({"nist", "nist", "-o", "nist.json"});
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_CONTAINS(r.out, "Broken      not run: bad input (below)");
  EXPECT_CONTAINS(r.out, "Misra1a        1");  // Misra1a still ran, from both starts
  EXPECT_CONTAINS(r.out, "Misra1a        2");
  EXPECT_CONTAINS(r.err, "fitbench: error: 1 of 2 problem files could not be read: nist/Broken.dat:1: not a NIST StRD file");
  const json j = read_json("nist.json");
  EXPECT_EQ(j.at("total"), 2);
  EXPECT_EQ(j.at("problems")[0].at("file"), "nist/Broken.dat");
}

}  // namespace

namespace {

// ------------------------------------------------------------------ found in review

TEST_F(Hardening, ACardCannotRunCommandsThroughGnuplot) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed (Debian: apt-get install gnuplot-nox)";
  // gnuplot reads one command per line: a line break in a title would start a command of the card's
  // choosing (system('...')). The card refuses it; a data file's name, used when there is no title,
  // reaches the plot with its line breaks as spaces.
  drag([](json& c) { c["title"] = "x'\nsystem('touch pwned')\n'"; });
  expect_refused({"fit", "d.csv", "--plot", "p.svg"}, "card d.json: title: must be one line of text");
  const std::string name = "a\nsystem('touch pwned')\nb";
  json card = shipped_card("drag_000_table1");
  card.erase("title");
  write_json(name + ".json", card);
  write(name + ".csv", kDragData);
  const RunResult r = run({"fit", name + ".csv", "--plot", "p.svg", "-q"});
  EXPECT_EQ(r.exit_code, 0) << r;
  EXPECT_FALSE(fs::exists(path("pwned")));
  EXPECT_TRUE(fs::exists(path("p.svg")));
}

TEST_F(Hardening, AnOutputThatCannotBeWrittenStopsTheCommandBeforeAnyIsWritten) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed (Debian: apt-get install gnuplot-nox)";
  drag();
  fs::create_directories(path("afolder"));
  expect_refused({"fit", "d.csv", "--plot", "p.svg", "-o", "afolder"}, "afolder: is a folder; give a file name for the output");
  expect_refused({"fit", "d.csv", "-o", "out/"}, "out/: ends with /, so it names a folder");
  expect_refused({"fit", "d.csv", "-o", "-", "--plot", "-"}, "-o and --plot both write to standard output");
  fs::create_directories(path("s.json"));
  expect_refused({"synth", "drag", "-o", "s.csv"}, "s.json: is a folder");
  expect_refused({"synth", "drag", "-o", "-"}, "synth -o -: must name a file: the card is written next to it");
  copy_dataset("decay_100");
  expect_refused({"refine", "decay_100.csv", "--plots", "r.json", "-o", "r.json"}, "clash: one would be a file inside the other");
}

TEST_F(Hardening, RunRefusesDatasetsWhoseOutputsWouldCollide) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed (Debian: apt-get install gnuplot-nox)";
  // Two cards naming one data file would write the same refine plots; a card "x.refine.json" would get
  // card x's refine JSON; a card "summary.json" would get its report replaced by the summary.
  copy_dataset("drag_000_table1", path("ds"));
  fs::copy_file(path("ds/drag_000_table1.json"), path("ds/drag_000_table1.refine.json"));
  expect_refused({"run", "ds", "-o", "out"}, "the refine JSON of drag_000_table1 and the fit JSON of drag_000_table1.refine name the same file");
  fs::remove(path("ds/drag_000_table1.refine.json"));
  fs::copy_file(path("ds/drag_000_table1.json"), path("ds/summary.json"));
  fs::copy_file(path("ds/drag_000_table1.csv"), path("ds/summary.csv"));
  expect_refused({"run", "ds", "-o", "out"}, "the report of summary and the summary name the same file");
}

TEST_F(Hardening, OtherTerminalControlsAreShownEscaped) {
  // U+009B (a one-byte CSI to many terminals) and U+202E (right-to-left override) in a cell.
  drag([](json&) {}, "U,F\n0.5,\xc2\x9b" "2J\n1,0.27\n");
  const RunResult r = expect_refused({"fit", "d.csv", "-o", "out.json"}, "d.csv:2: non-numeric cell '\\xc2\\x9b2J' in column 'F'");
  drag([](json&) {}, "U,F\n0.5,\xe2\x80\xae" "1\n1,0.27\n");
  expect_refused({"fit", "d.csv", "-o", "out.json"}, "non-numeric cell '\\xe2\\x80\\xae1'");
}

}  // namespace
