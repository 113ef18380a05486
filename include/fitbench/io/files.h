#pragma once
// Files: atomic output and content hashes for provenance.
#include <string>

namespace fitbench::io {

// Writes `content` to `path` atomically: to a temporary file in the same folder, flushed, then
// renamed over `path`. A failure leaves any existing `path` untouched and no temporary behind.
// Creates missing parent folders. Throws InputError(path, ...) on failure.
void write_file_atomically(const std::string& path, const std::string& content);

// Lower-case hex SHA-256 of the file's bytes (OpenSSL). Throws InputError(path, ...) if unreadable.
std::string sha256_file(const std::string& path);

}  // namespace fitbench::io
