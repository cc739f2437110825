// The URDF front end: urdfdom parses, this validates and extracts one serial chain.
//
//   rdyn::Chain chain = rdyn::load_chain("models/fanuc_m710ic70.urdf");
//
// Every refusal throws rdyn::ModelError whose message names the file, the element and the
// reason, e.g. "bad.urdf: joint 'joint_2': axis is zero". Nothing is written anywhere.
//
// What is refused: missing file, not XML, not a URDF, no movable joint left, root/tip not found
// or not connected, several candidate tips, floating/planar joints on the chain, mimic joints on
// the chain that nothing locks, zero or non-finite axis, non-finite numbers, negative or
// non-finite mass, an inertia tensor with a clearly negative principal moment, one violating the
// triangle inequality (unless allow_nonphysical_inertia), a chain whose inertia makes M(q)
// singular (e.g. a point mass on the axis of the only joint that moves it). A non-unit axis is
// normalised and noted in Chain::notes.
//
// Also refused: files larger than kMaxUrdfBytes (checked before reading), directories and other
// non-regular files, NUL bytes, XML nested more than 256 levels deep (tinyxml would overflow the
// stack), links with several parent joints or on a cycle (urdfdom 3.0 lets those through),
// a joint whose parent is its child, lower limit above upper or a limit range whose width
// overflows, negative velocity/effort limits, damping or friction, more than kMaxChainDof
// movable joints, and numbers that become non-finite while folding and lumping, including a
// body's inertia about its frame origin (urdfdom itself refuses "nan" and "inf" in the text).
// Locks (ChainOptions::locks, urdf2dyn --lock NAME=VALUE) naming no joint, a fixed, floating or
// planar joint, a joint not below the root link, or a value that is not finite or outside the
// joint's position limits.
//
// One message for all: the per-link and per-joint problems (mass, inertia, limits, damping,
// friction, axis, locks) of every link and joint the chain uses are collected and thrown as one
// ModelError, "file: N problems: element: reason; element: reason"; structural refusals (file,
// XML, tree, root/tip) stop at the first.
//
// Chain selection: the path from root to tip. Its movable joints are the chain's joints, except
// those locked. A locked joint becomes a fixed joint whose transform is its origin moved by the
// lock value, so its child is lumped into the body it hangs from (Pinocchio's
// buildReducedModel does the same). Links hanging on a moving body through fixed or locked
// joints are lumped into it. Every movable joint off the path (gripper fingers, joints past the
// tip, mimic joints among them) is locked: at its --lock value if given; a mimic joint whose
// mimicked joint is locked (or off the chain) follows it, multiplier · value + offset; any other
// at 0. Each gets a note naming it ("branches off the chain" or "continues the chain past the
// tip"). A mimic joint on the chain is locked the same way when the joint it mimics is locked;
// otherwise it is refused: its motion is not independent, which a serial chain cannot express.
// Everything hanging on the fixed root cannot affect the chain and is ignored (movable joints
// there are noted). Without a tip, the leaves below root with the most movable (unlocked)
// joints must all share the same movable joints; the first of them by name is taken (and
// noted); otherwise the message asks for --tip.
//
// Exactness: rotation-matrix and axis entries within kRotationSnapTolerance of 0, -1 or +1 are
// set to exactly that value, so URDF frames built from rpy multiples of π/2 give exact zeros. A
// joint locked at 0 contributes exactly its origin.
//
// Inertia checks, per URDF link with mass > 0, on the principal moments l0 <= l1 <= l2 of the
// inertia about its COM, with s = |l0| + |l1| + |l2| and the floor f = kInertiaPositiveTolerance
// · mass · (1 m)² (the rounding of a tensor that is 0: a point mass): positive semi-definite
// means l0 >= -max(kInertiaSemidefiniteTolerance · s, f); the triangle inequality is
// l2 <= l0 + l1 + max(kInertiaTriangleTolerance · s, f) (CAD exports print ~6 digits, and a
// thin disk sits exactly on the bound). Point masses (tensor 0) pass; M(q) is then checked to be
// regular. Sums of such tensors satisfy both, so lumped bodies need no second check. With
// allow_nonphysical_inertia a triangle violation is a warning (Chain::warnings) and the tensor
// is used as given (the user vouches for it, e.g. an identified model); a negative moment is
// always refused (M(q) could become indefinite). A massless link with a non-zero tensor is a
// warning and the tensor is ignored: without mass there is no rigid body to have that inertia
// (such tensors are placeholders for simulators), and keeping it would give rotational inertia
// with no mass, which KDL and the physical-consistency checks treat as invalid.
//
// Warnings: Chain::warnings holds those above and urdfdom's own warnings (captured while
// parsing, each once, instead of going to the console), for the caller to print once.
//
// Thread safety: not thread-safe. urdfdom reports its reasons only through console_bridge,
// whose output handler is process-wide; while parsing, it is replaced by a capturing handler
// and restored afterwards. Do not load chains from several threads at once, nor while another
// thread changes the console_bridge handler.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>

#include "rdyn/chain.hpp"

namespace rdyn {

class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ChainOptions {
  std::string root = {};  // root link; empty = the URDF's root link
  std::string tip = {};  // tip link; empty = the single leaf (leaves differing only by fixed joints
                         // count as one)
  std::map<std::string, double> locks = {};  // joint name -> value it is fixed at (rad or m)
  bool allow_nonphysical_inertia = false;    // triangle-inequality violations only warn

  bool is_default() const {
    return root.empty() && tip.empty() && locks.empty() && !allow_nonphysical_inertia;
  }
};

// Adds "NAME=VALUE" (urdf2dyn --lock, CMake LOCK) to options.locks. Throws ModelError naming
// the argument when it is malformed, its value not a finite number, or NAME already locked.
void add_lock(ChainOptions& options, const std::string& name_equals_value);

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
inline constexpr double kInertiaSemidefiniteTolerance = 1e-6;
inline constexpr double kInertiaTriangleTolerance = 1e-6;

// The bytes of the URDF file `path`, refused (ModelError naming the file) when it does not
// exist, is a directory, FIFO or device, is larger than kMaxUrdfBytes, or cannot be read.
std::string read_urdf_file(const std::filesystem::path& path);

// Loads and validates `path`. Throws ModelError.
Chain load_chain(const std::filesystem::path& path, const ChainOptions& options = {});

// Same, from URDF text; `source_name` is used in messages.
Chain parse_chain(const std::string& urdf_xml, const std::string& source_name,
                  const ChainOptions& options = {});

}  // namespace rdyn
