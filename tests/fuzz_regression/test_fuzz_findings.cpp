// One test per bug the fuzzers found (docs/robustness.md, "Fuzzing"): the behaviour that was
// wrong, checked through the public API rather than the harness.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "fopid/scenario_yaml.hpp"

namespace {

const std::filesystem::path kScenarios = std::filesystem::path(FOPID_SOURCE_DIR) / "scenarios";

std::string refusal(const std::string& yaml) {
  try {
    (void)fopid::parse_scenario(yaml, "f.yaml", kScenarios);
  } catch (const fopid::ScenarioError& e) {
    return e.what();
  }
  return "";
}

// scenario_yaml: a key that is a list or a map escaped as YAML::TypedBadConversion (the process
// terminated) instead of a ScenarioError.
TEST(FuzzFindings, ScenarioKeyThatIsNotAScalarIsRefused) {
  EXPECT_EQ(refusal("[a]: 1\n"), "f.yaml:1:1: : a key must be a plain string");
  EXPECT_EQ(
      refusal("model: planar_2r.urdf\ntrajectory: {q_init: [0, 0], q_fin: [1, 1], duration: 1}\n"
              "friction: {? {x: 1} : true}\n"),
      "f.yaml:3:14: friction: a key must be a plain string");
}

}  // namespace
