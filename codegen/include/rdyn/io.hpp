// File output that never leaves a half-written file behind, and content hashing.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace rdyn {

// Writes `content` to a temporary file in the same folder as `path`, flushes it, then renames
// it over `path` (atomic on POSIX file systems). On any failure the temporary is removed, `path`
// is untouched and std::runtime_error names the file and the reason.
void write_file_atomically(const std::filesystem::path& path, const std::string& content);

// A file to be written: where, and its whole content.
struct FileContent {
  std::filesystem::path path;
  std::string content;
};

// Writes a set of files that belong together (a result and its log, say) so that a failure
// leaves none of them changed: every file goes to a temporary next to it first, and only when
// all are written and flushed are they renamed into place, in the given order (so the last one
// can mark the set complete). On a failure before the renames, every temporary is removed and
// std::runtime_error names the file and the reason; a rename failing part-way (it should not on
// one file system) leaves the earlier files renamed and says which file failed.
void write_files_atomically(const std::vector<FileContent>& files);

// Whole file as bytes; throws std::runtime_error naming the file if it cannot be read.
std::string read_file(const std::filesystem::path& path);

// Lower-case hex SHA-256 of `bytes` (OpenSSL).
std::string sha256_hex(const std::string& bytes);

}  // namespace rdyn
