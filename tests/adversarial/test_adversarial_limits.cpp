// Large inputs through the real urdf2dyn, made here in a temporary folder (never committed): a
// 100-joint serial chain (500 joints: disabled, see below), ~50 MB files (a huge comment, huge
// whitespace), 100 000 fixed links branching off a short chain, a fixed chain 100 000 links
// deep, a file just over kMaxUrdfBytes and a chain just over kMaxChainDof. Each run has a time
// limit; it must either complete or refuse with a message naming the limit, never be killed by
// a signal and never hang. Time and peak memory are printed (figures in docs/robustness.md).
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "adversarial_support.hpp"
#include "rdyn/generator.hpp"
#include "rdyn/urdf_chain.hpp"

namespace {

namespace fs = std::filesystem;
using adversarial::Outcome;
using adversarial::shell_quote;

// Every folder of this suite is tagged adv_limits.
struct TempDir : adversarial::TempDir {
  TempDir() : adversarial::TempDir("adv_limits") {}
};

const std::string kTool = std::string(FOPID_BIN_DIR) + "/urdf2dyn";
constexpr int kTimeoutSeconds = 120;
constexpr int kExitTimedOut = 124;  // timeout(1)

const char* const kInertial =
    "<inertial><origin xyz=\"0.05 0 0.25\"/><mass value=\"1\"/><inertia ixx=\"0.02\" ixy=\"0\" "
    "ixz=\"0\" iyy=\"0.02\" iyz=\"0\" izz=\"0.01\"/></inertial>";

// Joint k (1-based) of a serial chain l(k-1) -> lk; axes alternate z, y.
void write_revolute(std::ofstream& out, int k) {
  out << "  <joint name=\"j" << k << "\" type=\"revolute\"><parent link=\"l" << k - 1
      << "\"/><child link=\"l" << k << "\"/><origin xyz=\"0 0 0.1\"/><axis xyz=\""
      << (k % 2 ? "0 0 1" : "0 1 0")
      << "\"/><limit lower=\"-2\" upper=\"2\" effort=\"10\" velocity=\"1\"/></joint>\n"
      << "  <link name=\"l" << k << "\">" << kInertial << "</link>\n";
}

void write_chain(const fs::path& path, int dof) {
  std::ofstream out(path);
  out << "<?xml version=\"1.0\"?>\n<robot name=\"chain\">\n  <link name=\"l0\"/>\n";
  for (int k = 1; k <= dof; ++k) write_revolute(out, k);
  out << "</robot>\n";
}

// A 2-joint chain followed by `filler` bytes of comment or whitespace.
void write_padded(const fs::path& path, std::uintmax_t filler, bool comment) {
  std::ofstream out(path);
  out << "<?xml version=\"1.0\"?>\n<robot name=\"padded\">\n  <link name=\"l0\"/>\n";
  write_revolute(out, 1);
  write_revolute(out, 2);
  const std::string line = std::string(1023, comment ? 'x' : ' ') + "\n";
  if (comment) out << "<!--";
  for (std::uintmax_t n = 0; n < filler; n += line.size()) out << line;
  if (comment) out << "-->";
  out << "</robot>\n";
}

// A 2-joint chain with `links` fixed links, alternately on the fixed root (ignored) and on the
// first moving body (lumped into it).
void write_branches(const fs::path& path, int links) {
  std::ofstream out(path);
  out << "<?xml version=\"1.0\"?>\n<robot name=\"branches\">\n  <link name=\"l0\"/>\n";
  write_revolute(out, 1);
  write_revolute(out, 2);
  for (int i = 0; i < links; ++i) {
    out << "  <joint name=\"f" << i << "\" type=\"fixed\"><parent link=\"l" << (i % 2)
        << "\"/><child link=\"x" << i << "\"/><origin xyz=\"0.001 0 0\"/></joint>\n"
        << "  <link name=\"x" << i
        << "\"><inertial><mass value=\"0.001\"/><inertia "
           "ixx=\"1e-6\" ixy=\"0\" ixz=\"0\" iyy=\"1e-6\" iyz=\"0\" izz=\"1e-6\"/></inertial>"
           "</link>\n";
  }
  out << "</robot>\n";
}

// One joint, then `depth` fixed links in series (the tip is the deepest); optionally a second,
// unconnected root link, which urdfdom refuses after building its tree.
void write_deep(const fs::path& path, int depth, bool second_root) {
  std::ofstream out(path);
  out << "<robot name=\"deep\"><link name=\"a0000000\"/><joint name=\"j\" type=\"continuous\">"
         "<parent link=\"a0000000\"/><child link=\"a0000001\"/><axis xyz=\"0 1 0\"/></joint>"
         "<link name=\"a0000001\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" "
         "ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\n";
  char name[16];
  char parent[16];
  for (int i = 2; i <= depth; ++i) {
    std::snprintf(name, sizeof name, "a%07d", i);
    std::snprintf(parent, sizeof parent, "a%07d", i - 1);
    out << "<joint name=\"f" << i << "\" type=\"fixed\"><parent link=\"" << parent
        << "\"/><child link=\"" << name << "\"/></joint><link name=\"" << name << "\"/>\n";
  }
  if (second_root) out << "<link name=\"orphan\"/>";
  out << "</robot>\n";
}

struct ToolRun {
  Outcome outcome;
  std::uintmax_t input_bytes = 0;
  std::uintmax_t header_bytes = 0;
};

// urdf2dyn under timeout(1) and an 8 MiB stack (the usual default, so that results do not
// depend on the caller's ulimit); the output folder is removed afterwards.
ToolRun run_tool(const TempDir& dir, const fs::path& urdf) {
  const fs::path out = dir.path() / "out";
  ToolRun r;
  r.input_bytes = fs::file_size(urdf);
  r.outcome = adversarial::run_shell(
      "ulimit -s 8192; timeout " + std::to_string(kTimeoutSeconds) + "s " + shell_quote(kTool) +
          " " + shell_quote(urdf.string()) + " --out " + shell_quote(out.string()) + " --name big",
      dir.path() / "log");
  std::error_code ec;
  if (fs::exists(out / "big.hpp")) r.header_bytes = fs::file_size(out / "big.hpp", ec);
  fs::remove_all(out, ec);
  const std::string figures =
      urdf.filename().string() + ": " + std::to_string(r.input_bytes) + " bytes in, " +
      std::to_string(r.outcome.seconds) + " s, peak RSS " + std::to_string(r.outcome.peak_rss_kib) +
      " KiB, header " + std::to_string(r.header_bytes) + " bytes, exit " +
      (r.outcome.exited ? "code " : "signal ") + std::to_string(r.outcome.code);
  std::cout << "[figures] " << figures << "\n";
  ::testing::Test::RecordProperty("figures", figures);
  return r;
}

std::string describe(const Outcome& o) {
  return (o.exited ? "exit code " : "killed by signal ") + std::to_string(o.code) + ": " +
         o.output.substr(0, 2000);
}

// Completed (exit 0 and a header) or refused (exit 2) with a message containing `limit_word`.
void expect_completed_or_refused(const ToolRun& r, const std::string& limit_word) {
  ASSERT_TRUE(r.outcome.exited) << describe(r.outcome);
  ASSERT_NE(r.outcome.code, kExitTimedOut) << "did not finish in " << kTimeoutSeconds << " s";
  if (r.outcome.code == 0) {
    EXPECT_GT(r.header_bytes, 0u);
  } else {
    EXPECT_EQ(r.outcome.code, 2) << describe(r.outcome);
    EXPECT_NE(r.outcome.output.find(limit_word), std::string::npos) << r.outcome.output;
  }
}

// A 100-joint spatial chain (axes alternate z, y) completes in seconds.
TEST(Limits, SerialChainOf100Joints) {
  TempDir dir;
  write_chain(dir.path() / "chain100.urdf", 100);
  const ToolRun r = run_tool(dir, dir.path() / "chain100.urdf");
  expect_completed_or_refused(r, std::to_string(rdyn::kMaxChainDof));
}

// 500 joints load (under kMaxChainDof) but exceed what the generator takes (kMaxGeneratedDof):
// refused at once with the limit named, instead of minutes and gigabytes (docs/robustness.md).
TEST(Limits, SerialChainOf500JointsIsRefusedByTheGenerator) {
  TempDir dir;
  write_chain(dir.path() / "chain500.urdf", 500);
  const ToolRun r = run_tool(dir, dir.path() / "chain500.urdf");
  ASSERT_TRUE(r.outcome.exited) << describe(r.outcome);
  EXPECT_EQ(r.outcome.code, 2) << describe(r.outcome);
  EXPECT_NE(r.outcome.output.find("at most " + std::to_string(rdyn::kMaxGeneratedDof)),
            std::string::npos)
      << r.outcome.output;
  EXPECT_LT(r.outcome.seconds, 10.0);
}

TEST(Limits, ChainJustOverTheDofLimitIsRefused) {
  TempDir dir;
  write_chain(dir.path() / "chain_over.urdf", rdyn::kMaxChainDof + 1);
  const ToolRun r = run_tool(dir, dir.path() / "chain_over.urdf");
  ASSERT_TRUE(r.outcome.exited) << describe(r.outcome);
  EXPECT_EQ(r.outcome.code, 2) << describe(r.outcome);
  EXPECT_NE(r.outcome.output.find("more than the " + std::to_string(rdyn::kMaxChainDof)),
            std::string::npos)
      << r.outcome.output;
}

TEST(Limits, FiftyMegabyteComment) {
  TempDir dir;
  write_padded(dir.path() / "comment50mb.urdf", 50'000'000, true);
  expect_completed_or_refused(run_tool(dir, dir.path() / "comment50mb.urdf"), "limit");
}

TEST(Limits, FiftyMegabytesOfWhitespace) {
  TempDir dir;
  write_padded(dir.path() / "space50mb.urdf", 50'000'000, false);
  expect_completed_or_refused(run_tool(dir, dir.path() / "space50mb.urdf"), "limit");
}

TEST(Limits, FileOverTheSizeLimitIsRefusedBeforeParsing) {
  TempDir dir;
  write_padded(dir.path() / "over.urdf", rdyn::kMaxUrdfBytes + 1024, true);
  const ToolRun r = run_tool(dir, dir.path() / "over.urdf");
  ASSERT_TRUE(r.outcome.exited) << describe(r.outcome);
  EXPECT_EQ(r.outcome.code, 2) << describe(r.outcome);
  EXPECT_NE(r.outcome.output.find("larger than the limit of " +
                                  std::to_string(rdyn::kMaxUrdfBytes) + " bytes"),
            std::string::npos)
      << r.outcome.output;
  EXPECT_LT(r.outcome.seconds, 5.0);  // refused from the file size, without reading it
}

TEST(Limits, HundredThousandFixedLinks) {
  TempDir dir;
  write_branches(dir.path() / "links100k.urdf", 100'000);
  expect_completed_or_refused(run_tool(dir, dir.path() / "links100k.urdf"), "limit");
}

// The front end's own walks are iterative: a fixed chain 100 000 links deep is fine.
TEST(Limits, FixedChainHundredThousandLinksDeep) {
  TempDir dir;
  write_deep(dir.path() / "deep.urdf", 100'000, false);
  expect_completed_or_refused(run_tool(dir, dir.path() / "deep.urdf"), "limit");
}

// Finding (docs/robustness.md): urdfdom frees a refused model by recursive shared_ptr
// destruction along child_links, which overflows the stack for a chain ~130 000 links deep;
// this 65 MB file is under kMaxUrdfBytes. Enable once the front end bounds the link count or
// depth before calling urdfdom.
TEST(Limits, DeepChainRefusedByUrdfdomDoesNotCrash) {
  TempDir dir;
  write_deep(dir.path() / "deep_two_roots.urdf", 560'000, true);
  expect_completed_or_refused(run_tool(dir, dir.path() / "deep_two_roots.urdf"), "limit");
}

}  // namespace
