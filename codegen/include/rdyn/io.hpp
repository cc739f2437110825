// File output that never leaves a half-written file behind, and content hashing.
#pragma once

#include <cstdint>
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
// std::runtime_error names the file and the reason. A destination that is a directory (or
// another non-file) is refused before any file is replaced; a rename failing part-way (it should
// not on one file system) puts the files replaced before it back (their old versions are kept
// as hard links until every rename has succeeded) and says which file failed.
void write_files_atomically(const std::vector<FileContent>& files);

// Checks, before any work, that `folder` can be an output folder: it is a writable folder, or
// the nearest existing folder above it is (create_directories will make the rest). Throws
// std::runtime_error "LABEL 'folder': reason" (LABEL as the user gave it, "--out" say): the
// tools' exit code 1, an output that cannot be written, but before the work instead of after.
void check_output_folder(const std::filesystem::path& folder, const std::string& label);

// Largest file read_file reads, bytes (1 GiB).
inline constexpr std::uintmax_t kMaxReadBytes = std::uintmax_t{1} << 30;

// Whole file as bytes. Throws std::runtime_error naming the file and the reason if it does not
// exist, is a directory, a FIFO or a device (which could block or never end), is larger than
// kMaxReadBytes, or cannot be read.
std::string read_file(const std::filesystem::path& path);

// Lower-case hex SHA-256 of `bytes` (OpenSSL).
std::string sha256_hex(const std::string& bytes);

}  // namespace rdyn
