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
#include <set>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "rdyn/mass_check.hpp"

namespace rdyn {
namespace {

namespace fs = std::filesystem;

using urdf::JointConstSharedPtr;
using urdf::LinkConstSharedPtr;

// tinyxml parses nested elements recursively; a URDF is about five levels deep, so this is
// generous while keeping any parser far from the end of a (even small, thread) stack.
constexpr int kMaxXmlDepth = 256;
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

// ---------------------------------------------------------------------------------------------
// Capturing urdfdom's reasons

// urdfdom reports why it refuses a file only through console_bridge, then returns null. While
// one of these is alive, error messages are collected here (so they reach the ModelError) and
// lower-level messages are forwarded to the previous handler unchanged.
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
    } else if (previous_handler_ != nullptr && level >= previous_level_) {
      previous_handler_->log(text, level, filename, line);
    }
  }

  const std::vector<std::string>& errors() const { return errors_; }

 private:
  console_bridge::OutputHandler* const previous_handler_;
  const console_bridge::LogLevel previous_level_;
  std::vector<std::string> errors_;
};

// ---------------------------------------------------------------------------------------------
// Reading and structural guards

std::string read_urdf_file(const fs::path& path) {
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

  TiXmlDocument doc;
  doc.Parse(xml.c_str());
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
                                                 const std::string& robot_name) {
  const std::string element = robot_name.empty() ? "robot" : "robot '" + robot_name + "'";
  std::vector<std::string> errors;
  urdf::ModelInterfaceSharedPtr model;
  {
    ConsoleCapture capture;  // not const: console_bridge calls log() on it
    try {
      model = urdf::parseURDF(xml);
    } catch (const std::exception& e) {  // some urdfdom versions throw instead of logging
      errors.push_back(e.what());
    }
    errors.insert(errors.begin(), capture.errors().begin(), capture.errors().end());
  }
  if (model == nullptr || model->getRoot() == nullptr) {
    refuse(source, element,
           "rejected by urdfdom: " + (errors.empty() ? "no reason given" : join(errors, "; ")));
  }
  return model;
}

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

// Refuses inertia tensors no rigid body can have. Eigenvalues do not depend on the frame, so
// this runs on the tensor as the URDF gives it.
void check_physical_inertia(const Eigen::Matrix3d& inertia, const std::string& source,
                            const std::string& element) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(inertia, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d l = solver.eigenvalues();  // ascending
  if (solver.info() != Eigen::Success || !finite(l)) {
    refuse(source, element, "inertia tensor has no finite principal moments");
  }
  if (!(l(0) > kInertiaPositiveTolerance * l(2))) {
    refuse(source, element, "inertia about the COM is not positive definite (" + moments(l) + ")");
  }
  // The largest moment is the only one that can exceed the sum of the other two.
  if (l(2) > l(0) + l(1) + kInertiaTriangleTolerance * l.sum()) {
    refuse(source, element,
           "inertia violates the triangle inequality (" + moments(l) +
               "; the largest exceeds the sum of the other two)");
  }
}

// The link's inertia in the frame of the body it is rigidly attached to at `link_in_body`.
Inertia link_inertia_in_body(const urdf::Link& link, const Pose& link_in_body,
                             const std::string& source) {
  if (link.inertial == nullptr) return {};
  const urdf::Inertial& in = *link.inertial;
  const std::string element = link_element(link.name);
  if (!std::isfinite(in.mass)) refuse(source, element, "mass is not finite");
  if (in.mass < 0.0) refuse(source, element, "mass is negative (" + num(in.mass) + " kg)");

  Eigen::Matrix3d local;
  local << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!local.allFinite()) refuse(source, element, "inertia tensor is not finite");
  if (in.mass == 0.0) {
    if ((local.array() != 0.0).any()) {
      refuse(source, element, "massless link has a non-zero inertia tensor");
    }
    return {};  // contributes nothing; its <origin> is irrelevant
  }
  check_physical_inertia(local, source, element);

  // <inertial><origin rpy> means the tensor is given in a frame rotated by rpy.
  const Pose inertial =
      compose(link_in_body, to_pose(in.origin, source, element, "inertial origin"));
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

// Everything the chain extraction needs, read-only.
struct Context {
  const urdf::ModelInterface& model;
  const std::string& source;
  const std::string& robot_element;

  LinkConstSharedPtr link(const std::string& name) const { return model.getLink(name); }
};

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

// The leaves below `root` whose paths have the most movable joints, sorted by name, and whether
// those paths all have the same movable joints. In a tree the movable joints on a path are
// fixed by the last of them, so comparing that one joint is enough (and keeps this linear).
struct DeepestLeaves {
  std::vector<std::string> names;
  bool same_movable_joints = true;
};

DeepestLeaves deepest_leaves(const Context& ctx, const std::string& root) {
  struct Visit {
    LinkConstSharedPtr link;
    int movable;                      // movable joints from root to here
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
        const bool movable = is_movable(*joint);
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
std::string default_tip(const Context& ctx, const std::string& root,
                        std::vector<std::string>& notes) {
  const DeepestLeaves leaves = deepest_leaves(ctx, root);
  if (!leaves.same_movable_joints) {
    refuse(ctx.source, ctx.robot_element,
           "several candidate tips below root link '" + root + "' (" + join(leaves.names, ", ") +
               "); pass the tip link to use (ChainOptions::tip)");
  }
  if (leaves.names.size() > 1) {
    notes.push_back(link_element(leaves.names.front()) + ": chosen as tip among leaves that " +
                    "differ only by fixed joints (" + join(leaves.names, ", ") + ")");
  }
  return leaves.names.front();
}

void check_path_joint(const Context& ctx, const urdf::Joint& joint) {
  const std::string element = joint_element(joint.name);
  switch (joint.type) {
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS:
    case urdf::Joint::PRISMATIC:
    case urdf::Joint::FIXED:
      break;
    default:
      refuse(ctx.source, element,
             type_name(joint) + " joint on the chain is not supported (only revolute, " +
                 "continuous, prismatic and fixed)");
  }
  if (joint.mimic != nullptr && is_movable(joint)) {
    refuse(ctx.source, element,
           "mimic joints are not supported yet (it mimics '" + joint.mimic->joint_name + "')");
  }
}

// ---------------------------------------------------------------------------------------------
// Rigid groups: a chain body and everything attached to it through fixed joints

struct AttachedLink {
  LinkConstSharedPtr link;
  Pose in_body;  // the link's frame in the body's frame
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

// Collects `base` and all links hanging on it through fixed joints. A movable joint that is not
// the chain's next joint is a branch: on the fixed root it cannot affect the chain and is
// ignored (with a note); on a moving body it would, so it is refused.
RigidGroup collect_group(const Context& ctx, const std::string& base, bool moving,
                         const std::set<std::string>& path_joints,
                         std::vector<std::string>& notes) {
  RigidGroup group;
  group.links.push_back({ctx.link(base), Pose{}});
  for (std::size_t next = 0; next < group.links.size(); ++next) {
    const AttachedLink current = group.links[next];  // copy: push_back below reallocates
    for (const auto& joint : current.link->child_joints) {
      const LinkConstSharedPtr child = ctx.link(joint->child_link_name);
      if (child == nullptr) continue;  // urdfdom guarantees it exists
      if (!is_movable(*joint)) {
        const Pose origin = to_pose(joint->parent_to_joint_origin_transform, ctx.source,
                                    joint_element(joint->name), "origin");
        group.links.push_back({child, compose(current.in_body, origin)});
      } else if (path_joints.count(joint->name) == 0) {
        const std::string what = type_name(*joint) + " joint branches off the chain at " +
                                 link_element(current.link->name);
        if (moving) {
          refuse(ctx.source, joint_element(joint->name),
                 what + "; only branches on fixed joints can be lumped into a moving body " +
                     "(choose root/tip so that the chain avoids it)");
        }
        notes.push_back(joint_element(joint->name) + ": " + what +
                        ", which is fixed to the root, so it cannot move the chain; ignored");
      }
    }
  }
  return group;
}

Inertia lump(const Context& ctx, const RigidGroup& group) {
  std::vector<Inertia> parts;
  parts.reserve(group.links.size());
  for (const AttachedLink& a : group.links) {
    parts.push_back(link_inertia_in_body(*a.link, a.in_body, ctx.source));
  }
  const Inertia body = combine(parts);
  const std::string element = link_element(group.links.front().link->name);
  if (!std::isfinite(body.mass) || !finite(body.com) || !body.inertia_com.allFinite()) {
    refuse(ctx.source, element, "lumped inertia of the body is not finite (numbers too large)");
  }
  // The dynamics use the inertia about the body frame's origin, I + m (|c|² E − c cᵀ).
  if (!std::isfinite(body.mass * body.com.squaredNorm())) {
    refuse(ctx.source, element,
           "inertia about the body frame origin is not finite (COM " + vec(body.com) +
               " too far away)");
  }
  return body;
}

// ---------------------------------------------------------------------------------------------
// Joints

Eigen::Vector3d unit_axis(const urdf::Joint& joint, const std::string& source,
                          std::vector<std::string>& notes) {
  const std::string element = joint_element(joint.name);
  const Eigen::Vector3d axis = to_eigen(joint.axis);
  if (!finite(axis)) refuse(source, element, "axis is not finite: " + vec(axis));
  const double norm = axis.stableNorm();  // stable: an axis like (0, 0, 1e200) is fine
  if (!(norm > kZeroAxisNorm)) refuse(source, element, "axis is zero " + vec(axis));
  // Snapped like rotations: exact 0 and ±1 for the code generator.
  const Eigen::Vector3d unit = (axis / norm).unaryExpr(&snap);
  if (std::abs(norm - 1.0) > kUnitAxisTolerance) {
    notes.push_back(element + ": axis " + vec(axis) + " normalised to " + vec(unit));
  }
  return unit;
}

void require_finite(double value, const std::string& what, const std::string& source,
                    const std::string& element) {
  if (!std::isfinite(value)) refuse(source, element, what + " is not finite");
}

void require_non_negative(double value, const std::string& what, const std::string& source,
                          const std::string& element) {
  require_finite(value, what, source, element);
  if (value < 0.0) refuse(source, element, what + " is negative (" + num(value) + ")");
}

JointLimits limits_of(const urdf::Joint& joint, const std::string& source) {
  const std::string element = joint_element(joint.name);
  JointLimits out;
  if (joint.limits == nullptr) return out;  // urdfdom requires them except for continuous
  const urdf::JointLimits& in = *joint.limits;
  require_non_negative(in.velocity, "velocity limit", source, element);
  require_non_negative(in.effort, "effort limit", source, element);
  out.velocity = in.velocity;
  out.effort = in.effort;
  if (joint.type == urdf::Joint::CONTINUOUS) return out;  // lower/upper mean nothing there
  require_finite(in.lower, "lower limit", source, element);
  require_finite(in.upper, "upper limit", source, element);
  if (in.lower > in.upper) {
    refuse(source, element,
           "lower limit " + num(in.lower) + " is above upper limit " + num(in.upper));
  }
  // Consumers sample and scale within the range; an infinite width breaks them all.
  if (!std::isfinite(in.upper - in.lower)) {
    refuse(source, element,
           "limit range " + num(in.lower) + " .. " + num(in.upper) + " is too wide (not finite)");
  }
  out.has_position_limits = true;
  out.lower = in.lower;
  out.upper = in.upper;
  return out;
}

Joint make_joint(const urdf::Joint& in, const Pose& origin, const std::string& source,
                 std::vector<std::string>& notes) {
  const std::string element = joint_element(in.name);
  Joint out;
  out.name = in.name;
  out.parent_link = in.parent_link_name;
  out.child_link = in.child_link_name;
  out.type = in.type == urdf::Joint::PRISMATIC    ? JointType::kPrismatic
             : in.type == urdf::Joint::CONTINUOUS ? JointType::kContinuous
                                                  : JointType::kRevolute;
  out.axis = unit_axis(in, source, notes);
  if (!finite(origin.translation) || !origin.rotation.allFinite()) {
    refuse(source, element, "origin is not finite after folding in fixed joints");
  }
  out.origin = origin;
  out.limits = limits_of(in, source);
  if (in.dynamics != nullptr) {
    require_non_negative(in.dynamics->damping, "damping", source, element);
    require_non_negative(in.dynamics->friction, "friction", source, element);
    out.damping = in.dynamics->damping;
    out.friction = in.dynamics->friction;
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Chain

Chain extract_chain(const Context& ctx, const ChainOptions& options) {
  Chain chain;
  chain.source = ctx.source;
  chain.root_link = options.root.empty() ? ctx.model.getRoot()->name : options.root;
  find_link(ctx, chain.root_link, "root");
  if (options.tip.empty()) {
    chain.tip_link = default_tip(ctx, chain.root_link, chain.notes);
  } else {
    chain.tip_link = options.tip;
    find_link(ctx, chain.tip_link, "tip");
  }

  const std::vector<JointConstSharedPtr> path = path_between(ctx, chain.root_link, chain.tip_link);
  std::vector<JointConstSharedPtr> movable;
  std::set<std::string> path_joints;
  for (const JointConstSharedPtr& joint : path) {
    check_path_joint(ctx, *joint);
    path_joints.insert(joint->name);
    if (is_movable(*joint)) movable.push_back(joint);
  }
  if (movable.empty()) {
    refuse(ctx.source, link_element(chain.tip_link),
           "no movable joint between root link '" + chain.root_link + "' and this tip");
  }
  if (movable.size() > static_cast<std::size_t>(kMaxChainDof)) {
    refuse(ctx.source, link_element(chain.tip_link),
           "chain has " + std::to_string(movable.size()) + " movable joints, more than the " +
               std::to_string(kMaxChainDof) + " supported");
  }

  // Links on the fixed root are collected only to place the first joint; their inertia does
  // not matter because they never move.
  RigidGroup group = collect_group(ctx, chain.root_link, false, path_joints, chain.notes);
  for (const JointConstSharedPtr& joint : movable) {
    const Pose* parent = group.pose_of(joint->parent_link_name);
    if (parent == nullptr) {  // cannot happen for a path from urdfdom's tree
      refuse(ctx.source, joint_element(joint->name), "parent link is not on the chain");
    }
    const Pose origin = compose(*parent, to_pose(joint->parent_to_joint_origin_transform,
                                                 ctx.source, joint_element(joint->name), "origin"));
    chain.joints.push_back(make_joint(*joint, origin, ctx.source, chain.notes));
    group = collect_group(ctx, joint->child_link_name, true, path_joints, chain.notes);
    chain.bodies.push_back(lump(ctx, group));
  }
  // The tip is on the path, so it is in the last body's group (fixed joints after the last
  // movable one lead to it).
  const Pose* tip = group.pose_of(chain.tip_link);
  if (tip == nullptr) refuse(ctx.source, link_element(chain.tip_link), "tip is not on the chain");
  if (!finite(tip->translation)) {
    refuse(ctx.source, link_element(chain.tip_link), "tip pose is not finite");
  }
  chain.tip_pose = *tip;
  return chain;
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
  const urdf::ModelInterfaceSharedPtr model = parse_with_urdfdom(urdf_xml, source_name, robot_name);
  const std::string robot_element = "robot '" + model->getName() + "'";
  const Context ctx{*model, source_name, robot_element};
  Chain chain = extract_chain(ctx, options);
  check_mass_matrix_regular(chain);
  return chain;
}

}  // namespace

Chain load_chain(const std::filesystem::path& path, const ChainOptions& options) {
  const std::string source = path.string();
  return converted(source, [&] { return parse_unchecked(read_urdf_file(path), source, options); });
}

Chain parse_chain(const std::string& urdf_xml, const std::string& source_name,
                  const ChainOptions& options) {
  return converted(source_name, [&] { return parse_unchecked(urdf_xml, source_name, options); });
}

}  // namespace rdyn
