// URDF front end: urdfdom parses, this file validates and extracts one serial chain.
//
// Pipeline: bounded read -> cheap structural guards (size, NUL bytes, nesting depth) -> tinyxml
// well-formedness, <robot> and joint-tree checks -> urdfdom, with its console messages captured
// -> choose root and tip -> walk the path, folding fixed joints into origins and lumping
// fixed-joint subtrees into the moving bodies (checking that the results stay finite) ->
// mass-matrix regularity.
//
// Every tree walk here is iterative: a 64 MiB URDF can describe a chain hundreds of thousands of
// links deep, and recursion that deep would overflow the stack.
#include "rdyn/urdf_chain.hpp"

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <new>
#include <optional>
#include <set>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "quiet_console.hpp"
#include "rdyn/mass_check.hpp"

namespace rdyn {
namespace {

namespace fs = std::filesystem;

using urdf::JointConstSharedPtr;
using urdf::LinkConstSharedPtr;

// tinyxml parses nested elements recursively; a URDF is about five levels deep, so this is
// generous while keeping any parser far from the end of a (even small, thread) stack.
constexpr int kMaxXmlDepth = 256;

// NUL bytes after the text handed to tinyxml (see check_xml): more than the 4 bytes of the
// longest UTF-8 sequence.
constexpr std::size_t kTinyxmlPadding = 16;
// Axes shorter than this are treated as zero rather than normalised: their direction is noise.
constexpr double kZeroAxisNorm = 1e-9;
// An axis whose norm differs from 1 by more than this is normalised with a note.
constexpr double kUnitAxisTolerance = 1e-12;
// How many urdfdom error lines and candidate tips a message lists at most.
constexpr std::size_t kMaxListedItems = 8;

// ---------------------------------------------------------------------------------------------
// Messages

[[noreturn]] void refuse(const std::string& source, const std::string& element,
                         const std::string& reason) {
  throw ModelError(source + ": " + element + ": " + reason);
}

std::string joint_element(const std::string& name) {
  return "joint '" + name + "'";
}
std::string link_element(const std::string& name) {
  return "link '" + name + "'";
}

// Shortest round-trip decimal form, so messages show the exact offending value.
std::string num(double value) {
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), result.ptr);
}

std::string vec(const Eigen::Vector3d& v) {
  return "(" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + ")";
}

std::string join(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (std::size_t i = 0; i < items.size() && i < kMaxListedItems; ++i) {
    if (i > 0) out += separator;
    out += items[i];
  }
  if (items.size() > kMaxListedItems) out += separator + "...";
  return out;
}

std::string trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return {};
  const auto last = text.find_last_not_of(" \t\r\n");
  return text.substr(first, last - first + 1);
}

// The per-link and per-joint problems of a URDF, so that one run reports them all: real files
// often have several, and fixing them one refusal at a time is slow. Structural refusals (which
// make the rest meaningless) still throw at once, with what was collected so far.
class Problems {
 public:
  explicit Problems(std::string source) : source_(std::move(source)) {}

  void add(const std::string& element, const std::string& reason) {
    const std::string item = element + ": " + reason;
    if (std::find(items_.begin(), items_.end(), item) == items_.end()) items_.push_back(item);
  }
  [[noreturn]] void fatal(const std::string& element, const std::string& reason) {
    add(element, reason);
    throw_all();
  }
  void throw_if_any() const {
    if (!items_.empty()) throw_all();
  }

 private:
  // More than this many are summarised: a message must stay readable.
  static constexpr std::size_t kMaxProblems = 50;

  [[noreturn]] void throw_all() const {
    if (items_.size() == 1) throw ModelError(source_ + ": " + items_.front());
    std::string message = source_ + ": " + std::to_string(items_.size()) + " problems: ";
    for (std::size_t i = 0; i < items_.size() && i < kMaxProblems; ++i) {
      message += (i > 0 ? "; " : "") + items_[i];
    }
    if (items_.size() > kMaxProblems) {
      message += "; and " + std::to_string(items_.size() - kMaxProblems) + " more";
    }
    throw ModelError(message);
  }

  std::string source_;
  std::vector<std::string> items_;
};

// ---------------------------------------------------------------------------------------------
// Capturing urdfdom's reasons

// urdfdom reports why it refuses a file only through console_bridge, then returns null. While
// one of these is alive, error messages are collected here (so they reach the ModelError),
// warnings too (so they reach Chain::warnings, each once, and callers that parse a file several
// times do not print them several times), and lower-level messages are forwarded to the
// previous handler unchanged.
//
// console_bridge has one process-wide handler, so this swap is not thread-safe: see the header.
// console_bridge calls log() with its internal mutex held, so log() must not call back into
// console_bridge.
class ConsoleCapture final : public console_bridge::OutputHandler {
 public:
  ConsoleCapture()
      : previous_handler_(console_bridge::getOutputHandler()),
        previous_level_(console_bridge::getLogLevel()) {
    console_bridge::useOutputHandler(this);
    // Errors must reach us even if the application silenced console_bridge; they are
    // captured, never printed, so this does not make anything noisier.
    if (previous_level_ > console_bridge::CONSOLE_BRIDGE_LOG_ERROR) {
      console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_ERROR);
    }
  }

  ~ConsoleCapture() override {
    console_bridge::setLogLevel(previous_level_);
    // Twice: console_bridge remembers one "previous" handler, which must not be left pointing
    // at this object once it is gone (restorePreviousOutputHandler() would then call it).
    console_bridge::useOutputHandler(previous_handler_);
    console_bridge::useOutputHandler(previous_handler_);
  }

  ConsoleCapture(const ConsoleCapture&) = delete;
  ConsoleCapture& operator=(const ConsoleCapture&) = delete;

  void log(const std::string& text, console_bridge::LogLevel level, const char* filename,
           int line) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) {
      errors_.push_back(trim(text));
    } else if (level == console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      const std::string warning = trim(text);
      if (std::find(warnings_.begin(), warnings_.end(), warning) == warnings_.end()) {
        warnings_.push_back(warning);
      }
    } else if (previous_handler_ != nullptr && level >= previous_level_) {
      previous_handler_->log(text, level, filename, line);
    }
  }

  const std::vector<std::string>& errors() const { return errors_; }
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  console_bridge::OutputHandler* const previous_handler_;
  const console_bridge::LogLevel previous_level_;
  std::vector<std::string> errors_;
  std::vector<std::string> warnings_;
};

// ---------------------------------------------------------------------------------------------
// Reading and structural guards

std::string read_urdf_bytes(const fs::path& path) {
  const std::string source = path.string();
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (status.type() == fs::file_type::not_found) refuse(source, "file", "does not exist");
  if (ec) refuse(source, "file", "cannot be accessed: " + ec.message());
  if (fs::is_directory(status)) refuse(source, "file", "is a directory, not a URDF file");
  // FIFOs and devices could block or never end; a URDF is a regular file.
  if (!fs::is_regular_file(status)) refuse(source, "file", "is not a regular file");

  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) refuse(source, "file", "cannot be read: " + ec.message());
  if (size > kMaxUrdfBytes) {
    refuse(source, "file",
           "is " + std::to_string(size) + " bytes, larger than the limit of " +
               std::to_string(kMaxUrdfBytes) + " bytes");
  }

  std::ifstream in(path, std::ios::binary);
  if (!in) refuse(source, "file", "cannot be opened for reading");
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) refuse(source, "file", "read error");
  text.resize(static_cast<std::size_t>(in.gcount()));  // the file may have shrunk meanwhile
  return text;
}

// True if elements nest deeper than `limit`. Reads tags the way tinyxml does (comments, CDATA,
// declarations and quoted attribute values skipped) but validates nothing; when unsure it
// over-counts, which can only refuse documents tinyxml would choke on anyway.
bool nesting_exceeds(std::string_view xml, int limit) {
  std::size_t i = 0;
  int depth = 0;
  const auto skip_past = [&](std::string_view terminator) {
    const std::size_t at = xml.find(terminator, i);
    i = at == std::string_view::npos ? xml.size() : at + terminator.size();
  };
  while ((i = xml.find('<', i)) != std::string_view::npos) {
    const std::string_view rest = xml.substr(i);
    if (rest.starts_with("<!--")) {
      i += 4;
      skip_past("-->");
    } else if (rest.starts_with("<![CDATA[")) {
      i += 9;
      skip_past("]]>");
    } else if (rest.starts_with("<?") || rest.starts_with("<!")) {
      skip_past(">");
    } else if (rest.starts_with("</")) {
      depth = std::max(0, depth - 1);
      skip_past(">");
    } else {
      char quote = 0;
      bool self_closing = false;
      for (++i; i < xml.size(); ++i) {
        const char c = xml[i];
        if (quote != 0) {
          if (c == quote) quote = 0;
        } else if (c == '"' || c == '\'') {
          quote = c;
        } else if (c == '>') {
          self_closing = xml[i - 1] == '/';
          break;
        }
      }
      ++i;
      if (!self_closing && ++depth > limit) return true;
    }
  }
  return false;
}

// A joint as the XML names it: urdfdom reads <joint> elements directly under <robot>, and the
// "link" attributes of their <parent> and <child>.
struct JointEdge {
  std::string joint, parent, child;
};

std::string child_link_attribute(const TiXmlElement& joint, const char* child) {
  const TiXmlElement* element = joint.FirstChildElement(child);
  const char* link = element != nullptr ? element->Attribute("link") : nullptr;
  return link != nullptr ? link : "";
}

std::vector<JointEdge> joint_edges(const TiXmlElement& robot) {
  std::vector<JointEdge> edges;
  for (const TiXmlElement* joint = robot.FirstChildElement("joint"); joint != nullptr;
       joint = joint->NextSiblingElement("joint")) {
    const char* name = joint->Attribute("name");
    JointEdge edge{name != nullptr ? name : "", child_link_attribute(*joint, "parent"),
                   child_link_attribute(*joint, "child")};
    // Joints without parent or child are urdfdom's to refuse, with its own message. An empty
    // joint name is kept: urdfdom accepts it, so its joint must be checked too.
    if (!edge.parent.empty() && !edge.child.empty()) {
      edges.push_back(std::move(edge));
    }
  }
  return edges;
}

// Bounds what urdfdom is handed: it builds and frees the link tree recursively (one stack frame
// per level when a refused model is destroyed), so a very deep tree would overflow the stack, and
// a huge number of links costs time and memory for nothing a serial chain needs.
void check_tree_size(const TiXmlElement& robot,
                     const std::map<std::string, const JointEdge*>& parent_of,
                     const std::string& source) {
  std::size_t links = 0;
  for (const TiXmlElement* link = robot.FirstChildElement("link"); link != nullptr;
       link = link->NextSiblingElement("link")) {
    ++links;
  }
  if (links > kMaxLinks) {
    refuse(source, "robot",
           "has " + std::to_string(links) + " links, more than the limit of " +
               std::to_string(kMaxLinks));
  }
  // Depth of every link below its root, memoised; the joint graph is a tree by now.
  std::map<std::string, std::size_t> depth;
  for (const auto& [child, edge] : parent_of) {
    std::vector<std::string> walk;
    std::string link = child;
    std::size_t base = 0;
    while (true) {
      const auto known = depth.find(link);
      if (known != depth.end()) {
        base = known->second;
        break;
      }
      const auto parent = parent_of.find(link);
      if (parent == parent_of.end()) break;  // a root: depth 0
      walk.push_back(link);
      link = parent->second->parent;
    }
    for (auto l = walk.rbegin(); l != walk.rend(); ++l) {
      depth[*l] = ++base;
      if (base > kMaxLinkTreeDepth) {
        refuse(source, link_element(*l),
               "lies more than the limit of " + std::to_string(kMaxLinkTreeDepth) +
                   " joints below its root link");
      }
    }
  }
}

// urdfdom 3.0 accepts a link that is the child of several joints, a joint that is its own
// parent, and cycles away from the root; it then builds links that own each other (a leak) and
// every walk below would assume a tree. So the joint graph is checked here, before urdfdom.
void check_joint_tree(const TiXmlElement& robot, const std::string& source) {
  std::map<std::string, const JointEdge*> parent_of;  // child link -> its joint
  const std::vector<JointEdge> edges = joint_edges(robot);
  for (const JointEdge& edge : edges) {
    if (edge.parent == edge.child) {
      refuse(source, joint_element(edge.joint), "parent and child are the same link");
    }
    const auto [it, inserted] = parent_of.emplace(edge.child, &edge);
    if (!inserted) {
      refuse(source, link_element(edge.child),
             "is the child of several joints ('" + it->second->joint + "' and '" + edge.joint +
                 "'); a URDF must be a tree");
    }
  }
  // With one parent each, what is left is a cycle: walking up from a link must end at a link
  // without a parent (or at one already known to).
  std::set<std::string> ends_at_a_root;
  for (const JointEdge& edge : edges) {
    std::vector<std::string> walk;  // links, upwards
    std::set<std::string> on_walk;  // the same, for lookup: chains can be very long
    for (std::string link = edge.child; ends_at_a_root.count(link) == 0;) {
      if (!on_walk.insert(link).second) {
        std::vector<std::string> cycle;
        for (auto l = std::find(walk.begin(), walk.end(), link); l != walk.end(); ++l) {
          cycle.push_back(parent_of.at(*l)->joint);
        }
        refuse(source, link_element(link),
               "lies on a cycle of joints (" + join(cycle, ", ") + "); a URDF must be a tree");
      }
      walk.push_back(link);
      const auto parent = parent_of.find(link);
      if (parent == parent_of.end()) break;
      link = parent->second->parent;
    }
    ends_at_a_root.insert(walk.begin(), walk.end());
  }
  check_tree_size(robot, parent_of, source);
}

// Refuses what is not a well-formed XML document with a <robot> element, before urdfdom sees
// it, so "not XML" and "not a URDF" get their own messages, and refuses joint graphs that are
// not trees. tinyxml is the parser urdfdom uses, so both agree on what is well-formed. Returns
// the robot's name (may be empty).
std::string check_xml(const std::string& xml, const std::string& source) {
  if (xml.size() > kMaxUrdfBytes) {
    refuse(source, "xml",
           "text is " + std::to_string(xml.size()) + " bytes, larger than the limit of " +
               std::to_string(kMaxUrdfBytes) + " bytes");
  }
  const std::size_t start = xml.find_first_not_of(" \t\r\n");
  if (start == std::string::npos) refuse(source, "xml", "is empty, not XML");
  // tinyxml's report for this case is "Error document empty", which would mislead.
  const bool byte_order_mark = xml.compare(start, 3, "\xEF\xBB\xBF") == 0;
  if (xml[byte_order_mark ? start + 3 : start] != '<') {
    refuse(source, "xml", "is not XML (the text does not start with '<')");
  }
  // tinyxml reads a C string; text after a NUL byte would be silently ignored.
  if (xml.find('\0') != std::string::npos) refuse(source, "xml", "contains a NUL byte, not XML");
  if (nesting_exceeds(xml, kMaxXmlDepth)) {
    refuse(
        source, "xml",
        "elements nested more than " + std::to_string(kMaxXmlDepth) + " levels deep, not a URDF");
  }

  // tinyxml 2.6 steps over a UTF-8 lead byte by the length of its sequence without looking for
  // the terminator, so a lead byte among the last bytes of the text made it read past the end
  // of the buffer (a heap over-read the fuzzer found, tests/data/fuzz_regression/urdf_codegen).
  // NUL padding longer than any UTF-8 sequence keeps every such step inside the buffer, where it
  // stops at a NUL.
  std::string padded = xml;
  padded.append(kTinyxmlPadding, '\0');
  TiXmlDocument doc;
  doc.Parse(padded.c_str());
  if (doc.Error()) {
    refuse(source, "xml",
           std::string("not well-formed XML: ") + doc.ErrorDesc() + " (line " +
               std::to_string(doc.ErrorRow()) + ", column " + std::to_string(doc.ErrorCol()) + ")");
  }
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) {
    const TiXmlElement* top = doc.RootElement();
    refuse(source, "xml",
           "no <robot> element, not a URDF" +
               (top != nullptr ? " (top-level element is <" + std::string(top->Value()) + ">)"
                               : std::string()));
  }
  check_joint_tree(*robot, source);
  const char* name = robot->Attribute("name");
  return name != nullptr ? name : "";
}

urdf::ModelInterfaceSharedPtr parse_with_urdfdom(const std::string& xml, const std::string& source,
                                                 const std::string& robot_name,
                                                 std::vector<std::string>& warnings) {
  const std::string element = robot_name.empty() ? "robot" : "robot '" + robot_name + "'";
  std::vector<std::string> errors;
  urdf::ModelInterfaceSharedPtr model;
  // urdfdom hands some messages built from the file's own text to console_bridge as the printf
  // format itself (a vector it cannot read: "Unable to parse component [...]"), so a '%' in the
  // file became a conversion there: "%n" wrote through a null pointer (found by fuzzing;
  // tests/data/fuzz_regression/urdf_options). A file with a '%' is therefore parsed twice: for
  // the model with console_bridge below its lowest level (it formats nothing then), and for
  // urdfdom's reasons with every '%' doubled, which the formatting turns back into one.
  const bool has_percent = xml.find('%') != std::string::npos;
  if (has_percent) {
    const detail::QuietConsole quiet;
    try {
      model = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      errors.push_back(e.what());
    }
  }
  {
    std::string escaped;
    if (has_percent) {
      escaped.reserve(xml.size() + 16);
      for (const char c : xml) escaped.append(c == '%' ? 2 : 1, c);
    }
    ConsoleCapture capture;  // not const: console_bridge calls log() on it
    try {
      if (has_percent) {
        (void)urdf::parseURDF(escaped);  // for the messages only
      } else {
        model = urdf::parseURDF(xml);
      }
    } catch (const std::exception& e) {  // some urdfdom versions throw instead of logging
      if (!has_percent) errors.push_back(e.what());
    }
    errors.insert(errors.begin(), capture.errors().begin(), capture.errors().end());
    errors.insert(errors.end(), capture.warnings().begin(), capture.warnings().end());
  }
  if (model == nullptr || model->getRoot() == nullptr) {
    refuse(source, element,
           "rejected by urdfdom: " + (errors.empty() ? "no reason given" : join(errors, "; ")));
  }
  // urdfdom drops an <inertial> it cannot read (a mass "5kg", an inertia "nan", a missing
  // <inertia>) and keeps the link as a massless one: the dynamics would be silently wrong, so
  // that is refused, naming the link, with urdfdom's reasons (the messages logged before it).
  static const std::string kInertialDropped = "Could not parse inertial element for Link [";
  std::size_t reasons_from = 0;
  for (std::size_t i = 0; i < errors.size(); ++i) {
    const std::string& e = errors[i];
    if (e.rfind("Could not parse", 0) != 0) continue;
    if (e.rfind(kInertialDropped, 0) == 0 && e.size() > kInertialDropped.size() &&
        e.back() == ']') {
      const std::string link =
          e.substr(kInertialDropped.size(), e.size() - kInertialDropped.size() - 1);
      std::vector<std::string> reasons(errors.begin() + static_cast<std::ptrdiff_t>(reasons_from),
                                       errors.begin() + static_cast<std::ptrdiff_t>(i));
      refuse(source, link_element(link),
             "<inertial> cannot be read (urdfdom: " +
                 (reasons.empty() ? std::string("no reason given") : join(reasons, "; ")) +
                 "); its mass and inertia are needed for the dynamics");
    }
    reasons_from = i + 1;
  }
  // urdfdom also logs errors on parts it then skips (a <visual> it cannot read) and accepts the
  // model: for us those are warnings, like its own.
  for (const std::string& e : errors) {
    if (std::find(warnings.begin(), warnings.end(), "urdfdom: " + e) == warnings.end()) {
      warnings.push_back("urdfdom: " + e);
    }
  }
  return model;
}

// ---------------------------------------------------------------------------------------------
// Everything the chain extraction needs: the model and options (read-only), and where problems,
// notes and warnings go.
struct Context {
  const urdf::ModelInterface& model;
  const std::string& source;
  const std::string& robot_element;
  const ChainOptions& options;
  Problems& problems;
  std::vector<std::string>& notes;
  std::vector<std::string>& warnings;

  LinkConstSharedPtr link(const std::string& name) const { return model.getLink(name); }
  JointConstSharedPtr joint(const std::string& name) const { return model.getJoint(name); }
};

// ---------------------------------------------------------------------------------------------
// Numbers and frames

// Entries within kRotationSnapTolerance of 0 or ±1 become exactly that: rpy multiples of π/2
// reach us as quaternions and come back with entries like 6e-17, and the code generator relies
// on exact zeros to drop terms.
double snap(double v) {
  for (const double target : {-1.0, 0.0, 1.0}) {
    if (std::abs(v - target) <= kRotationSnapTolerance) return target;
  }
  return v;
}

Eigen::Matrix3d snap_rotation(const Eigen::Matrix3d& r) {
  return r.unaryExpr(&snap);
}

Eigen::Vector3d to_eigen(const urdf::Vector3& v) {
  return {v.x, v.y, v.z};
}

bool finite(const Eigen::Vector3d& v) {
  return v.allFinite();
}

Pose to_pose(const urdf::Pose& p, const std::string& source, const std::string& element,
             const std::string& what) {
  const Eigen::Quaterniond q(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  const Eigen::Vector3d t = to_eigen(p.position);
  if (!finite(t)) refuse(source, element, what + " xyz is not finite: " + vec(t));
  if (!q.coeffs().allFinite() || q.norm() < 0.5) {  // urdfdom builds unit quaternions
    refuse(source, element, what + " rotation is not finite or not a rotation");
  }
  return {snap_rotation(q.normalized().toRotationMatrix()), t};
}

// Pose b given in frame a, expressed in a's parent frame.
Pose compose(const Pose& a, const Pose& b) {
  return {snap_rotation(a.rotation * b.rotation), a.rotation * b.translation + a.translation};
}

// ---------------------------------------------------------------------------------------------
// Inertia

std::string moments(const Eigen::Vector3d& l) {
  return "principal moments " + num(l(0)) + ", " + num(l(1)) + ", " + num(l(2));
}

// Checks that the tensor is one a rigid body can have (see the header comment for the
// tolerances). Eigenvalues do not depend on the frame, so this runs on the tensor as the URDF
// gives it. Returns false (with a problem recorded) when the tensor must not be used.
bool check_physical_inertia(const Context& ctx, const Eigen::Matrix3d& inertia, double mass,
                            const std::string& element) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(inertia, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d l = solver.eigenvalues();  // ascending
  if (solver.info() != Eigen::Success || !finite(l)) {
    ctx.problems.add(element, "inertia tensor has no finite principal moments");
    return false;
  }
  const double scale = l.cwiseAbs().sum();
  // A point mass has the tensor 0, and rounding leaves entries like ±1e-20: relative to the
  // tensor's own scale those are large, relative to the mass spread over a micrometre they are
  // nothing.
  const double floor = kInertiaPositiveTolerance * mass * 1.0;  // mass · (1 m)²
  if (l(0) < -std::max(kInertiaSemidefiniteTolerance * scale, floor)) {
    ctx.problems.add(element, "inertia about the COM has a negative principal moment (" +
                                  moments(l) + "); no rigid body has that");
    return false;
  }
  // The largest moment is the only one that can exceed the sum of the other two.
  if (l(2) > l(0) + l(1) + std::max(kInertiaTriangleTolerance * scale, floor)) {
    const std::string what = "inertia violates the triangle inequality (" + moments(l) +
                             "; the largest exceeds the sum of the other two)";
    if (!ctx.options.allow_nonphysical_inertia) {
      ctx.problems.add(element,
                       what + "; if the tensor is meant, pass --allow-nonphysical-inertia");
      return false;
    }
    ctx.warnings.push_back(element + ": " + what + "; used as given (--allow-nonphysical-inertia)");
  }
  return true;
}

// The link's inertia in the frame of the body it is rigidly attached to at `link_in_body`. A
// link whose numbers are refused contributes nothing (the problem is recorded and thrown later).
Inertia link_inertia_in_body(const Context& ctx, const urdf::Link& link, const Pose& link_in_body) {
  if (link.inertial == nullptr) return {};
  const urdf::Inertial& in = *link.inertial;
  const std::string element = link_element(link.name);
  if (!std::isfinite(in.mass)) {
    ctx.problems.add(element, "mass is not finite");
    return {};
  }
  if (in.mass < 0.0) {
    ctx.problems.add(element, "mass is negative (" + num(in.mass) + " kg)");
    return {};
  }

  Eigen::Matrix3d local;
  local << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!local.allFinite()) {
    ctx.problems.add(element, "inertia tensor is not finite");
    return {};
  }
  if (in.mass == 0.0) {
    if ((local.array() != 0.0).any()) {
      ctx.warnings.push_back(element +
                             ": massless link has a non-zero inertia tensor; the tensor is "
                             "ignored (without mass there is no body to have that inertia)");
    }
    return {};  // contributes nothing; its <origin> is irrelevant
  }
  if (!check_physical_inertia(ctx, local, in.mass, element)) return {};

  // <inertial><origin rpy> means the tensor is given in a frame rotated by rpy.
  const Pose inertial =
      compose(link_in_body, to_pose(in.origin, ctx.source, element, "inertial origin"));
  Inertia out;
  out.mass = in.mass;
  out.com = inertial.translation;
  const Eigen::Matrix3d rotated = inertial.rotation * local * inertial.rotation.transpose();
  out.inertia_com = 0.5 * (rotated + rotated.transpose());  // exactly symmetric
  return out;
}

// Rigid union of parts given in one frame: total mass, combined COM and the inertia about it
// (each part shifted by the parallel-axis theorem, I + m (|d|² E − d dᵀ), d = its COM − COM).
Inertia combine(const std::vector<Inertia>& parts) {
  Inertia out;
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();
  for (const Inertia& p : parts) {
    out.mass += p.mass;
    first_moment += p.mass * p.com;
  }
  if (out.mass == 0.0) return {};
  out.com = first_moment / out.mass;
  for (const Inertia& p : parts) {
    const Eigen::Vector3d d = p.com - out.com;
    out.inertia_com += p.inertia_com +
                       p.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Tree structure

bool is_movable(const urdf::Joint& joint) {
  return joint.type != urdf::Joint::FIXED;
}

std::string type_name(const urdf::Joint& joint) {
  switch (joint.type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    case urdf::Joint::FIXED:
      return "fixed";
    default:
      return "unknown-type";
  }
}

LinkConstSharedPtr find_link(const Context& ctx, const std::string& name, const std::string& role) {
  LinkConstSharedPtr link = ctx.link(name);
  if (link == nullptr) refuse(ctx.source, link_element(name), role + " link not found");
  return link;
}

// Joints from `root` down to `tip`. The walk is bounded by the number of joints, so even a
// malformed parent structure cannot make it loop.
std::vector<JointConstSharedPtr> path_between(const Context& ctx, const std::string& root,
                                              const std::string& tip) {
  std::vector<JointConstSharedPtr> path;
  LinkConstSharedPtr link = ctx.link(tip);
  while (link != nullptr && link->name != root) {
    if (link->parent_joint == nullptr || path.size() > ctx.model.joints_.size()) {
      refuse(ctx.source, link_element(tip),
             "tip is not a descendant of root link '" + root + "' (not connected)");
    }
    path.push_back(link->parent_joint);
    link = ctx.link(link->parent_joint->parent_link_name);
  }
  if (link == nullptr) refuse(ctx.source, link_element(tip), "broken parent structure");
  std::reverse(path.begin(), path.end());
  return path;
}

// A joint that --lock names counts as fixed when choosing the tip and walking the chain.
bool is_free(const Context& ctx, const urdf::Joint& joint) {
  return is_movable(joint) && ctx.options.locks.count(joint.name) == 0;
}

// The leaves below `root` whose paths have the most free movable joints, sorted by name, and
// whether those paths all have the same ones. In a tree the movable joints on a path are fixed
// by the last of them, so comparing that one joint is enough (and keeps this linear).
struct DeepestLeaves {
  std::vector<std::string> names;
  bool same_movable_joints = true;
};

DeepestLeaves deepest_leaves(const Context& ctx, const std::string& root) {
  struct Visit {
    LinkConstSharedPtr link;
    int movable;                      // free movable joints from root to here
    const urdf::Joint* last_movable;  // the last of them, null if none
  };
  std::vector<Visit> stack{{ctx.link(root), 0, nullptr}};
  DeepestLeaves out;
  int most = -1;
  const urdf::Joint* shared_last = nullptr;
  while (!stack.empty()) {
    const Visit visit = stack.back();
    stack.pop_back();
    if (visit.link->child_joints.empty() && visit.movable >= most) {
      if (visit.movable > most) {
        most = visit.movable;
        out.names.clear();
        out.same_movable_joints = true;
        shared_last = visit.last_movable;
      }
      out.names.push_back(visit.link->name);
      out.same_movable_joints = out.same_movable_joints && visit.last_movable == shared_last;
    }
    for (const auto& joint : visit.link->child_joints) {
      if (LinkConstSharedPtr child = ctx.link(joint->child_link_name)) {
        const bool movable = is_free(ctx, *joint);
        stack.push_back(
            {child, visit.movable + (movable ? 1 : 0), movable ? joint.get() : visit.last_movable});
      }
    }
  }
  std::sort(out.names.begin(), out.names.end());
  return out;
}

// Without an explicit tip, the single leaf; several leaves are one candidate when they differ
// only by fixed joints (e.g. flange and tool0 on the last link), and then the first by name is
// taken — the bodies are the same either way.
std::string default_tip(const Context& ctx, const std::string& root) {
  const DeepestLeaves leaves = deepest_leaves(ctx, root);
  if (!leaves.same_movable_joints) {
    refuse(ctx.source, ctx.robot_element,
           "several candidate tips below root link '" + root + "' (" + join(leaves.names, ", ") +
               "); pass the tip link to use with --tip (movable joints beyond it, e.g. gripper "
               "fingers, are then locked), or lock the joints that differ with --lock");
  }
  if (leaves.names.size() > 1) {
    ctx.notes.push_back(link_element(leaves.names.front()) + ": chosen as tip among leaves that " +
                        "differ only by fixed joints (" + join(leaves.names, ", ") + ")");
  }
  return leaves.names.front();
}

// ---------------------------------------------------------------------------------------------
// Locks

// True when `link` is `root` or hangs below it. The walk up is bounded by the number of joints.
bool is_at_or_below(const Context& ctx, const std::string& link, const std::string& root) {
  LinkConstSharedPtr current = ctx.link(link);
  for (std::size_t step = 0; current != nullptr && step <= ctx.model.joints_.size(); ++step) {
    if (current->name == root) return true;
    if (current->parent_joint == nullptr) return false;
    current = ctx.link(current->parent_joint->parent_link_name);
  }
  return false;
}

// Every --lock must name a joint that can be locked, at a value it can take, and that the chain
// below `root` contains (on the chain or hanging from it): a lock anywhere else would change
// nothing and was most likely meant for another --root or another joint.
void check_locks(const Context& ctx, const std::string& root) {
  for (const auto& [name, value] : ctx.options.locks) {
    const std::string element = joint_element(name);
    const JointConstSharedPtr joint = ctx.joint(name);
    if (joint == nullptr) {
      ctx.problems.add(element, "--lock names no joint of this URDF");
      continue;
    }
    if (!is_at_or_below(ctx, joint->parent_link_name, root)) {
      ctx.problems.add(element, "--lock: the joint is not below root link '" + root +
                                    "' (it is above it or on another branch), so it is no "
                                    "part of the chain and locking it would change nothing; "
                                    "drop this --lock or choose another --root");
      continue;
    }
    if (!std::isfinite(value)) {
      ctx.problems.add(element, "--lock value is not finite");
      continue;
    }
    switch (joint->type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::PRISMATIC:
        // Limits that are themselves refused (lower > upper, ...) are reported as such.
        if (joint->limits != nullptr && std::isfinite(joint->limits->lower) &&
            std::isfinite(joint->limits->upper) && joint->limits->lower <= joint->limits->upper &&
            (value < joint->limits->lower || value > joint->limits->upper)) {
          ctx.problems.add(element,
                           "--lock value " + num(value) + " is outside the joint's limits " +
                               num(joint->limits->lower) + " .. " + num(joint->limits->upper));
        }
        break;
      case urdf::Joint::CONTINUOUS:
        break;
      case urdf::Joint::FIXED:
        ctx.problems.add(element,
                         "--lock: the joint is fixed already (only movable joints can "
                         "be locked)");
        break;
      default:
        ctx.problems.add(element, "--lock: a " + type_name(*joint) +
                                      " joint has several coordinates; only revolute, continuous "
                                      "and prismatic joints can be locked at one value");
    }
  }
}

// Where a joint that is not a degree of freedom is held, and why (for the note).
struct LockValue {
  double value = 0.0;
  std::string why;
};

// The value a joint is locked at: its --lock value; for a mimic joint whose mimicked joint is
// locked or off the chain, multiplier · (that joint's value) + offset, through mimics of mimics;
// nullopt when it follows a free joint of the chain (or mimics form a cycle or name no joint).
// `on_path` holds the names of the joints from root to tip.
std::optional<LockValue> locked_value(const Context& ctx, const urdf::Joint& joint,
                                      const std::set<std::string>& on_path) {
  if (const auto lock = ctx.options.locks.find(joint.name); lock != ctx.options.locks.end()) {
    return LockValue{lock->second, "--lock"};
  }
  // q = multiplier · q_base + offset, composed along the mimic links.
  double multiplier = 1.0;
  double offset = 0.0;
  const urdf::Joint* current = &joint;
  for (std::size_t step = 0; current->mimic != nullptr && step <= ctx.model.joints_.size();
       ++step) {
    const urdf::JointMimic& mimic = *current->mimic;
    offset += multiplier * mimic.offset;
    multiplier *= mimic.multiplier;
    const JointConstSharedPtr base = ctx.joint(mimic.joint_name);
    if (base == nullptr) return std::nullopt;
    const std::string because = "mimic: " + num(multiplier) + " · q('" + base->name + "') + " +
                                num(offset) + ", with '" + base->name + "' ";
    if (const auto lock = ctx.options.locks.find(base->name); lock != ctx.options.locks.end()) {
      return LockValue{multiplier * lock->second + offset,
                       because + "locked by --lock at " + num(lock->second)};
    }
    if (on_path.count(base->name) != 0 && is_movable(*base) && base->mimic == nullptr) {
      return std::nullopt;  // follows a degree of freedom of the chain
    }
    if (base->mimic == nullptr) {
      return LockValue{offset, because + (is_movable(*base) ? "off the chain, locked at 0"
                                                            : "a fixed joint, at 0")};
    }
    current = base.get();
  }
  return std::nullopt;
}

// The pose of a locked joint's child in its parent link's frame: the origin moved by the value.
// A lock at 0 is the origin exactly (no axis needed, no rounding).
Pose locked_transform(const Context& ctx, const urdf::Joint& joint, double value);

// ---------------------------------------------------------------------------------------------
// Path joints

void check_path_joint(const Context& ctx, const urdf::Joint& joint,
                      const std::set<std::string>& on_path) {
  const std::string element = joint_element(joint.name);
  switch (joint.type) {
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS:
    case urdf::Joint::PRISMATIC:
    case urdf::Joint::FIXED:
      break;
    default:
      ctx.problems.fatal(element, type_name(joint) +
                                      " joint on the chain is not supported (only revolute, "
                                      "continuous, prismatic and fixed)");
  }
  // A mimic joint's motion is a function of another joint's, which a chain of independent
  // joints cannot express; once the mimicked joint is locked, the mimic joint is determined.
  if (joint.mimic != nullptr && is_movable(joint) && !locked_value(ctx, joint, on_path)) {
    const std::string& base = joint.mimic->joint_name;
    ctx.problems.add(element,
                     "mimic joint on the chain (it mimics '" + base +
                         "'): its motion is not independent, which a serial chain "
                         "cannot model; lock it (--lock " +
                         joint.name + "=VALUE), or lock '" + base + "' (--lock " + base +
                         "=VALUE, which locks it too), or end the chain before it (--tip)");
  }
}

// ---------------------------------------------------------------------------------------------
// Rigid groups: a chain body and everything attached to it through fixed or locked joints

struct AttachedLink {
  LinkConstSharedPtr link;
  Pose in_body;           // the link's frame in the body's frame
  bool past_tip = false;  // the tip link or below it
};

struct RigidGroup {
  std::vector<AttachedLink> links;  // links[0] is the body's own link, at identity

  const Pose* pose_of(const std::string& link_name) const {
    for (const AttachedLink& a : links) {
      if (a.link->name == link_name) return &a.in_body;
    }
    return nullptr;
  }
};

// Collects `base` and all links hanging on it through fixed and locked joints, stopping at the
// chain's free joints (`free_joints`). Locks of joints off the path are noted here; on the fixed
// root they cannot affect the chain, so their subtrees are only collected, never lumped.
RigidGroup collect_group(const Context& ctx, const std::string& base, bool moving,
                         const std::set<std::string>& on_path,
                         const std::set<std::string>& free_joints, const std::string& tip) {
  RigidGroup group;
  group.links.push_back({ctx.link(base), Pose{}, base == tip});
  for (std::size_t next = 0; next < group.links.size(); ++next) {
    const AttachedLink current = group.links[next];  // copy: push_back below reallocates
    for (const auto& joint : current.link->child_joints) {
      const LinkConstSharedPtr child = ctx.link(joint->child_link_name);
      if (child == nullptr) continue;                     // urdfdom guarantees it exists
      if (free_joints.count(joint->name) != 0) continue;  // the next body of the chain
      Pose origin = to_pose(joint->parent_to_joint_origin_transform, ctx.source,
                            joint_element(joint->name), "origin");
      if (is_movable(*joint)) {
        const bool off_path = on_path.count(joint->name) == 0;
        // Off the path every movable joint gets a value (0 when nothing else says); on the
        // path, check_path_joint has made sure a non-free one has one.
        const LockValue lock =
            locked_value(ctx, *joint, on_path).value_or(LockValue{0.0, "off the chain, default"});
        origin = locked_transform(ctx, *joint, lock.value);
        const std::string element = joint_element(joint->name);
        const std::string at = " locked at " + num(lock.value) + " (" + lock.why + ")";
        if (!off_path) {
          ctx.notes.push_back(element + ": on the chain," + at + "; link '" + child->name +
                              (moving ? "' is lumped into the body of link '" + base + "'"
                                      : "' is fixed to the root"));
        } else if (!moving) {
          ctx.notes.push_back(element + ": " + type_name(*joint) +
                              " joint branches off the chain at " +
                              link_element(current.link->name) +
                              ", which is fixed to the root, so it cannot move the chain; ignored");
        } else {
          const std::string where =
              current.past_tip
                  ? " joint continues the chain past tip link '" + tip + "'"
                  : " joint branches off the chain at " + link_element(current.link->name);
          const bool by_default = lock.why.rfind("--lock", 0) != 0;
          ctx.notes.push_back(element + ": " + type_name(*joint) + where + ";" + at +
                              ", its links lumped into the body of link '" + base + "'" +
                              (by_default
                                   ? " (--lock " + joint->name + "=VALUE for another value" +
                                         (current.past_tip ? ", or move --tip past it)" : ")")
                                   : std::string()));
        }
      }
      group.links.push_back(
          {child, compose(current.in_body, origin), current.past_tip || child->name == tip});
    }
  }
  return group;
}

Inertia lump(const Context& ctx, const RigidGroup& group) {
  std::vector<Inertia> parts;
  parts.reserve(group.links.size());
  for (const AttachedLink& a : group.links) {
    parts.push_back(link_inertia_in_body(ctx, *a.link, a.in_body));
  }
  const Inertia body = combine(parts);
  const std::string element = link_element(group.links.front().link->name);
  if (!std::isfinite(body.mass) || !finite(body.com) || !body.inertia_com.allFinite()) {
    ctx.problems.fatal(element, "lumped inertia of the body is not finite (numbers too large)");
  }
  // The dynamics use the inertia about the body frame's origin, I + m (|c|² E − c cᵀ).
  if (!std::isfinite(body.mass * body.com.squaredNorm())) {
    ctx.problems.fatal(element, "inertia about the body frame origin is not finite (COM " +
                                    vec(body.com) + " too far away)");
  }
  return body;
}

// ---------------------------------------------------------------------------------------------
// Joints

Eigen::Vector3d unit_axis(const Context& ctx, const urdf::Joint& joint) {
  const std::string element = joint_element(joint.name);
  const Eigen::Vector3d axis = to_eigen(joint.axis);
  if (!finite(axis)) {
    ctx.problems.add(element, "axis is not finite: " + vec(axis));
    return Eigen::Vector3d::UnitZ();
  }
  const double norm = axis.stableNorm();  // stable: an axis like (0, 0, 1e200) is fine
  if (!(norm > kZeroAxisNorm)) {
    ctx.problems.add(element, "axis is zero " + vec(axis));
    return Eigen::Vector3d::UnitZ();
  }
  // Snapped like rotations: exact 0 and ±1 for the code generator.
  const Eigen::Vector3d unit = (axis / norm).unaryExpr(&snap);
  if (std::abs(norm - 1.0) > kUnitAxisTolerance) {
    ctx.notes.push_back(element + ": axis " + vec(axis) + " normalised to " + vec(unit));
  }
  return unit;
}

Pose locked_transform(const Context& ctx, const urdf::Joint& joint, double value) {
  const Pose origin = to_pose(joint.parent_to_joint_origin_transform, ctx.source,
                              joint_element(joint.name), "origin");
  if (value == 0.0) return origin;
  Pose motion;
  const Eigen::Vector3d axis = unit_axis(ctx, joint);
  if (joint.type == urdf::Joint::PRISMATIC) {
    motion.translation = value * axis;
  } else {
    motion.rotation = snap_rotation(Eigen::AngleAxisd(value, axis).toRotationMatrix());
  }
  return compose(origin, motion);
}

bool require_finite(const Context& ctx, double value, const std::string& what,
                    const std::string& element) {
  if (std::isfinite(value)) return true;
  ctx.problems.add(element, what + " is not finite");
  return false;
}

void require_non_negative(const Context& ctx, double value, const std::string& what,
                          const std::string& element) {
  if (require_finite(ctx, value, what, element) && value < 0.0) {
    ctx.problems.add(element, what + " is negative (" + num(value) + ")");
  }
}

JointLimits limits_of(const Context& ctx, const urdf::Joint& joint) {
  const std::string element = joint_element(joint.name);
  JointLimits out;
  if (joint.limits == nullptr) return out;  // urdfdom requires them except for continuous
  const urdf::JointLimits& in = *joint.limits;
  require_non_negative(ctx, in.velocity, "velocity limit", element);
  require_non_negative(ctx, in.effort, "effort limit", element);
  out.velocity = in.velocity;
  out.effort = in.effort;
  if (joint.type == urdf::Joint::CONTINUOUS) return out;  // lower/upper mean nothing there
  if (!require_finite(ctx, in.lower, "lower limit", element) ||
      !require_finite(ctx, in.upper, "upper limit", element)) {
    return out;
  }
  if (in.lower > in.upper) {
    ctx.problems.add(element,
                     "lower limit " + num(in.lower) + " is above upper limit " + num(in.upper));
    return out;
  }
  // Consumers sample and scale within the range; an infinite width breaks them all.
  if (!std::isfinite(in.upper - in.lower)) {
    ctx.problems.add(element, "limit range " + num(in.lower) + " .. " + num(in.upper) +
                                  " is too wide (not finite)");
    return out;
  }
  out.has_position_limits = true;
  out.lower = in.lower;
  out.upper = in.upper;
  return out;
}

Joint make_joint(const Context& ctx, const urdf::Joint& in, const Pose& origin) {
  const std::string element = joint_element(in.name);
  Joint out;
  out.name = in.name;
  out.parent_link = in.parent_link_name;
  out.child_link = in.child_link_name;
  out.type = in.type == urdf::Joint::PRISMATIC    ? JointType::kPrismatic
             : in.type == urdf::Joint::CONTINUOUS ? JointType::kContinuous
                                                  : JointType::kRevolute;
  out.axis = unit_axis(ctx, in);
  if (!finite(origin.translation) || !origin.rotation.allFinite()) {
    ctx.problems.fatal(element, "origin is not finite after folding in fixed joints");
  }
  out.origin = origin;
  out.limits = limits_of(ctx, in);
  if (in.dynamics != nullptr) {
    require_non_negative(ctx, in.dynamics->damping, "damping", element);
    require_non_negative(ctx, in.dynamics->friction, "friction", element);
    out.damping = in.dynamics->damping;
    out.friction = in.dynamics->friction;
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Chain

void extract_chain(const Context& ctx, Chain& chain) {
  const ChainOptions& options = ctx.options;
  chain.root_link = options.root.empty() ? ctx.model.getRoot()->name : options.root;
  find_link(ctx, chain.root_link, "root");
  if (options.tip.empty()) {
    chain.tip_link = default_tip(ctx, chain.root_link);
  } else {
    chain.tip_link = options.tip;
    find_link(ctx, chain.tip_link, "tip");
  }
  check_locks(ctx, chain.root_link);

  const std::vector<JointConstSharedPtr> path = path_between(ctx, chain.root_link, chain.tip_link);
  std::set<std::string> on_path;
  for (const JointConstSharedPtr& joint : path) on_path.insert(joint->name);
  std::vector<JointConstSharedPtr> free;  // the chain's degrees of freedom
  std::set<std::string> free_joints;
  for (const JointConstSharedPtr& joint : path) {
    check_path_joint(ctx, *joint, on_path);
    if (is_free(ctx, *joint) && !(joint->mimic != nullptr && locked_value(ctx, *joint, on_path))) {
      free.push_back(joint);
      free_joints.insert(joint->name);
    }
  }
  // Lock problems first: a bad --lock can be why no movable joint is left.
  ctx.problems.throw_if_any();
  if (free.empty()) {
    refuse(ctx.source, link_element(chain.tip_link),
           "no movable joint between root link '" + chain.root_link + "' and this tip" +
               (options.locks.empty() ? "" : " that --lock leaves free"));
  }
  if (free.size() > static_cast<std::size_t>(kMaxChainDof)) {
    refuse(ctx.source, link_element(chain.tip_link),
           "chain has " + std::to_string(free.size()) + " movable joints, more than the " +
               std::to_string(kMaxChainDof) + " supported");
  }

  // Links on the fixed root are collected only to place the first joint; their inertia does
  // not matter because they never move.
  RigidGroup group =
      collect_group(ctx, chain.root_link, false, on_path, free_joints, chain.tip_link);
  for (const JointConstSharedPtr& joint : free) {
    const Pose* parent = group.pose_of(joint->parent_link_name);
    if (parent == nullptr) {  // cannot happen for a path from urdfdom's tree
      ctx.problems.fatal(joint_element(joint->name), "parent link is not on the chain");
    }
    const Pose origin = compose(*parent, to_pose(joint->parent_to_joint_origin_transform,
                                                 ctx.source, joint_element(joint->name), "origin"));
    chain.joints.push_back(make_joint(ctx, *joint, origin));
    group = collect_group(ctx, joint->child_link_name, true, on_path, free_joints, chain.tip_link);
    chain.bodies.push_back(lump(ctx, group));
  }
  ctx.problems.throw_if_any();
  // The tip is on the path, so it is in the last body's group (fixed and locked joints after
  // the last free one lead to it).
  const Pose* tip = group.pose_of(chain.tip_link);
  if (tip == nullptr) refuse(ctx.source, link_element(chain.tip_link), "tip is not on the chain");
  if (!finite(tip->translation)) {
    refuse(ctx.source, link_element(chain.tip_link), "tip pose is not finite");
  }
  chain.tip_pose = *tip;
}

// The API boundary (urdf_chain.hpp: every refusal is a ModelError): anything else std,
// tinyxml or urdfdom throw while reading `source` is converted, naming the file. Only bad_alloc
// passes: it is no property of the input.
template <class Load>
Chain converted(const std::string& source, const Load& load) {
  try {
    return load();
  } catch (const ModelError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    refuse(source, "file", e.what());
  }
}

Chain parse_unchecked(const std::string& urdf_xml, const std::string& source_name,
                      const ChainOptions& options) {
  const std::string robot_name = check_xml(urdf_xml, source_name);
  Chain chain;
  chain.source = source_name;
  const urdf::ModelInterfaceSharedPtr model =
      parse_with_urdfdom(urdf_xml, source_name, robot_name, chain.warnings);
  const std::string robot_element = "robot '" + model->getName() + "'";
  Problems problems(source_name);
  const Context ctx{*model,   source_name, robot_element, options,
                    problems, chain.notes, chain.warnings};
  extract_chain(ctx, chain);
  check_mass_matrix_regular(chain);
  return chain;
}

}  // namespace

void add_lock(ChainOptions& options, const std::string& name_equals_value) {
  const std::string argument = "--lock '" + name_equals_value + "'";
  // The last '=': joint names may contain '=', numbers never do.
  const std::size_t equals = name_equals_value.rfind('=');
  if (equals == std::string::npos || equals == 0) {
    throw ModelError(argument +
                     ": expected NAME=VALUE (a joint name and the value, rad or m, "
                     "to lock it at)");
  }
  const std::string name = name_equals_value.substr(0, equals);
  const std::string text = trim(name_equals_value.substr(equals + 1));
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec == std::errc::result_out_of_range) {
    throw ModelError(argument + ": the value '" + text + "' is beyond the range of a double");
  }
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() ||
      !std::isfinite(value)) {
    throw ModelError(argument + ": the value '" + text +
                     "' is not a finite decimal number (such as 0.5 or -1e-3; no '+')");
  }
  if (!options.locks.emplace(name, value).second) {
    throw ModelError(argument + ": joint '" + name + "' is locked twice");
  }
}

std::string read_urdf_file(const std::filesystem::path& path) {
  return read_urdf_bytes(path);
}

Chain load_chain(const std::filesystem::path& path, const ChainOptions& options) {
  const std::string source = path.string();
  return converted(source, [&] { return parse_unchecked(read_urdf_bytes(path), source, options); });
}

Chain parse_chain(const std::string& urdf_xml, const std::string& source_name,
                  const ChainOptions& options) {
  return converted(source_name, [&] { return parse_unchecked(urdf_xml, source_name, options); });
}

}  // namespace rdyn
