// Verification of generated dynamics against independent references (urdf2dyn verify).
//
//   rdyn::verify::Options options;                 // chain options, states, seed, header
//   const rdyn::verify::Report report = rdyn::verify::run("my_arm.urdf", options);
//   std::cout << rdyn::verify::format_table(report);   // exit 1 when !report.passed()
//
// What is checked: the *generated* functions, compiled and loaded as the JIT does
// (rdyn/jit.hpp; the header generated in-process, or the header file given in
// Options::header_file), on `states` random states against
// - KDL's tree recursive Newton–Euler solver (orocos-kdl, the tree built by kdl_parser from the
//   same URDF, rooted at the chain's root link): every body below the root is in it, the
//   movable joints that are not degrees of freedom held at their lock values with zero velocity
//   and acceleration; G = ID(q, 0, 0), C q̇ = ID(q, q̇, 0) − G, column i of M = ID(q, 0, e_i)
//   without gravity, τ = ID(q, q̇, q̈);
// - the project's templated algorithms on the Chain (rdyn::crba, coriolis_matrix,
//   gravity_torque, bias_torque, rnea);
// - the defining properties: M symmetric and positive definite, Ṁ − 2C skew-symmetric, with Ṁ
//   the exact directional derivative of the generated M along q̇ (the generated mass_matrix
//   instantiated on a dual number q + ε q̇ in the compiled translation unit: no step size, so
//   the residual is rounding only).
//
// Relative error of a quantity X (table column "worst"): over all states s,
//   max_s ‖X_s − R_s‖max / max(max_s ‖R_s‖max, floor),
// the largest entry-wise difference from the reference R divided by the largest entry of R over
// the states, i.e. relative to the quantity's scale on this robot (not per state, so states
// where X happens to be ~0, e.g. C q̇ at small q̇, do not inflate it). The floor is 1e-3 of the
// robot's scale for that kind of quantity: of the largest inverse-dynamics torque (KDL) for the
// torques G, C q̇, C q̇ + G and τ; of max‖M‖max · max|q̇| for C. So a quantity that is ~0 on
// this robot (C q̇ of a chain with constant M, G of an arm moving in a horizontal plane) is
// measured against the torques it adds to, not against the rounding noise of its reference;
// any quantity above 1e-3 of that scale is measured against itself. M has no floor (positive
// definite). Symmetry: max_s ‖M − Mᵀ‖max / max_s ‖M‖max. Skew residual:
// max_s ‖N + Nᵀ‖max / max(max_s ‖Ṁ‖max, max_s ‖2C‖max, the floor of 2C), N = Ṁ − 2C.
// Positive definiteness: the smallest eigenvalue of M over the states, relative to the largest
// in the same state (must be > 0).
//
// Lock values for KDL: --lock values; a mimic joint whose mimicked joint is locked or off the
// chain follows it (multiplier · value + offset); every other movable joint off the chain 0
// (the rules of rdyn/urdf_chain.hpp, applied here from the URDF independently of the front end,
// so its lock handling is checked too).
//
// States (reproducible from Options::seed, the same on every platform): q uniform within each
// joint's position limits (±π for continuous joints), q̇ uniform within ± the velocity limit
// (±2 rad/s or m/s when none is given), q̈ uniform within ±5 rad/s² (m/s²).
//
// Errors: bad input (URDF, options, header file) throws rdyn::ModelError; a compiler failure
// rdyn::jit::Error (its log_file names the log); KDL failing to load the URDF std::runtime_error.
//
// Thread safety: as rdyn::load_chain, not thread-safe (urdfdom's console_bridge level is
// process-wide and is lowered while the URDF is parsed a second time for KDL).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "rdyn/chain.hpp"
#include "rdyn/jit.hpp"
#include "rdyn/urdf_chain.hpp"

namespace rdyn::verify {

// The acceptance threshold for every relative error.
inline constexpr double kDefaultTolerance = 1e-9;

struct Options {
  ChainOptions chain{};                  // --root, --tip, --lock, --allow-nonphysical-inertia
  int states = 100;                      // random states checked
  std::uint64_t seed = 1;                // of the states
  double tolerance = kDefaultTolerance;  // pass when every relative error is at most this
  std::filesystem::path header_file{};   // empty: generate the header in-process
  jit::Options jit{};                    // cache folder, compiler, notes while compiling
  // Root frame, m/s²: of the references, and of the header generated (the JIT's default; a
  // --header file must have been written with the same --gravity).
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};
};

// One row of the table.
struct Check {
  std::string quantity;   // e.g. "M(q)"
  std::string reference;  // "KDL tree RNEA", "templated", "property"
  double value = 0.0;     // worst relative error (for "positive definite": min λ / max λ)
  int worst_state = -1;   // the state where it occurred (0-based)
  bool passed = false;
  std::string note;  // what value means when it is not an error
};

struct Report {
  std::string urdf;  // as given
  int dof = 0;
  int states = 0;
  std::uint64_t seed = 0;
  double tolerance = 0.0;
  std::string header_source;  // "generated in-process" or the --header file
  std::string header_sha256;
  // Non-empty: the header does not fit the check (its DoF or joint names are not the chain's,
  // or it was generated for another gravity than options.gravity), and nothing was compared.
  std::string mismatch;
  std::vector<std::string> notes, warnings;  // the chain's (Chain::notes, Chain::warnings)
  std::vector<Check> checks;
  bool passed() const;
  std::vector<std::string> failed_quantities() const;  // "M(q) vs KDL tree RNEA", ...
};

// Checks the generated code of the chain `urdf` + options.chain. Throws as listed above.
Report run(const std::filesystem::path& urdf, const Options& options = {});

// The report as a plain-text table (one line per check, then PASS or FAIL naming the failures).
std::string format_table(const Report& report);

// Random state number `index` of the sequence `seed` for `chain` (see the header comment).
void random_state(const Chain& chain, std::uint64_t seed, int index, Eigen::VectorXd& q,
                  Eigen::VectorXd& qd, Eigen::VectorXd& qdd);

// KDL's tree RNEA for the degrees of freedom of `chain`, loaded from `urdf` (the file the chain
// was loaded from, with the same options): bodies off the chain included, joints that are not
// degrees of freedom at their lock values. Also the tests' KDL reference (tests/common).
class KdlReference {
 public:
  KdlReference(const std::filesystem::path& urdf, const Chain& chain,
               const ChainOptions& options = {},
               const Eigen::Vector3d& gravity = Eigen::Vector3d(0.0, 0.0, -9.81));
  ~KdlReference();
  KdlReference(const KdlReference&) = delete;
  KdlReference& operator=(const KdlReference&) = delete;

  // Vectors of length chain.dof() (std::invalid_argument otherwise), in chain order.
  Eigen::MatrixXd mass(const Eigen::VectorXd& q) const;
  Eigen::VectorXd coriolis_times_velocity(const Eigen::VectorXd& q,
                                          const Eigen::VectorXd& qd) const;
  Eigen::VectorXd gravity(const Eigen::VectorXd& q) const;
  Eigen::VectorXd inverse_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                   const Eigen::VectorXd& qdd) const;
  // Values the tree's joints that are not degrees of freedom are held at, by name.
  const std::vector<std::pair<std::string, double>>& held_joints() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rdyn::verify
