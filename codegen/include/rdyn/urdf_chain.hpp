// The URDF front end: urdfdom parses, this validates and extracts one serial chain.
//
//   rdyn::Chain chain = rdyn::load_chain("models/fanuc_m710ic70.urdf");
//
// Every refusal throws rdyn::ModelError whose message names the file, the element and the
// reason, e.g. "bad.urdf: joint 'joint_2': axis is zero". Nothing is written anywhere.
//
// What is refused: missing file, not XML, not a URDF, no movable joint, root/tip not found or
// not connected, several candidate tips, floating/planar joints on the chain, mimic joints,
// branches that hang on movable joints, zero or non-finite axis, non-finite numbers, negative
// or non-finite mass, inertia not positive definite (for a body with mass) or violating the
// triangle inequality, a chain whose inertia makes M(q) singular. A non-unit axis is
// normalised and noted in Chain::notes.
//
// Also refused: files larger than kMaxUrdfBytes (checked before reading), directories and other
// non-regular files, NUL bytes, XML nested more than 256 levels deep (tinyxml would overflow the
// stack), links with several parent joints or on a cycle (urdfdom 3.0 lets those through),
// a joint whose parent is its child, lower limit above upper or a limit range whose width
// overflows, negative velocity/effort limits, damping or friction, a massless link with a
// non-zero inertia tensor, more than kMaxChainDof movable joints, and numbers that become
// non-finite while folding and lumping, including a body's inertia about its frame origin
// (urdfdom itself refuses "nan" and "inf" in the text).
//
// Chain selection: the path from root to tip. Links hanging on a moving body through fixed
// joints are lumped into it; a movable joint branching off a moving body is refused. Everything
// hanging on the fixed root (fixed or movable) cannot affect the chain and is ignored; ignored
// movable joints are noted. Without a tip, the leaves below root with the most movable joints
// must all share the same movable joints; the first of them by name is taken (and noted).
//
// Exactness: rotation-matrix and axis entries within kRotationSnapTolerance of 0, -1 or +1 are
// set to exactly that value, so URDF frames built from rpy multiples of π/2 give exact zeros.
//
// Inertia checks, per URDF link with mass > 0, on the principal moments l0 <= l1 <= l2 of the
// inertia about its COM: positive definite means l0 > kInertiaPositiveTolerance · l2; the
// triangle inequality is l2 <= l0 + l1 + kInertiaTriangleTolerance · (l0 + l1 + l2) (CAD
// exports print ~6 digits, and a thin disk sits exactly on the bound). Sums of such tensors
// satisfy both, so lumped bodies need no second check.
//
// Thread safety: not thread-safe. urdfdom reports its reasons only through console_bridge,
// whose output handler is process-wide; while parsing, it is replaced by a capturing handler
// and restored afterwards. Do not load chains from several threads at once, nor while another
// thread changes the console_bridge handler.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "rdyn/chain.hpp"

namespace rdyn {

class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ChainOptions {
  std::string root;  // root link; empty = the URDF's root link
  std::string tip;   // tip link; empty = the single leaf (leaves differing only by fixed joints
                     // count as one)
};

// Largest URDF file accepted, bytes; larger files are refused before parsing.
inline constexpr std::uintmax_t kMaxUrdfBytes = 64u * 1024u * 1024u;

// Most movable joints a chain may have (M(q) checks and code generation are O(n²) or worse).
inline constexpr int kMaxChainDof = 512;

// Most <link> elements, and most joints between a link and its root, accepted in a URDF:
// checked on the XML before urdfdom builds (and recursively frees) its link tree.
inline constexpr std::size_t kMaxLinks = 200000;
inline constexpr std::size_t kMaxLinkTreeDepth = 50000;

// Rotation and axis entries this close to 0 or ±1 are snapped to exactly 0 or ±1.
inline constexpr double kRotationSnapTolerance = 1e-12;

// Relative tolerances of the inertia checks (see the header comment).
inline constexpr double kInertiaPositiveTolerance = 1e-12;
inline constexpr double kInertiaTriangleTolerance = 1e-6;

// Loads and validates `path`. Throws ModelError.
Chain load_chain(const std::filesystem::path& path, const ChainOptions& options = {});

// Same, from URDF text; `source_name` is used in messages.
Chain parse_chain(const std::string& urdf_xml, const std::string& source_name,
                  const ChainOptions& options = {});

}  // namespace rdyn
