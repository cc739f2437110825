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
  auto remove_from = [&](std::size_t first) {
    for (std::size_t i = first; i < temporaries.size(); ++i) ::unlink(temporaries[i].c_str());
  };
  try {
    for (const FileContent& f : files) temporaries.push_back(write_temporary(f.path, f.content));
  } catch (...) {
    remove_from(0);
    throw;
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    try {
      rename_into_place(temporaries[i], files[i].path);
    } catch (...) {
      remove_from(i + 1);
      throw;
    }
  }
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw std::runtime_error(path.string() + ": read failed");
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
