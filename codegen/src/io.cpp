#include "rdyn/io.hpp"

#include <openssl/evp.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace rdyn {

namespace {

// Writes `content` to a new temporary file next to `path`, flushed and closed; returns its
// name. Throws std::runtime_error naming `path` (and leaves no temporary) on failure.
std::string write_temporary(const std::filesystem::path& path, const std::string& content) {
  const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : ".";
  // Built by appending: GCC 12 gives a false -Wrestrict for chained std::string operator+.
  std::string stem = ".";
  stem.append(path.filename().string()).append(".tmp.XXXXXX");
  const std::string pattern = (folder / stem).string();
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) {
    throw std::runtime_error(path.string() +
                             ": cannot create a temporary file: " + std::strerror(errno));
  }
  const std::string temporary(name.data());
  auto fail = [&](const std::string& what) {
    ::close(fd);
    ::unlink(temporary.c_str());
    throw std::runtime_error(path.string() + ": " + what + ": " + std::strerror(errno));
  };
  std::size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write failed");
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fchmod(fd, 0644) != 0) fail("chmod failed");
  if (::fsync(fd) != 0) fail("fsync failed");
  if (::close(fd) != 0) {
    ::unlink(temporary.c_str());
    throw std::runtime_error(path.string() + ": close failed: " + std::strerror(errno));
  }
  return temporary;
}

// Renames `temporary` over `path`; on failure removes the temporary and throws.
void rename_into_place(const std::string& temporary, const std::filesystem::path& path) {
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    throw std::runtime_error(path.string() + ": rename failed: " + std::strerror(error));
  }
}

}  // namespace

void write_file_atomically(const std::filesystem::path& path, const std::string& content) {
  rename_into_place(write_temporary(path, content), path);
}

void write_files_atomically(const std::vector<FileContent>& files) {
  std::vector<std::string> temporaries;
  temporaries.reserve(files.size());
  auto remove_temporaries = [&](std::size_t first) {
    for (std::size_t i = first; i < temporaries.size(); ++i) ::unlink(temporaries[i].c_str());
  };
  try {
    for (const FileContent& f : files) temporaries.push_back(write_temporary(f.path, f.content));
  } catch (...) {
    remove_temporaries(0);
    throw;
  }
  // A destination that is a directory (or a FIFO, a device) would fail its rename after the
  // earlier files were replaced: refused before any.
  for (const FileContent& f : files) {
    struct stat st {};
    if (::lstat(f.path.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISLNK(st.st_mode)) {
      remove_temporaries(0);
      throw std::runtime_error(
          f.path.string() + (S_ISDIR(st.st_mode) ? ": is a directory" : ": is not a regular file") +
          ", not replaced; nothing was written");
    }
  }
  // Each file replaced keeps its old version under a second name (a hard link) until every
  // rename has succeeded, so that a failure part-way puts the earlier ones back.
  std::vector<std::string> kept(files.size());  // the old version's name, or empty if none
  std::vector<bool> existed(files.size(), false);
  auto restore_before = [&](std::size_t end) {
    for (std::size_t j = 0; j < end; ++j) {
      if (!kept[j].empty()) {
        std::rename(kept[j].c_str(), files[j].path.c_str());
      } else if (!existed[j]) {
        ::unlink(files[j].path.c_str());  // it is new: remove it
      }  // else an old version that could not be kept (no hard links here): left as written
    }
  };
  for (std::size_t i = 0; i < files.size(); ++i) {
    const std::string old_version = temporaries[i] + ".old";
    struct stat st {};
    existed[i] = ::lstat(files[i].path.c_str(), &st) == 0;
    if (existed[i] && ::link(files[i].path.c_str(), old_version.c_str()) == 0) {
      kept[i] = old_version;
    }
    try {
      rename_into_place(temporaries[i], files[i].path);
    } catch (...) {
      if (!kept[i].empty()) ::unlink(kept[i].c_str());
      remove_temporaries(i + 1);
      restore_before(i);
      throw;
    }
  }
  for (const std::string& k : kept) {
    if (!k.empty()) ::unlink(k.c_str());
  }
}

void check_output_folder(const std::filesystem::path& folder, const std::string& label) {
  const std::string named = std::string(label).append(" '").append(folder.string()).append("'");
  if (folder.empty()) throw std::runtime_error(label + ": an empty path is no folder");
  std::filesystem::path existing = folder;
  for (;;) {
    std::error_code ec;
    const std::filesystem::file_status status = std::filesystem::status(existing, ec);
    if (status.type() == std::filesystem::file_type::not_found) {
      const std::filesystem::path parent = existing.parent_path();
      existing = parent.empty() || parent == existing ? std::filesystem::path(".") : parent;
      continue;
    }
    if (ec) throw std::runtime_error(named + ": cannot be accessed: " + ec.message());
    // Built by appending: GCC 12 gives a false -Wrestrict for "'" + std::string.
    std::string which = "it";
    if (existing != folder) which = std::string("'").append(existing.string()).append("'");
    if (!std::filesystem::is_directory(status)) {
      throw std::runtime_error(named + ": " + which + " is not a folder");
    }
    if (::access(existing.c_str(), W_OK | X_OK) != 0) {
      throw std::runtime_error(named + ": " + which + " is not writable");
    }
    return;
  }
}

std::string read_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  // A FIFO or a device (/dev/zero) could block or never end: only regular files are read.
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (status.type() == std::filesystem::file_type::not_found) {
    throw std::runtime_error(name + ": does not exist");
  }
  if (ec) throw std::runtime_error(name + ": cannot be accessed: " + ec.message());
  if (std::filesystem::is_directory(status)) {
    throw std::runtime_error(name + ": is a directory, not a file");
  }
  if (!std::filesystem::is_regular_file(status)) {
    throw std::runtime_error(name + ": is not a regular file");
  }
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw std::runtime_error(name + ": cannot be read: " + ec.message());
  if (size > kMaxReadBytes) {
    throw std::runtime_error(name + ": is " + std::to_string(size) +
                             " bytes, larger than the limit of " + std::to_string(kMaxReadBytes) +
                             " bytes");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(name + ": cannot be opened for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw std::runtime_error(name + ": read failed");
  return buffer.str();
}

std::string sha256_hex(const std::string& bytes) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int length = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest.data(), &length, EVP_sha256(), nullptr) != 1) {
    throw std::runtime_error("SHA-256 failed");
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  for (unsigned int i = 0; i < length; ++i) {
    hex += kHex[digest[i] >> 4];
    hex += kHex[digest[i] & 15];
  }
  return hex;
}

}  // namespace rdyn
