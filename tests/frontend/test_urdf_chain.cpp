// Tests of the URDF front end (rdyn::load_chain / rdyn::parse_chain).
//
// Refusals: every file in tests/data/bad_urdf/ has one reason to be refused and an entry in
// kBadCases below; inputs that cannot sensibly be committed (huge, directories, FIFOs, deep
// nesting, NUL bytes, very long chains) are generated at run time in a temporary directory.
// Accepted edge cases live in tests/data/good_urdf/; the robots in models/ are loaded too.
#include <console_bridge/console.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "rdyn/algorithm/crba.hpp"
#include "rdyn/model.hpp"
#include "rdyn/urdf_chain.hpp"

#include "../common/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;

const fs::path kDataDir = FOPID_TEST_DATA_DIR;
const fs::path kBadDir = kDataDir / "bad_urdf";
const fs::path kGoodDir = kDataDir / "good_urdf";
const fs::path kModelsDir = FOPID_MODELS_DIR;

// The message of the ModelError that loading `path` throws ("" and a failure if it loads).
std::string refusal(const fs::path& path, const rdyn::ChainOptions& options = {}) {
  try {
    rdyn::load_chain(path, options);
  } catch (const rdyn::ModelError& e) {
    return e.what();
  }
  ADD_FAILURE() << path << " was accepted";
  return {};
}

// Checks the "<source>: <element>: <reason>" format of a refusal of `path`.
void expect_refusal(const std::string& message, const fs::path& path, const std::string& element,
                    const std::string& reason) {
  EXPECT_EQ(message.rfind(path.string() + ": ", 0), 0u)
      << "does not start with the file: " << message;
  EXPECT_NE(message.find(path.filename().string()), std::string::npos) << message;
  EXPECT_NE(message.find(": " + element + ": "), std::string::npos)
      << "element " << element << " missing: " << message;
  EXPECT_NE(message.find(reason), std::string::npos) << "reason missing: " << message;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

bool contains_note(const rdyn::Chain& chain, const std::string& a, const std::string& b) {
  for (const std::string& note : chain.notes) {
    if (note.find(a) != std::string::npos && note.find(b) != std::string::npos) return true;
  }
  return false;
}

std::vector<std::string> joint_names(const rdyn::Chain& chain) {
  std::vector<std::string> names;
  for (const rdyn::Joint& j : chain.joints) names.push_back(j.name);
  return names;
}

// A fresh directory per test, with write(name, text).
struct TempDir : fopid_test::TempDir {
  TempDir() : fopid_test::TempDir("frontend") {}
};

// "l7" and the like. (Built with += : GCC 12 warns falsely on "l" + std::to_string(i).)
std::string numbered(const std::string& prefix, int i) {
  std::string name = prefix;
  name += std::to_string(i);
  return name;
}

// A link with a valid inertia, and a revolute joint about z, as URDF text.
std::string link_xml(const std::string& name) {
  return "<link name=\"" + name +
         "\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" "
         "iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>\n";
}
std::string joint_xml(const std::string& name, const std::string& type, const std::string& parent,
                      const std::string& child, const std::string& xyz = "0 0 0") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent +
         "\"/><child link=\"" + child + "\"/><origin xyz=\"" + xyz +
         "\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" "
         "velocity=\"1\"/></joint>\n";
}

// ---------------------------------------------------------------------------------------------
// Refused files: one reason each.

struct BadCase {
  std::string file;     // in tests/data/bad_urdf/
  std::string element;  // expected element part of the message
  std::string reason;   // expected substring of the reason
  rdyn::ChainOptions options = {};
};

const std::vector<BadCase> kBadCases = {
    {"does_not_exist.urdf", "file", "does not exist"},  // deliberately not committed
    {"empty.urdf", "xml", "is empty, not XML"},
    {"not_xml.urdf", "xml", "is not XML (the text does not start with '<')"},
    {"truncated.urdf", "xml", "not well-formed XML"},
    {"no_robot.urdf", "xml", "no <robot> element, not a URDF (top-level element is <sdf>)"},
    {"revolute_without_limits.urdf", "robot 'r'",
     "rejected by urdfdom: Joint [j1] is of type REVOLUTE"},
    {"two_roots.urdf", "robot 'r'", "rejected by urdfdom: Failed to find root link"},
    {"nan_origin.urdf", "robot 'r'", "rejected by urdfdom: Unable to parse component [nan]"},
    {"inf_axis.urdf", "robot 'r'", "rejected by urdfdom: Malformed axis element for joint [j1]"},
    {"overflow_origin.urdf", "joint 'j2'", "origin is not finite after folding in fixed joints"},
    {"overflow_mass.urdf", "link 'l1'", "lumped inertia of the body is not finite"},
    {"no_movable_joint.urdf", "link 'l1'", "no movable joint between root link 'base'"},
    {"wrong_root_tip.urdf", "link 'nowhere'", "root link not found", {"nowhere", ""}},
    {"wrong_root_tip.urdf", "link 'nowhere'", "tip link not found", {"", "nowhere"}},
    {"wrong_root_tip.urdf", "link 'l1'", "tip is not a descendant of root link 'l2'", {"l2", "l1"}},
    {"wrong_root_tip.urdf", "link 'l1'", "no movable joint", {"l1", "l1"}},
    {"ambiguous_tip.urdf", "robot 'r'",
     "several candidate tips below root link 'base' (left, right); pass the tip link"},
    {"floating_joint.urdf", "joint 'j1'", "floating joint on the chain is not supported"},
    {"planar_joint.urdf", "joint 'j2'", "planar joint on the chain is not supported"},
    {"mimic_joint.urdf", "joint 'j2'",
     "mimic joint on the chain (it mimics 'j1'): its motion is not independent, which a serial "
     "chain cannot model; lock it (--lock j2=VALUE), or lock 'j1' (--lock j1=VALUE, which locks "
     "it too), or end the chain before it (--tip)"},
    {"mimic_joint.urdf",
     "link 'l2'",
     "no movable joint between root link 'base' and this tip that --lock leaves free",
     {.locks = {{"j1", 0.5}}}},
    {"zero_axis.urdf", "joint 'j2'", "axis is zero"},
    {"negative_mass.urdf", "link 'l1'", "mass is negative (-1 kg)"},
    {"not_positive_definite.urdf", "link 'l1'",
     "inertia about the COM has a negative principal moment (principal moments -0.5, 1, 2.4"},
    // Not relaxed by the flag: a negative moment can make M(q) indefinite.
    {"not_positive_definite.urdf",
     "link 'l1'",
     "negative principal moment",
     {.allow_nonphysical_inertia = true}},
    {"triangle_inequality.urdf", "link 'l1'",
     "inertia violates the triangle inequality (principal moments 1, 1, 3; the largest exceeds "
     "the sum of the other two); if the tensor is meant, pass --allow-nonphysical-inertia"},
    {"singular_mass_matrix.urdf", "joint 'j2'", "the mass matrix is singular"},
    {"point_mass_on_axis.urdf", "joint 'j1'",
     "the mass matrix is singular: moving this joint moves no inertia (massless links beyond "
     "it, or point masses or thin bodies on its axis)"},
    {"several_problems.urdf", "link 'l1'", "4 problems: link 'l1': mass is negative (-1 kg); "},
    {"several_parents.urdf", "link 'l2'", "is the child of several joints"},
    {"cycle.urdf", "link 'b'", "lies on a cycle of joints (ja, jb); a URDF must be a tree"},
    {"cycle_unnamed_joint.urdf", "link 'l1'", "is the child of several joints ('j1' and '')"},
    {"limit_range_overflow.urdf", "joint 'j1'", "limit range -1e+308 .. 1e+308 is too wide"},
    {"com_overflow.urdf", "link 'l1'", "inertia about the body frame origin is not finite"},
    {"self_parent.urdf", "joint 'j2'", "parent and child are the same link"},
    {"lower_above_upper.urdf", "joint 'j1'", "lower limit 1 is above upper limit -1"},
    {"negative_damping.urdf", "joint 'j1'", "damping is negative (-0.5)"},
    {"negative_effort.urdf", "joint 'j1'", "effort limit is negative (-10)"},
    // urdfdom drops an <inertial> it cannot read and keeps the link massless: refused, with
    // its reasons, instead of dynamics without that link's mass.
    {"unreadable_mass.urdf", "link 'l1'",
     "<inertial> cannot be read (urdfdom: Inertial: mass [5kg] is not a float); its mass and "
     "inertia are needed for the dynamics"},
    {"unreadable_inertia.urdf", "link 'l2'", "<inertial> cannot be read (urdfdom: "},
    {"inertial_without_inertia.urdf", "link 'l1'",
     "<inertial> cannot be read (urdfdom: Inertial element must have inertia element)"},
};

// Readable test names in failure output instead of a byte dump.
void PrintTo(const BadCase& c, std::ostream* out) {
  *out << c.file << " (root '" << c.options.root << "', tip '" << c.options.tip << "', "
       << c.options.locks.size() << " locks)";
}

class BadUrdf : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadUrdf, IsRefusedNamingFileElementAndReason) {
  const BadCase& c = GetParam();
  const fs::path path = kBadDir / c.file;
  expect_refusal(refusal(path, c.options), path, c.element, c.reason);
}

std::string bad_case_name(const ::testing::TestParamInfo<BadCase>& info) {
  std::string name = fs::path(info.param.file).stem().string() + "_" + std::to_string(info.index);
  for (char& ch : name) {
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadUrdf, ::testing::ValuesIn(kBadCases), bad_case_name);

// A file added to the corpus without a table entry would silently test nothing.
TEST(BadUrdfCorpus, EveryFileHasATableEntry) {
  std::set<std::string> listed;
  for (const BadCase& c : kBadCases) listed.insert(c.file);
  int files = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(kBadDir)) {
    ++files;
    EXPECT_EQ(listed.count(entry.path().filename().string()), 1u)
        << entry.path().filename() << " has no entry in kBadCases";
  }
  EXPECT_GT(files, 20);
}

// ---------------------------------------------------------------------------------------------
// Refused inputs generated at run time.

TEST(GeneratedBadInput, FileLargerThanLimitIsRefusedBeforeReading) {
  const TempDir dir;
  const fs::path huge = dir.path() / "huge.urdf";
  std::ofstream(huge).put('<');
  fs::resize_file(huge, rdyn::kMaxUrdfBytes + 1);  // sparse: nothing is written to disk
  expect_refusal(refusal(huge), huge, "file",
                 "is " + std::to_string(rdyn::kMaxUrdfBytes + 1) +
                     " bytes, larger than the limit of " + std::to_string(rdyn::kMaxUrdfBytes));
}

TEST(GeneratedBadInput, DirectoryIsRefused) {
  const TempDir dir;
  const fs::path directory = dir.path() / "robot.urdf";
  fs::create_directory(directory);
  expect_refusal(refusal(directory), directory, "file", "is a directory, not a URDF file");
}

TEST(GeneratedBadInput, FifoIsRefusedWithoutBlocking) {
  const TempDir dir;
  const fs::path fifo = dir.path() / "pipe.urdf";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expect_refusal(refusal(fifo), fifo, "file", "is not a regular file");
}

TEST(GeneratedBadInput, UnreadableFileIsRefused) {
  const TempDir dir;
  const fs::path file = dir.write("unreadable.urdf", read_text(kGoodDir / "continuous.urdf"));
  fs::permissions(file, fs::perms::none);
  if (std::ifstream(file).is_open()) GTEST_SKIP() << "running with permission to read anything";
  expect_refusal(refusal(file), file, "file", "cannot be opened for reading");
}

TEST(GeneratedBadInput, DeepNestingIsRefusedWithoutOverflowingTheStack) {
  // tinyxml (inside urdfdom) recurses per nesting level; this depth crashes it.
  const TempDir dir;
  std::string text = "<robot name=\"r\">";
  for (int i = 0; i < 200000; ++i) text += "<a>";
  for (int i = 0; i < 200000; ++i) text += "</a>";
  text += "</robot>";
  const fs::path file = dir.write("deep.urdf", text);
  expect_refusal(refusal(file), file, "xml", "elements nested more than 256 levels deep");
}

TEST(GeneratedBadInput, NulByteIsRefused) {
  // tinyxml would stop reading at the NUL and accept the robot before it.
  const TempDir dir;
  const fs::path file = dir.write(
      "nul.urdf", read_text(kGoodDir / "continuous.urdf") + std::string(1, '\0') + "junk");
  expect_refusal(refusal(file), file, "xml", "contains a NUL byte, not XML");
}

TEST(GeneratedBadInput, TooManyJointsAreRefused) {
  const TempDir dir;
  constexpr int kJoints = rdyn::kMaxChainDof + 1;
  std::string text = "<robot name=\"long\"><link name=\"l0\"/>\n";
  for (int i = 1; i <= kJoints; ++i) {
    text += link_xml(numbered("l", i)) +
            joint_xml(numbered("j", i), "revolute", numbered("l", i - 1), numbered("l", i));
  }
  text += "</robot>";
  const fs::path file = dir.write("long.urdf", text);
  expect_refusal(refusal(file), file, "link '" + numbered("l", kJoints) + "'",
                 "chain has " + std::to_string(kJoints) + " movable joints, more than the " +
                     std::to_string(rdyn::kMaxChainDof) + " supported");
}

TEST(ParseChain, MessagesNameTheGivenSource) {
  try {
    rdyn::parse_chain("<robot name=\"r\"><link name=\"a\"/></robot>", "inline.urdf");
    FAIL() << "accepted a robot without joints";
  } catch (const rdyn::ModelError& e) {
    EXPECT_STREQ(e.what(),
                 "inline.urdf: link 'a': no movable joint between root link 'a' and "
                 "this tip");
  }
}

// urdfdom's reasons are captured during parsing; the application's handler must be back (and
// console_bridge's one-deep "previous" slot must not point at the dead capturing handler).
TEST(ParseChain, ConsoleBridgeHandlerIsRestored) {
  struct Recorder : console_bridge::OutputHandler {
    std::vector<std::string> lines;
    void log(const std::string& text, console_bridge::LogLevel, const char*, int) override {
      lines.push_back(text);
    }
  };
  Recorder recorder;
  console_bridge::OutputHandler* const original = console_bridge::getOutputHandler();
  console_bridge::useOutputHandler(&recorder);

  EXPECT_NE(refusal(kBadDir / "two_roots.urdf").find("Two root links"), std::string::npos);
  EXPECT_EQ(console_bridge::getOutputHandler(), &recorder);
  EXPECT_TRUE(recorder.lines.empty()) << "urdfdom's error leaked: " << recorder.lines.front();
  console_bridge::restorePreviousOutputHandler();
  EXPECT_EQ(console_bridge::getOutputHandler(), &recorder);

  console_bridge::useOutputHandler(original);
}

// ---------------------------------------------------------------------------------------------
// Accepted edge cases.

rdyn::Chain load_good(const std::string& file, const rdyn::ChainOptions& options = {}) {
  return rdyn::load_chain(kGoodDir / file, options);
}

TEST(GoodUrdf, NonUnitAxisIsNormalisedWithANote) {
  const rdyn::Chain chain = load_good("nonunit_axis.urdf");
  ASSERT_EQ(chain.dof(), 3);
  EXPECT_EQ(chain.joints[0].axis, Eigen::Vector3d(0, 0, 1));  // exact: (0 0 2) / 2
  EXPECT_NEAR(chain.joints[1].axis.x(), std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(chain.joints[1].axis.y(), std::sqrt(0.5), 1e-15);
  EXPECT_EQ(chain.joints[1].axis.z(), 0.0);
  EXPECT_EQ(chain.joints[2].axis, Eigen::Vector3d(0, 1, 0));  // no overflow in the norm
  for (const std::string joint : {"joint 'j1'", "joint 'j2'", "joint 'j3'"}) {
    EXPECT_TRUE(contains_note(chain, joint, "normalised")) << joint;
  }
}

TEST(GoodUrdf, ContinuousJointHasNoPositionLimits) {
  const rdyn::Chain chain = load_good("continuous.urdf");
  ASSERT_EQ(chain.dof(), 1);
  const rdyn::Joint& j = chain.joints[0];
  EXPECT_EQ(j.name, "spin");
  EXPECT_EQ(j.type, rdyn::JointType::kContinuous);
  EXPECT_FALSE(j.limits.has_position_limits);
  EXPECT_EQ(j.limits.lower, 0.0);
  EXPECT_EQ(j.limits.upper, 0.0);
  EXPECT_EQ(j.limits.velocity, 3.5);
  EXPECT_EQ(j.limits.effort, 12.0);
  EXPECT_EQ(j.damping, 0.25);
  EXPECT_EQ(j.friction, 0.75);
  EXPECT_EQ(j.origin.translation, Eigen::Vector3d(0, 0, 0.1));
  EXPECT_EQ(j.origin.rotation, Eigen::Matrix3d::Identity());
  EXPECT_EQ(chain.bodies[0].mass, 2.0);
  EXPECT_EQ(chain.bodies[0].inertia_com,
            Eigen::Vector3d(0.02, 0.02, 0.03).asDiagonal().toDenseMatrix());
  EXPECT_TRUE(chain.notes.empty());
}

TEST(GoodUrdf, PrismaticJoint) {
  const rdyn::Chain chain = load_good("prismatic.urdf");
  ASSERT_EQ(chain.dof(), 2);
  const rdyn::Joint& slide = chain.joints[0];
  EXPECT_EQ(slide.type, rdyn::JointType::kPrismatic);
  EXPECT_EQ(slide.axis, Eigen::Vector3d(1, 0, 0));
  EXPECT_TRUE(slide.limits.has_position_limits);
  EXPECT_EQ(slide.limits.lower, -0.5);
  EXPECT_EQ(slide.limits.upper, 0.75);
  EXPECT_EQ(slide.limits.effort, 200.0);
  EXPECT_EQ(slide.damping, 3.0);
  EXPECT_EQ(slide.parent_link, "base");
  EXPECT_EQ(slide.child_link, "carriage");
  EXPECT_EQ(chain.joints[1].type, rdyn::JointType::kRevolute);
  EXPECT_EQ(chain.bodies[1].com, Eigen::Vector3d(0.25, 0, 0));
  EXPECT_EQ(chain.root_link, "base");
  EXPECT_EQ(chain.tip_link, "arm");
}

TEST(GoodUrdf, ExplicitRootAndTipPickASubChainOfATree) {
  // Without options the two arms are two candidate tips.
  const fs::path path = kGoodDir / "tree_subchain.urdf";
  expect_refusal(refusal(path), path, "robot 'tree_subchain'",
                 "several candidate tips below root link 'base' (left2, right2)");

  const rdyn::Chain chain = load_good("tree_subchain.urdf", {"torso", "left2"});
  EXPECT_EQ(chain.root_link, "torso");
  EXPECT_EQ(chain.tip_link, "left2");
  EXPECT_EQ(joint_names(chain), (std::vector<std::string>{"left_j1", "left_j2"}));
  EXPECT_EQ(chain.joints[0].origin.translation, Eigen::Vector3d(0, 0.2, 0.5));
  ASSERT_EQ(chain.bodies.size(), 2u);
  EXPECT_EQ(chain.bodies[0].mass, 1.0);  // torso (10 kg) is the fixed root: not a body
  EXPECT_TRUE(contains_note(chain, "joint 'right_j1'", "fixed to the root"));
  EXPECT_TRUE(contains_note(chain, "joint 'right_j1'", "ignored"));
}

TEST(GoodUrdf, FixedBranchOnAMovingBodyIsLumped) {
  const rdyn::Chain chain = load_good("fixed_branch.urdf");
  EXPECT_EQ(chain.tip_link, "l2");
  EXPECT_EQ(joint_names(chain), (std::vector<std::string>{"j1", "j2"}));
  // Body 0 = l1 (2 kg at 0) + camera (0.5 kg at (0 0 0.4)): 2.5 kg, COM z = 0.2 / 2.5 = 0.08.
  // About the COM: Ixx = Iyy = 0.02 + 0.001 + 2·0.08² + 0.5·0.32² = 0.021 + 0.0128 + 0.0512
  // = 0.085; Izz = 0.02 + 0.001 = 0.021 (both COMs on the z axis).
  const rdyn::Inertia& body = chain.bodies[0];
  EXPECT_DOUBLE_EQ(body.mass, 2.5);
  EXPECT_NEAR((body.com - Eigen::Vector3d(0, 0, 0.08)).norm(), 0.0, 1e-15);
  const Eigen::Matrix3d expected = Eigen::Vector3d(0.085, 0.085, 0.021).asDiagonal();
  EXPECT_NEAR((body.inertia_com - expected).norm(), 0.0, 1e-15) << body.inertia_com;
  // The 7 kg sensor on the fixed base is not part of any body.
  EXPECT_DOUBLE_EQ(chain.bodies[0].mass + chain.bodies[1].mass, 3.5);
}

TEST(GoodUrdf, FixedJointsInTheMiddleAreFoldedIntoTheNextOrigin) {
  const rdyn::Chain chain = load_good("fixed_middle.urdf");
  EXPECT_EQ(joint_names(chain), (std::vector<std::string>{"j1", "j2"}));
  EXPECT_EQ(chain.joints[0].origin.translation, Eigen::Vector3d(0, 0, 0.1));
  EXPECT_EQ(chain.joints[0].origin.rotation, Eigen::Matrix3d::Identity());
  Eigen::Matrix3d rz90;
  rz90 << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_EQ(chain.joints[1].origin.rotation, rz90);  // exact, thanks to snapping
  EXPECT_EQ(chain.joints[1].origin.translation, Eigen::Vector3d(0, 0.1, 0.5));
  EXPECT_EQ(chain.joints[1].parent_link, "l1b");
  EXPECT_EQ(chain.tip_link, "tool0");
  EXPECT_NEAR((chain.tip_pose.translation - Eigen::Vector3d(0.2, 0, 0.05)).norm(), 0.0, 1e-15);
  EXPECT_EQ(chain.tip_pose.rotation, Eigen::Matrix3d::Identity());
}

TEST(GoodUrdf, LumpedInertiaMatchesHandComputation) {
  // Body 0 = l1 + l1b (lumped_inertia.urdf), in l1's frame.
  //   l1:  m1 = 2, COM c1 = (0.1, 0, 0), I1 = diag(0.01, 0.02, 0.03).
  //   l1b: fixed at (0, 0.2, 0) with R = Rz(π/2) = [[0 -1 0] [1 0 0] [0 0 1]]; m2 = 1,
  //        COM (0.1, 0, 0) and diag(0.004, 0.005, 0.006) in l1b's frame. In l1's frame:
  //        c2 = (0, 0.2, 0) + R (0.1, 0, 0) = (0, 0.3, 0);
  //        I2 = R diag(0.004, 0.005, 0.006) Rᵀ = diag(0.005, 0.004, 0.006) (x and y swap).
  //   m = 3; c = (2 (0.1, 0, 0) + (0, 0.3, 0)) / 3 = (1/15, 0.1, 0).
  //   Parallel axis, m (|d|² E − d dᵀ) with d = cᵢ − c:
  //     d1 = (1/30, −1/10, 0), |d1|² = 1/900 + 9/900 = 1/90:
  //       xx = 2 (1/90 − 1/900) = 0.02, yy = 2 (1/90 − 1/100) = 1/450, zz = 2/90 = 1/45,
  //       xy = −2 (1/30)(−1/10) = 1/150.
  //     d2 = (−1/15, 1/5, 0), |d2|² = 1/225 + 9/225 = 2/45:
  //       xx = 2/45 − 1/225 = 0.04, yy = 2/45 − 1/25 = 1/225, zz = 2/45,
  //       xy = −(−1/15)(1/5) = 1/75.
  //   Ixx = 0.01 + 0.005 + 0.02 + 0.04           = 0.075
  //   Iyy = 0.02 + 0.004 + 1/450 + 1/225         = 0.024 + 1/150
  //   Izz = 0.03 + 0.006 + 1/45 + 2/45           = 0.036 + 1/15
  //   Ixy = 1/150 + 1/75                         = 0.02;   Ixz = Iyz = 0.
  const rdyn::Chain chain = load_good("lumped_inertia.urdf");
  ASSERT_EQ(chain.bodies.size(), 1u);
  const rdyn::Inertia& body = chain.bodies[0];
  EXPECT_DOUBLE_EQ(body.mass, 3.0);
  EXPECT_NEAR((body.com - Eigen::Vector3d(1.0 / 15.0, 0.1, 0)).norm(), 0.0, 1e-15) << body.com;
  Eigen::Matrix3d expected;
  expected << 0.075, 0.02, 0,        //
      0.02, 0.024 + 1.0 / 150.0, 0,  //
      0, 0, 0.036 + 1.0 / 15.0;
  EXPECT_NEAR((body.inertia_com - expected).norm(), 0.0, 1e-15) << body.inertia_com;
  EXPECT_EQ(body.inertia_com, body.inertia_com.transpose());
}

TEST(GoodUrdf, QuarterTurnRotationsAreSnappedToExactValues) {
  const rdyn::Chain chain = load_good("snap_rotation.urdf");
  ASSERT_EQ(chain.dof(), 3);
  Eigen::Matrix3d r1;  // rpy (π/2, 0, −π/2) = Rz(−π/2) Rx(π/2)
  r1 << 0, 0, -1, -1, 0, 0, 0, 1, 0;
  EXPECT_EQ(chain.joints[0].origin.rotation, r1);
  EXPECT_EQ(chain.joints[1].origin.rotation,
            Eigen::Vector3d(-1, -1, 1).asDiagonal().toDenseMatrix());
  // Not a quarter turn: left alone.
  const Eigen::Matrix3d& r3 = chain.joints[2].origin.rotation;
  EXPECT_NEAR(r3(0, 0), std::cos(0.3), 1e-15);
  EXPECT_NEAR(r3(1, 0), std::sin(0.3), 1e-15);
  EXPECT_EQ(r3(2, 2), 1.0);
  EXPECT_EQ(r3(0, 2), 0.0);
  // <inertial><origin rpy="0 π/2 0">: diag(1 2 3) in the rotated frame is diag(3 2 1).
  EXPECT_EQ(chain.bodies[0].inertia_com, Eigen::Vector3d(3, 2, 1).asDiagonal().toDenseMatrix());
  // Every entry of the quarter-turn matrices is exactly 0 or ±1.
  for (int j = 0; j < 2; ++j) {
    for (const double v : chain.joints[j].origin.rotation.reshaped()) {
      EXPECT_TRUE(v == 0.0 || v == 1.0 || v == -1.0) << v;
    }
  }
}

TEST(GoodUrdf, LeavesDifferingOnlyByFixedJointsPickTheFirstByName) {
  const rdyn::Chain chain = load_good("fixed_leaves.urdf");
  EXPECT_EQ(chain.tip_link, "flange");
  EXPECT_TRUE(contains_note(chain, "link 'flange'", "chosen as tip"));
  EXPECT_EQ(chain.tip_pose.translation, Eigen::Vector3d(0, 0, 0.2));
  EXPECT_EQ(chain.dof(), 1);
}

TEST(GoodUrdf, LongFixedChainIsWalkedWithoutRecursion) {
  // 20000 fixed joints before the only movable one, all folded into its origin. Written tip
  // first, so that the first tree walk goes all the way up.
  const TempDir dir;
  constexpr int kLinks = 20000;
  std::vector<std::string> elements;
  for (int i = 1; i <= kLinks; ++i) {
    elements.push_back("<link name=\"" + numbered("f", i) + "\"/><joint name=\"" +
                       numbered("fj", i) + "\" type=\"fixed\"><parent link=\"" +
                       numbered("f", i - 1) + "\"/><child link=\"" + numbered("f", i) +
                       "\"/><origin xyz=\"0 0 0.5\"/></joint>\n");
  }
  std::string text = "<robot name=\"long_fixed\">\n";
  text += link_xml("arm") + joint_xml("j", "revolute", numbered("f", kLinks), "arm");
  for (auto e = elements.rbegin(); e != elements.rend(); ++e) text += *e;
  text += "<link name=\"f0\"/></robot>";
  const rdyn::Chain chain = rdyn::load_chain(dir.write("long_fixed.urdf", text));
  ASSERT_EQ(chain.dof(), 1);
  EXPECT_EQ(chain.root_link, "f0");
  EXPECT_EQ(chain.joints[0].origin.translation.z(), 0.5 * kLinks);  // exact: multiples of 0.5
}

// ---------------------------------------------------------------------------------------------
// Real-URDF rules: point masses, placeholder tensors, locks, mimic joints, all problems at once.

Eigen::MatrixXd mass_matrix(const rdyn::Chain& chain, const Eigen::VectorXd& q) {
  return rdyn::crba(rdyn::make_model(chain), q);
}

// Configurations spread over ±1 rad, deterministic.
std::vector<Eigen::VectorXd> probes(int dof) {
  std::vector<Eigen::VectorXd> out;
  for (int k = 0; k < 5; ++k) {
    Eigen::VectorXd q(dof);
    for (int i = 0; i < dof; ++i) q(i) = std::sin(1.7 * k + 0.9 * i + 0.3);
    out.push_back(q);
  }
  return out;
}

bool contains_warning(const rdyn::Chain& chain, const std::string& a, const std::string& b) {
  for (const std::string& w : chain.warnings) {
    if (w.find(a) != std::string::npos && w.find(b) != std::string::npos) return true;
  }
  return false;
}

// One of several problems in a message "<source>: N problems: <element>: <reason>; ...".
void expect_problem(const std::string& message, const fs::path& path, const std::string& element,
                    const std::string& reason) {
  EXPECT_EQ(message.rfind(path.string() + ": ", 0), 0u) << message;
  EXPECT_NE(message.find(element + ": " + reason), std::string::npos)
      << element << ": " << reason << " missing: " << message;
}

TEST(RealUrdf, PointMassesAreAcceptedAndGiveTheTextbookMassMatrix) {
  const rdyn::Chain chain = load_good("point_mass.urdf");
  ASSERT_EQ(chain.dof(), 2);
  EXPECT_TRUE(chain.warnings.empty());
  constexpr double m1 = 2, c1 = 0.4, m2 = 1.5, c2 = 0.3, l1 = 0.7;
  for (const Eigen::VectorXd& q : probes(2)) {
    const double c = std::cos(q(1));
    Eigen::Matrix2d expected;
    expected << m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2 * l1 * c2 * c),
        m2 * (c2 * c2 + l1 * c2 * c), m2 * (c2 * c2 + l1 * c2 * c), m2 * c2 * c2;
    // Measured error at most 4.4e-16; the ±1e-20 of l2's tensor are far below.
    EXPECT_NEAR((mass_matrix(chain, q) - expected).norm(), 0.0, 2e-15) << q.transpose();
  }
}

TEST(RealUrdf, MasslessLinkWithATensorIsAWarningAndTheTensorIsIgnored) {
  const rdyn::Chain chain = load_good("massless_with_tensor.urdf");
  ASSERT_EQ(chain.dof(), 1);
  EXPECT_TRUE(contains_warning(chain, "link 'l1'", "massless link has a non-zero inertia tensor"));
  EXPECT_TRUE(contains_warning(chain, "link 'l1'", "ignored"));
  // Only l1_mass: 1 kg at (0.2, 0, 0), 0.01 about its COM (l1's 0.5 would be 50 times more).
  EXPECT_EQ(chain.bodies[0].mass, 1.0);
  EXPECT_EQ(chain.bodies[0].com, Eigen::Vector3d(0.2, 0, 0));
  EXPECT_EQ(chain.bodies[0].inertia_com, 0.01 * Eigen::Matrix3d::Identity());
}

TEST(RealUrdf, TriangleViolationIsUsedAsGivenWithTheFlag) {
  const rdyn::Chain chain =
      rdyn::load_chain(kBadDir / "triangle_inequality.urdf", {.allow_nonphysical_inertia = true});
  EXPECT_TRUE(contains_warning(chain, "link 'l1'", "violates the triangle inequality"));
  EXPECT_TRUE(contains_warning(chain, "link 'l1'", "used as given (--allow-nonphysical-inertia)"));
  EXPECT_EQ(chain.bodies[0].inertia_com, Eigen::Vector3d(1, 1, 3).asDiagonal().toDenseMatrix());
}

TEST(RealUrdf, GripperFingersAreLockedAndLumpedLikeFixedJoints) {
  const fs::path gripper = kGoodDir / "gripper.urdf";
  // Two finger leaves with different movable joints: the tip must be given.
  expect_refusal(refusal(gripper), gripper, "robot 'gripper'",
                 "several candidate tips below root link 'base' (finger_left, finger_right); "
                 "pass the tip link to use with --tip");

  const rdyn::Chain at_zero = load_good("gripper.urdf", {.tip = "hand"});
  EXPECT_EQ(joint_names(at_zero), (std::vector<std::string>{"j1", "j2"}));
  EXPECT_TRUE(contains_note(at_zero, "joint 'finger_left_joint'",
                            "prismatic joint continues the chain past tip link 'hand'; locked at "
                            "0 (off the chain, default)"));
  EXPECT_TRUE(contains_note(at_zero, "joint 'finger_right_joint'", "locked at 0 (mimic"));
  EXPECT_DOUBLE_EQ(at_zero.bodies[1].mass, 2.0 + 0.5 + 0.2 + 0.2);

  // Locking the left finger at 0.01 moves the right one (its mimic) too: the same as the
  // fingers made fixed there.
  const rdyn::Chain locked =
      load_good("gripper.urdf", {.tip = "hand", .locks = {{"finger_left_joint", 0.01}}});
  EXPECT_TRUE(contains_note(locked, "joint 'finger_right_joint'",
                            "locked at 0.01 (mimic: 1 · q('finger_left_joint') + 0, with "
                            "'finger_left_joint' locked by --lock at 0.01)"));
  const rdyn::Chain fixed = load_good("gripper_fixed.urdf", {.tip = "hand"});
  ASSERT_EQ(fixed.dof(), 2);
  for (const Eigen::VectorXd& q : probes(2)) {
    const Eigen::MatrixXd m = mass_matrix(locked, q);
    // Measured difference 0 (the finger offsets are exact in both); allow rounding.
    EXPECT_NEAR((m - mass_matrix(fixed, q)).norm(), 0.0, 1e-15) << q.transpose();
    // The fingers' position matters (2e-4 here), so the comparison can tell 0 from 0.01.
    EXPECT_GT((m - mass_matrix(at_zero, q)).norm(), 2e-5) << q.transpose();
  }
}

TEST(RealUrdf, LockOnTheChainReducesTheDofLikeAFixedJoint) {
  const rdyn::Chain locked = load_good("lock_on_chain.urdf", {.locks = {{"j2", 0.3}}});
  EXPECT_EQ(joint_names(locked), (std::vector<std::string>{"j1", "j3"}));
  EXPECT_TRUE(contains_note(locked, "joint 'j2'", "on the chain, locked at 0.3 (--lock)"));
  const rdyn::Chain fixed = load_good("lock_on_chain_fixed.urdf");
  ASSERT_EQ(fixed.dof(), 2);
  // Angle-axis against urdfdom's rpy: measured 1.6e-16 apart.
  EXPECT_NEAR((locked.joints[1].origin.rotation - fixed.joints[1].origin.rotation).norm(), 0.0,
              5e-16);
  EXPECT_NEAR((locked.joints[1].origin.translation - fixed.joints[1].origin.translation).norm(),
              0.0, 1e-15);
  for (const Eigen::VectorXd& q : probes(2)) {
    EXPECT_NEAR((mass_matrix(locked, q) - mass_matrix(fixed, q)).norm(), 0.0, 5e-16)  // 1.1e-16
        << q.transpose();
  }
  EXPECT_EQ(load_good("lock_on_chain.urdf").dof(), 3);
  // Locking the first joint puts the chain's start on the fixed root, l1 and its mass with it.
  const rdyn::Chain first = load_good("lock_on_chain.urdf", {.locks = {{"j1", 0.7}}});
  EXPECT_EQ(joint_names(first), (std::vector<std::string>{"j2", "j3"}));
  EXPECT_TRUE(contains_note(first, "joint 'j1'", "link 'l1' is fixed to the root"));
  EXPECT_DOUBLE_EQ(first.bodies[0].mass + first.bodies[1].mass, 3.0);
  EXPECT_NEAR(first.joints[0].origin.rotation(1, 0), std::sin(0.7), 1e-15);
}

TEST(RealUrdf, ATipBeforeTheEndSaysTheJointContinuesTheChain) {
  const rdyn::Chain chain = load_good("lock_on_chain.urdf", {.tip = "l2"});
  EXPECT_EQ(joint_names(chain), (std::vector<std::string>{"j1", "j2"}));
  EXPECT_TRUE(contains_note(chain, "joint 'j3'",
                            "revolute joint continues the chain past tip link 'l2'; locked at 0"));
  EXPECT_TRUE(contains_note(chain, "joint 'j3'", "or move --tip past it"));
  for (const std::string& note : chain.notes) {
    EXPECT_EQ(note.find("branches off"), std::string::npos) << note;
  }
}

TEST(RealUrdf, MimicOnTheChainFollowsTheLockOfTheJointItMimics) {
  const fs::path path = kGoodDir / "mimic_follows.urdf";
  expect_refusal(refusal(path), path, "joint 'j2'", "mimic joint on the chain (it mimics 'j1')");
  // q2 = 2 · 0.2 + 0.1 = 0.5: l2 sits at Rz(0.2) (0.5, 0, 0) + (0.5, 0, 0), turned by 0.7.
  const rdyn::Chain chain = load_good("mimic_follows.urdf", {.locks = {{"j1", 0.2}}});
  EXPECT_EQ(joint_names(chain), (std::vector<std::string>{"j0"}));
  EXPECT_TRUE(contains_note(chain, "joint 'j2'", "locked at 0.5 (mimic: 2 · q('j1') + 0.1"));
  const Eigen::Vector3d expected(0.5 + 0.5 * std::cos(0.2), 0.5 * std::sin(0.2), 0.0);
  EXPECT_NEAR((chain.tip_pose.translation - expected).norm(), 0.0, 1e-15);
  EXPECT_NEAR((chain.tip_pose.rotation -
               Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix())
                  .norm(),
              0.0, 1e-15);
  // Locking the mimic joint itself works too.
  EXPECT_EQ(joint_names(load_good("mimic_follows.urdf", {.locks = {{"j2", 0.0}}})),
            (std::vector<std::string>{"j0", "j1"}));
}

TEST(RealUrdf, BadLocksAreRefusedNamingTheJointAndAllTogether) {
  const fs::path path = kGoodDir / "gripper.urdf";
  rdyn::ChainOptions options{
      .tip = "hand",
      .locks = {{"nope", 0.0}, {"finger_left_joint", 0.05}, {"j2", -2.5}, {"j_hand", 0.0}}};
  const std::string message = refusal(path, options);
  expect_problem(message, path, "joint 'nope'", "--lock names no joint of this URDF");
  expect_problem(message, path, "joint 'finger_left_joint'",
                 "--lock value 0.05 is outside the joint's limits 0 .. 0.04");
  expect_problem(message, path, "joint 'j2'",
                 "--lock value -2.5 is outside the joint's limits -2 .. 2");
  expect_problem(message, path, "joint 'j_hand'", "--lock: the joint is fixed already");
  EXPECT_NE(message.find(": 4 problems: "), std::string::npos) << message;
  EXPECT_EQ(message.find("ChainOptions"), std::string::npos) << message;
  // The limits themselves are accepted.
  EXPECT_EQ(
      load_good("gripper.urdf", {.tip = "hand", .locks = {{"finger_left_joint", 0.04}, {"j2", -2}}})
          .dof(),
      1);
}

TEST(RealUrdf, LockArgumentsAreParsed) {
  rdyn::ChainOptions options;
  rdyn::add_lock(options, "j1=0.25");
  rdyn::add_lock(options, "a=b=-1e-3");  // the last '=' splits: names may contain '='
  EXPECT_EQ(options.locks, (std::map<std::string, double>{{"j1", 0.25}, {"a=b", -1e-3}}));
  for (const std::string bad : {"j1", "=1", "j2=", "j2=abc", "j2=1x", "j2=nan", "j2=inf", "j1=0"}) {
    try {
      rdyn::add_lock(options, bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const rdyn::ModelError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--lock '" + bad + "': ", 0), 0u) << e.what();
    }
  }
  EXPECT_FALSE(options.is_default());
  EXPECT_TRUE(rdyn::ChainOptions{}.is_default());
}

TEST(RealUrdf, EveryProblemOfAUrdfIsReportedInOneMessage) {
  const fs::path path = kBadDir / "several_problems.urdf";
  const std::string message = refusal(path);
  EXPECT_NE(message.find(": 4 problems: "), std::string::npos) << message;
  expect_problem(message, path, "link 'l1'", "mass is negative (-1 kg)");
  expect_problem(message, path, "link 'l2'", "inertia violates the triangle inequality");
  expect_problem(message, path, "joint 'j2'", "damping is negative (-0.5)");
  expect_problem(message, path, "joint 'j3'", "lower limit 1 is above upper limit -1");
}

TEST(RealUrdf, UrdfdomWarningsAreCollectedOnce) {
  const rdyn::Chain chain = load_good("urdfdom_warning.urdf");
  ASSERT_FALSE(chain.warnings.empty());
  EXPECT_TRUE(
      contains_warning(chain, "urdfdom: ", "Mesh scale was specified, but could not be parsed"));
  const std::set<std::string> distinct(chain.warnings.begin(), chain.warnings.end());
  EXPECT_EQ(distinct.size(), chain.warnings.size());
}

// ---------------------------------------------------------------------------------------------
// The robots in models/.

struct ModelCase {
  std::string file;
  int dof;                          // -1: not known in advance, count the URDF's movable joints
  std::vector<std::string> joints;  // empty: the URDF's movable joints in document order
};

// Movable joint names of a URDF in document order, read with a plain text scan so that the
// check does not depend on the code under test.
std::vector<std::string> movable_joints_in_text(const std::string& text) {
  std::vector<std::string> names;
  for (std::size_t at = text.find("<joint"); at != std::string::npos;
       at = text.find("<joint", at + 1)) {
    const std::string tag = text.substr(at, text.find('>', at) - at);
    const auto attribute = [&tag](const std::string& key) {
      const std::size_t start = tag.find(key + "=\"");
      if (start == std::string::npos) return std::string();
      const std::size_t value = start + key.size() + 2;
      return tag.substr(value, tag.find('"', value) - value);
    };
    const std::string type = attribute("type");
    if (type == "revolute" || type == "continuous" || type == "prismatic") {
      names.push_back(attribute("name"));
    }
  }
  return names;
}

void PrintTo(const ModelCase& c, std::ostream* out) {
  *out << c.file;
}

class RobotModel : public ::testing::TestWithParam<ModelCase> {};

TEST_P(RobotModel, LoadsWithExpectedJoints) {
  const ModelCase& c = GetParam();
  const fs::path path = kModelsDir / c.file;
  if (!fs::exists(path)) GTEST_SKIP() << c.file << " is not there yet";
  const rdyn::Chain chain = rdyn::load_chain(path);
  const std::vector<std::string> expected =
      c.joints.empty() ? movable_joints_in_text(read_text(path)) : c.joints;
  if (c.dof >= 0) {
    EXPECT_EQ(chain.dof(), c.dof);
  }
  EXPECT_EQ(joint_names(chain), expected);
  EXPECT_EQ(chain.bodies.size(), chain.joints.size());
  EXPECT_EQ(chain.source, path.string());
}

const std::vector<ModelCase> kModelCases = {
    {"fanuc_m710ic70.urdf", 6, {"joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6"}},
    {"planar_2r.urdf", 2, {}},
    {"fixed_chain.urdf", -1, {}},
    {"prismatic_rpy.urdf", -1, {}},
    {"arm_7dof.urdf", 7, {}},
};

INSTANTIATE_TEST_SUITE_P(Models, RobotModel, ::testing::ValuesIn(kModelCases),
                         [](const ::testing::TestParamInfo<ModelCase>& info) {
                           return fs::path(info.param.file).stem().string();
                         });

}  // namespace
