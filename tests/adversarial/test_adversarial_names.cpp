// Hostile names and extreme numbers through the real urdf2dyn, and the emitted header through the
// real compiler. Each accepted URDF (tests/data/adversarial_urdf, plus 10 000-character names
// made here) must give a header that
//   - compiles with -Wall -Wextra -Werror and runs every function for double,
//   - has, outside comments and the kJointNames line, exactly the code of its "plain twin" (the
//     same URDF with every name replaced by n0, n1, ...): names change no code,
//   - contains no comment terminator, trigraph, line splice, CR, stray directive, and no raw
//     hostile name; its non-ASCII bytes are only the generator's own (those of a plain model),
//   - gives back, from the compiled kJointNames, the URDF's joint names byte for byte, and from
//     the limit and friction arrays the URDF's numbers bit for bit.
// Refused URDFs must be refused cleanly: exit code 2, a message naming the file, nothing written.
// Results are summarised in docs/robustness.md.
#include <gtest/gtest.h>
#include <tinyxml2.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "adversarial_support.hpp"
#include "generator_directives.hpp"
#include "rdyn/urdf_chain.hpp"

namespace {

namespace fs = std::filesystem;
using adversarial::Outcome;
using adversarial::shell_quote;
using adversarial::slurp;
using adversarial::spit;
using adversarial::TempDir;

const std::string kTool = std::string(FOPID_BIN_DIR) + "/urdf2dyn";
const fs::path kData = fs::path(FOPID_TEST_DATA_DIR) / "adversarial_urdf";
const std::string kCompile = "g++ -std=c++20 -Wall -Wextra -Werror";

Outcome run_tool(const fs::path& urdf, const fs::path& out, const std::string& extra,
                 const fs::path& log) {
  return adversarial::run_shell("timeout 120s " + shell_quote(kTool) + " " +
                                    shell_quote(urdf.string()) + " --out " +
                                    shell_quote(out.string()) + " " + extra,
                                log);
}

std::string describe(const Outcome& r) {
  return (r.exited ? "exit code " : "killed by signal ") + std::to_string(r.code) + ": " +
         r.output.substr(0, 2000);
}

// ---------------------------------------------------------------------------------------------
// What the URDF says, read independently of the front end (tinyxml2, not urdfdom's tinyxml).

struct MovableJoint {
  std::string name;
  std::vector<std::string> numbers;  // lower, upper, effort, velocity, damping, friction (text)
};

struct UrdfNames {
  std::vector<std::string> all;       // robot, links and joints
  std::vector<MovableJoint> movable;  // in file order (the committed files list them root to tip)
};

std::string attribute(const tinyxml2::XMLElement* e, const char* child, const char* name,
                      const char* fallback) {
  const tinyxml2::XMLElement* c = e->FirstChildElement(child);
  const char* v = c != nullptr ? c->Attribute(name) : nullptr;
  return v != nullptr ? v : fallback;
}

UrdfNames read_names(const fs::path& urdf) {
  tinyxml2::XMLDocument doc;
  EXPECT_EQ(doc.LoadFile(urdf.string().c_str()), tinyxml2::XML_SUCCESS) << urdf;
  UrdfNames out;
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) return out;
  out.all.push_back(robot->Attribute("name") ? robot->Attribute("name") : "");
  for (const tinyxml2::XMLElement* e = robot->FirstChildElement(); e != nullptr;
       e = e->NextSiblingElement()) {
    const char* name = e->Attribute("name");
    if (name == nullptr) continue;
    out.all.push_back(name);
    const std::string type = e->Attribute("type") ? e->Attribute("type") : "";
    if (std::string(e->Name()) == "joint" && type != "fixed") {
      out.movable.push_back(
          {name,
           {attribute(e, "limit", "lower", "0"), attribute(e, "limit", "upper", "0"),
            attribute(e, "limit", "effort", "0"), attribute(e, "limit", "velocity", "0"),
            attribute(e, "dynamics", "damping", "0"), attribute(e, "dynamics", "friction", "0")}});
    }
  }
  return out;
}

// The same URDF with every robot, link and joint name replaced by a plain one.
void write_plain_twin(const fs::path& urdf, const fs::path& twin) {
  tinyxml2::XMLDocument doc;
  ASSERT_EQ(doc.LoadFile(urdf.string().c_str()), tinyxml2::XML_SUCCESS);
  tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  ASSERT_NE(robot, nullptr);
  robot->SetAttribute("name", "plain");
  std::map<std::string, std::string> links, joints;
  for (tinyxml2::XMLElement* e = robot->FirstChildElement(); e != nullptr;
       e = e->NextSiblingElement()) {
    const char* name = e->Attribute("name");
    if (name == nullptr) continue;
    auto& map = std::string(e->Name()) == "link" ? links : joints;
    if (map.count(name) == 0) {
      // Built by appending: GCC 12 gives a false -Wrestrict for "literal" + std::string.
      std::string fresh(&map == &links ? "l" : "j");
      fresh.append(std::to_string(map.size()));
      map[name] = fresh;
    }
    e->SetAttribute("name", map[name].c_str());
  }
  for (tinyxml2::XMLElement* e = robot->FirstChildElement("joint"); e != nullptr;
       e = e->NextSiblingElement("joint")) {
    for (const char* role : {"parent", "child"}) {
      tinyxml2::XMLElement* r = e->FirstChildElement(role);
      if (r != nullptr && r->Attribute("link")) {
        r->SetAttribute("link", links.at(r->Attribute("link")).c_str());
      }
    }
  }
  ASSERT_EQ(doc.SaveFile(twin.string().c_str()), tinyxml2::XML_SUCCESS);
}

// ---------------------------------------------------------------------------------------------
// Header checks

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

bool is_comment_line(const std::string& line) {
  return line.rfind("//", 0) == 0;
}

bool is_names_line(const std::string& line) {
  return line.rfind("inline constexpr const char* kJointNames[kDof] = ", 0) == 0;
}

// Code lines: everything but comments and the names line, where names are allowed (escaped).
std::vector<std::string> code_lines(const std::string& header) {
  std::vector<std::string> out;
  for (const std::string& line : lines_of(header)) {
    if (!is_comment_line(line) && !is_names_line(line)) out.push_back(line);
  }
  return out;
}

// The names line is {"...", "..."} where literals hold only [A-Za-z0-9_ .-] and \ooo escapes.
bool names_line_is_escaped(const std::string& line) {
  const std::string prefix = "inline constexpr const char* kJointNames[kDof] = {";
  if (line.rfind(prefix, 0) != 0) return false;
  std::size_t i = prefix.size();
  const auto plain = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == ' ' || c == '.' || c == '-';
  };
  const auto octal = [](char c) { return c >= '0' && c <= '7'; };
  for (bool first = true;; first = false) {
    if (line.compare(i, 2, "};") == 0 && i + 2 == line.size()) return true;
    if (!first) {
      if (line.compare(i, 2, ", ") != 0) return false;
      i += 2;
    }
    if (i >= line.size() || line[i] != '"') return false;
    for (++i; i < line.size() && line[i] != '"'; ++i) {
      if (line[i] == '\\') {
        if (i + 3 >= line.size() || !octal(line[i + 1]) || !octal(line[i + 2]) ||
            !octal(line[i + 3])) {
          return false;
        }
        i += 3;
      } else if (!plain(line[i])) {
        return false;
      }
    }
    if (i >= line.size()) return false;
    ++i;
  }
}

// Maximal runs of bytes >= 0x80.
std::set<std::string> non_ascii_runs(const std::string& text) {
  std::set<std::string> out;
  std::string run;
  for (const char c : text) {
    if (static_cast<unsigned char>(c) >= 0x80) {
      run += c;
    } else if (!run.empty()) {
      out.insert(run);
      run.clear();
    }
  }
  if (!run.empty()) out.insert(run);
  return out;
}

bool is_hostile(const std::string& name) {
  for (const char c : name) {
    if (static_cast<unsigned char>(c) >= 0x80 || std::strchr("\"'\\\n\r\t#?%", c) != nullptr) {
      return true;
    }
  }
  return name.find("*/") != std::string::npos || name.find("/*") != std::string::npos;
}

// The generator's own non-ASCII text, from a header of a robot with plain names.
const std::set<std::string>& generator_non_ascii() {
  static const std::set<std::string> runs = [] {
    TempDir dir("adv_ref");
    const Outcome r = run_tool(fs::path(FOPID_MODELS_DIR) / "planar_2r.urdf", dir.path(),
                               "--name adv", dir.path() / "log");
    EXPECT_TRUE(r.exited && r.code == 0) << describe(r);
    return non_ascii_runs(slurp(dir.path() / "adv.hpp"));
  }();
  return runs;
}

void check_header_text(const std::string& header, const std::string& twin, const UrdfNames& names) {
  for (const char* forbidden : {"*/", "/*", "??", "\r", "#include <cstdlib>", "#define"}) {
    EXPECT_EQ(header.find(forbidden), std::string::npos) << "header contains '" << forbidden << "'";
  }
  for (const std::string& line : lines_of(header)) {
    EXPECT_TRUE(line.empty() || line.back() != '\\') << "line splice: " << line.substr(0, 200);
    if (!line.empty() && line[0] == '#') {
      EXPECT_TRUE(fopid::fuzz::generator_directive(line)) << line.substr(0, 200);
    }
    if (is_names_line(line)) {
      EXPECT_TRUE(names_line_is_escaped(line)) << line.substr(0, 400);
    }
    if (!is_comment_line(line)) {
      EXPECT_TRUE(non_ascii_runs(line).empty()) << "non-ASCII in code: " << line.substr(0, 200);
    }
  }
  for (const std::string& run : non_ascii_runs(header)) {
    EXPECT_EQ(generator_non_ascii().count(run), 1u)
        << "non-ASCII bytes not from the generator (" << run.size() << " bytes)";
  }
  // Outside the names line (whose literals are checked above and round-tripped below; their
  // octal escapes contain backslashes), no hostile name may appear raw.
  std::string outside_names;
  for (const std::string& line : lines_of(header)) {
    if (!is_names_line(line)) outside_names += line + "\n";
  }
  for (const std::string& name : names.all) {
    if (!is_hostile(name) || twin.find(name) != std::string::npos) continue;
    EXPECT_EQ(outside_names.find(name), std::string::npos)
        << "raw name in the header: '" << name.substr(0, 200) << "'";
  }
  EXPECT_EQ(code_lines(header), code_lines(twin)) << "names changed the generated code";
}

// ---------------------------------------------------------------------------------------------
// Compiling and running the header

// Calls every function for double and prints the names (hex bytes) and constants (bits).
constexpr const char* kProgram = R"(#include "adv.hpp"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

namespace {
void bits(const char* what, const double* v, int n) {
  std::printf("%s", what);
  for (int i = 0; i < n; ++i) {
    std::uint64_t b = 0;
    std::memcpy(&b, &v[i], sizeof b);
    std::printf(" %016llx", static_cast<unsigned long long>(b));
  }
  std::printf("\n");
}
}  // namespace

int main() {
  constexpr int n = adv::kDof;
  std::vector<double> q(n, 0.25), qd(n, -0.5), qdd(n, 0.75), M(n * n), C(n * n), g(n), b(n),
      tau(n), f(n), M2(n * n), b2(n);
  adv::mass_matrix(q.data(), M.data());
  adv::coriolis_matrix(q.data(), qd.data(), C.data());
  adv::gravity(q.data(), g.data());
  adv::bias(q.data(), qd.data(), b.data());
  adv::inverse_dynamics(q.data(), qd.data(), qdd.data(), tau.data());
  adv::mass_matrix_and_bias(q.data(), qd.data(), M2.data(), b2.data());
  adv::friction(qd.data(), f.data());
  adv::friction(qd.data(), f.data(), 0.01);
  for (int i = 0; i < n; ++i) {
    std::printf("name");
    for (const char* p = adv::kJointNames[i]; *p != '\0'; ++p) {
      std::printf(" %02x", static_cast<unsigned>(static_cast<unsigned char>(*p)));
    }
    std::printf("\n");
  }
  bits("numbers", adv::kPositionLower, n);
  bits("numbers", adv::kPositionUpper, n);
  bits("numbers", adv::kEffortLimit, n);
  bits("numbers", adv::kVelocityLimit, n);
  bits("numbers", adv::kDamping, n);
  bits("numbers", adv::kCoulomb, n);
  return 0;
}
)";

struct ProgramOutput {
  std::vector<std::string> names;
  std::vector<std::vector<std::uint64_t>> numbers;  // six arrays of kDof
};

ProgramOutput parse_program_output(const std::string& text) {
  ProgramOutput out;
  for (const std::string& line : lines_of(text)) {
    std::istringstream in(line);
    std::string tag;
    in >> tag;
    if (tag == "name") {
      std::string name;
      for (unsigned byte = 0; in >> std::hex >> byte;) name += static_cast<char>(byte);
      out.names.push_back(name);
    } else if (tag == "numbers") {
      std::vector<std::uint64_t> values;
      for (std::uint64_t v = 0; in >> std::hex >> v;) values.push_back(v);
      out.numbers.push_back(values);
    }
  }
  return out;
}

std::uint64_t bits_of(const std::string& text) {
  const double v = std::strtod(text.c_str(), nullptr);
  std::uint64_t b = 0;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

// The whole check for one accepted URDF; `extra` is passed to urdf2dyn as well.
void check_accepted(const fs::path& urdf, const std::string& extra = "") {
  SCOPED_TRACE(urdf.filename().string());
  TempDir dir("adv_names");
  const fs::path out = dir.path() / "out";
  const Outcome r = run_tool(urdf, out, "--name adv " + extra, dir.path() / "log");
  ASSERT_TRUE(r.exited && r.code == 0) << describe(r);
  const std::string header = slurp(out / "adv.hpp");
  ASSERT_FALSE(header.empty());

  // The plain twin is generated without `extra` (root/tip names are URDF names too).
  const fs::path twin_urdf = dir.path() / "twin.urdf";
  write_plain_twin(urdf, twin_urdf);
  const Outcome t = run_tool(twin_urdf, dir.path() / "twin", "--name adv", dir.path() / "log");
  ASSERT_TRUE(t.exited && t.code == 0) << describe(t);
  const std::string twin = slurp(dir.path() / "twin" / "adv.hpp");

  const UrdfNames names = read_names(urdf);
  check_header_text(header, twin, names);

  spit(out / "main.cpp", kProgram);
  const Outcome c =
      adversarial::run_shell(kCompile + " -O0 -o " + shell_quote((out / "prog").string()) + " " +
                                 shell_quote((out / "main.cpp").string()),
                             dir.path() / "log");
  ASSERT_TRUE(c.exited && c.code == 0) << "the header does not compile: " << describe(c);
  const Outcome p =
      adversarial::run_shell(shell_quote((out / "prog").string()), dir.path() / "log");
  ASSERT_TRUE(p.exited && p.code == 0) << describe(p);
  const ProgramOutput program = parse_program_output(p.output);

  // Names: compiled literal == the URDF's text (tinyxml2) == what the front end read (urdfdom).
  const rdyn::Chain chain = rdyn::load_chain(urdf);
  ASSERT_EQ(program.names.size(), names.movable.size());
  ASSERT_EQ(chain.joints.size(), names.movable.size());
  for (std::size_t i = 0; i < names.movable.size(); ++i) {
    EXPECT_EQ(program.names[i], names.movable[i].name) << "joint " << i;
    EXPECT_EQ(chain.joints[i].name, names.movable[i].name) << "joint " << i;
  }
  // Numbers: the limit and friction arrays hold the URDF's numbers exactly (sign of zero too).
  ASSERT_EQ(program.numbers.size(), 6u);
  for (std::size_t k = 0; k < 6; ++k) {
    ASSERT_EQ(program.numbers[k].size(), names.movable.size());
    for (std::size_t i = 0; i < names.movable.size(); ++i) {
      EXPECT_EQ(program.numbers[k][i], bits_of(names.movable[i].numbers[k]))
          << "array " << k << ", joint " << i << ": " << names.movable[i].numbers[k];
    }
  }
}

class AcceptedUrdf : public ::testing::TestWithParam<std::string> {};

TEST_P(AcceptedUrdf, CompilesAndRoundTrips) {
  check_accepted(kData / GetParam());
}

INSTANTIATE_TEST_SUITE_P(Adversarial, AcceptedUrdf,
                         ::testing::Values("comment_breakers.urdf", "quotes_backslashes.urdf",
                                           "preprocessor.urdf", "code_closers.urdf", "unicode.urdf",
                                           "keywords.urdf", "collisions.urdf", "invalid_utf8.urdf",
                                           "empty_joint_name.urdf", "numbers.urdf",
                                           "numbers_huge.urdf", "underflow.urdf"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = info.param.substr(0, info.param.find('.'));
                           return name;
                         });

// --root and --tip with hostile link names reach the header's "regenerate with" comment.
TEST(AdversarialNames, HostileRootAndTipOnTheCommandLine) {
  check_accepted(kData / "comment_breakers.urdf",
                 "--root " + shell_quote("/**/") + " --tip " + shell_quote("tool0 */"));
  check_accepted(kData / "quotes_backslashes.urdf", "--tip " + shell_quote("tool0\n#define x"));
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      case '\n':
        out += "&#10;";
        break;
      case '\r':
        out += "&#13;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// Names of 10 000 bytes, plain and hostile, for the robot, every link and every joint.
TEST(AdversarialNames, TenThousandCharacterNames) {
  TempDir dir("adv_long");
  const std::string unit = "*/\"\\?\?/\xc3\xa9\xe4\xb8\xad\xf0\x9f\x98\x80\n#{};'\r";
  std::string hostile;
  while (hostile.size() + unit.size() <= 10000) hostile += unit;
  hostile += std::string(10000 - hostile.size(), '\\');  // ends with a backslash
  const std::vector<std::string> joint_names = {std::string(10000, 'a'), hostile,
                                                std::string(9999, 'b') + "\\"};
  std::string urdf = "<?xml version=\"1.0\"?>\n<robot name=\"" + xml_escape(hostile) + "\">\n";
  const auto link_name = [&](std::size_t k) { return std::to_string(k) + hostile.substr(1); };
  urdf += "  <link name=\"" + xml_escape(link_name(0)) + "\"/>\n";
  for (std::size_t k = 0; k < joint_names.size(); ++k) {
    urdf += "  <joint name=\"" + xml_escape(joint_names[k]) + "\" type=\"revolute\">\n" +
            "    <parent link=\"" + xml_escape(link_name(k)) + "\"/><child link=\"" +
            xml_escape(link_name(k + 1)) + "\"/>\n" + "    <origin xyz=\"0 0 0.5\"/><axis xyz=\"" +
            (k % 2 ? "0 1 0" : "0 0 1") +
            "\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"/>\n  </joint>\n" +
            "  <link name=\"" + xml_escape(link_name(k + 1)) +
            "\"><inertial><origin xyz=\"0.1 0 0.25\"/><mass value=\"1\"/><inertia ixx=\"0.02\" "
            "ixy=\"0\" ixz=\"0\" iyy=\"0.02\" iyz=\"0\" izz=\"0.01\"/></inertial></link>\n";
  }
  urdf += "</robot>\n";
  spit(dir.path() / "long_names.urdf", urdf);
  check_accepted(dir.path() / "long_names.urdf");
}

// ---------------------------------------------------------------------------------------------
// Refusals: exit code 2, one message naming the file, nothing written.

class RefusedUrdf : public ::testing::TestWithParam<std::string> {};

TEST_P(RefusedUrdf, IsRefusedCleanly) {
  TempDir dir("adv_refused");
  const fs::path out = dir.path() / "out";
  const Outcome r = run_tool(kData / GetParam(), out, "--name adv", dir.path() / "log");
  ASSERT_TRUE(r.exited) << describe(r);
  EXPECT_EQ(r.code, 2) << describe(r);
  EXPECT_NE(r.output.find(GetParam()), std::string::npos) << r.output;
  EXPECT_EQ(r.output.rfind("urdf2dyn: ", 0), 0u) << r.output;
  EXPECT_FALSE(fs::exists(out / "adv.hpp"));
  std::cout << "[refusal] " << r.output;
}

INSTANTIATE_TEST_SUITE_P(Adversarial, RefusedUrdf,
                         ::testing::Values("duplicate_joint.urdf", "duplicate_link.urdf",
                                           "empty_link_name.urdf", "refused_out_of_range.urdf",
                                           "refused_limits_overflow.urdf",
                                           "refused_inertia_overflow.urdf",
                                           "refused_tiny_mass.urdf"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param.substr(0, info.param.find('.'));
                         });

// ---------------------------------------------------------------------------------------------
// File stems: without --name the namespace is the sanitised file stem.

// Runs urdf2dyn on a copy of planar_2r named `stem`.urdf; returns the header path or "".
fs::path generate_from_stem(const TempDir& dir, const std::string& stem, Outcome* outcome) {
  const fs::path urdf = dir.path() / (stem + ".urdf");
  fs::copy_file(fs::path(FOPID_MODELS_DIR) / "planar_2r.urdf", urdf,
                fs::copy_options::overwrite_existing);
  const fs::path out = dir.path() / "out";
  fs::remove_all(out);
  *outcome = run_tool(urdf, out, "", dir.path() / "log");
  if (!outcome->exited || outcome->code != 0 || !fs::exists(out)) return {};
  for (const auto& entry : fs::directory_iterator(out)) return entry.path();
  return {};
}

// The header must compile after the common C headers, whose macros could clash with the name.
void check_stem(const std::string& stem) {
  SCOPED_TRACE("stem '" + stem + "'");
  TempDir dir("adv_stem");
  Outcome r;
  const fs::path header = generate_from_stem(dir, stem, &r);
  ASSERT_FALSE(header.empty()) << describe(r);
  const fs::path tu = dir.path() / "tu.cpp";
  spit(tu,
       "#include <cassert>\n#include <cerrno>\n#include <cstdio>\n#include <cstdlib>\n"
       "#include \"" +
           header.filename().string() + "\"\n");
  fs::copy_file(header, dir.path() / header.filename());
  const Outcome c = adversarial::run_shell(kCompile + " -fsyntax-only " + shell_quote(tu.string()),
                                           dir.path() / "log");
  EXPECT_TRUE(c.exited && c.code == 0) << describe(c);
}

TEST(AdversarialStems, HostileStemsGiveAValidNamespace) {
  for (const std::string stem : {"a-b", "9lives", "class", "std", "\xc3\xa9", "x$(id)", "new\nline",
                                 "__", "kDof", "a b", "*", "?\?="}) {
    check_stem(stem);
  }
}

// Stems that name standard functions, globals or macros get a derived namespace.
TEST(AdversarialStems, StemsThatAreStandardNames) {
  for (const std::string stem :
       {"cos", "sin", "HUGE_VAL", "INFINITY", "M_PI", "NULL", "errno", "EOF", "assert"}) {
    check_stem(stem);
  }
}

TEST(AdversarialStems, StemWithLeadingUnderscore) {
  check_stem("_x");
}

TEST(AdversarialStems, StemsThatCollideAfterSanitisingCanBeIncludedTogether) {
  TempDir dir("adv_collide");
  std::string includes;
  for (const std::string stem : {"a-b", "a_b"}) {
    const fs::path sub = dir.path() / stem;
    fs::create_directories(sub);
    fs::copy_file(fs::path(FOPID_MODELS_DIR) / "planar_2r.urdf", sub / (stem + ".urdf"));
    const Outcome r = run_tool(sub / (stem + ".urdf"), sub, "", dir.path() / "log");
    ASSERT_TRUE(r.exited && r.code == 0) << describe(r);
    int headers = 0;
    for (const auto& entry : fs::directory_iterator(sub)) {
      if (entry.path().extension() != ".hpp") continue;
      includes += "#include \"" + entry.path().string() + "\"\n";
      ++headers;
    }
    ASSERT_EQ(headers, 1) << stem;
  }
  spit(dir.path() / "tu.cpp", includes);
  const Outcome c = adversarial::run_shell(
      kCompile + " -fsyntax-only " + shell_quote((dir.path() / "tu.cpp").string()),
      dir.path() / "log");
  EXPECT_TRUE(c.exited && c.code == 0) << describe(c);
}

}  // namespace
