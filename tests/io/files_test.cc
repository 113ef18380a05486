// Atomic output and SHA-256 hashes (src/io/files.cc).
#include "fitbench/io/files.h"

#include <unistd.h>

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

// ---------------------------------------------------------------- write_file_atomically

TEST_F(FilesTest, WritesTheExactBytes) {
  const std::string content = std::string("line 1\r\nnul \0 byte\n\xff\xfe end", 25);
  ASSERT_EQ(content.size(), 25u);
  const fs::path target = dir_ / "out.bin";
  write_file_atomically(target.string(), content);
  EXPECT_EQ(read_bytes(target), content);
  EXPECT_EQ(fs::file_size(target), content.size());
  EXPECT_EQ(entries(dir_), (std::set<std::string>{"out.bin"}));
}

TEST_F(FilesTest, WritesAnEmptyFile) {
  const fs::path target = dir_ / "empty.txt";
  write_file_atomically(target.string(), "");
  ASSERT_TRUE(fs::is_regular_file(target));
  EXPECT_EQ(fs::file_size(target), 0u);
}

TEST_F(FilesTest, CreatesMissingParentFolders) {
  const fs::path target = dir_ / "a" / "b" / "c" / "fit.json";
  ASSERT_FALSE(fs::exists(dir_ / "a"));
  write_file_atomically(target.string(), "{}\n");
  EXPECT_TRUE(fs::is_directory(dir_ / "a" / "b" / "c"));
  EXPECT_EQ(read_bytes(target), "{}\n");
  EXPECT_EQ(entries(dir_ / "a" / "b" / "c"), (std::set<std::string>{"fit.json"}));
}

TEST_F(FilesTest, ReplacesAnExistingFileCompletely) {
  const fs::path target = dir_ / "out.json";
  write_bytes(target, "a much longer old content that must not survive in any part\n");
  write_file_atomically(target.string(), "new");
  EXPECT_EQ(read_bytes(target), "new");  // not "new" followed by the old tail
  write_file_atomically(target.string(), "newer content\n");
  EXPECT_EQ(read_bytes(target), "newer content\n");
}

TEST_F(FilesTest, LeavesNoTemporaryFileBehind) {
  const fs::path target = dir_ / "out.json";
  write_bytes(dir_ / "neighbour.txt", "keep");
  write_file_atomically(target.string(), "1");
  write_file_atomically(target.string(), "2");
  EXPECT_EQ(entries(dir_), (std::set<std::string>{"neighbour.txt", "out.json"}));
  EXPECT_EQ(read_bytes(dir_ / "neighbour.txt"), "keep");
}

TEST_F(FilesTest, TargetIsAFolderIsAnInputErrorAndTheFolderIsUntouched) {
  const fs::path folder = dir_ / "results";
  fs::create_directories(folder);
  write_bytes(folder / "inside.txt", "old");
  const std::string path = folder.string();
  try {
    write_file_atomically(path, "content");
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
    write_file_atomically(path, "content");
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
  // A 250-character file name is valid, but "<name>.tmp.<pid>" exceeds NAME_MAX (255): the temporary
  // cannot be created even by root, so this exercises the failure path without permissions.
  const std::string name(250, 'n');
  const fs::path target = dir_ / name;
  write_bytes(target, "old content");
  const std::string path = target.string();
  const std::string temp = path + ".tmp." + std::to_string(::getpid());
  try {
    write_file_atomically(path, "new content");
    FAIL() << "expected fitbench::InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), (path + ": cannot write (temporary file " + temp + " could not be created)").c_str());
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
  EXPECT_THROW(write_file_atomically(path, "content"), InputError);
  fs::permissions(folder, fs::perms::owner_all);
  EXPECT_TRUE(entries(folder).empty());
}

// ---------------------------------------------------------------- sha256_file

TEST_F(FilesTest, Sha256OfKnownContents) {
  // Reference digests from `sha256sum`.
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
    ASSERT_EQ(fs::file_size(file), c.content.size()) << c.name;
    EXPECT_EQ(sha256_file(file.string()), c.digest) << c.name;
  }
}

TEST_F(FilesTest, Sha256OfAFileWrittenAtomically) {
  const fs::path file = dir_ / "sub" / "abc.txt";
  write_file_atomically(file.string(), "abc");
  EXPECT_EQ(sha256_file(file.string()), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST_F(FilesTest, Sha256OfAMissingFileIsAnInputError) {
  const std::string path = (dir_ / "missing.csv").string();
  try {
    sha256_file(path);
    FAIL() << "expected fitbench::InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), (path + ": cannot open file").c_str());
    EXPECT_EQ(e.where(), path);
    EXPECT_EQ(e.problem(), "cannot open file");
  }
}

TEST_F(FilesTest, Sha256OfAFolderIsAnInputErrorNotTheDigestOfNothing) {
  // The header promises an InputError when the file is unreadable; a folder opens as a stream on
  // Linux but every read fails, which must not be reported as the digest of an empty file.
  const fs::path folder = dir_ / "folder";
  fs::create_directories(folder);
  std::string digest;
  EXPECT_THROW(digest = sha256_file(folder.string()), InputError) << "returned " << digest;
}

}  // namespace
}  // namespace fitbench::io
