#include "fitbench/io/files.h"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>
#include <set>

#include <fcntl.h>
#include <openssl/evp.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fitbench/errors.h"

namespace fitbench::io {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string system_reason(int error) { return std::strerror(error); }

// Closes a file descriptor on every path out of a scope.
struct Descriptor {
  int fd = -1;
  explicit Descriptor(int f) : fd(f) {}
  ~Descriptor() {
    if (fd >= 0) ::close(fd);
  }
  Descriptor(const Descriptor&) = delete;
  Descriptor& operator=(const Descriptor&) = delete;
  int release() {
    const int f = fd;
    fd = -1;
    return f;
  }
};

void check_path_text(const std::string& path, const std::string& kind) {
  if (path.empty()) throw InputError(kind, "the path is empty: give a file name");
  if (path.find('\0') != std::string::npos) {
    std::string shown = path;
    for (char& c : shown) c = c == '\0' ? '?' : c;
    throw InputError(shown, "the path contains a NUL character");
  }
}

const char* file_type(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISLNK(mode)) return "a symbolic link";
  return "not a regular file";
}

// Writes every byte of `content` to `fd`; returns 0 or the errno of the failure.
int write_all(int fd, const std::string& content) {
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    done += static_cast<std::size_t>(n);
  }
  return 0;
}

// Appends the bytes of `fd` from offset 0 to its end to `out`, stopping once `out` holds more than
// `limit` bytes; returns 0 or the errno of the failure.
int read_to_end(int fd, std::string& out, std::uintmax_t limit) {
  char buffer[1 << 16];
  for (off_t offset = 0; out.size() <= limit;) {
    const ssize_t n = ::pread(fd, buffer, sizeof buffer, offset);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return errno;
    if (n == 0) break;
    out.append(buffer, static_cast<std::size_t>(n));
    offset += n;
  }
  return 0;
}

// ------------------------------------------------------------------ temporaries and signals

// Paths of the temporary files not yet committed or removed, for the signal handler: fixed buffers,
// written before their flag is raised, so the handler reads only complete paths. A slot is claimed
// (0 -> 1) by one thread at a time (`fitbench run --jobs` writes from several), then its path is
// written and the flag raised to 2, which is what the handler looks at. Lock-free atomics are safe to
// read in a signal handler.
constexpr int kTemporarySlots = 64;
constexpr std::size_t kTemporaryPathBytes = 4096;
char g_temporary_paths[kTemporarySlots][kTemporaryPathBytes];
std::atomic<int> g_temporary_used[kTemporarySlots];
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler reads the slots' flags");

int register_temporary(const std::string& path) {
  if (path.size() >= kTemporaryPathBytes) return -1;
  for (int k = 0; k < kTemporarySlots; ++k) {
    int free_slot = 0;
    if (!g_temporary_used[k].compare_exchange_strong(free_slot, 1)) continue;
    std::memcpy(g_temporary_paths[k], path.c_str(), path.size() + 1);
    g_temporary_used[k].store(2);  // the path is complete before the handler may read it
    return k;
  }
  return -1;  // more than 64 outputs pending at once: still written, just not removed on a signal
}

void unregister_temporary(int slot) {
  if (slot >= 0) g_temporary_used[slot].store(0);
}

extern "C" void remove_temporaries_and_reraise(int signal_number) {
  for (int k = 0; k < kTemporarySlots; ++k) {
    if (g_temporary_used[k].load() == 2) ::unlink(g_temporary_paths[k]);
  }
  struct sigaction action {};
  action.sa_handler = SIG_DFL;
  sigemptyset(&action.sa_mask);
  ::sigaction(signal_number, &action, nullptr);
  ::raise(signal_number);
}

// The permission bits a new file gets under the process's current umask. Linux reports the umask in
// /proc/self/status ("Umask:", since 4.7) without changing it; elsewhere it is read by setting it and
// putting it back, under a lock, since `fitbench run --jobs` writes from several threads.
mode_t new_file_mode() {
  mode_t mask = 0;
  bool known = false;
  if (std::FILE* status = std::fopen("/proc/self/status", "r")) {
    char line[256];
    unsigned int value = 0;
    while (!known && std::fgets(line, sizeof line, status)) known = std::sscanf(line, "Umask: %o", &value) == 1;
    std::fclose(status);
    mask = static_cast<mode_t>(value);
  }
  if (!known) {
    static std::mutex umask_lock;
    std::lock_guard<std::mutex> lock(umask_lock);
    mask = ::umask(0);
    ::umask(mask);
  }
  return static_cast<mode_t>(0666 & ~mask);
}

// ------------------------------------------------------------------ where an output goes

enum class Destination { kStandardOutput, kStandardError, kWriteThrough, kReplace };

struct ResolvedOutput {
  Destination how = Destination::kReplace;
  std::string path;  // the file to replace (symbolic links followed) or to write through
  bool exists = false;
  mode_t mode = 0;  // of the existing file
};

bool same_file_as_descriptor(const struct stat& st, int fd) {
  struct stat other {};
  return ::fstat(fd, &other) == 0 && other.st_dev == st.st_dev && other.st_ino == st.st_ino;
}

// The path a chain of symbolic links ends at (the path itself when it is no link), even when the last
// target does not exist yet: that is the file a shell's `>` would create. At most 40 links.
std::string follow_links(const std::string& path) {
  fs::path current = path;
  for (int hop = 0; hop < 40; ++hop) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(current, ec))) return current.string();
    const fs::path target = fs::read_symlink(current, ec);
    if (ec) throw InputError(path, "cannot follow the symbolic link: " + ec.message());
    current = target.is_absolute() ? target : current.parent_path() / target;
  }
  throw InputError(path, "too many levels of symbolic links");
}

ResolvedOutput resolve_output(const std::string& path) {
  check_path_text(path, "output");
  // An output's name goes into gnuplot's scripts and the reports: no line breaks or other controls.
  for (const char c : path) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) throw InputError(printable(path), "the path contains a control character: choose another name");
  }
  if (path.back() == '/') throw InputError(path, "ends with /, so it names a folder: give a file name for the output");
  ResolvedOutput r;
  r.path = path;
  if (is_standard_output(path)) {
    r.how = Destination::kStandardOutput;
    return r;
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    r.exists = true;
    r.mode = st.st_mode;
    if (S_ISDIR(st.st_mode)) throw InputError(path, "is a folder; give a file name for the output");
    if (same_file_as_descriptor(st, STDOUT_FILENO)) {
      r.how = Destination::kStandardOutput;
      return r;
    }
    if (same_file_as_descriptor(st, STDERR_FILENO)) {
      r.how = Destination::kStandardError;
      return r;
    }
    if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) {
      r.how = Destination::kWriteThrough;
      return r;
    }
    if (!S_ISREG(st.st_mode)) {
      throw InputError(path, std::string("is ") + file_type(st.st_mode) +
                                 ": fitbench writes only to regular files, character devices, FIFOs and - (standard output)");
    }
  }
  // Replace the file a link names (created if the link dangles), keep the link.
  r.path = follow_links(path);
  return r;
}

void write_to_stream(std::ostream& stream, const std::string& content, const std::string& path) {
  stream.write(content.data(), static_cast<std::streamsize>(content.size()));
  stream.flush();
  if (!stream) throw InputError(path, "write failed (standard output or error closed?)");
}

void write_through(const std::string& path, const std::string& content) {
  Descriptor fd(::open(path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC));
  if (fd.fd < 0) throw InputError(path, "cannot open for writing: " + system_reason(errno));
  // What was opened must still be the device or FIFO seen before: a regular file put there in between
  // would be overwritten in place, not replaced.
  struct stat st {};
  if (::fstat(fd.fd, &st) != 0 || !(S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode))) {
    throw InputError(path, "changed while fitbench was writing it (no longer a device or FIFO): nothing written");
  }
  if (const int error = write_all(fd.fd, content)) throw InputError(path, "write failed: " + system_reason(error));
  if (::close(fd.release()) != 0) throw InputError(path, "write failed: " + system_reason(errno));
}

void deliver(const ResolvedOutput& r, const std::string& content, const std::string& shown_path) {
  switch (r.how) {
    case Destination::kStandardOutput:
      write_to_stream(std::cout, content, shown_path);
      return;
    case Destination::kStandardError:
      write_to_stream(std::cerr, content, shown_path);
      return;
    case Destination::kWriteThrough:
      write_through(r.path, content);
      return;
    case Destination::kReplace:
      break;
  }
}

void create_parent_folders(const std::string& path, const std::string& shown_path) {
  const fs::path target(path);
  if (!target.has_parent_path()) return;
  std::error_code ec;
  fs::create_directories(target.parent_path(), ec);
  if (ec) throw InputError(shown_path, "cannot create folder " + target.parent_path().string() + ": " + ec.message());
}

}  // namespace

// ------------------------------------------------------------------ reading

InputFile read_input_file(const std::string& path, const std::string& kind, std::uintmax_t max_bytes) {
  check_path_text(path, kind);
  // Look before opening: a FIFO or a device is never opened (opening a FIFO blocks until a writer
  // comes; some devices act on open). The descriptor is checked again after opening, in case the path
  // changed in between.
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw InputError(path, "cannot open the " + kind + ": " + system_reason(errno));
  const auto refuse_type = [&](mode_t mode) {
    if (S_ISDIR(mode)) throw InputError(path, "is a folder, not a " + kind);
    if (!S_ISREG(mode)) {
      throw InputError(path, std::string("is not a regular file (") + file_type(mode) + "): fitbench reads a " + kind +
                                 " only from a regular file");
    }
  };
  refuse_type(st.st_mode);
  Descriptor fd(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC));
  if (fd.fd < 0) throw InputError(path, "cannot open the " + kind + ": " + system_reason(errno));
  if (::fstat(fd.fd, &st) != 0) throw InputError(path, "cannot read the " + kind + ": " + system_reason(errno));
  refuse_type(st.st_mode);
  const auto too_large = [&](std::uintmax_t size) {
    return InputError(path, "the " + kind + " is " + std::to_string(size) + " bytes, more than the limit of " +
                                std::to_string(max_bytes) + " bytes");
  };
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes) throw too_large(static_cast<std::uintmax_t>(st.st_size));
  InputFile file;
  file.path = path;
  file.bytes.reserve(static_cast<std::size_t>(st.st_size));
  // Read to the end, not to st_size: the size of a file under /proc is 0, and a file may grow.
  if (const int error = read_to_end(fd.fd, file.bytes, max_bytes)) {
    throw InputError(path, "cannot read the " + kind + ": " + system_reason(error));
  }
  if (file.bytes.size() > max_bytes) throw too_large(file.bytes.size());
  file.sha256 = sha256_hex(file.bytes);
  return file;
}

std::string sha256_hex(const std::string& bytes) {
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx(EVP_MD_CTX_new(), &EVP_MD_CTX_free);
  EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr);
  EVP_DigestUpdate(ctx.get(), bytes.data(), bytes.size());
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  EVP_DigestFinal_ex(ctx.get(), digest, &length);
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned int i = 0; i < length; ++i) {
    out += hex[digest[i] >> 4];
    out += hex[digest[i] & 15];
  }
  return out;
}

json parse_json(const std::string& text, const std::string& where, bool refuse_repeated_keys) {
  // nlohmann's parser is iterative, but copying or comparing a value recurses: the depth limit keeps
  // a hostile file from overflowing the stack later. The callback sees every opening bracket with the
  // depth of its parent. JSON allows repeated keys (nlohmann keeps the last); a card with two "model"
  // entries is ambiguous, so the callback also tracks the keys of each open object.
  struct TooDeep {};
  std::vector<std::set<std::string>> open_objects;
  std::string repeated;
  const json::parser_callback_t callback = [&](int depth, json::parse_event_t event, json& parsed) {
    const bool opening = event == json::parse_event_t::object_start || event == json::parse_event_t::array_start;
    if (opening && depth + 1 > kMaxJsonDepth) throw TooDeep{};
    if (!refuse_repeated_keys) return true;
    if (event == json::parse_event_t::object_start) open_objects.emplace_back();
    if (event == json::parse_event_t::object_end && !open_objects.empty()) open_objects.pop_back();
    if (event == json::parse_event_t::key && !open_objects.empty() && repeated.empty()) {
      const std::string key = parsed.get<std::string>();
      if (!open_objects.back().insert(key).second) repeated = key;
    }
    return true;
  };
  json j;
  try {
    j = json::parse(text, callback);
  } catch (const TooDeep&) {
    throw InputError(where, "nested deeper than " + std::to_string(kMaxJsonDepth) +
                                " levels of objects and arrays (fitbench's own files nest a few levels)");
  } catch (const json::exception& e) {
    // nlohmann's message carries the line and column of a syntax error, or the offending number.
    const std::string what = e.what();
    const auto pos = what.find("] ");
    throw InputError(where, "not valid JSON: " + (pos == std::string::npos ? what : what.substr(pos + 2)));
  }
  if (!repeated.empty()) throw InputError(where + ": " + repeated, "the key appears twice in the same object: keep one");
  return j;
}

// ------------------------------------------------------------------ writing

void write_output(const std::string& path, const std::string& content) {
  const ResolvedOutput r = resolve_output(path);
  if (r.how != Destination::kReplace) {
    deliver(r, content, path);
    return;
  }
  TemporaryFile temporary(path);
  temporary.write(content);
  temporary.commit();
}

bool is_standard_output(const std::string& path) {
  if (path == "-") return true;
  struct stat st {};
  return !path.empty() && path.find('\0') == std::string::npos && ::stat(path.c_str(), &st) == 0 &&
         same_file_as_descriptor(st, STDOUT_FILENO);
}

namespace {

// Blocks SIGINT, SIGTERM and SIGHUP for its lifetime: a temporary is created and entered in the
// handler's list, or removed and taken out of it, with no signal in between.
struct SignalsHeld {
  sigset_t previous;
  SignalsHeld() {
    sigset_t held;
    sigemptyset(&held);
    sigaddset(&held, SIGINT);
    sigaddset(&held, SIGTERM);
    sigaddset(&held, SIGHUP);
    ::sigprocmask(SIG_BLOCK, &held, &previous);
  }
  ~SignalsHeld() { ::sigprocmask(SIG_SETMASK, &previous, nullptr); }
};

}  // namespace

TemporaryFile::TemporaryFile(const std::string& final_path) : final_path_(final_path) {
  const ResolvedOutput r = resolve_output(final_path);
  fs::path folder;
  std::string name = fs::path(r.path).filename().string();
  if (r.how == Destination::kReplace) {
    create_parent_folders(r.path, final_path);
    folder = fs::path(r.path).parent_path();
  } else {
    // Rendered elsewhere, then copied through to the stream or device.
    std::error_code ec;
    folder = fs::temp_directory_path(ec);
    if (ec) folder = "/tmp";
    name = "fitbench-output";
  }
  std::string pattern = ((folder.empty() ? fs::path(".") : folder) / (name + ".tmp.XXXXXX")).string();
  {
    // mkostemp creates the file with O_CREAT|O_EXCL and mode 0600 under a random name: a file or link
    // already there is never opened.
    const SignalsHeld held;
    fd_ = ::mkostemp(pattern.data(), O_CLOEXEC);
    if (fd_ >= 0) {
      path_ = pattern;
      slot_ = register_temporary(path_);
    }
  }
  if (fd_ < 0) {
    throw InputError(final_path, "cannot write: no temporary file could be created in " +
                                     (folder.empty() ? std::string(".") : folder.string()) + ": " + system_reason(errno));
  }
  // The mode the output gets, set when it is complete (a read-only mode set now would stop the write).
  mode_ = r.how == Destination::kReplace && r.exists ? (r.mode & 07777) : new_file_mode();
}

TemporaryFile::TemporaryFile(TemporaryFile&& other) noexcept
    : final_path_(std::move(other.final_path_)),
      path_(std::move(other.path_)),
      fd_(other.fd_),
      slot_(other.slot_),
      mode_(other.mode_) {
  other.path_.clear();
  other.fd_ = -1;
  other.slot_ = -1;
}

TemporaryFile::~TemporaryFile() {
  if (fd_ >= 0) ::close(fd_);
  if (path_.empty()) return;
  const SignalsHeld held;
  ::unlink(path_.c_str());
  unregister_temporary(slot_);
}

void TemporaryFile::write(const std::string& content) {
  if (const int error = write_all(fd_, content)) throw InputError(final_path_, "write failed: " + system_reason(error));
}

void TemporaryFile::commit() {
  if (path_.empty()) return;
  // Through the descriptor mkostemp returned: the file flushed, read back and given its mode is the one
  // created exclusively, whatever is now at its name.
  if (::fsync(fd_) != 0) throw InputError(final_path_, "write failed (flushing to disk): " + system_reason(errno));
  // Resolved again: what is at the destination now decides how the bytes get there.
  const ResolvedOutput r = resolve_output(final_path_);
  if (r.how != Destination::kReplace) {
    std::string content;
    if (const int error = read_to_end(fd_, content, UINTMAX_MAX)) {
      throw InputError(final_path_, "cannot read back the temporary file: " + system_reason(error));
    }
    deliver(r, content, final_path_);
    return;  // the destructor removes the temporary
  }
  if (::fchmod(fd_, static_cast<mode_t>(mode_)) != 0) {
    throw InputError(final_path_, "cannot set the permissions of the output: " + system_reason(errno));
  }
  if (::close(fd_) != 0) {
    fd_ = -1;
    throw InputError(final_path_, "write failed: " + system_reason(errno));
  }
  fd_ = -1;
  create_parent_folders(r.path, final_path_);
  const SignalsHeld held;
  if (::rename(path_.c_str(), r.path.c_str()) != 0) {
    throw InputError(final_path_, "cannot replace the file: " + system_reason(errno));
  }
  unregister_temporary(slot_);
  path_.clear();
}

void OutputSet::add(const std::string& final_path, const std::string& content) {
  files_.emplace_back(final_path);
  files_.back().write(content);
}

std::string OutputSet::rendered(const std::string& final_path) {
  files_.emplace_back(final_path);
  return files_.back().path();
}

void OutputSet::commit_all() {
  for (auto& f : files_) f.commit();
  files_.clear();
}

void OutputSet::rethrow_for_final(const InputError& e) const {
  for (const auto& f : files_) {
    if (e.where() == f.path()) throw InputError(f.final_path(), e.problem());
  }
  throw e;
}

void remove_temporaries_on_signals() {
  static bool installed = false;
  if (installed) return;
  installed = true;
  for (const int signal_number : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction current {};
    ::sigaction(signal_number, nullptr, &current);
    if (current.sa_handler == SIG_IGN) continue;  // e.g. under nohup: stay ignored
    struct sigaction action {};
    action.sa_handler = remove_temporaries_and_reraise;
    sigemptyset(&action.sa_mask);
    ::sigaction(signal_number, &action, nullptr);
  }
}

// ------------------------------------------------------------------ outputs against inputs

namespace {

struct Identity {
  bool exists = false, character_device = false;
  dev_t device = 0;
  ino_t inode = 0;
  std::string normal;  // absolute, "..", "." and existing symbolic links resolved
};

Identity identify(const std::string& path) {
  Identity id;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    id.exists = true;
    id.device = st.st_dev;
    id.inode = st.st_ino;
    id.character_device = S_ISCHR(st.st_mode);
  }
  std::error_code ec;
  const fs::path absolute = fs::absolute(id.exists ? fs::path(path) : fs::path(follow_links(path)), ec);
  const fs::path normal = fs::weakly_canonical(absolute, ec);
  id.normal = (ec ? absolute.lexically_normal() : normal.lexically_normal()).string();
  return id;
}

bool same_file(const Identity& a, const Identity& b) {
  if (a.exists && b.exists) return a.device == b.device && a.inode == b.inode;
  return a.normal == b.normal;
}

}  // namespace

void check_outputs(const std::vector<RolePath>& inputs, const std::vector<RolePath>& outputs) {
  std::vector<std::pair<const RolePath*, Identity>> in, out;
  for (const auto& i : inputs) {
    if (!i.path.empty() && i.path != "-") in.emplace_back(&i, identify(i.path));
  }
  const RolePath* to_stdout = nullptr;
  for (const auto& o : outputs) {
    if (o.path.empty()) continue;
    resolve_output(o.path);  // refuses a folder, a block device, "x/", ... before anything is written
    if (is_standard_output(o.path)) {
      if (to_stdout) {
        throw InputError(o.path, to_stdout->role + " and " + o.role +
                                     " both write to standard output: give one of them a file");
      }
      to_stdout = &o;
      continue;
    }
    const Identity id = identify(o.path);
    if (id.character_device) continue;
    for (const auto& [input, input_id] : in) {
      if (same_file(id, input_id)) {
        throw InputError(o.path, o.role + " would overwrite " + input->role + " " + input->path +
                                     ", an input of this command: choose another output path");
      }
    }
    for (const auto& [other, other_id] : out) {
      if (same_file(id, other_id)) {
        throw InputError(o.path, other->role + " and " + o.role + " name the same file: give each output its own path");
      }
      // One output inside the other, as if it were a folder (--plots out.json -o out.json).
      const auto inside = [](const std::string& a, const std::string& b) {
        return b.size() > a.size() && b.compare(0, a.size(), a) == 0 && b[a.size()] == '/';
      };
      if (inside(id.normal, other_id.normal) || inside(other_id.normal, id.normal)) {
        throw InputError(o.path, other->role + " and " + o.role +
                                     " clash: one would be a file inside the other as if it were a folder");
      }
    }
    out.emplace_back(&o, id);
  }
}

}  // namespace fitbench::io
