// A fresh folder for a test's files: under the system's temporary folder, named with the
// process id so that suites running side by side on one machine (two build trees, or a
// developer's run beside a CI run) never share one, and removed when the process exits.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace fopid_test {

inline std::filesystem::path scratch_dir(const std::string& name) {
  namespace fs = std::filesystem;
  struct Created {
    std::vector<fs::path> paths;
    ~Created() {
      std::error_code ignored;
      for (const fs::path& p : paths) fs::remove_all(p, ignored);
    }
  };
  static Created created;
  const fs::path p =
      fs::temp_directory_path() / ("fopid_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  created.paths.push_back(p);
  return p;
}

}  // namespace fopid_test
