// What a call refuses with: the message of the exception of type E it throws, "" when it
// returns, "not a <what>" for another exception. For tests of bad input, whose expectations
// are the messages themselves.
#pragma once

#include <exception>
#include <filesystem>
#include <string>

#include "fopid/scenario_yaml.hpp"

namespace fopid_test {

template <class E, class Call>
std::string refusal_of(const Call& call) {
  try {
    call();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("not the expected exception type: ") + e.what();
  }
  return "";
}

// The scenario loader's refusal of `yaml`, read as the file "f.yaml" in `base_dir`.
inline std::string scenario_refusal(const std::string& yaml,
                                    const std::filesystem::path& base_dir) {
  return refusal_of<fopid::ScenarioError>(
      [&] { (void)fopid::parse_scenario(yaml, "f.yaml", base_dir); });
}

}  // namespace fopid_test
