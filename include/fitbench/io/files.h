#pragma once
// Files: what fitbench reads and writes, and how. The README's "Bad input" and "Outputs" sections
// say the same for users; this header is the contract.
//
// Reading. Every input (data file, card, fit JSON, NIST .dat, truth file) is read once, whole, by
// read_input_file(), and its SHA-256 (for the provenance) is computed from exactly the bytes that were
// parsed, so a file that changes while fitbench runs cannot get a hash of other bytes. Only regular
// files are read: a FIFO, socket or device (/dev/zero, /dev/urandom) is refused without blocking, and a
// file larger than its kind's limit (kMaxDataFileBytes, kMaxJsonFileBytes) is refused before it is read.
// JSON is parsed by parse_json(), which refuses nesting deeper than kMaxJsonDepth.
//
// Writing. write_output() puts one output in place:
//   - "-" is standard output;
//   - a path naming the file behind standard output or standard error (/dev/stdout, /proc/self/fd/2, or
//     the file the shell redirected stdout to) is that stream;
//   - a character device or FIFO (/dev/null, a named pipe; also through a symbolic link) is written
//     through, in place: never replaced, never atomic (a FIFO blocks until a reader opens it, as a shell
//     redirection does);
//   - anything else is a regular file, replaced atomically: the bytes go to a new temporary file in the
//     same folder with an unpredictable name, created exclusively (O_CREAT|O_EXCL, so a symbolic link
//     planted at that name is never followed), flushed to disk (fsync), given the mode a new file gets
//     (or the mode of the file it replaces), then renamed over the path. A symbolic link at the path is
//     followed: the file it names is replaced and the link stays. Missing parent folders are created.
//   - a folder, a block device, a socket, an empty path, a path ending with "/" and a path with a NUL or
//     another control character (a line break would reach gnuplot's script) are refused.
// A temporary file is removed if the write fails, and, once remove_temporaries_on_signals() has been
// called (the CLI does it first thing), if SIGINT, SIGTERM or SIGHUP ends the process.
//
// check_outputs() refuses, before anything runs, a command whose outputs would overwrite one of its
// inputs or one another.
//
// Every failure is a fitbench::InputError whose where() is the path and whose problem gives the system's
// reason (e.g. "write failed: No space left on device").
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace fitbench {
class InputError;
}

namespace fitbench::io {

// Size limits of inputs, checked before reading. A data file of 1 GiB holds some 3·10⁷ rows of two
// columns; cards and fit JSONs are a few kilobytes.
inline constexpr std::uintmax_t kMaxDataFileBytes = std::uintmax_t{1} << 30;  // data files, NIST .dat
inline constexpr std::uintmax_t kMaxJsonFileBytes = std::uintmax_t{16} << 20;  // cards, fit JSONs, truth files
// JSON nesting limit (objects and arrays): fitbench's own files nest at most 6 deep.
inline constexpr int kMaxJsonDepth = 64;

// An input file as read: its bytes, and the SHA-256 of exactly those bytes.
struct InputFile {
  std::string path;
  std::string bytes;
  std::string sha256;  // lower-case hex
};

// Reads the regular file at `path` whole. `kind` names it in messages ("data file", "card", ...).
// Throws InputError(path, problem) with problems such as
//   "cannot open the card: No such file or directory", "is a folder, not a card",
//   "is not a regular file (a FIFO): fitbench reads a card only from a regular file",
//   "the data file is 2147483648 bytes, more than the limit of 1073741824 bytes",
//   "cannot read the data file: Input/output error", "the path is empty", "the path contains a NUL character".
InputFile read_input_file(const std::string& path, const std::string& kind, std::uintmax_t max_bytes);

// Lower-case hex SHA-256 of `bytes` (OpenSSL).
std::string sha256_hex(const std::string& bytes);

// Parses JSON `text`. Throws InputError(where, "not valid JSON: <nlohmann's message: line, column, what>")
// for a syntax error, InputError(where, "nested deeper than 64 levels ...") beyond kMaxJsonDepth, and,
// with refuse_repeated_keys, InputError(where + ": <key>", "the key appears twice in the same object: keep one").
nlohmann::json parse_json(const std::string& text, const std::string& where, bool refuse_repeated_keys = false);

// Writes `content` to `path` as the header describes. Throws InputError(path, ...) on failure; a failed
// write leaves an existing regular file at `path` untouched and no temporary behind.
void write_output(const std::string& path, const std::string& content);

// True for "-" and for a path that names the file behind standard output (/dev/stdout, /proc/self/fd/1,
// the file the shell redirected stdout to): a command then puts its human report on standard error.
bool is_standard_output(const std::string& path);

// A temporary file next to `final_path`, for an output rendered by another program (gnuplot): created
// exclusively with an unpredictable name, removed by the destructor unless commit() moved it into place
// (write_output's rules: renamed over a regular file, copied through to a device, FIFO or "-").
class TemporaryFile {
 public:
  explicit TemporaryFile(const std::string& final_path);
  ~TemporaryFile();
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  TemporaryFile(TemporaryFile&& other) noexcept;

  const std::string& path() const { return path_; }
  const std::string& final_path() const { return final_path_; }
  // Appends `content` through the descriptor the exclusive creation returned. Throws InputError.
  void write(const std::string& content);
  // Flushes the temporary to disk, gives it its mode (the replaced file's, or a new file's under the
  // umask) and puts it at final_path(). Throws InputError(final_path(), ...).
  void commit();

 private:
  std::string final_path_, path_;
  int fd_ = -1;
  int slot_ = -1;           // in the signal handler's list
  unsigned int mode_ = 0600;  // permission bits given at commit
};

// The outputs of one command, written together: each goes to its temporary first (add() with its bytes,
// or rendered() for a program to write), and commit_all() puts them in place only once every one of
// them is complete, so a failure on one output leaves every output as it was. The destructor removes
// what was not committed.
class OutputSet {
 public:
  void add(const std::string& final_path, const std::string& content);
  // The temporary path for a file another program renders (gnuplot).
  std::string rendered(const std::string& final_path);
  void commit_all();
  // `e`, an error about one of the temporaries (gnuplot failed on it), restated for the file the user
  // named; other errors unchanged.
  [[noreturn]] void rethrow_for_final(const InputError& e) const;

 private:
  std::vector<TemporaryFile> files_;
};

// Installs SIGINT, SIGTERM and SIGHUP handlers that remove every temporary file still open, then end the
// process by the same signal (so the shell sees it). Idempotent.
void remove_temporaries_on_signals();

// One path a command reads or writes, with the name users know it by ("the data file", "-o").
struct RolePath {
  std::string role;
  std::string path;
};

// Throws InputError(output path, "<role> would overwrite <input role> <path>, an input of this command:
// choose another output path") when an output names the same file as an input, and InputError(path,
// "<role> and <role> name the same file: give each output its own path") when two outputs do. Files are
// compared by identity (device and inode, so symbolic links, hard links and ".." are seen through) and,
// for outputs not there yet, by their absolute normal form (symbolic links followed). Two outputs to
// standard output ("-", /dev/stdout) are refused; character devices (/dev/null) may repeat; empty
// paths are skipped (an option not given). Every output is also resolved as write_output() would
// (a folder, a block device, a path ending in "/" refused) before the command writes anything.
void check_outputs(const std::vector<RolePath>& inputs, const std::vector<RolePath>& outputs);

}  // namespace fitbench::io
