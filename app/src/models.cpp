// The model registry: compiled-in generated dynamics or the templated algorithms (see
// fopid/models.hpp).
#include "fopid/models.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <mutex>
#include <ostream>
#include <system_error>

#include "fopid/batch_simulator.hpp"  // supported_simd_archs
#include "jit_batch.hpp"
#include "rdyn/generator.hpp"
#include "rdyn/io.hpp"
#include "rdyn/jit.hpp"
#include "rdyn/urdf_chain.hpp"

namespace fopid {

std::optional<JitMode> parse_jit_mode(const std::string& text) {
  if (text == "auto") return JitMode::automatic;
  if (text == "off") return JitMode::off;
  if (text == "force") return JitMode::force;
  return std::nullopt;
}

namespace {

// SHA-256 of the header add_robot_dynamics generated for a compiled-in model: generated again
// with urdf2dyn's default options (deterministic, so the same bytes), once per model.
std::string compiled_header_sha256(const std::string& bytes, const std::string& urdf_sha,
                                   const std::filesystem::path& urdf) {
  static std::mutex mutex;
  static std::map<std::string, std::string> known;  // URDF SHA-256 -> header SHA-256
  const std::lock_guard<std::mutex> lock(mutex);
  if (auto it = known.find(urdf_sha); it != known.end()) return it->second;
  rdyn::GeneratorOptions options;
  options.name = rdyn::sanitize_identifier(urdf.stem().string());
  options.source_file_name = urdf.filename().string();
  options.source_sha256 = urdf_sha;
  const rdyn::Chain chain = rdyn::parse_chain(bytes, urdf.string());
  const std::string sha = rdyn::sha256_hex(rdyn::generate_header(chain, options).text);
  known.emplace(urdf_sha, sha);
  return sha;
}

// The JIT's extra source for the batched simulation: the model's mass_matrix_and_bias on SIMD
// batches (fopid/batch_dynamics.hpp) for every instruction set this processor runs, exported as
// fopid_jit_mass_matrix_and_bias_<set>. One source for all of them, compiled with the widest
// set's flags (it is compiled for this processor only: the flags are in the cache key; a
// narrower set's kernel then may use the wider set's encodings of the same operations), which
// costs one parse of xsimd's headers instead of one per set; as the core's batched files, without
// FMA contraction, so that a lane rounds as the scalar code does.
struct BatchKernelSources {
  std::vector<rdyn::jit::ExtraSource> sources;
  std::vector<std::string> symbols;
  std::vector<SimdArch> archs;
};

BatchKernelSources batch_kernel_sources(const std::string& header) {
  BatchKernelSources out;
  const std::vector<SimdArch> archs = supported_simd_archs();  // narrowest first
  if (archs.empty()) return out;
  std::vector<std::string> flags = detail::kXsimdFlags;
  if (archs.back() == SimdArch::kAvx2) flags.push_back("-mavx2");
  if (archs.back() == SimdArch::kAvx512) {
    flags.insert(flags.end(), detail::kAvx512Flags.begin(), detail::kAvx512Flags.end());
  }
  flags.push_back("-ffp-contract=off");
  std::string text = detail::kBatchDynamicsText;
  text += "\n" + header;
  text +=
      "\n// The C ABI of the batched simulation's kernels (fopid/dynamics.hpp, "
      "BatchMassAndBias).\n";
  const std::string ns = std::string("::") + rdyn::jit::kNamespace;
  for (SimdArch arch : archs) {
    const char* name =
        arch == SimdArch::kAvx512 ? "avx512" : (arch == SimdArch::kAvx2 ? "avx2" : "sse2");
    const char* xsimd_arch =
        arch == SimdArch::kAvx512 ? "avx512f" : (arch == SimdArch::kAvx2 ? "avx2" : "sse2");
    const std::string symbol = std::string("fopid_jit_mass_matrix_and_bias_") + name;
    text += "extern \"C\" __attribute__((visibility(\"default\"))) void " + symbol +
            "(const double* q, const double* qd, double* M, double* b) {\n"
            "  fopid::batch_mass_and_bias<xsimd::" +
            xsimd_arch + ", " + ns +
            "::kDof>(\n"
            "      [](const auto* q, const auto* qd, auto* M, auto* b) {\n"
            "        " +
            ns +
            "::mass_matrix_and_bias(q, qd, M, b);\n"
            "      },\n"
            "      q, qd, M, b);\n"
            "}\n";
    out.symbols.push_back(symbol);
    out.archs.push_back(arch);
  }
  out.sources.push_back({std::move(text), std::move(flags)});
  return out;
}

DynamicsPtr make_jit_dynamics(const rdyn::Chain& chain, const std::string& urdf_sha,
                              const std::filesystem::path& urdf, const DynamicsOptions& options) {
  rdyn::jit::Options jit_options;
  jit_options.cache_dir = options.cache_dir;
  jit_options.compiler = options.compiler;
  jit_options.notes = options.notes;
  const std::string header = rdyn::jit::generate_jit_header(chain, urdf_sha);
  const std::string tu = rdyn::jit::translation_unit(header);
  const std::string header_sha = rdyn::sha256_hex(header);
  BatchKernelSources batch = batch_kernel_sources(header);
  jit_options.extra_sources = batch.sources;
  jit_options.extra_symbols = batch.symbols;
  rdyn::jit::Library lib;
  try {
    lib = rdyn::jit::load_translation_unit(tu, header_sha, chain.dof(), jit_options);
  } catch (const rdyn::jit::Error& e) {
    // The SIMD kernels are a speed-up: when they alone fail, the scalar code still serves.
    if (e.kind() != rdyn::jit::Error::Kind::compile_failed || batch.sources.empty()) throw;
    jit_options.extra_sources.clear();
    jit_options.extra_symbols.clear();
    lib = rdyn::jit::load_translation_unit(tu, header_sha, chain.dof(), jit_options);
    if (options.notes != nullptr) {
      *options.notes << "warning: " << urdf.string()
                     << ": the SIMD kernels of the JIT-compiled dynamics did not compile ("
                     << e.what() << "); the batched simulation runs its lanes one by one\n";
    }
    batch = {};
  }
  DynamicsFunctionTable table;
  table.dof = reinterpret_cast<rdyn::jit::IntFn>(lib.symbol(rdyn::jit::kDofSymbol))();
  table.joint_names =
      reinterpret_cast<rdyn::jit::NamesFn>(lib.symbol(rdyn::jit::kJointNamesSymbol))();
  auto array = [&](const char* name) {
    return reinterpret_cast<rdyn::jit::ArrayFn>(lib.symbol(name))();
  };
  table.position_lower = array(rdyn::jit::kPositionLowerSymbol);
  table.position_upper = array(rdyn::jit::kPositionUpperSymbol);
  table.velocity_limit = array(rdyn::jit::kVelocityLimitSymbol);
  table.effort_limit = array(rdyn::jit::kEffortLimitSymbol);
  table.damping = array(rdyn::jit::kDampingSymbol);
  table.coulomb = array(rdyn::jit::kCoulombSymbol);
  table.mass_matrix_and_bias =
      reinterpret_cast<rdyn::jit::MassAndBiasFn>(lib.symbol(rdyn::jit::kMassAndBias));
  table.inverse_dynamics =
      reinterpret_cast<rdyn::jit::InverseDynamicsFn>(lib.symbol(rdyn::jit::kInverseDynamics));
  table.gravity = reinterpret_cast<rdyn::jit::GravityFn>(lib.symbol(rdyn::jit::kGravity));
  table.coriolis_matrix =
      reinterpret_cast<rdyn::jit::CoriolisFn>(lib.symbol(rdyn::jit::kCoriolisMatrix));
  for (std::size_t k = 0; k < batch.archs.size(); ++k) {
    table.batch.push_back(
        {batch.archs[k], reinterpret_cast<void (*)(const double*, const double*, double*, double*)>(
                             lib.symbol(batch.symbols[k].c_str()))});
  }
  if (table.dof != chain.dof()) {
    throw rdyn::jit::Error(rdyn::jit::Error::Kind::load_failed,
                           lib.path.string() + ": DoF " + std::to_string(table.dof) +
                               " does not match the chain's " + std::to_string(chain.dof()));
  }
  return make_function_table_dynamics(table, urdf.string(), "jit", lib.header_sha256, lib.handle);
}

// The JIT-compiled dynamics of `chain` (from the file `urdf`, SHA-256 `sha`) when the options
// allow it, else the templated algorithms; `changed`: the chain is the file's after a change
// (a plant mismatch), so the compiled-in code never was a candidate.
DynamicsPtr chain_dynamics(const rdyn::Chain& chain, const std::string& sha,
                           const std::filesystem::path& urdf, const DynamicsOptions& options,
                           bool changed) {
  const char* what = changed ? "modified chain's dynamics" : "dynamics";
  if (options.allow_generated && options.jit != JitMode::off && chain.dof() <= kMaxDof &&
      chain.dof() <= rdyn::kMaxGeneratedDof) {
    try {
      return make_jit_dynamics(chain, sha, urdf, options);
    } catch (const rdyn::jit::Error& e) {
      if (options.jit == JitMode::force) {
        throw JitFailure(urdf.string() + ": JIT compilation of the " + what +
                         " failed: " + e.what());
      }
      if (options.notes != nullptr) {
        *options.notes << "warning: " << urdf.string() << ": JIT compilation of the " << what
                       << " failed (" << e.what() << "); using the templated algorithms, which "
                       << "are several times slower\n";
      }
    }
  } else if (options.allow_generated && options.jit == JitMode::force) {
    throw JitFailure(urdf.string() + ": JIT forced, but the chain has " +
                     std::to_string(chain.dof()) + " joints (at most " + std::to_string(kMaxDof) +
                     ")");
  } else if (options.notes != nullptr && options.allow_generated && !changed) {
    *options.notes << "note: " << urdf.string()
                   << " is not one of the models compiled in (stem and SHA-256) and "
                   << (options.jit == JitMode::off
                           ? std::string("the JIT is off")
                           : "has " + std::to_string(chain.dof()) + " joints, more than the " +
                                 std::to_string(std::min(kMaxDof, rdyn::kMaxGeneratedDof)) +
                                 " the JIT compiles")
                   << "; using the templated algorithms. Generating it (add_robot_dynamics) "
                      "is faster.\n";
  }
  return make_templated_dynamics(chain);
}

}  // namespace

DynamicsPtr make_dynamics(const std::filesystem::path& urdf, const DynamicsOptions& options) {
  const std::string bytes = rdyn::read_urdf_file(urdf);  // ModelError naming the file
  const std::string stem = urdf.stem().string();
  const std::string sha = rdyn::sha256_hex(bytes);
  if (options.allow_generated && options.chain.is_default()) {
    for (const CompiledModel& model : compiled_models()) {
      if (stem == model.stem && sha == model.sha256) {
        return model.make(urdf.string(), compiled_header_sha256(bytes, sha, urdf));
      }
    }
  }
  const rdyn::Chain chain = rdyn::parse_chain(bytes, urdf.string(), options.chain);
  if (options.notes != nullptr) {
    for (const std::string& w : chain.warnings) {
      *options.notes << "warning: " << urdf.string() << ": " << w << "\n";
    }
  }
  return chain_dynamics(chain, sha, urdf, options, /*changed=*/false);
}

DynamicsPtr make_chain_dynamics(const rdyn::Chain& chain, const std::filesystem::path& urdf,
                                const DynamicsOptions& options) {
  return chain_dynamics(chain, rdyn::sha256_hex(rdyn::read_urdf_file(urdf)), urdf, options,
                        /*changed=*/true);
}

std::filesystem::path data_dir() {
  if (const char* env = std::getenv("FOPID_DATA_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  std::error_code ec;
  std::filesystem::path by_executable;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    by_executable = (exe.parent_path() / ".." / "share" / "fopid").lexically_normal();
    std::error_code missing;
    if (std::filesystem::is_directory(by_executable, missing)) return by_executable;
  }
  // Loaded into another program (the Python module into python3): share/fopid above the
  // object this function is in (<prefix>/lib/python3/dist-packages/fopid/_fopid.so when
  // installed, <build>/python/fopid/_fopid.so in a build tree).
  Dl_info info{};
  if (dladdr(reinterpret_cast<const void*>(&data_dir), &info) != 0 && info.dli_fname != nullptr) {
    std::filesystem::path dir =
        std::filesystem::weakly_canonical(std::filesystem::path(info.dli_fname), ec).parent_path();
    for (int up = 0; !ec && up < 6 && !dir.empty(); ++up, dir = dir.parent_path()) {
      const std::filesystem::path shipped = dir / "share" / "fopid";
      std::error_code missing;  // not there: look one folder up
      if (std::filesystem::is_directory(shipped, missing)) return shipped;
      if (dir == dir.root_path()) break;
    }
  }
  return by_executable;
}

}  // namespace fopid
