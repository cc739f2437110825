// One test per defect found by using the tools as a user would, with bad or unusual input
// (docs/robustness.md, "Review findings"): the behaviour that was wrong, checked through the
// public API. The command-line side (exit codes, nothing computed before a bad --out) is in
// tests/exit_codes, the Python side in python/tests/test_errors.py.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

#include "../common/refusal.hpp"
#include "../common/temp_dir.hpp"
#include "fopid/controller.hpp"
#include "fopid/fractional_soe.hpp"
#include "fopid/models.hpp"
#include "fopid/scenario_yaml.hpp"
#include "fopid/simulator.hpp"
#include "fopid/trajectory.hpp"
#include "rdyn/generator.hpp"
#include "rdyn/io.hpp"
#include "rdyn/urdf_chain.hpp"

namespace {

namespace fs = std::filesystem;

const fs::path kSource = FOPID_SOURCE_DIR;
const fs::path kScenarios = kSource / "scenarios";
const std::string kPlanar = (kSource / "models" / "planar_2r.urdf").string();

// What the scenario loader says of `yaml` ("<accepted>" if it accepts it).
std::string refusal(const std::string& yaml) {
  return fopid_test::refusal_of<fopid::ScenarioError>(
      [&] { (void)fopid::parse_scenario(yaml, "f.yaml", kScenarios); });
}

// tune_quick.yaml's keys on the planar arm, with `extra` lines appended (a later key of the
// same name would be a duplicate: only new keys go there).
std::string quick(const std::string& trajectory_duration = "1.5", const std::string& extra = "") {
  return "model: " + kPlanar +
         "\ntrajectory: {q_init: [0, 0], q_fin: [1, 0.5], duration: " + trajectory_duration +
         "}\nhorizon: 2.0\nlimits: {effort: [60, 30]}\nfriction: {plant: false, compensate: "
         "false}\n" +
         extra;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A FIFO given as a scenario blocked the loader forever (nothing ever writes to it); /dev/zero
// was read until memory ran out; a directory was "expected a map" with an empty key.
TEST(ReviewFindings, ScenarioThatIsNoRegularFileIsRefusedWithoutReading) {
  fopid_test::TempDir temp{"review"};
  const fs::path fifo = temp.path() / "fifo.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto message = [](const fs::path& path) {
    return fopid_test::refusal_of<fopid::ScenarioError>([&] { (void)fopid::load_scenario(path); });
  };
  EXPECT_EQ(message(fifo), fifo.string() + ": is not a regular file");
  EXPECT_EQ(message("/dev/zero"), "/dev/zero: is not a regular file");
  EXPECT_EQ(message(kScenarios), kScenarios.string() + ": is a directory, not a file");
  EXPECT_EQ(message(temp.path() / "none.yaml"),
            (temp.path() / "none.yaml").string() + ": does not exist");
}

// make_dynamics read its URDF without the front end's guards: a FIFO blocked, a directory was
// "xml: is empty, not XML", a missing file a plain std::runtime_error (exit 1, not 2).
TEST(ReviewFindings, DynamicsFromAFileThatIsNoUrdfIsAModelErrorNamingTheFile) {
  fopid_test::TempDir temp{"review"};
  const fs::path fifo = temp.path() / "fifo.urdf";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto message = [](const fs::path& path) {
    return fopid_test::refusal_of<rdyn::ModelError>([&] { (void)fopid::make_dynamics(path); });
  };
  EXPECT_EQ(message(fifo), fifo.string() + ": file: is not a regular file");
  const fs::path models = kSource / "models";
  EXPECT_EQ(message(models), models.string() + ": file: is a directory, not a URDF file");
  EXPECT_EQ(message(temp.path() / "none.urdf"),
            (temp.path() / "none.urdf").string() + ": file: does not exist");
}

// An empty file or a YAML list gave "f.yaml: : expected a map" (no key, no reason).
TEST(ReviewFindings, EmptyOrNonMapDocumentSaysWhatAScenarioIs) {
  EXPECT_EQ(refusal(""), "f.yaml: is empty; expected a scenario (a YAML map of keys)");
  EXPECT_EQ(refusal("- a\n- b\n"), "f.yaml:1:1: scenario: expected a map of keys, got a list");
  EXPECT_EQ(refusal("42\n"), "f.yaml:1:1: scenario: expected a map of keys, got a single value");
  EXPECT_EQ(refusal("model: /\n"), "f.yaml:1:8: model: '/' is a directory, not a URDF file");
}

// trajectory.duration: 1e-300 was accepted; the reference's q̈ at t = 0 was 0/0, which `check`
// skipped (feasible: yes) and `simulate` reported as a divergence at t = 0.
TEST(ReviewFindings, TooShortTrajectorySegmentIsRefused) {
  EXPECT_EQ(refusal(quick("1e-300")), "f.yaml:2:57: trajectory.duration: must be at least 1e-9 s");
  EXPECT_EQ(refusal(quick("1e-9")), "<accepted>");
  const fopid::JointVector a = fopid::JointVector::Zero(2), b = fopid::JointVector::Ones(2);
  EXPECT_THROW((void)fopid::Reference::quintic(a, b, 1e-12), std::invalid_argument);
  // A segment after a long one: its end must still be a later time than its start.
  EXPECT_THROW((void)fopid::Reference::path(a, {{b, 1e9}, {a, 1e-8}}), std::invalid_argument);
  EXPECT_NO_THROW((void)fopid::Reference::path(a, {{b, 1.0}, {a, 1e-8}}));
}

// integration_step: 1e-12 against a 1 ms control period was accepted (2e12 RK4 steps, days);
// operator.horizon: 1e300 built a soe kernel over 300 decades (minutes, gigabytes).
TEST(ReviewFindings, StepCountsThatWouldRunForDaysAreRefused) {
  EXPECT_EQ(refusal(quick("1.5", "control_period: 0.001\nintegration_step: 1.0e-12\n")),
            "f.yaml:7:19: integration_step: more than 1e8 RK4 steps over the horizon");
  EXPECT_EQ(refusal(quick("1.5", "operator: {horizon: 1.0e300}\n")),
            "f.yaml:6:11: operator: horizon: must be at most 1e8 steps");
  EXPECT_THROW((void)fopid::SoeKernel::build(0.5, 1e-3, 1e300, 1e-10), std::invalid_argument);
}

// output.decimation: 4294967297 was cast to int (1: every sample written); 2^31 said "must be
// >= 1" of a positive value.
TEST(ReviewFindings, DecimationBeyondAnIntIsRefusedForWhatItIs) {
  EXPECT_EQ(refusal(quick("1.5", "output: {decimation: 4294967297}\n")),
            "f.yaml:6:22: output.decimation: must be at most 2147483647");
  EXPECT_EQ(refusal(quick("1.5", "output: {decimation: 2147483647}\n")), "<accepted>");
}

// noise: [{joints: [1, 1], ...}] was accepted, and drew joint 1's noise twice.
TEST(ReviewFindings, NoiseOnAJointTwiceIsRefused) {
  EXPECT_EQ(refusal(quick("1.5", "noise: [{joints: [1, 1], std: 0.001}]\n")),
            "f.yaml:6:22: noise[0].joints: joint 1 given twice");
}

// mismatch: {payload_mass: 1e308} was accepted: its inertia is finite, the dynamics are not,
// and every run "diverged" (link_mass_scale 1e308 was refused, but in the generator's words).
TEST(ReviewFindings, MismatchBeyondAnyRobotIsRefused) {
  EXPECT_EQ(refusal(quick("1.5", "mismatch: {payload_mass: 1.0e308}\n")),
            "f.yaml:6:11: mismatch: payload mass must be at most 1e6 kg");
  EXPECT_EQ(refusal(quick("1.5", "mismatch: {link_mass_scale: 1.0e308}\n")),
            "f.yaml:6:11: mismatch: link_mass_scale factors must be at most 1e6");
  EXPECT_EQ(refusal(quick("1.5", "mismatch: {payload_mass: 1, payload_com: [1.0e200, 0, 0]}\n")),
            "f.yaml:6:11: mismatch: payload_com must be within 1e3 m of the flange on each axis");
  EXPECT_EQ(refusal(quick("1.5", "mismatch: {payload_mass: 35, payload_com: [0.1, 0, 0]}\n")),
            "<accepted>");
}

// check_feasibility did not validate: a default Scenario crashed (null plant), a NaN horizon
// was "feasible", a limit vector of the wrong size was read past its end.
TEST(ReviewFindings, FeasibilityCheckValidatesTheScenarioAsSimulateDoes) {
  EXPECT_THROW((void)fopid::check_feasibility(fopid::Scenario{}), fopid::ScenarioError);
  const fopid::Scenario loaded = fopid::parse_scenario(quick(), "f.yaml", kScenarios);
  fopid::Scenario s = loaded;
  s.horizon = std::nan("");
  EXPECT_THROW((void)fopid::check_feasibility(s), fopid::ScenarioError);
  s = loaded;
  s.effort_limit = fopid::JointVector::Ones(1);
  EXPECT_THROW((void)fopid::check_feasibility(s), fopid::ScenarioError);
  s = loaded;
  s.reference =
      fopid::Reference::quintic(fopid::JointVector::Zero(3), fopid::JointVector::Ones(3), 1.0);
  try {
    (void)fopid::check_feasibility(s);
    ADD_FAILURE() << "accepted";
  } catch (const fopid::ScenarioError& e) {  // the field that differs, not "model and plant"
    EXPECT_EQ(std::string(e.what()),
              "f: trajectory: 3 joints, the model has 2");  // name: f.yaml's stem
  }
  EXPECT_TRUE(fopid::check_feasibility(loaded).peak_torque.allFinite());
}

// λ = 1.0000001 was refused as "must be in (0, 1], got 1.000000".
TEST(ReviewFindings, GainOutOfRangeIsPrintedSoThatItReadsBack) {
  fopid::Gains g = fopid::Gains::uniform(2, 1.0, 1.0, 1.0, 1.0000001, 0.5);
  try {
    fopid::validate(g, 2);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "lambda: must be in (0, 1], got 1.0000001");
  }
}

// A URDF whose <inertial> urdfdom cannot read ("5kg") was generated with that link massless.
TEST(ReviewFindings, UnreadableInertialIsRefusedNotDropped) {
  std::string urdf = read_text(kPlanar);
  const std::string mass = "<mass value=\"5.0\"/>";
  const std::size_t at = urdf.find(mass);
  ASSERT_NE(at, std::string::npos);
  urdf.replace(at, mass.size(), "<mass value=\"5kg\"/>");
  try {
    (void)rdyn::parse_chain(urdf, "m.urdf");
    ADD_FAILURE() << "accepted";
  } catch (const rdyn::ModelError& e) {
    EXPECT_EQ(std::string(e.what()),
              "m.urdf: link 'link_1': <inertial> cannot be read (urdfdom: Inertial: mass [5kg] "
              "is not a float); its mass and inertia are needed for the dynamics");
  }
}

// A long file stem gave a default --name cut after an '_', then "__" before the hash: refused
// as "not a valid C++ identifier" although --name was not given.
TEST(ReviewFindings, DefaultNameOfALongStemIsAValidIdentifier) {
  std::string stem;
  for (int i = 0; i < 33; ++i) stem += "a-";
  const std::string name = rdyn::sanitize_identifier(stem);
  EXPECT_TRUE(rdyn::is_valid_identifier(name)) << name;
  EXPECT_EQ(name.find("__"), std::string::npos) << name;
}

// write_files_atomically renamed one file after the other: a directory in the way of the second
// (summary.json) left the first (trajectory.csv) already replaced.
TEST(ReviewFindings, FilesWrittenTogetherAreAllOrNothing) {
  fopid_test::TempDir temp{"review"};
  const fs::path first = temp.path() / "trajectory.csv", second = temp.path() / "summary.json";
  std::ofstream(first) << "old";
  fs::create_directories(second);
  EXPECT_THROW(rdyn::write_files_atomically({{first, "new"}, {second, "{}"}}), std::runtime_error);
  EXPECT_EQ(read_text(first), "old");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(temp.path())) ++entries;
  EXPECT_EQ(entries, 2);  // no temporary, no kept old version left
  fs::remove(second);
  rdyn::write_files_atomically({{first, "new"}, {second, "{}"}});
  EXPECT_EQ(read_text(first), "new");
  EXPECT_EQ(read_text(second), "{}");
}

// An output folder that cannot be one is told before the work: fopid tune and paper ran for
// minutes, then failed to create it.
TEST(ReviewFindings, OutputFolderIsCheckedBeforeTheWork) {
  fopid_test::TempDir temp{"review"};
  std::ofstream(temp.path() / "file") << "x";
  EXPECT_NO_THROW(rdyn::check_output_folder(temp.path() / "new" / "deeper", "--out"));
  EXPECT_NO_THROW(rdyn::check_output_folder(temp.path(), "--out"));
  try {
    rdyn::check_output_folder(temp.path() / "file" / "out", "--out");
    ADD_FAILURE() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "--out '" + (temp.path() / "file" / "out").string() + "': '" +
                                         (temp.path() / "file").string() + "' is not a folder");
  }
  EXPECT_THROW(rdyn::check_output_folder(temp.path() / "file", "--out"), std::runtime_error);
  EXPECT_THROW(rdyn::check_output_folder("", "--out"), std::runtime_error);
  EXPECT_THROW(rdyn::check_output_folder("/dev/null", "--out"), std::runtime_error);
}

}  // namespace
