// One test per bug the fuzzers found (docs/robustness.md, "Fuzzing"): the behaviour that was
// wrong, checked through the public API rather than the harness.
#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "../common/refusal.hpp"
#include "fopid/dynamics.hpp"
#include "fopid/models.hpp"
#include "fopid/scenario_yaml.hpp"
#include "rdyn/urdf_chain.hpp"

namespace {

const std::filesystem::path kScenarios = std::filesystem::path(FOPID_SOURCE_DIR) / "scenarios";
const std::filesystem::path kCorpus = std::filesystem::path(FOPID_SOURCE_DIR) / "tests" / "data" /
                                      "fuzz_regression" / "scenario_yaml";

std::string refusal(const std::string& yaml) {
  return fopid_test::refusal_of<fopid::ScenarioError>(
      [&] { (void)fopid::parse_scenario(yaml, "f.yaml", kScenarios); });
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

// A `model:` longer than the file-name limit (NAME_MAX, 255 on Linux): the throwing
// std::filesystem::is_regular_file let std::filesystem::filesystem_error (ENAMETOOLONG) out of
// parse_scenario, and the fopid command exited 1 with a message from inside the library instead
// of 2 naming the key. Input: tests/data/fuzz_regression/scenario_yaml/model_name_too_long.yaml.
TEST(FuzzFindings, ModelNameLongerThanTheFileNameLimitIsRefused) {
  const std::string name = std::string(300, 'a') + ".urdf";
  const std::string yaml =
      "model: " + name + "\ntrajectory: {q_init: [0, 0], q_fin: [1, 1], duration: 1}\n";
  EXPECT_EQ(refusal(yaml), "f.yaml:1:8: model: cannot be checked: File name too long");
  // Absolute: the same refusal, not "no such file".
  EXPECT_EQ(refusal("model: /" + name + "\n"),
            "f.yaml:1:8: model: cannot be checked: File name too long");
  // And the committed corpus file, through the file loader.
  try {
    (void)fopid::load_scenario(kCorpus / "model_name_too_long.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const fopid::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("model_name_too_long.yaml:1:8: model: cannot be checked"),
              std::string::npos)
        << e.what();
  }
}

// The same name given to the other entry points: each refuses with its own error type
// (ScenarioError, rdyn::ModelError), never filesystem_error.
TEST(FuzzFindings, OverlongPathsGiveTheProjectsErrorTypes) {
  const std::filesystem::path too_long = std::filesystem::path(std::string(300, 'a') + ".urdf");
  const auto kind = [](const auto& call) -> std::string {
    try {
      call();
    } catch (const std::filesystem::filesystem_error& e) {
      return std::string("filesystem_error: ") + e.what();
    } catch (const fopid::ScenarioError& e) {
      return std::string("ScenarioError: ") + e.what();
    } catch (const rdyn::ModelError& e) {
      return std::string("ModelError: ") + e.what();
    } catch (const std::runtime_error& e) {
      return std::string("runtime_error: ") + e.what();
    }
    return "accepted";
  };
  EXPECT_EQ(kind([&] { (void)rdyn::load_chain(too_long); }),
            "ModelError: " + too_long.string() + ": file: cannot be accessed: File name too long");
  EXPECT_EQ(kind([&] { (void)fopid::make_dynamics(too_long); }),
            "ModelError: " + too_long.string() + ": file: cannot be accessed: File name too long");
  const std::filesystem::path yaml = std::string(300, 'b') + ".yaml";
  EXPECT_EQ(kind([&] { (void)fopid::load_scenario(yaml); }),
            "ScenarioError: " + yaml.string() + ": cannot be accessed: File name too long");
}

}  // namespace
