// What fitbench reads and writes, and how (include/fitbench/io/files.h).
#include "fitbench/io/files.h"

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "fitbench/errors.h"

#include "../support/example_data.h"

namespace fitbench::io {
namespace {

namespace fs = std::filesystem;

using fitbench::testing_support::read_bytes;

using fitbench::testing_support::write_bytes;

using fitbench::testing_support::entries;

class FilesTest : public fitbench::testing_support::ScratchFolderTest {
 protected:
};

// The message check_outputs throws, or "" when it accepts.
std::string outputs_error(const std::vector<RolePath>& inputs, const std::vector<RolePath>& outputs) {
  try {
    check_outputs(inputs, outputs);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// ---------------------------------------------------------------- write_output

TEST_F(FilesTest, WritesTheExactBytes) {
  const std::string content = std::string("line 1\r\nnul \0 byte\n\xff\xfe end", 25);
  ASSERT_EQ(content.size(), 25u);
  const fs::path target = dir_ / "out.bin";
  write_output(target.string(), content);
  EXPECT_EQ(read_bytes(target), content);
  EXPECT_EQ(fs::file_size(target), content.size());
  EXPECT_EQ(entries(dir_), (std::set<std::string>{"out.bin"}));
}

TEST_F(FilesTest, WritesAnEmptyFile) {
  const fs::path target = dir_ / "empty.txt";
  write_output(target.string(), "");
  ASSERT_TRUE(fs::is_regular_file(target));
  EXPECT_EQ(fs::file_size(target), 0u);
}

TEST_F(FilesTest, CreatesMissingParentFolders) {
  const fs::path target = dir_ / "a" / "b" / "c" / "fit.json";
  ASSERT_FALSE(fs::exists(dir_ / "a"));
  write_output(target.string(), "{}\n");
  EXPECT_TRUE(fs::is_directory(dir_ / "a" / "b" / "c"));
  EXPECT_EQ(read_bytes(target), "{}\n");
  EXPECT_EQ(entries(dir_ / "a" / "b" / "c"), (std::set<std::string>{"fit.json"}));
}

TEST_F(FilesTest, ReplacesAnExistingFileCompletely) {
  const fs::path target = dir_ / "out.json";
  write_bytes(target, "a much longer old content that must not survive in any part\n");
  write_output(target.string(), "new");
  EXPECT_EQ(read_bytes(target), "new");  // not "new" followed by the old tail
  write_output(target.string(), "newer content\n");
  EXPECT_EQ(read_bytes(target), "newer content\n");
}

TEST_F(FilesTest, LeavesNoTemporaryFileBehind) {
  const fs::path target = dir_ / "out.json";
  write_bytes(dir_ / "neighbour.txt", "keep");
  write_output(target.string(), "1");
  write_output(target.string(), "2");
  EXPECT_EQ(entries(dir_), (std::set<std::string>{"neighbour.txt", "out.json"}));
  EXPECT_EQ(read_bytes(dir_ / "neighbour.txt"), "keep");
}

TEST_F(FilesTest, TargetIsAFolderIsAnInputErrorAndTheFolderIsUntouched) {
  const fs::path folder = dir_ / "results";
  fs::create_directories(folder);
  write_bytes(folder / "inside.txt", "old");
  const std::string path = folder.string();
  try {
    write_output(path, "content");
    FAIL() << "expected fitbench::InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), (path + ": is a folder; give a file name for the output").c_str());
    EXPECT_EQ(e.where(), path);
    EXPECT_EQ(e.problem(), "is a folder; give a file name for the output");
  }
  EXPECT_TRUE(fs::is_directory(folder));
  EXPECT_EQ(entries(folder), (std::set<std::string>{"inside.txt"}));
  EXPECT_EQ(read_bytes(folder / "inside.txt"), "old");
  EXPECT_EQ(entries(dir_), (std::set<std::string>{"results"}));  // no temporary next to it either
}

TEST_F(FilesTest, FolderThatCannotBeCreatedIsAnInputErrorAndLeavesNothing) {
  // "afile" is a regular file, so "afile/x.json" has a parent that can never be a folder.
  write_bytes(dir_ / "afile", "I am a file");
  const std::string path = (dir_ / "afile" / "x.json").string();
  try {
    write_output(path, "content");
    FAIL() << "expected fitbench::InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), (path + ": cannot create folder " + (dir_ / "afile").string() + ": Not a directory").c_str());
    EXPECT_EQ(e.where(), path);
  }
  EXPECT_EQ(entries(dir_), (std::set<std::string>{"afile"}));
  EXPECT_TRUE(fs::is_regular_file(dir_ / "afile"));
  EXPECT_EQ(read_bytes(dir_ / "afile"), "I am a file");
}

TEST_F(FilesTest, TemporaryThatCannotBeCreatedIsAnInputErrorAndKeepsTheOldFile) {
  // A 250-character file name is valid, but "<name>.tmp.XXXXXX" exceeds NAME_MAX (255): the temporary
  // cannot be created even by root, so this exercises the failure path without permissions.
  const std::string name(250, 'n');
  const fs::path target = dir_ / name;
  write_bytes(target, "old content");
  const std::string path = target.string();
  try {
    write_output(path, "new content");
    FAIL() << "expected fitbench::InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 (path + ": cannot write: no temporary file could be created in " + dir_.string() + ": File name too long").c_str());
    EXPECT_EQ(e.where(), path);
  }
  EXPECT_EQ(read_bytes(target), "old content");
  EXPECT_EQ(entries(dir_), (std::set<std::string>{name}));
}

TEST_F(FilesTest, ReadOnlyFolderIsAnInputErrorAndLeavesNothing) {
  if (::geteuid() == 0) GTEST_SKIP() << "running as root: permissions do not stop root from writing";
  const fs::path folder = dir_ / "readonly";
  fs::create_directories(folder);
  fs::permissions(folder, fs::perms::owner_read | fs::perms::owner_exec);
  const std::string path = (folder / "x.json").string();
  EXPECT_THROW(write_output(path, "content"), InputError);
  fs::permissions(folder, fs::perms::owner_all);
  EXPECT_TRUE(entries(folder).empty());
}

TEST_F(FilesTest, TemporaryNamesAreUnpredictableAndAPlantedLinkIsNeverFollowed) {
  // The old temporary name was "<path>.tmp.<pid>": a link planted at the next PIDs' names made a run
  // overwrite the file it pointed to. Plant links at every name the old scheme could pick for this
  // process and the next ones; none is followed.
  const fs::path victim = dir_ / "victim.txt";
  write_bytes(victim, "precious");
  const fs::path target = dir_ / "out.json";
  for (int pid = ::getpid(); pid < ::getpid() + 50; ++pid) {
    fs::create_symlink(victim, dir_ / ("out.json.tmp." + std::to_string(pid)));
  }
  write_output(target.string(), "result\n");
  EXPECT_EQ(read_bytes(victim), "precious");
  EXPECT_EQ(read_bytes(target), "result\n");
  EXPECT_FALSE(fs::is_symlink(target));
  EXPECT_EQ(entries(dir_).size(), 2u + 50u);  // victim, out.json and the planted links, nothing else
}

TEST_F(FilesTest, TwoTemporariesForOnePathHaveDifferentNames) {
  TemporaryFile a((dir_ / "plot.svg").string()), b((dir_ / "plot.svg").string());
  EXPECT_NE(a.path(), b.path());
  EXPECT_EQ(fs::path(a.path()).parent_path(), dir_);
  EXPECT_EQ(fs::path(a.path()).filename().string().rfind("plot.svg.tmp.", 0), 0u) << a.path();
  // Created exclusively and empty, owner-readable.
  EXPECT_TRUE(fs::is_regular_file(a.path()));
  EXPECT_EQ(fs::file_size(a.path()), 0u);
}

TEST_F(FilesTest, ATemporaryThatIsNotCommittedIsRemoved) {
  std::string path;
  {
    TemporaryFile t((dir_ / "plot.svg").string());
    path = t.path();
    write_bytes(path, "half a plot");
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(entries(dir_).empty());
}

TEST_F(FilesTest, ACommittedTemporaryTakesTheFinalName) {
  TemporaryFile t((dir_ / "sub" / "plot.svg").string());
  write_bytes(t.path(), "<svg/>");
  t.commit();
  EXPECT_EQ(read_bytes(dir_ / "sub" / "plot.svg"), "<svg/>");
  EXPECT_EQ(entries(dir_ / "sub"), (std::set<std::string>{"plot.svg"}));
}

TEST_F(FilesTest, ANewFileGetsTheModeTheUmaskAllowsAndAReplacedFileKeepsItsMode) {
  const mode_t mask = ::umask(022);
  const fs::path fresh = dir_ / "fresh.json";
  write_output(fresh.string(), "1");
  EXPECT_EQ(static_cast<int>(fs::status(fresh).permissions()), 0644);  // not mkstemp's 0600
  const fs::path kept = dir_ / "kept.json";
  write_bytes(kept, "old");
  fs::permissions(kept, static_cast<fs::perms>(0640));
  write_output(kept.string(), "new");
  EXPECT_EQ(static_cast<int>(fs::status(kept).permissions()), 0640);
  ::umask(mask);
}

TEST_F(FilesTest, ASymbolicLinkIsFollowedTheFileItNamesIsReplacedAndTheLinkStays) {
  fs::create_directories(dir_ / "real");
  write_bytes(dir_ / "real" / "fit.json", "old");
  fs::create_symlink(dir_ / "real" / "fit.json", dir_ / "link.json");
  write_output((dir_ / "link.json").string(), "new");
  EXPECT_TRUE(fs::is_symlink(dir_ / "link.json"));
  EXPECT_EQ(read_bytes(dir_ / "real" / "fit.json"), "new");
  EXPECT_EQ(entries(dir_ / "real"), (std::set<std::string>{"fit.json"}));
  EXPECT_EQ(entries(dir_), (std::set<std::string>{"link.json", "real"}));
}

TEST_F(FilesTest, ACharacterDeviceIsWrittenThroughNotReplaced) {
  // A device stays the device (as root, the old rename replaced /dev/null with a regular file). The
  // test uses its own node like /dev/null, so that a broken build cannot damage the system's.
  const fs::path null = dir_ / "null";
  if (!fitbench::testing_support::make_character_device(null, 1, 3)) GTEST_SKIP() << "cannot make a device node here (not root)";
  write_output(null.string(), "discarded");
  EXPECT_TRUE(fs::is_character_file(null));
  // Also through a symbolic link to it.
  fs::create_symlink(null, dir_ / "sink");
  write_output((dir_ / "sink").string(), "discarded");
  EXPECT_TRUE(fs::is_symlink(dir_ / "sink"));
  EXPECT_TRUE(fs::is_character_file(null));
  EXPECT_EQ(entries(dir_), (std::set<std::string>{"null", "sink"}));
}

TEST_F(FilesTest, AFifoIsWrittenThroughToItsReader) {
  const fs::path fifo = dir_ / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The reader: copy what arrives to a file, then leave.
    const std::string got = read_bytes(fifo);
    std::ofstream((dir_ / "received").string(), std::ios::binary) << got;
    std::_Exit(0);
  }
  write_output(fifo.string(), "through the pipe\n");
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_EQ(read_bytes(dir_ / "received"), "through the pipe\n");
  EXPECT_TRUE(fs::is_fifo(fifo));  // still the FIFO, not a regular file
}

TEST_F(FilesTest, OutputsThatCannotBeWrittenAreRefusedBeforeAnyIsWritten) {
  fs::create_directories(dir_ / "folder");
  EXPECT_EQ(outputs_error({}, {{"--plot", (dir_ / "p.svg").string()}, {"-o", (dir_ / "folder").string()}}),
            (dir_ / "folder").string() + ": is a folder; give a file name for the output");
  EXPECT_EQ(outputs_error({}, {{"-o", (dir_ / "out").string() + "/"}}),
            (dir_ / "out").string() + "/: ends with /, so it names a folder: give a file name for the output");
  EXPECT_EQ(outputs_error({}, {{"-o", (dir_ / "line\nbreak.json").string()}}),
            (dir_ / "line\\x0abreak.json").string() + ": the path contains a control character: choose another name");
  EXPECT_EQ(outputs_error({}, {{"-o", (dir_ / "out.json").string()}, {"--plots", (dir_ / "out.json" / "fit.svg").string()}}),
            (dir_ / "out.json" / "fit.svg").string() +
                ": -o and --plots clash: one would be a file inside the other as if it were a folder");
  EXPECT_EQ(entries(dir_), (std::set<std::string>{"folder"}));  // nothing created, not even "out"
}

TEST_F(FilesTest, ADanglingLinkIsFollowedItsTargetCreatedAndTheLinkKept) {
  fs::create_symlink("real.json", dir_ / "link.json");
  write_output((dir_ / "link.json").string(), "new");
  EXPECT_TRUE(fs::is_symlink(dir_ / "link.json"));
  EXPECT_EQ(read_bytes(dir_ / "real.json"), "new");
  // And a clash through it is seen though neither file existed.
  fs::create_symlink("other.json", dir_ / "link2.json");
  EXPECT_NE(outputs_error({}, {{"-o", (dir_ / "link2.json").string()}, {"--plot", (dir_ / "other.json").string()}}), "");
}

TEST_F(FilesTest, ARestrictiveModeIsGivenOnlyOnceTheOutputIsComplete) {
  // A replaced read-only file keeps its mode, and a umask that leaves no write bit still lets the
  // write through (the mode is set after the bytes are in; as root the old order also worked).
  const fs::path kept = dir_ / "readonly.json";
  write_bytes(kept, "old");
  fs::permissions(kept, static_cast<fs::perms>(0444));
  write_output(kept.string(), "new");
  EXPECT_EQ(read_bytes(kept), "new");
  EXPECT_EQ(static_cast<int>(fs::status(kept).permissions()), 0444);
  const mode_t mask = ::umask(0277);
  write_output((dir_ / "private.json").string(), "secret");
  ::umask(mask);
  EXPECT_EQ(read_bytes(dir_ / "private.json"), "secret");
  EXPECT_EQ(static_cast<int>(fs::status(dir_ / "private.json").permissions()), 0400);
}

TEST_F(FilesTest, DashIsStandardOutput) {
  EXPECT_TRUE(is_standard_output("-"));
  EXPECT_FALSE(is_standard_output("./-"));
  testing::internal::CaptureStdout();
  write_output("-", "{\"to\": \"stdout\"}\n");
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "{\"to\": \"stdout\"}\n");
  EXPECT_TRUE(entries(dir_).empty());
}

TEST_F(FilesTest, EmptyPathsAndPathsWithNulAreRefused) {
  try {
    write_output("", "x");
    FAIL() << "expected fitbench::InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "output: the path is empty: give a file name");
  }
  try {
    write_output(std::string("a\0b", 3), "x");
    FAIL() << "expected fitbench::InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "a?b: the path contains a NUL character");
  }
  EXPECT_FALSE(fs::exists("a"));
}

TEST_F(FilesTest, ASignalRemovesTheTemporaryAndEndsTheProcessByThatSignal) {
  // A child process creates a temporary (as a plot being rendered), then receives SIGTERM.
  const fs::path target = dir_ / "plot.svg";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    remove_temporaries_on_signals();
    TemporaryFile t(target.string());
    std::ofstream(t.path()) << "a complete plot that was never committed";
    ::raise(SIGTERM);
    std::_Exit(0);  // not reached
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "exit status " << status;
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
  EXPECT_TRUE(entries(dir_).empty()) << "left behind: " << *entries(dir_).begin();
}

// ---------------------------------------------------------------- read_input_file

TEST_F(FilesTest, Sha256OfKnownContents) {
  // Reference digests from `sha256sum`; the digest is of the bytes read, reported with them.
  struct Case {
    std::string name, content, digest;
  };
  const Case cases[] = {
      {"abc", "abc", "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"},
      {"empty", "", "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"},
      {"binary", std::string("x\0y\n", 4), "59ffbeed7935bf5deb30480afbee626fddea85d5235eedb5cdb5e598b5eba077"},
      // 200000 zero bytes: more than the 64 KiB read buffer, so several reads and a partial last one.
      {"zeros", std::string(200000, '\0'), "4cbbd9be0cba685835755f827758705db5a413c5494c34262cd25946a73e7582"},
  };
  for (const auto& c : cases) {
    const fs::path file = dir_ / c.name;
    write_bytes(file, c.content);
    const InputFile read = read_input_file(file.string(), "data file", kMaxDataFileBytes);
    EXPECT_EQ(read.bytes, c.content) << c.name;
    EXPECT_EQ(read.sha256, c.digest) << c.name;
    EXPECT_EQ(sha256_hex(c.content), c.digest) << c.name;
  }
}

// Expects read_input_file(path, "card", limit) to throw InputError(path, problem) exactly.
void expect_read_error(const std::string& path, const std::string& problem, std::uintmax_t limit = kMaxJsonFileBytes) {
  try {
    read_input_file(path, "card", limit);
    FAIL() << "expected fitbench::InputError for " << path;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), path);
    EXPECT_EQ(e.problem(), problem);
  }
}

TEST_F(FilesTest, AMissingFileNamesTheSystemsReason) {
  expect_read_error((dir_ / "missing.json").string(), "cannot open the card: No such file or directory");
}

TEST_F(FilesTest, AFolderIsNotReadAsAnEmptyFile) {
  expect_read_error(dir_.string(), "is a folder, not a card");
}

TEST_F(FilesTest, AFifoIsRefusedWithoutBlocking) {
  // No writer ever opens it: reading would block forever in open().
  const fs::path fifo = dir_ / "card.json";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expect_read_error(fifo.string(), "is not a regular file (a FIFO): fitbench reads a card only from a regular file");
}

TEST_F(FilesTest, EndlessDevicesAreRefusedBeforeReading) {
  expect_read_error("/dev/zero", "is not a regular file (a character device): fitbench reads a card only from a regular file");
  expect_read_error("/dev/urandom",
                    "is not a regular file (a character device): fitbench reads a card only from a regular file");
}

TEST_F(FilesTest, AFileBeyondTheLimitIsRefusedBeforeItIsRead) {
  const fs::path big = dir_ / "big.json";
  write_bytes(big, std::string(1001, ' '));
  expect_read_error(big.string(), "the card is 1001 bytes, more than the limit of 1000 bytes", 1000);
  EXPECT_EQ(read_input_file(big.string(), "card", 1001).bytes.size(), 1001u);
}

TEST_F(FilesTest, AnUnreadableSystemFileIsAnInputError) {
  // /proc/self/mem is a regular file whose reads at offset 0 fail: an input error, not an internal one.
  expect_read_error("/proc/self/mem", "cannot read the card: Input/output error");
}

TEST_F(FilesTest, AFileUnderProcIsReadToItsEndThoughItsSizeIsZero) {
  const InputFile f = read_input_file("/proc/self/status", "card", kMaxJsonFileBytes);
  EXPECT_NE(f.bytes.find("Pid:"), std::string::npos);
}

// ---------------------------------------------------------------- parse_json

TEST(ParseJson, NestingBeyondTheLimitIsAnInputErrorNotACrash) {
  const auto nested = [](int depth) { return std::string(depth, '[') + std::string(depth, ']'); };
  EXPECT_EQ(parse_json(nested(kMaxJsonDepth), "x.json").dump().size(), 2u * kMaxJsonDepth);
  try {
    parse_json(nested(kMaxJsonDepth + 1), "x.json");
    FAIL() << "expected fitbench::InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "x.json: nested deeper than 64 levels of objects and arrays (fitbench's own files nest a few levels)");
  }
  // A million levels, as a hostile card's "notes" had: refused as quickly, no stack overflow.
  std::string deep;
  for (int k = 0; k < 100000; ++k) deep += "{\"a\":";
  deep += "1" + std::string(100000, '}');
  EXPECT_THROW(parse_json("{\"notes\": " + deep + "}", "x.json"), InputError);
  EXPECT_THROW(parse_json(std::string(1000000, '['), "x.json"), InputError);
}

TEST(ParseJson, SyntaxErrorsAndRepeatedKeys) {
  try {
    parse_json("{\"a\": 1,}", "c.json");
    FAIL() << "expected fitbench::InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("c.json: not valid JSON: parse error at line 1, column 9: ", 0), 0u) << e.what();
  }
  EXPECT_EQ(parse_json("{\"a\": 1, \"a\": 2}", "c.json").at("a"), 2);  // JSON allows it
  try {
    parse_json("{\"b\": {\"a\": 1, \"a\": 2}}", "c.json", /*refuse_repeated_keys=*/true);
    FAIL() << "expected fitbench::InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "c.json: a: the key appears twice in the same object: keep one");
  }
}

// ---------------------------------------------------------------- check_outputs

TEST_F(FilesTest, AnOutputNamingAnInputIsRefusedHoweverItIsSpelt) {
  fs::create_directories(dir_ / "sub");
  const std::string data = (dir_ / "data.csv").string();
  write_bytes(data, "t,y\n0,1\n");
  fs::create_symlink(data, dir_ / "alias.csv");
  fs::create_hard_link(data, dir_ / "hard.csv");
  const std::vector<RolePath> inputs = {{"the data file", data}, {"the card", (dir_ / "data.json").string()}};
  for (const std::string& spelt : {data, (dir_ / "sub" / ".." / "data.csv").string(), (dir_ / "." / "data.csv").string(),
                                   (dir_ / "alias.csv").string(), (dir_ / "hard.csv").string()}) {
    EXPECT_EQ(outputs_error(inputs, {{"-o", spelt}}),
              spelt + ": -o would overwrite the data file " + data + ", an input of this command: choose another output path");
  }
  // The card does not exist yet it is an input (its name would still be clobbered): by name.
  EXPECT_NE(outputs_error(inputs, {{"--plot", (dir_ / "sub" / ".." / "data.json").string()}}), "");
  EXPECT_EQ(outputs_error(inputs, {{"-o", (dir_ / "fit.json").string()}}), "");
}

TEST_F(FilesTest, TwoOutputsNamingOneFileAreRefused) {
  const std::string x = (dir_ / "x.json").string();
  EXPECT_EQ(outputs_error({}, {{"--plot", x}, {"-o", (dir_ / "sub" / ".." / "x.json").string()}}),
            (dir_ / "sub" / ".." / "x.json").string() + ": --plot and -o name the same file: give each output its own path");
  // Options not given and a device like /dev/null may repeat; standard output may not (the two outputs
  // would be glued together).
  EXPECT_EQ(outputs_error({}, {{"-o", "-"}, {"--y", ""}, {"--z", ""}}), "");
  EXPECT_EQ(outputs_error({}, {{"-o", "-"}, {"--report", "-"}}),
            "-: -o and --report both write to standard output: give one of them a file");
  const std::string null = (dir_ / "null").string();
  if (fitbench::testing_support::make_character_device(null, 1, 3)) {
    EXPECT_EQ(outputs_error({}, {{"--plot", null}, {"-o", null}}), "");
  }
}

}  // namespace
}  // namespace fitbench::io
