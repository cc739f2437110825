// urdf2dyn as a user runs it: reproducible bytes, --check, exit codes, and nothing written on
// bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "rdyn/generator.hpp"
#include "rdyn/io.hpp"
#include "rdyn/urdf_chain.hpp"

#include "../common/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;

const std::string kTool = std::string(FOPID_BIN_DIR) + "/urdf2dyn";
const std::string kFanuc = std::string(FOPID_MODELS_DIR) + "/fanuc_m710ic70.urdf";
const std::string kCheckedIn =
    std::string(FOPID_SOURCE_DIR) + "/generated/fanuc_m710ic70/fanuc_m710ic70.hpp";

struct Result {
  int exit_code = -1;
  std::string output;  // stdout + stderr
};

std::string quote(const std::string& s) {
  return "'" + s + "'";
}

Result run(const std::string& arguments) {
  const fs::path log = fs::temp_directory_path() / ("urdf2dyn_test_" + std::to_string(::getpid()));
  const std::string command = kTool + " " + arguments + " > " + quote(log.string()) + " 2>&1";
  const int status = std::system(command.c_str());
  Result r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = rdyn::read_file(log);
  fs::remove(log);
  return r;
}

// An output folder that does not exist yet (urdf2dyn creates it; some tests check that it
// did not), inside a fresh folder removed afterwards.
class TempDir {
 public:
  const fs::path& path() const { return path_; }

 private:
  fopid_test::TempDir parent_{"urdf2dyn"};
  fs::path path_ = parent_.path() / "out";
};

TEST(Urdf2dyn, RegeneratesTheCheckedInHeaderByteForByte) {
  TempDir dir;
  const Result r = run(quote(kFanuc) + " --out " + quote(dir.path().string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(rdyn::read_file(dir.path() / "fanuc_m710ic70.hpp"), rdyn::read_file(kCheckedIn));
}

TEST(Urdf2dyn, IsDeterministic) {
  TempDir a, b;
  ASSERT_EQ(run(quote(kFanuc) + " --out " + quote(a.path().string()) + " --name x").exit_code, 0);
  ASSERT_EQ(run(quote(kFanuc) + " --out " + quote(b.path().string()) + " --name x").exit_code, 0);
  EXPECT_EQ(rdyn::read_file(a.path() / "x.hpp"), rdyn::read_file(b.path() / "x.hpp"));
}

// --max-piece-ops (documented in --help) cuts large functions into pieces; the regenerate
// command in the header says so, and the default leaves the Fanuc header in one piece each.
TEST(Urdf2dyn, MaxPieceOpsSplitsFunctionsAndIsRecordedInTheHeader) {
  const Result help = run("--help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("--max-piece-ops"), std::string::npos) << help.output;
  EXPECT_EQ(rdyn::read_file(kCheckedIn).find("_part0"), std::string::npos);  // no pieces
  TempDir dir;
  const std::string out = " --out " + quote(dir.path().string());
  ASSERT_EQ(run(quote(kFanuc) + out + " --max-piece-ops 1000").exit_code, 0);
  const std::string split = rdyn::read_file(dir.path() / "fanuc_m710ic70.hpp");
  EXPECT_NE(split.find("--name fanuc_m710ic70 --max-piece-ops 1000\n"), std::string::npos);
  EXPECT_NE(split.find("namespace detail {"), std::string::npos);
  EXPECT_NE(split.find("[[gnu::noinline]] void coriolis_matrix_part1("), std::string::npos);
  EXPECT_EQ(split.find("coriolis_matrix_part2"), std::string::npos);  // 1 304 ops: 2 pieces
  EXPECT_EQ(run(quote(kFanuc) + out + " --max-piece-ops 1000 --check").exit_code, 0);
  EXPECT_EQ(run(quote(kFanuc) + out + " --check").exit_code, 1);  // default: not split
  EXPECT_EQ(run(quote(kFanuc) + out + " --max-piece-ops many").exit_code, 2);
}

// Every function is traced in the URDF's body frames and in joint-aligned ones (model.hpp), in
// each of its formulations (M, the forward dynamics and the fused call: composed or stepwise
// joint poses; C: local composites or common frame, coriolis_lean.hpp), and the variant of
// fewest operations is emitted, the first of equals, with the others' counts in the header.
// Which one wins depends on the chain: the Fanuc's URDF frames are already axis-aligned, and its
// M wins in aligned ones only since the composite inertias turn by the double angle (218
// operations against 244); the general chain's rotated frames favour aligned frames and
// stepwise poses throughout.
TEST(Generator, KeepsTheVariantOfFewestOperations) {
  struct Expected {
    std::string urdf, function, form, frames;
  };
  const std::string models = std::string(FOPID_MODELS_DIR) + "/";
  const std::string general = std::string(FOPID_TEST_DATA_DIR) + "/good_urdf/general_7dof.urdf";
  const std::vector<Expected> expected = {
      {models + "fanuc_m710ic70.urdf", "mass_matrix", "stepwise-pose", "joint-aligned"},
      {models + "fanuc_m710ic70.urdf", "coriolis_matrix", "local-composite", "joint-aligned"},
      {models + "prismatic_rpy.urdf", "coriolis_matrix", "common-frame", "joint-aligned"},
      {general, "mass_matrix", "stepwise-pose", "joint-aligned"},
      {general, "coriolis_matrix", "common-frame", "joint-aligned"},
      {general, "gravity", "", "joint-aligned"}};
  const std::map<std::string, std::size_t> formulations = {{"mass_matrix", 2},
                                                           {"coriolis_matrix", 2},
                                                           {"forward_dynamics", 2},
                                                           {"mass_matrix_and_bias", 2}};
  std::map<std::string, rdyn::GeneratedHeader> headers;
  for (const Expected& e : expected) {
    if (headers.count(e.urdf) > 0) continue;
    rdyn::GeneratorOptions options;
    options.name = "robot";
    headers[e.urdf] = rdyn::generate_header(rdyn::load_chain(e.urdf), options);
  }
  for (const auto& [urdf, header] : headers) {
    SCOPED_TRACE(urdf);
    for (const rdyn::FunctionStats& f : header.functions) {
      SCOPED_TRACE(f.name);
      const std::size_t forms = formulations.count(f.name) > 0 ? formulations.at(f.name) : 1;
      EXPECT_EQ(f.other_forms.size(), 2 * forms - 1);
      EXPECT_EQ(f.form.empty(), forms == 1);
      EXPECT_TRUE(f.frames == "URDF" || f.frames == "joint-aligned") << f.frames;
      for (const auto& [label, total] : f.other_forms) EXPECT_GE(total, f.total()) << label;
      const std::string line = "// " + f.name + ": " +
                               (f.form.empty() ? "" : f.form + " formulation, ") + f.frames +
                               " frames; not:";
      EXPECT_NE(header.text.find(line), std::string::npos) << line;
    }
  }
  for (const Expected& e : expected) {
    SCOPED_TRACE(e.urdf + " " + e.function);
    const std::vector<rdyn::FunctionStats>& functions = headers.at(e.urdf).functions;
    const auto f = std::find_if(functions.begin(), functions.end(),
                                [&](const rdyn::FunctionStats& s) { return s.name == e.function; });
    ASSERT_NE(f, functions.end());
    EXPECT_EQ(f->form, e.form);
    EXPECT_EQ(f->frames, e.frames);
  }
}

// mass_matrix for double carries the bodies' forces on vector lanes where the lane estimate
// (straight-line operations + vector operations + lane insertions) is below the scalar
// variant's count: the general chain (rotated frames, every carry a dense step), not the Fanuc
// (quarter turns, whose scalar carries mostly fold away). kAlways and kNever override it, and
// the CLI's --mass-matrix-lanes reaches the option and the regenerate command.
TEST(Generator, CarriesForcesOnVectorLanesWhereThatTakesFewerOperations) {
  const std::string general = std::string(FOPID_TEST_DATA_DIR) + "/good_urdf/general_7dof.urdf";
  using Lanes = rdyn::GeneratorOptions::MassMatrixLanes;
  const auto mass_matrix_of = [](const std::string& urdf, Lanes rule) {
    rdyn::GeneratorOptions options;
    options.mass_matrix_lanes = rule;
    rdyn::GeneratedHeader header = rdyn::generate_header(rdyn::load_chain(urdf), options);
    const rdyn::FunctionStats stats = header.functions.front();
    EXPECT_EQ(stats.name, "mass_matrix");
    return std::pair{stats, header.text};
  };
  const auto [general_stats, general_text] = mass_matrix_of(general, Lanes::kWhenFewer);
  EXPECT_EQ(general_stats.lanes, 8);
  EXPECT_EQ(general_stats.lanes_frames, "joint-aligned");
  const long estimate = general_stats.lanes_graph_operations +
                        general_stats.lanes_vector_operations + general_stats.lanes_insertions;
  EXPECT_LT(estimate, general_stats.total());
  EXPECT_GT(general_stats.lanes_vector_operations, 0);
  EXPECT_EQ(general_stats.lanes_insertions, 30);  // 5 of each of the 6 forces (f_z = 0)
  EXPECT_NE(general_text.find("// mass_matrix for double with GCC or Clang: each body's force"),
            std::string::npos);
  EXPECT_NE(general_text.find("    if constexpr (std::is_same_v<T, double>) {\n"
                              "      // Body i's force F_i"),
            std::string::npos);
  EXPECT_EQ(general_text.find("body_force", general_text.find("struct coriolis_matrix_body")),
            std::string::npos);  // only mass_matrix

  const auto [never_stats, never_text] = mass_matrix_of(general, Lanes::kNever);
  EXPECT_EQ(never_stats.lanes, 0);
  EXPECT_EQ(never_stats.total(), general_stats.total());  // the scalar body is the same
  EXPECT_EQ(never_text.find("body_force"), std::string::npos);

  const std::string fanuc = std::string(FOPID_MODELS_DIR) + "/fanuc_m710ic70.urdf";
  const auto [fanuc_stats, fanuc_text] = mass_matrix_of(fanuc, Lanes::kWhenFewer);
  EXPECT_EQ(fanuc_stats.lanes, 0);
  EXPECT_EQ(fanuc_text.find("body_force"), std::string::npos);
  const auto [forced_stats, forced_text] = mass_matrix_of(fanuc, Lanes::kAlways);
  EXPECT_EQ(forced_stats.lanes, 8);  // 5 forces
  EXPECT_GE(forced_stats.lanes_graph_operations + forced_stats.lanes_vector_operations +
                forced_stats.lanes_insertions,
            forced_stats.total());
  EXPECT_NE(forced_text.find("body_force"), std::string::npos);

  TempDir dir;
  const std::string out = " --out " + quote(dir.path().string());
  EXPECT_EQ(run(quote(kFanuc) + out + " --mass-matrix-lanes sometimes").exit_code, 2);
  ASSERT_EQ(run(quote(kFanuc) + out + " --mass-matrix-lanes always").exit_code, 0);
  const std::string written = rdyn::read_file(dir.path() / "fanuc_m710ic70.hpp");
  EXPECT_NE(written.find("--name fanuc_m710ic70 --mass-matrix-lanes always\n"), std::string::npos);
  EXPECT_NE(written.find("body_force"), std::string::npos);
  EXPECT_EQ(run(quote(kFanuc) + out + " --mass-matrix-lanes always --check").exit_code, 0);
  EXPECT_EQ(run(quote(kFanuc) + out + " --check").exit_code, 1);
}

TEST(Urdf2dyn, CheckDetectsStaleAndMissingHeaders) {
  TempDir dir;
  const std::string out = " --out " + quote(dir.path().string());
  EXPECT_EQ(run(quote(kFanuc) + out + " --check").exit_code, 1);  // missing
  EXPECT_FALSE(fs::exists(dir.path()));                           // --check writes nothing
  ASSERT_EQ(run(quote(kFanuc) + out).exit_code, 0);
  EXPECT_EQ(run(quote(kFanuc) + out + " --check").exit_code, 0);
  {
    std::ofstream f(dir.path() / "fanuc_m710ic70.hpp", std::ios::app);
    f << "// edited\n";
  }
  const Result stale = run(quote(kFanuc) + out + " --check");
  EXPECT_EQ(stale.exit_code, 1);
  EXPECT_NE(stale.output.find("stale"), std::string::npos) << stale.output;
}

TEST(Urdf2dyn, BadUsageExitsTwoAndWritesNothing) {
  TempDir dir;
  const std::string out = " --out " + quote(dir.path().string());
  EXPECT_EQ(run(quote(kFanuc) + out + " --name 'bad name'").exit_code, 2);
  EXPECT_EQ(run(quote(kFanuc) + out + " --name class").exit_code, 2);
  EXPECT_EQ(run(quote(kFanuc) + out + " --gravity 1,2").exit_code, 2);
  EXPECT_EQ(run(quote(kFanuc) + out + " --gravity 0,0,nan").exit_code, 2);
  EXPECT_EQ(run(quote(kFanuc)).exit_code, 2);  // --out missing
  EXPECT_EQ(run(quote(kFanuc) + out + " --tip no_such_link").exit_code, 2);
  EXPECT_FALSE(fs::exists(dir.path()));
}

const fs::path kGood = fs::path(FOPID_TEST_DATA_DIR) / "good_urdf";

// --lock and --allow-nonphysical-inertia reach the front end, are recorded in the header's
// regenerate command, and bad values are refused in the command's own words.
TEST(Urdf2dyn, LockLocksJointsOnAndOffTheChain) {
  TempDir dir;
  const std::string out = " --out " + quote(dir.path().string());
  const std::string gripper = quote((kGood / "gripper.urdf").string());
  // Without --tip: two candidate tips, and the message says which option to use.
  const Result ambiguous = run(gripper + out);
  EXPECT_EQ(ambiguous.exit_code, 2);
  EXPECT_NE(ambiguous.output.find("pass the tip link to use with --tip"), std::string::npos)
      << ambiguous.output;
  EXPECT_EQ(ambiguous.output.find("ChainOptions"), std::string::npos) << ambiguous.output;

  const Result fingers = run(gripper + out + " --tip hand --lock finger_left_joint=0.02");
  ASSERT_EQ(fingers.exit_code, 0) << fingers.output;
  EXPECT_NE(fingers.output.find("(2 DoF,"), std::string::npos) << fingers.output;
  EXPECT_NE(fingers.output.find("note: joint 'finger_right_joint'"), std::string::npos)
      << fingers.output;
  const std::string header = rdyn::read_file(dir.path() / "gripper.hpp");
  EXPECT_NE(header.find("--tip hand --lock finger_left_joint"), std::string::npos);
  EXPECT_EQ(run(gripper + out + " --tip hand --lock finger_left_joint=0.02 --check").exit_code, 0);
  EXPECT_EQ(run(gripper + out + " --tip hand --check").exit_code, 1);  // another model

  // On the chain, twice: one DoF left.
  const Result reduced =
      run(gripper + out + " --name reduced --tip hand --lock j2=0.5 --lock finger_left_joint=0");
  ASSERT_EQ(reduced.exit_code, 0) << reduced.output;
  EXPECT_NE(reduced.output.find("(1 DoF,"), std::string::npos) << reduced.output;
}

TEST(Urdf2dyn, BadLocksAreRefusedNamingTheJoint) {
  TempDir dir;
  const std::string out = " --out " + quote(dir.path().string());
  const std::string gripper = quote((kGood / "gripper.urdf").string()) + " --tip hand";
  const std::map<std::string, std::string> cases = {
      {" --lock finger_left_joint", "--lock 'finger_left_joint': expected NAME=VALUE"},
      {" --lock j2=fast", "--lock 'j2=fast': the value 'fast' is not a finite decimal number"},
      {" --lock j2=1e-400",
       "--lock 'j2=1e-400': the value '1e-400' is beyond the range of a "
       "double"},
      {" --lock j2=1 --lock j2=2", "--lock 'j2=2': joint 'j2' is locked twice"},
      {" --lock no_such_joint=0", "joint 'no_such_joint': --lock names no joint of this URDF"},
      {" --lock j2=3", "joint 'j2': --lock value 3 is outside the joint's limits -2 .. 2"},
  };
  for (const auto& [arguments, message] : cases) {
    const Result r = run(gripper + out + arguments);
    EXPECT_EQ(r.exit_code, 2) << arguments << ": " << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << arguments << ": " << r.output;
  }
  EXPECT_FALSE(fs::exists(dir.path()));
}

TEST(Urdf2dyn, AllowNonphysicalInertiaTurnsTheRefusalIntoAWarning) {
  TempDir dir;
  const std::string out = " --out " + quote(dir.path().string());
  const std::string urdf =
      quote((fs::path(FOPID_TEST_DATA_DIR) / "bad_urdf" / "triangle_inequality.urdf").string());
  const Result refused = run(urdf + out);
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.output.find("pass --allow-nonphysical-inertia"), std::string::npos)
      << refused.output;
  const Result allowed = run(urdf + out + " --allow-nonphysical-inertia");
  ASSERT_EQ(allowed.exit_code, 0) << allowed.output;
  EXPECT_NE(allowed.output.find("warning: link 'l1': inertia violates the triangle inequality"),
            std::string::npos)
      << allowed.output;
  EXPECT_NE(
      rdyn::read_file(dir.path() / "triangle_inequality.hpp").find("--allow-nonphysical-inertia"),
      std::string::npos);
}

// urdfdom's complaints about an accepted file are printed, each once.
TEST(Urdf2dyn, UrdfdomWarningsArePrintedOnce) {
  TempDir dir;
  const Result r = run(quote((kGood / "urdfdom_warning.urdf").string()) + " --out " +
                       quote(dir.path().string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string warning = "warning: urdfdom: Mesh scale was specified";
  const std::size_t first = r.output.find(warning);
  ASSERT_NE(first, std::string::npos) << r.output;
  EXPECT_EQ(r.output.find(warning, first + 1), std::string::npos) << r.output;
}

// Every file of the bad-input corpus: exit code 2, a message naming the file, nothing written.
// Files that are valid URDF and only bad for a chosen root/tip get those options.
TEST(Urdf2dyn, RefusesEveryBadUrdfOfTheCorpus) {
  const std::map<std::string, std::string> options = {
      {"wrong_root_tip.urdf", " --root l2 --tip l1"}};
  const fs::path corpus = fs::path(FOPID_TEST_DATA_DIR) / "bad_urdf";
  ASSERT_TRUE(fs::is_directory(corpus));
  int count = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(corpus)) {
    if (entry.path().extension() != ".urdf") continue;
    TempDir dir;
    const std::string name = entry.path().filename().string();
    const std::string extra = options.count(name) ? options.at(name) : "";
    const Result r =
        run(quote(entry.path().string()) + " --out " + quote(dir.path().string()) + extra);
    EXPECT_EQ(r.exit_code, 2) << entry.path().filename() << ": " << r.output;
    EXPECT_NE(r.output.find(entry.path().filename().string()), std::string::npos)
        << entry.path().filename() << ": " << r.output;
    EXPECT_FALSE(fs::exists(dir.path())) << entry.path().filename();
    ++count;
  }
  EXPECT_GE(count, 15);
}

}  // namespace
