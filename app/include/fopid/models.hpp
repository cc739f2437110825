// The model registry of the application layer: which robot dynamics a URDF file gets.
//
//   make_dynamics(path) returns the compiled-in generated dynamics when the file's stem and
//   SHA-256 match a model compiled into this library, else the generated dynamics compiled at
//   run time into a cache (rdyn/jit.hpp; a few seconds once per model), else (JIT off or
//   impossible, with a warning) the templated algorithms of the core on the loaded chain.
//   The models compiled in are those of the CMake list FOPID_COMPILED_MODELS (default: the
//   models the shipped scenarios use, fanuc_m710ic70 and planar_2r); app/CMakeLists.txt
//   generates one small adaptor per model and the registry behind compiled_models().
//
// Usage
//   fopid::DynamicsPtr robot = fopid::make_dynamics("models/fanuc_m710ic70.urdf");
//   robot->info().implementation   // "generated" or "templated"
//   robot->info().code_source      // "compiled-in", "jit" or "templated"
#pragma once

#include <filesystem>
#include <iosfwd>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>

#include "fopid/dynamics.hpp"
#include "rdyn/urdf_chain.hpp"

namespace fopid {

// A model compiled in at build time (one per entry of FOPID_COMPILED_MODELS).
struct CompiledModel {
  const char* stem;    // file stem, e.g. "fanuc_m710ic70"
  const char* sha256;  // lower-case hex SHA-256 of the URDF file it was generated from
  DynamicsPtr (*make)(const std::string& source, const std::string& header_sha256);
};

// Every compiled-in model (generated registry, sorted by stem).
std::span<const CompiledModel> compiled_models();

// Whether a URDF that is not compiled in is generated and compiled at run time (rdyn/jit.hpp).
enum class JitMode {
  automatic,  // JIT; if it cannot (no compiler, cache not writable, compile error) warn on
              // `notes` and run the templated algorithms
  off,        // templated algorithms
  force,      // JIT or throw JitFailure
};

// "auto", "off", "force"; nullopt for anything else.
std::optional<JitMode> parse_jit_mode(const std::string& text);

struct DynamicsOptions {
  bool allow_generated = true;    // false forces the templated path (no JIT either)
  std::ostream* notes = nullptr;  // notes and warnings (the JIT's "compiling" line, a fallback
                                  // to the templated algorithms); null = silent (the fopid
                                  // command passes std::cerr)
  JitMode jit = JitMode::automatic;
  std::filesystem::path cache_dir{};  // JIT cache; empty = $FOPID_CACHE_DIR, $XDG_CACHE_HOME/fopid
                                      // or ~/.cache/fopid
  std::string compiler{};             // empty = $FOPID_JIT_COMPILER, else the configure-time one
  rdyn::ChainOptions chain = {};      // root, tip, locks, ...: anything but the default selects a
                                  // chain the compiled-in code is not of (then JIT or templated)
};

// JitMode::force and the JIT failed: the message names the reason (and the compiler's log).
class JitFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The compiled-in dynamics when the file's stem and SHA-256 match a registered model
// (code_source "compiled-in"), else the JIT-compiled generated dynamics ("jit", unless
// options.jit is off), else the templated algorithms on the loaded chain ("templated"). Throws
// rdyn::ModelError (bad URDF), std::runtime_error (unreadable file) or JitFailure.
DynamicsPtr make_dynamics(const std::filesystem::path& urdf, const DynamicsOptions& options = {});

// The dynamics of a chain no file holds as such: the chain of `urdf` after a change (a plant
// mismatch: payload, link masses, friction; fopid::apply_mismatch). The JIT-compiled generated
// code as make_dynamics would give for a file that is not compiled in (options.allow_generated,
// options.jit), else the templated algorithms. The JIT's key holds every number of the chain,
// so each change gets its own cache entry. Throws std::runtime_error (unreadable `urdf`) or
// JitFailure.
DynamicsPtr make_chain_dynamics(const rdyn::Chain& chain, const std::filesystem::path& urdf,
                                const DynamicsOptions& options = {});

// The folder of the shipped data (models/, scenarios/, the plotting script): the environment
// variable FOPID_DATA_DIR when set, else share/fopid next to the running executable's bin/
// (<prefix>/share/fopid when installed, <build>/share/fopid in a build tree) when it exists,
// else the first share/fopid in the folders above the library this function is in (the Python
// module run by python3: <prefix>/lib/python3/dist-packages/fopid/ or <build>/python/fopid/);
// else the executable's, or empty when no executable can be told. Never throws.
std::filesystem::path data_dir();

}  // namespace fopid
