// Shared by the adversarial suites: running urdf2dyn and the compiler as a user would, in
// throw-away folders (implemented in adversarial_support.cpp).
#pragma once

#include <filesystem>
#include <string>
#include <system_error>

namespace adversarial {

struct Outcome {
  bool exited = false;  // normal exit (else killed by a signal)
  int code = -1;        // exit code, or the signal number when !exited
  std::string output;   // stdout + stderr
  double seconds = 0;
  long peak_rss_kib = 0;  // peak resident set of the command (wait4)
};

std::string shell_quote(const std::string& s);
std::string slurp(const std::filesystem::path& path);
void spit(const std::filesystem::path& path, const std::string& text);
Outcome run_shell(const std::string& command, const std::filesystem::path& log);
std::filesystem::path make_temp_dir(const std::string& tag);

// A fresh temporary folder, removed with everything in it when the object goes.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) : path_(make_temp_dir(tag)) {}
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace adversarial
