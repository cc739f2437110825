// Just-in-time compilation of generated dynamics: a chain in, a loaded shared object out.
//
//   rdyn::jit::Options options;             // cache folder, compiler, notes stream
//   const rdyn::jit::Library lib = rdyn::jit::load(chain, urdf_sha256, options);
//   auto* mb = reinterpret_cast<rdyn::jit::MassAndBiasFn>(lib.symbol(rdyn::jit::kMassAndBias));
//
// What happens: the header is generated in-process (rdyn::generate_header, namespace
// kNamespace: no name from the URDF becomes code), a fixed C-ABI wrapper is appended
// (translation_unit), and the whole is compiled with the C++ compiler recorded when the project
// was configured and fixed flags (compiler_flags(): -std=c++20 -O2 -fPIC, nothing
// machine-specific), beside any further sources of the caller's (Options::extra_sources, each
// with flags of its own, e.g. SIMD kernels for one instruction set; all compiled at once, one
// compiler process each), and linked (-shared) into `<cache>/<key>.so`, then dlopen'ed. The key
// is the SHA-256 of the sources (the translation unit holds the URDF's SHA-256, the generator
// version and every number of the chain, so the chain options and the gravity are covered),
// the ABI version, the compiler's path, size and modification time, and every flag. File names
// in the cache are the key only.
//
// Cache folder: options.cache_dir, else $FOPID_CACHE_DIR, else $XDG_CACHE_HOME/fopid, else
// $HOME/.cache/fopid. Entry: `<key>.so` and `<key>.sha256` (the SHA-256 of the .so, written
// after it: the entry is complete only when both exist and agree). Each process compiles to its
// own temporary in the folder, loads that, and renames it into place (atomic), so processes
// sharing the cache never see a partial file; an entry that is incomplete, does not match its
// checksum, does not dlopen or lacks a symbol is rebuilt. A failed compile keeps its log in
// `<key>.log`. The compiler runs through fork + execv with an argument array (no shell).
//
// Compiler: options.compiler, else $FOPID_JIT_COMPILER, else the recorded one.
//
// CPU time: each compiler process may use options.compiler_cpu_seconds of CPU (else
// $FOPID_JIT_CPU_SECONDS, else kDefaultCompilerCpuSeconds), a limit the kernel enforces
// (RLIMIT_CPU, which the driver's own children, cc1plus and the assembler, inherit): a compile
// that runs away ends with Error compile_failed, naming the limit, instead of holding its
// caller for good. A compiler that waits without using the CPU is not bounded by it.
//
// Thread safety: load() may run in several threads and processes at once (temporaries are per
// process and thread). Failures throw rdyn::jit::Error with its kind.
#pragma once

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "rdyn/chain.hpp"

namespace rdyn::jit {

// Version of the C ABI below; part of the cache key and checked at load.
inline constexpr int kAbiVersion = 1;
// Namespace of the generated code inside the shared object.
inline constexpr const char* kNamespace = "fopid_jit_model";

// Exported symbol names (extern "C") and their types. Arrays are of length dof; matrices are
// row-major n×n as in the generated header.
inline constexpr const char* kAbiVersionSymbol = "fopid_jit_abi_version";  // int()
inline constexpr const char* kDofSymbol = "fopid_jit_dof";                 // int()
inline constexpr const char* kJointNamesSymbol = "fopid_jit_joint_names";  // const char* const*()
inline constexpr const char* kPositionLowerSymbol = "fopid_jit_position_lower";  // const double*()
inline constexpr const char* kPositionUpperSymbol = "fopid_jit_position_upper";
inline constexpr const char* kVelocityLimitSymbol = "fopid_jit_velocity_limit";
inline constexpr const char* kEffortLimitSymbol = "fopid_jit_effort_limit";
inline constexpr const char* kDampingSymbol = "fopid_jit_damping";
inline constexpr const char* kCoulombSymbol = "fopid_jit_coulomb";
inline constexpr const char* kMassAndBias = "fopid_jit_mass_matrix_and_bias";
inline constexpr const char* kInverseDynamics = "fopid_jit_inverse_dynamics";
inline constexpr const char* kGravity = "fopid_jit_gravity";
inline constexpr const char* kCoriolisMatrix = "fopid_jit_coriolis_matrix";

using IntFn = int (*)();
using NamesFn = const char* const* (*)();
using ArrayFn = const double* (*)();
using MassAndBiasFn = void (*)(const double* q, const double* qd, double* M, double* b);
using InverseDynamicsFn = void (*)(const double* q, const double* qd, const double* qdd,
                                   double* tau);
using GravityFn = void (*)(const double* q, double* g);
using CoriolisFn = void (*)(const double* q, const double* qd, double* C);

// A further source compiled into the same shared object, with flags of its own after
// compiler_flags() (e.g. -mavx2 for kernels on one instruction set).
struct ExtraSource {
  std::string text;
  std::vector<std::string> flags;
};

// The default CPU limit of one compiler process, s: far above what any header takes (the
// 48-DoF one about a minute, the 100-DoF limit of urdf2dyn a few).
inline constexpr long kDefaultCompilerCpuSeconds = 3600;
inline constexpr long kMaxCompilerCpuSeconds = 1000000;

struct Options {
  std::filesystem::path cache_dir{};  // empty: default_cache_dir()
  std::string compiler{};             // empty: $FOPID_JIT_COMPILER, else recorded_compiler()
  long compiler_cpu_seconds = 0;      // 0: $FOPID_JIT_CPU_SECONDS, else kDefaultCompilerCpuSeconds
  std::ostream* notes = nullptr;      // the one line while compiling; null = silent
  std::vector<ExtraSource> extra_sources{};  // compiled beside the translation unit
  std::vector<std::string> extra_symbols{};  // they export: checked at load as the ABI's are
};

class Error : public std::runtime_error {
 public:
  enum class Kind {
    no_cache,        // no cache folder can be told, created or written
    no_compiler,     // the compiler does not exist or cannot be run
    compile_failed,  // the compiler ran and failed (log_file says where its output is)
    load_failed,     // the freshly built object does not load
  };
  Error(Kind kind, const std::string& message, std::filesystem::path log_file = {})
      : std::runtime_error(message), kind_(kind), log_file_(std::move(log_file)) {}
  Kind kind() const { return kind_; }
  const std::filesystem::path& log_file() const { return log_file_; }

 private:
  Kind kind_;
  std::filesystem::path log_file_;
};

// A loaded shared object; copies share the handle (dlclose with the last one).
struct Library {
  std::shared_ptr<void> handle;
  std::filesystem::path path;            // the cache entry
  std::string header_sha256;             // SHA-256 of the generated header text
  bool cached = false;                   // true: loaded from the cache without compiling
  void* symbol(const char* name) const;  // null if absent
};

// $FOPID_CACHE_DIR, else $XDG_CACHE_HOME/fopid, else $HOME/.cache/fopid; empty if none is set.
std::filesystem::path default_cache_dir();

// The C++ compiler recorded at configure time (CMAKE_CXX_COMPILER).
std::string recorded_compiler();

// The fixed compile flags, without -c and the file arguments (the link adds -shared).
std::vector<std::string> compiler_flags();

// The generated header text followed by the extern "C" wrappers over the functions of
// `header_namespace` (kNamespace for generate_jit_header; a header urdf2dyn wrote has its
// --name). Throws std::invalid_argument if header_namespace is not a plain identifier.
std::string translation_unit(const std::string& header_text,
                             const std::string& header_namespace = kNamespace);

// The generated header for `chain` as the JIT compiles it (namespace kNamespace; the header
// comment names no file, only `urdf_sha256`).
std::string generate_jit_header(const Chain& chain, const std::string& urdf_sha256);

// Generates, compiles (on a cache miss) and loads. Throws Error; std::invalid_argument from the
// generator (chain too long).
Library load(const Chain& chain, const std::string& urdf_sha256, const Options& options = {});

// What load() does after generating: compiles `tu` (from translation_unit(), to which more
// exported functions may be appended, e.g. by urdf2dyn verify) into the same cache, keyed by
// its text, and loads it; the kinds of Error are load()'s. `header_sha256` goes into
// Library::header_sha256 and `dof` into the note printed while compiling.
Library load_translation_unit(const std::string& tu, const std::string& header_sha256, int dof,
                              const Options& options = {});

}  // namespace rdyn::jit
