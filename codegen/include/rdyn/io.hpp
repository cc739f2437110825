// File output that never leaves a half-written file behind, and content hashing.
#pragma once

#include <filesystem>
#include <string>

namespace rdyn {

// Writes `content` to a temporary file in the same folder as `path`, flushes it, then renames
// it over `path` (atomic on POSIX file systems). On any failure the temporary is removed, `path`
// is untouched and std::runtime_error names the file and the reason.
void write_file_atomically(const std::filesystem::path& path, const std::string& content);

// Whole file as bytes; throws std::runtime_error naming the file if it cannot be read.
std::string read_file(const std::filesystem::path& path);

// Lower-case hex SHA-256 of `bytes` (OpenSSL).
std::string sha256_hex(const std::string& bytes);

}  // namespace rdyn
