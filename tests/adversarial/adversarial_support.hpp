// Shared by the adversarial suites: running urdf2dyn and the compiler as a user would, in
// throw-away folders (implemented in adversarial_support.cpp).
#pragma once

#include <filesystem>
#include <string>
#include <system_error>

#include "../common/temp_dir.hpp"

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

// A fresh temporary folder, removed with everything in it when the object goes.
using TempDir = fopid_test::TempDir;

}  // namespace adversarial
