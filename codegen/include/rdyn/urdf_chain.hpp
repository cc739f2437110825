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
#pragma once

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

// Loads and validates `path`. Throws ModelError.
Chain load_chain(const std::filesystem::path& path, const ChainOptions& options = {});

// Same, from URDF text; `source_name` is used in messages.
Chain parse_chain(const std::string& urdf_xml, const std::string& source_name,
                  const ChainOptions& options = {});

}  // namespace rdyn
