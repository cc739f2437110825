// The model registry of the application layer: which robot dynamics a URDF file gets.
//
//   make_dynamics(path) returns the compiled-in generated dynamics when the file's stem and
//   SHA-256 match a model compiled into this library, else the templated algorithms of the
//   core on the loaded chain (with a note that the generated path is faster).
//   The models compiled in are those of the CMake list FOPID_COMPILED_MODELS (default: the
//   models the shipped scenarios use, fanuc_m710ic70 and planar_2r); app/CMakeLists.txt
//   generates one small adaptor per model and the registry behind compiled_models().
//
// Usage
//   fopid::DynamicsPtr robot = fopid::make_dynamics("models/fanuc_m710ic70.urdf");
//   robot->info().implementation   // "generated" or "templated"
#pragma once

#include <filesystem>
#include <iosfwd>
#include <span>
#include <string>

#include "fopid/dynamics.hpp"
#include "rdyn/urdf_chain.hpp"

namespace fopid {

// A model compiled in at build time (one per entry of FOPID_COMPILED_MODELS).
struct CompiledModel {
  const char* stem;    // file stem, e.g. "fanuc_m710ic70"
  const char* sha256;  // lower-case hex SHA-256 of the URDF file it was generated from
  DynamicsPtr (*make)(const std::string& source);
};

// Every compiled-in model (generated registry, sorted by stem).
std::span<const CompiledModel> compiled_models();

struct DynamicsOptions {
  bool allow_generated = true;    // false forces the templated path
  std::ostream* notes = nullptr;  // where the "generated path is faster" note and the URDF's
                                  // warnings go; null = silent (the fopid command passes
                                  // std::cerr)
  rdyn::ChainOptions chain = {};  // root, tip, locks, ...: anything but the default selects a
                                  // chain the compiled-in code is not of, so the templated path
};

// The compiled-in dynamics when the file's stem and SHA-256 match a registered model and
// options.chain is the default, else the templated algorithms on the loaded chain. Throws
// rdyn::ModelError (bad URDF) or std::runtime_error (unreadable file).
DynamicsPtr make_dynamics(const std::filesystem::path& urdf, const DynamicsOptions& options = {});

// The folder of the shipped data (models/, scenarios/, the plotting script): the environment
// variable FOPID_DATA_DIR when set, else share/fopid next to the running executable's bin/
// (<prefix>/share/fopid when installed, <build>/share/fopid in a build tree); empty when neither
// can be told. Never throws.
std::filesystem::path data_dir();

}  // namespace fopid
