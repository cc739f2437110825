// Harness: the library path of `urdf2dyn verify` without the compiler (rdyn/verify.hpp).
//
// Input: as urdf_options (one line of chain options `lock NAME=VALUE;root NAME;tip NAME;allow`,
// then the URDF text). The text goes through the front end (rdyn::parse_chain) and, written to a
// file unchanged, through verify's KDL reference (rdyn::verify::KdlReference: urdfdom +
// kdl_parser, the tree rooted at the chain's root, joints off the chain held at their lock
// values); on verify's first kStates random states (rdyn::verify::random_state, seed 1) the
// templated algorithms on the chain (rdyn::crba, coriolis_matrix · q̇, gravity_torque, rnea),
// which the generated code is tested against bit for bit elsewhere, are compared with KDL's M,
// C q̇, G and τ with verify's measure (largest entry-wise difference over the states divided by
// the largest reference entry, floored at 1e-3 of the largest KDL torque for the torques).
// An input must be
//   - refused by the front end (rdyn::ModelError), or
//   - refused by the KDL reference with std::runtime_error (documented in verify.hpp; it reads
//     the file a second time with urdfdom and kdl_parser), or
//   - a chain whose quantities agree with KDL within rdyn::verify::kDefaultTolerance: verify
//     would otherwise report FAIL for code that is right (or the front end models the URDF
//     differently from KDL). States where a reference or the algorithms are not finite (values
//     near the double range, e.g. masses of 1e300) are not compared: there is no number to
//     agree on; a front end accepting those is not this harness's concern.
// Only chains of at most kMaxUrdfDof joints are compared (one input stays well under a second).
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "harnesses.hpp"
#include "header_checks.hpp"
#include "rdyn/algorithm/coriolis.hpp"
#include "rdyn/algorithm/crba.hpp"
#include "rdyn/algorithm/rnea.hpp"
#include "rdyn/model.hpp"
#include "rdyn/urdf_chain.hpp"
#include "rdyn/verify.hpp"

namespace fopid::fuzz {
namespace {

constexpr const char* kHarness = "urdf_verify";
constexpr int kStates = 4;
constexpr double kScaleFloor = 1e-3;  // as verify.cpp: of the largest torque, for torques

[[noreturn]] void fail(const std::string& what) {
  invariant_broken(kHarness, what);
}

// The file verify's KDL reference reads: one per process (libFuzzer's fork mode runs several),
// removed at exit.
struct UrdfFile {
  std::filesystem::path path;
  UrdfFile() {
    std::error_code ec;
    std::filesystem::path dir = std::filesystem::temp_directory_path(ec);
    if (ec) dir = "/tmp";
    path = dir / ("fopid_fuzz_urdf_verify_" + std::to_string(::getpid()) + ".urdf");
  }
  ~UrdfFile() {
    std::error_code ec;
    std::filesystem::remove(path, ec);
  }
  void write(const std::string& text) const {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) fail("cannot write " + path.string());
  }
};

// Largest entry-wise difference and largest reference entry over the states (verify.cpp's
// Accumulator).
struct Error {
  double worst = 0.0, scale = 0.0;
  int state = -1;
  void add(const Eigen::MatrixXd& value, const Eigen::MatrixXd& reference, int s) {
    const double e = (value - reference).cwiseAbs().maxCoeff();
    if (e > worst) {
      worst = e;
      state = s;
    }
    scale = std::max(scale, reference.cwiseAbs().maxCoeff());
  }
  double relative(double floor) const {
    if (worst == 0.0) return 0.0;
    const double s = std::max(scale, floor);
    return s > 0.0 ? worst / s : HUGE_VAL;
  }
};

bool finite(const Eigen::MatrixXd& m) {
  return m.allFinite();
}

}  // namespace

int urdf_verify(const std::uint8_t* data, std::size_t size) {
  std::string urdf;
  rdyn::ChainOptions options;
  rdyn::Chain chain;
  if (!parse_options_input(data, size, urdf, options, chain)) return 0;
  if (chain.dof() < 1 || chain.dof() > kMaxUrdfDof) return 0;

  static const UrdfFile file;
  file.write(urdf);
  std::unique_ptr<rdyn::verify::KdlReference> kdl;
  try {
    kdl = std::make_unique<rdyn::verify::KdlReference>(file.path, chain, options);
  } catch (const std::runtime_error&) {
    return 0;  // documented refusal of the reference (verify.hpp, "Errors")
  }
  const rdyn::Model<double> model = rdyn::make_model(chain);

  Error mass, cqd, gravity, tau;
  double tau_scale = 0.0;
  int compared = 0;
  Eigen::VectorXd q, qd, qdd;
  for (int s = 0; s < kStates; ++s) {
    rdyn::verify::random_state(chain, 1, s, q, qd, qdd);
    const Eigen::MatrixXd m = rdyn::crba(model, q), kdl_m = kdl->mass(q);
    const Eigen::VectorXd c = rdyn::coriolis_matrix(model, q, qd) * qd;
    const Eigen::VectorXd kdl_c = kdl->coriolis_times_velocity(q, qd);
    const Eigen::VectorXd g = rdyn::gravity_torque(model, q), kdl_g = kdl->gravity(q);
    const Eigen::VectorXd t = rdyn::rnea(model, q, qd, qdd);
    const Eigen::VectorXd kdl_t = kdl->inverse_dynamics(q, qd, qdd);
    if (!(finite(m) && finite(kdl_m) && finite(c) && finite(kdl_c) && finite(g) && finite(kdl_g) &&
          finite(t) && finite(kdl_t))) {
      continue;
    }
    ++compared;
    mass.add(m, kdl_m, s);
    cqd.add(c, kdl_c, s);
    gravity.add(g, kdl_g, s);
    tau.add(t, kdl_t, s);
    tau_scale = std::max(tau_scale, kdl_t.cwiseAbs().maxCoeff());
  }
  if (compared == 0) return 0;
  const double tol = rdyn::verify::kDefaultTolerance;
  const double floor = kScaleFloor * tau_scale;
  const struct {
    const char* name;
    const Error& error;
    double floor;
  } rows[] = {{"M(q)", mass, 0.0},
              {"C(q,qd)*qd", cqd, floor},
              {"G(q)", gravity, floor},
              {"inverse dynamics", tau, floor}};
  for (const auto& row : rows) {
    const double e = row.error.relative(row.floor);
    if (!(e <= tol)) {
      std::ostringstream what;
      what << row.name << " differs from KDL: relative error " << e << " > " << tol << " (state "
           << row.error.state << ", " << chain.dof() << " DoF)";
      fail(what.str());
    }
  }
  return 0;
}

}  // namespace fopid::fuzz
