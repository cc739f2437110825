// urdf2dyn verify as a user runs it, and the library behind it (rdyn/verify.hpp).
#include "rdyn/verify.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include "rdyn/io.hpp"
#include "rdyn/urdf_chain.hpp"

#include "../common/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;

const std::string kTool = std::string(FOPID_BIN_DIR) + "/urdf2dyn";
const std::string kFanuc = std::string(FOPID_MODELS_DIR) + "/fanuc_m710ic70.urdf";
const std::string kGood = std::string(FOPID_TEST_DATA_DIR) + "/good_urdf";

struct Result {
  int exit_code = -1;
  std::string output;  // stdout + stderr
};

std::string quote(const std::string& s) {
  return "'" + s + "'";
}

struct TempDir : fopid_test::TempDir {
  TempDir() : fopid_test::TempDir("verify") {}
};

Result run(const std::string& arguments, const std::string& environment = "") {
  const TempDir dir;
  const fs::path log = dir.path() / "log";
  const std::string command =
      environment + " " + kTool + " " + arguments + " > " + quote(log.string()) + " 2>&1";
  const int status = std::system(command.c_str());
  Result r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = rdyn::read_file(log);
  return r;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The line of the table for `quantity` vs `reference`.
std::string row(const std::string& output, const std::string& quantity,
                const std::string& reference) {
  std::size_t start = 0;
  while (start < output.size()) {
    const std::size_t end = output.find('\n', start);
    const std::string line = output.substr(start, end - start);
    if (line.rfind(quantity + " ", 0) == 0 && contains(line, reference)) return line;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return {};
}

TEST(Verify, PassesOnTheFanuc) {
  const Result r = run("verify " + quote(kFanuc));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "6 DoF, 100 random states (seed 1)")) << r.output;
  EXPECT_TRUE(contains(r.output, "PASS: every relative error <= 1e-09")) << r.output;
  for (const char* quantity : {"M(q)", "C(q,qd)*qd", "G(q)", "inverse dynamics"}) {
    EXPECT_TRUE(contains(row(r.output, quantity, "KDL tree RNEA"), "ok")) << quantity;
    EXPECT_TRUE(contains(row(r.output, quantity, "templated"), "ok")) << quantity;
  }
  EXPECT_TRUE(contains(row(r.output, "Mdot - 2C skew", "property"), "ok")) << r.output;
}

// The library on the Fanuc: every error within a few times what was measured (worst 7.5e-16
// over 100 states, 6.5e-16 over 10 000; docs/codegen.md), far below the 1e-9 the command uses.
TEST(Verify, MeasuredErrorsOnTheFanuc) {
  const rdyn::verify::Report report = rdyn::verify::run(kFanuc);
  ASSERT_TRUE(report.passed()) << rdyn::verify::format_table(report);
  ASSERT_EQ(report.checks.size(), 14u);
  for (const rdyn::verify::Check& c : report.checks) {
    if (c.quantity == "M(q) positive definite") {
      EXPECT_GT(c.value, 1e-6) << c.quantity;  // measured 3.97e-6
    } else {
      EXPECT_LT(c.value, 3e-15) << c.quantity << " vs " << c.reference;
    }
  }
  // A stricter tolerance than rounding fails: the threshold is applied.
  rdyn::verify::Options strict;
  strict.tolerance = 1e-17;
  strict.states = 10;
  EXPECT_FALSE(rdyn::verify::run(kFanuc, strict).passed());
}

// --gravity reaches both the generated header and the references; a header generated with
// another gravity is refused, naming both and the --gravity to give.
TEST(Verify, Gravity) {
  const TempDir dir;
  EXPECT_EQ(run("verify " + quote(kFanuc) + " --gravity 0,-9.81,0 --states 10").exit_code, 0);
  ASSERT_EQ(run(quote(kFanuc) + " --out " + quote(dir.path().string()) +
                " --name sideways --gravity 0,-9.81,0")
                .exit_code,
            0);
  const std::string header = quote((dir.path() / "sideways.hpp").string());
  EXPECT_EQ(run("verify " + quote(kFanuc) + " --header " + header + " --gravity 0,-9.81,0 " +
                "--states 10")
                .exit_code,
            0);
  // Checked against the default gravity, it is refused before any comparison, saying why.
  const Result wrong = run("verify " + quote(kFanuc) + " --header " + header + " --states 10");
  EXPECT_EQ(wrong.exit_code, 1);
  EXPECT_TRUE(contains(wrong.output,
                       "FAIL: the header does not fit this check: the header was "
                       "generated for gravity 0,-9.81,0 m/s^2, the check is for "
                       "0,0,-9.81 (give verify --gravity 0,-9.81,0)"))
      << wrong.output;
  EXPECT_EQ(run("verify " + quote(kFanuc) + " --gravity 0,0,nan").exit_code, 2);
}

// Fingers off the chain base..hand, one locked by --lock at 0.02 and the mimic one following it:
// KDL holds both in the full tree, the generated code has them lumped into the hand.
TEST(Verify, PassesWithLockedAndLumpedBranches) {
  const std::string gripper = quote(kGood + "/gripper.urdf");
  const Result locked = run("verify " + gripper + " --tip hand --lock finger_left_joint=0.02");
  ASSERT_EQ(locked.exit_code, 0) << locked.output;
  EXPECT_TRUE(contains(locked.output, "2 DoF")) << locked.output;
  // Locked at 0 by default, and a lock on the chain (a joint removed from the chain).
  EXPECT_EQ(run("verify " + gripper + " --tip hand --states 20").exit_code, 0);
  const Result on_chain =
      run("verify " + quote(kGood + "/lock_on_chain.urdf") + " --lock j2=0.3 --states 20");
  EXPECT_EQ(on_chain.exit_code, 0) << on_chain.output;
  // A waist and an arm on a torso carrying a second arm, off the chain: locked at 0 by default,
  // or elsewhere by --lock, lumped into the moving torso; and a --root below the URDF's root.
  const std::string tree = quote(kGood + "/tree_subchain.urdf");
  EXPECT_EQ(run("verify " + tree + " --tip left2 --states 20").exit_code, 0);
  const std::string locks = " --tip left2 --lock right_j1=0.5 --lock right_j2=-0.7";
  EXPECT_EQ(run("verify " + tree + locks + " --states 20").exit_code, 0);
  EXPECT_EQ(run("verify " + tree + " --root torso --tip left2 --states 20").exit_code, 0);
  // The lock value matters: the header for one value fails against the references for another.
  const TempDir dir;
  ASSERT_EQ(run(tree + locks + " --out " + quote(dir.path().string()) + " --name locked").exit_code,
            0);
  const Result other =
      run("verify " + tree + " --tip left2 --lock right_j1=0.4 --lock " +
          "right_j2=-0.7 --states 20 --header " + quote((dir.path() / "locked.hpp").string()));
  EXPECT_EQ(other.exit_code, 1) << other.output;
  // The arm's inertia about the vertical waist axis changes (its gravity torque cannot).
  EXPECT_TRUE(contains(row(other.output, "M(q)", "KDL tree RNEA"), "FAIL")) << other.output;
}

// A header generated for the Fanuc with the mass of link_5 × 1.01 (5.705 kg -> 5.76205 kg) is
// checked against the unmodified URDF: exit 1, the failing quantities named.
TEST(Verify, FailsOnAHeaderWithOneMassChangedByOnePercent) {
  const TempDir dir;
  std::string urdf = rdyn::read_file(kFanuc);
  const std::string mass = "<mass value=\"5.705\"/>";
  const std::size_t at = urdf.find(mass);
  ASSERT_NE(at, std::string::npos);
  urdf.replace(at, mass.size(), "<mass value=\"5.76205\"/>");
  const fs::path modified = dir.path() / "fanuc_m710ic70.urdf";
  rdyn::write_file_atomically(modified, urdf);
  ASSERT_EQ(
      run(quote(modified.string()) + " --out " + quote(dir.path().string()) + " --name tampered")
          .exit_code,
      0);
  const std::string header = (dir.path() / "tampered.hpp").string();
  const Result r = run("verify " + quote(kFanuc) + " --header " + quote(header) + " --states 20");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(row(r.output, "G(q)", "KDL tree RNEA"), "FAIL")) << r.output;
  EXPECT_TRUE(contains(row(r.output, "M(q)", "templated"), "FAIL")) << r.output;
  EXPECT_TRUE(contains(r.output, "FAIL: M(q) vs KDL tree RNEA")) << r.output;
  // Properties hold for any mass: the check that fails is the comparison.
  EXPECT_TRUE(contains(row(r.output, "Mdot - 2C skew", "property"), "ok")) << r.output;

  // The same URDF's own header passes through --header (a header urdf2dyn wrote, any name).
  ASSERT_EQ(
      run(quote(kFanuc) + " --out " + quote(dir.path().string()) + " --name original").exit_code,
      0);
  const Result own = run("verify " + quote(kFanuc) + " --header " +
                         quote((dir.path() / "original.hpp").string()) + " --states 20");
  EXPECT_EQ(own.exit_code, 0) << own.output;

  // A header of another chain: exit 1, saying so.
  ASSERT_EQ(run(quote(kGood + "/gripper.urdf") + " --tip hand --out " + quote(dir.path().string()) +
                " --name other")
                .exit_code,
            0);
  const Result other =
      run("verify " + quote(kFanuc) + " --header " + quote((dir.path() / "other.hpp").string()));
  EXPECT_EQ(other.exit_code, 1) << other.output;
  EXPECT_TRUE(contains(other.output, "the header has 2 DoF, the chain 6")) << other.output;
}

TEST(Verify, BadInputExitsTwo) {
  const TempDir dir;
  const std::string fanuc = quote(kFanuc);
  struct Case {
    std::string arguments;
    std::string message;
  };
  const fs::path not_header = dir.path() / "not_a_header.hpp";
  rdyn::write_file_atomically(not_header, "int x;\n");
  const std::vector<Case> cases = {
      {"verify", "urdf is required"},
      {"verify /nonexistent/robot.urdf", "/nonexistent/robot.urdf"},
      {"verify " + quote(kGood + "/gripper.urdf"), "several candidate tips"},
      {"verify " + fanuc + " --lock nope=0", "joint 'nope': --lock names no joint"},
      {"verify " + fanuc + " --lock joint_2=9", "outside the joint's limits"},
      {"verify " + fanuc + " --lock joint_2", "expected NAME=VALUE"},
      {"verify " + fanuc + " --tip no_such_link", "no_such_link"},
      {"verify " + fanuc + " --states 0", "--states must be in [1, 1000000]"},
      {"verify " + fanuc + " --states 1000000000", "--states must be in [1, 1000000]"},
      {"verify " + fanuc + " --states many", "--states"},
      {"verify " + fanuc + " --header /nonexistent/x.hpp", "--header: no such file"},
      {"verify " + fanuc + " --header " + quote(kGood), "--header: is a directory, not a header"},
      {"verify " + fanuc + " --seed -1", "must be >= 0, got -1"},
      {"verify " + fanuc + " --header " + quote(not_header.string()), "no line 'namespace NAME {'"},
      // Generator options before the subcommand were ignored; now refused by name.
      {fanuc + " --out " + quote(dir.path().string()) + " verify " + fanuc,
       "given before 'verify'"},
      {"--gravity 0,0,-3 verify " + fanuc, "--gravity: given before 'verify'"},
  };
  for (const Case& c : cases) {
    const Result r = run(c.arguments);
    EXPECT_EQ(r.exit_code, 2) << c.arguments << "\n" << r.output;
    EXPECT_TRUE(contains(r.output, c.message)) << c.arguments << "\n" << r.output;
  }
}

TEST(Verify, CompilerFailureNamesItsLogAndExitsOne) {
  const TempDir dir;
  const Result r = run("verify " + quote(kFanuc), "FOPID_CACHE_DIR=" + quote(dir.path().string()) +
                                                      " FOPID_JIT_COMPILER=/bin/false");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output,
                       "failed on the generated dynamics; its output is in " + dir.path().string()))
      << r.output;
}

// The old form (no subcommand) is unchanged; --help lists verify.
TEST(Verify, GenerationFormStillWorks) {
  const TempDir dir;
  const Result r = run(quote(kFanuc) + " --out " + quote(dir.path().string()));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir.path() / "fanuc_m710ic70.hpp"));
  const Result missing = run(quote(kFanuc));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_TRUE(contains(missing.output, "--out is required")) << missing.output;
  EXPECT_TRUE(contains(run("--help").output, "verify")) << run("--help").output;
}

// A --lock on a joint that is not below the root (here above it) changes nothing: refused.
TEST(Verify, LockOfAJointNotBelowTheRootIsRefused) {
  const std::string path = kGood + "/tree_subchain.urdf";
  const rdyn::Chain chain = rdyn::load_chain(path, {.root = "torso", .tip = "left2"});
  EXPECT_EQ(chain.dof(), 2);
  try {
    rdyn::load_chain(path, {.root = "torso", .tip = "left2", .locks = {{"waist", 0.1}}});
    FAIL() << "accepted";
  } catch (const rdyn::ModelError& e) {
    EXPECT_TRUE(contains(e.what(),
                         "joint 'waist': --lock: the joint is not below root link "
                         "'torso'"))
        << e.what();
  }
  // Through the command line, both forms.
  const TempDir dir;
  const std::string args = quote(path) + " --root torso --tip left2 --lock waist=0.1";
  const Result generate = run(args + " --out " + quote(dir.path().string()));
  EXPECT_EQ(generate.exit_code, 2) << generate.output;
  EXPECT_TRUE(contains(generate.output, "not below root link 'torso'")) << generate.output;
  EXPECT_TRUE(fs::is_empty(dir.path()));
  EXPECT_EQ(run("verify " + args).exit_code, 2);
  // A joint on a branch hanging on the fixed root is below it: noted as ignored, not refused.
  EXPECT_NO_THROW(
      rdyn::load_chain(path, {.root = "torso", .tip = "left2", .locks = {{"right_j1", 0.1}}}));
}

// The library's KDL reference holds the fingers at the front end's lock values (the mimic
// finger follows the locked one) and agrees with the templated algorithms' lumped chain.
TEST(KdlReference, HoldsJointsAtTheirLockValues) {
  const std::string path = kGood + "/gripper.urdf";
  const rdyn::ChainOptions options{.tip = "hand", .locks = {{"finger_left_joint", 0.02}}};
  const rdyn::Chain chain = rdyn::load_chain(path, options);
  const rdyn::verify::KdlReference kdl(path, chain, options);
  std::map<std::string, double> held(kdl.held_joints().begin(), kdl.held_joints().end());
  EXPECT_EQ(held, (std::map<std::string, double>{{"finger_left_joint", 0.02},
                                                 {"finger_right_joint", 0.02}}));
  // Against the same arm with the fingers fixed at 0.02 in the URDF: no lock logic involved.
  std::string fixed = rdyn::read_file(path);
  for (const std::string joint : {"finger_left_joint", "finger_right_joint"}) {
    const std::size_t at = fixed.find("<joint name=\"" + joint + "\" type=\"prismatic\">");
    ASSERT_NE(at, std::string::npos);
    fixed.replace(fixed.find("prismatic", at), 9, "fixed");
    const std::size_t origin = fixed.find("<origin xyz=\"0.05 ", at);
    const std::string y = joint == "finger_left_joint" ? "0.04" : "-0.04";
    fixed.replace(origin, fixed.find("/>", origin) + 2 - origin,
                  "<origin xyz=\"0.05 " + y + " 0\"/>");
  }
  const TempDir dir;
  const fs::path fixed_path = dir.path() / "gripper_fixed_at_002.urdf";
  rdyn::write_file_atomically(fixed_path, fixed);
  const rdyn::Chain fixed_chain = rdyn::load_chain(fixed_path, {.tip = "hand"});
  const rdyn::verify::KdlReference fixed_kdl(fixed_path, fixed_chain);
  EXPECT_TRUE(fixed_kdl.held_joints().empty());
  Eigen::VectorXd q, qd, qdd;
  for (int s = 0; s < 20; ++s) {
    rdyn::verify::random_state(chain, 7, s, q, qd, qdd);
    EXPECT_LT((kdl.inverse_dynamics(q, qd, qdd) - fixed_kdl.inverse_dynamics(q, qd, qdd))
                  .cwiseAbs()
                  .maxCoeff(),
              1e-12);  // measured 0 to 5e-15 N·m on torques of ~10 N·m
    EXPECT_LT((kdl.mass(q) - fixed_kdl.mass(q)).cwiseAbs().maxCoeff(), 1e-13);
  }
}

// The states are reproducible: state k does not depend on how many are drawn, and lie within
// the limits.
TEST(RandomState, ReproducibleAndWithinLimits) {
  const rdyn::Chain chain = rdyn::load_chain(kFanuc);
  Eigen::VectorXd q1, qd1, qdd1, q2, qd2, qdd2;
  rdyn::verify::random_state(chain, 3, 5, q1, qd1, qdd1);
  rdyn::verify::random_state(chain, 3, 5, q2, qd2, qdd2);
  EXPECT_EQ(q1, q2);
  EXPECT_EQ(qd1, qd2);
  rdyn::verify::random_state(chain, 4, 5, q2, qd2, qdd2);
  EXPECT_NE(q1, q2);
  for (int s = 0; s < 200; ++s) {
    rdyn::verify::random_state(chain, 1, s, q1, qd1, qdd1);
    for (int i = 0; i < chain.dof(); ++i) {
      const rdyn::JointLimits& lim = chain.joints[i].limits;
      EXPECT_GE(q1(i), lim.lower);
      EXPECT_LE(q1(i), lim.upper);
      EXPECT_LE(std::abs(qd1(i)), lim.velocity);
      EXPECT_LE(std::abs(qdd1(i)), 5.0);
    }
  }
}

}  // namespace
