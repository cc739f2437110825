// The model registry: compiled-in generated dynamics or the templated algorithms (see
// fopid/models.hpp).
#include "fopid/models.hpp"

#include <cstdlib>
#include <ostream>
#include <system_error>

#include "rdyn/io.hpp"
#include "rdyn/urdf_chain.hpp"

namespace fopid {

DynamicsPtr make_dynamics(const std::filesystem::path& urdf, const DynamicsOptions& options) {
  const std::string bytes = rdyn::read_file(urdf);
  const std::string stem = urdf.stem().string();
  if (options.allow_generated && options.chain.is_default()) {
    const std::string sha = rdyn::sha256_hex(bytes);
    for (const CompiledModel& model : compiled_models()) {
      if (stem == model.stem && sha == model.sha256) return model.make(urdf.string());
    }
  }
  const rdyn::Chain chain = rdyn::parse_chain(bytes, urdf.string(), options.chain);
  if (options.notes != nullptr) {
    for (const std::string& w : chain.warnings) {
      *options.notes << "warning: " << urdf.string() << ": " << w << "\n";
    }
  }
  if (options.notes != nullptr && options.allow_generated && options.chain.is_default()) {
    *options.notes << "note: " << urdf.string()
                   << " is not one of the models compiled in (stem and SHA-256); using the "
                      "templated algorithms. Generating it (add_robot_dynamics) is faster.\n";
  }
  return make_templated_dynamics(chain);
}

std::filesystem::path data_dir() {
  if (const char* env = std::getenv("FOPID_DATA_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  return (exe.parent_path() / ".." / "share" / "fopid").lexically_normal();
}

}  // namespace fopid
