// Robot dynamics as the simulator and the controller see them: eq. (1) of Rezali et al. (2023),
//   M(q) q̈ + C(q, q̇) q̇ + G(q) + F(q̇) = τ + τ_d.
//
// What it is for
//   `RobotDynamics` is an immutable interface (dof, names, limits, M and C q̇ + G in one call,
//   G and C separately, friction, inverse dynamics). The providers:
//     * GeneratedDynamics<Robot>: wraps a urdf2dyn header (straight-line closed form; fastest),
//       for a header generated at build time (add_robot_dynamics) and compiled in;
//     * a table of C functions (DynamicsFunctionTable, make_function_table_dynamics): the same
//       generated code, JIT-compiled and loaded at run time (rdyn::jit);
//     * the templated `double` algorithms (rdyn::crba, rdyn::bias_torque) on an rdyn::Chain
//       (any chain; make_templated_dynamics).
//   The application layer's model registry (fopid/models.hpp, make_dynamics(path)) picks the
//   compiled-in provider for a URDF file when one matches it, else the JIT-compiled one, else
//   (no compiler, or the JIT off) the templated one.
//
// Usage
//   #include "my_arm/my_arm.hpp"              // from add_robot_dynamics(... NAME my_arm)
//   FOPID_DEFINE_GENERATED_ROBOT(MyArm, ::my_arm);
//   fopid::DynamicsPtr robot = std::make_shared<fopid::GeneratedDynamics<MyArm>>("my_arm");
//   fopid::JointVector q = ..., qd = ...;  fopid::JointMatrix M;  fopid::JointVector b;
//   robot->mass_and_bias(q, qd, M, b);     // M(q), C(q, q̇) q̇ + G(q)
//
// Size limit: vectors and matrices are Eigen fixed-max-size types of at most kMaxDof joints
// (FOPID_MAX_DOF, 10 unless the library was configured with -DFOPID_MAX_DOF=N; the value is a
// compile definition of the fopid::core target, so every user of the headers sees the same
// one). No heap use in the hot path. A model with more joints is refused with a message naming
// the limit. M is symmetric, so its storage order does not matter. Objects are immutable after
// construction: share them freely between threads.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "rdyn/chain.hpp"

namespace fopid {

#ifndef FOPID_MAX_DOF
#define FOPID_MAX_DOF 10
#endif
// Most joints the simulator handles (fixed-max-size storage; see "Size limit" above).
inline constexpr int kMaxDof = FOPID_MAX_DOF;

using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxDof, 1>;
using JointMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxDof, kMaxDof>;

// Descriptive data of a model, SI units; limits of 0 mean "not given" (as in URDF).
struct DynamicsInfo {
  std::string source;          // file or name it was built from, for messages
  std::string implementation;  // "generated" or "templated"
  // Which code runs: "compiled-in" (a header compiled into the program), "jit" (a header
  // generated and compiled at run time, rdyn/jit.hpp) or "templated". Empty for providers
  // outside this library.
  std::string code_source;
  std::string header_sha256;                   // SHA-256 of the generated header; empty if none
  std::vector<std::string> joint_names;        // root to tip
  JointVector position_lower, position_upper;  // rad (m); ±inf for continuous joints
  JointVector velocity_limit;                  // rad/s (m/s)
  JointVector effort_limit;                    // N·m (N), eq. (23) for the default model
  JointVector damping;                         // viscous friction, N·m·s/rad
  JointVector coulomb;                         // Coulomb friction, N·m
};

// x86-64 instruction sets of the batched simulation (fopid/batch_simulator.hpp): the lanes
// of one SIMD register of doubles. kSse2 is the x86-64 baseline.
enum class SimdArch { kSse2, kAvx2, kAvx512 };
// Doubles per register: 2, 4, 8.
constexpr int simd_lanes(SimdArch arch) {
  return arch == SimdArch::kAvx512 ? 8 : (arch == SimdArch::kAvx2 ? 4 : 2);
}

// A batched M(q), b = C q̇ + G for `simd_lanes(arch)` lanes, compiled for `arch` (see
// RobotDynamics::mass_and_bias_batch for the layout), e.g. from fopid/batch_dynamics.hpp.
struct BatchMassAndBias {
  SimdArch arch = SimdArch::kSse2;
  void (*function)(const double* q, const double* qd, double* M, double* b) = nullptr;
};

class RobotDynamics {
 public:
  virtual ~RobotDynamics() = default;

  int dof() const { return static_cast<int>(info().joint_names.size()); }
  virtual const DynamicsInfo& info() const = 0;

  // M(q) (n×n, kg·m²) and b = C(q, q̇) q̇ + G(q) (n, N·m). Friction is not included.
  virtual void mass_and_bias(const JointVector& q, const JointVector& qd, JointMatrix& M,
                             JointVector& b) const = 0;

  // mass_and_bias for W = simd_lanes(arch) states at once, lane-interleaved (structure of
  // arrays): q[i W + l], qd[i W + l] is joint i of lane l, M[(i n + j) W + l] = M_ij of lane l,
  // b[i W + l]. Each lane's values equal mass_and_bias's for that lane's state (the generated
  // code's: bit for bit; docs/simulator.md, "Batched simulation"). The caller
  // guarantees the processor runs `arch` (batch_simulator.hpp: supported_simd_archs). The
  // default runs the lanes one by one through mass_and_bias; GeneratedDynamics runs the
  // generated code on SIMD batches when it was given kernels for `arch`.
  virtual void mass_and_bias_batch(SimdArch arch, const double* q, const double* qd, double* M,
                                   double* b) const;

  // True when mass_and_bias_batch runs compiled SIMD code for `arch` (else it goes lane by
  // lane through mass_and_bias, correct but without the speed-up).
  virtual bool has_batch_kernel(SimdArch arch) const;

  // τ = M(q) q̈ + C(q, q̇) q̇ + G(q), N·m; friction not included.
  virtual void inverse_dynamics(const JointVector& q, const JointVector& qd, const JointVector& qdd,
                                JointVector& tau) const = 0;

  // G(q), N·m (the bias at q̇ = 0). Not on the simulator's hot path (it uses mass_and_bias).
  // The default evaluates mass_and_bias at q̇ = 0, so implementations outside this library
  // (e.g. the KDL one of the benchmarks) need not provide it.
  virtual void gravity(const JointVector& q, JointVector& g) const;

  // C(q, q̇) (n×n, N·m·s/rad), the Christoffel-symbol one: Ṁ − 2C is skew-symmetric and
  // C q̇ = bias − G. Not on the simulator's hot path. The default throws std::logic_error
  // (C cannot be recovered from the bias alone); both implementations here provide it.
  virtual void coriolis_matrix(const JointVector& q, const JointVector& qd, JointMatrix& C) const;

  // F(q̇) = damping q̇ + coulomb sign(q̇), N·m; velocity_scale > 0 (rad/s) smooths sign to
  // tanh(q̇ / velocity_scale).
  void friction(const JointVector& qd, double velocity_scale, JointVector& f) const;
};

using DynamicsPtr = std::shared_ptr<const RobotDynamics>;

// Adaptor over a urdf2dyn header. `Robot` forwards to the generated namespace; define it with
// FOPID_DEFINE_GENERATED_ROBOT(MyRobot, my_namespace) after including the generated header.
template <class Robot>
class GeneratedDynamics final : public RobotDynamics {
 public:
  static_assert(Robot::kDof <= kMaxDof, "model has more joints than fopid::kMaxDof");

  // `header_sha256`: SHA-256 of the generated header, for the record (DynamicsInfo).
  // `batch`: the header's mass_matrix_and_bias instantiated on SIMD batches, one per
  // instruction set (fopid/batch_dynamics.hpp); others take the lane-by-lane default.
  explicit GeneratedDynamics(std::string source, std::string header_sha256 = {},
                             std::vector<BatchMassAndBias> batch = {})
      : batch_(std::move(batch)) {
    info_.source = std::move(source);
    info_.header_sha256 = std::move(header_sha256);
    info_.implementation = "generated";
    info_.code_source = "compiled-in";
    const int n = Robot::kDof;
    for (JointVector* v : {&info_.position_lower, &info_.position_upper, &info_.velocity_limit,
                           &info_.effort_limit, &info_.damping, &info_.coulomb}) {
      v->resize(n);
    }
    for (int i = 0; i < n; ++i) {
      info_.joint_names.emplace_back(Robot::kJointNames[i]);
      info_.position_lower(i) = Robot::kPositionLower[i];
      info_.position_upper(i) = Robot::kPositionUpper[i];
      info_.velocity_limit(i) = Robot::kVelocityLimit[i];
      info_.effort_limit(i) = Robot::kEffortLimit[i];
      info_.damping(i) = Robot::kDamping[i];
      info_.coulomb(i) = Robot::kCoulomb[i];
    }
  }

  const DynamicsInfo& info() const override { return info_; }

  void mass_and_bias(const JointVector& q, const JointVector& qd, JointMatrix& M,
                     JointVector& b) const override {
    M.resize(Robot::kDof, Robot::kDof);
    b.resize(Robot::kDof);
    Robot::mass_matrix_and_bias(q.data(), qd.data(), M.data(), b.data());
  }

  void mass_and_bias_batch(SimdArch arch, const double* q, const double* qd, double* M,
                           double* b) const override {
    for (const BatchMassAndBias& k : batch_) {
      if (k.arch == arch && k.function != nullptr) return k.function(q, qd, M, b);
    }
    RobotDynamics::mass_and_bias_batch(arch, q, qd, M, b);
  }

  bool has_batch_kernel(SimdArch arch) const override {
    for (const BatchMassAndBias& k : batch_) {
      if (k.arch == arch && k.function != nullptr) return true;
    }
    return false;
  }

  void inverse_dynamics(const JointVector& q, const JointVector& qd, const JointVector& qdd,
                        JointVector& tau) const override {
    tau.resize(Robot::kDof);
    Robot::inverse_dynamics(q.data(), qd.data(), qdd.data(), tau.data());
  }

  void gravity(const JointVector& q, JointVector& g) const override {
    g.resize(Robot::kDof);
    Robot::gravity(q.data(), g.data());
  }

  void coriolis_matrix(const JointVector& q, const JointVector& qd, JointMatrix& C) const override {
    // The generated code writes row-major; C is not symmetric, so transpose into Eigen's order.
    double row_major[Robot::kDof * Robot::kDof];
    Robot::coriolis_matrix(q.data(), qd.data(), row_major);
    C.resize(Robot::kDof, Robot::kDof);
    for (int i = 0; i < Robot::kDof; ++i) {
      for (int j = 0; j < Robot::kDof; ++j) C(i, j) = row_major[i * Robot::kDof + j];
    }
  }

 private:
  DynamicsInfo info_;
  std::vector<BatchMassAndBias> batch_;
};

// Defines struct `traits` forwarding to the urdf2dyn namespace `ns` (for GeneratedDynamics).
#define FOPID_DEFINE_GENERATED_ROBOT(traits, ns)                                                \
  struct traits {                                                                               \
    static constexpr int kDof = ns::kDof;                                                       \
    static constexpr const auto& kJointNames = ns::kJointNames;                                 \
    static constexpr const auto& kPositionLower = ns::kPositionLower;                           \
    static constexpr const auto& kPositionUpper = ns::kPositionUpper;                           \
    static constexpr const auto& kVelocityLimit = ns::kVelocityLimit;                           \
    static constexpr const auto& kEffortLimit = ns::kEffortLimit;                               \
    static constexpr const auto& kDamping = ns::kDamping;                                       \
    static constexpr const auto& kCoulomb = ns::kCoulomb;                                       \
    static void mass_matrix_and_bias(const double* q, const double* qd, double* M, double* b) { \
      ns::mass_matrix_and_bias(q, qd, M, b);                                                    \
    }                                                                                           \
    static void inverse_dynamics(const double* q, const double* qd, const double* qdd,          \
                                 double* tau) {                                                 \
      ns::inverse_dynamics(q, qd, qdd, tau);                                                    \
    }                                                                                           \
    static void gravity(const double* q, double* g) { ns::gravity(q, g); }                      \
    static void coriolis_matrix(const double* q, const double* qd, double* C) {                 \
      ns::coriolis_matrix(q, qd, C);                                                            \
    }                                                                                           \
  }

// Generated dynamics behind plain function pointers (e.g. from a shared object compiled at run
// time, rdyn/jit.hpp): the same functions as a urdf2dyn header's for double, and its constants
// (arrays of `dof` entries; matrices row-major). Every pointer must be non-null, except in
// `batch`: mass_matrix_and_bias on SIMD batches, for the instruction sets it has (as
// GeneratedDynamics takes them).
struct DynamicsFunctionTable {
  int dof = 0;
  const char* const* joint_names = nullptr;
  const double* position_lower = nullptr;
  const double* position_upper = nullptr;
  const double* velocity_limit = nullptr;
  const double* effort_limit = nullptr;
  const double* damping = nullptr;
  const double* coulomb = nullptr;
  void (*mass_matrix_and_bias)(const double* q, const double* qd, double* M, double* b) = nullptr;
  void (*inverse_dynamics)(const double* q, const double* qd, const double* qdd,
                           double* tau) = nullptr;
  void (*gravity)(const double* q, double* g) = nullptr;
  void (*coriolis_matrix)(const double* q, const double* qd, double* C) = nullptr;
  std::vector<BatchMassAndBias> batch{};
};

// A RobotDynamics over `table` (implementation "generated"). `keep_alive` owns whatever the
// pointers live in (a library handle) and is released with the object. Throws
// std::invalid_argument for a null pointer, a dof outside 1..kMaxDof.
DynamicsPtr make_function_table_dynamics(const DynamicsFunctionTable& table, std::string source,
                                         std::string code_source, std::string header_sha256,
                                         std::shared_ptr<const void> keep_alive);

// The templated double algorithms on `chain` (gravity −9.81 m/s² along root z). Throws
// rdyn::ModelError if the chain has more than kMaxDof joints.
DynamicsPtr make_templated_dynamics(const rdyn::Chain& chain);

// Plant/model mismatch (scenario key `mismatch`): the plant's chain is modified, the controller
// keeps the nominal model.
struct PlantMismatch {
  double payload_mass = 0.0;  // kg, a point mass rigidly attached at the tool (tip) frame
  Eigen::Vector3d payload_com = Eigen::Vector3d::Zero();  // m, in the tip (tool) frame
  std::vector<double> link_mass_scale;  // per body, empty = all 1; scales mass and inertia
                                        // tensor, COM unchanged (e.g. 1.2 = +20 %)
  std::vector<double> friction_scale;   // per joint, empty = all 1; scales the plant's viscous
                                        // and Coulomb friction (the controller's F̂ stays
                                        // nominal; only acts with friction.plant)

  bool any() const;
};

// Largest payload mass (kg) and link mass factor, and largest payload_com entry (m), a
// mismatch may have: far beyond any robot, far short of where the dynamics overflow.
inline constexpr double kMaxMismatchFactor = 1e6;
inline constexpr double kMaxPayloadOffset = 1e3;

// `chain` with the payload lumped into its last body, the link masses and the joint friction
// scaled. Throws std::invalid_argument on a negative mass, a non-positive link mass scale, a
// negative friction scale, a size mismatch, a value beyond the limits above, or a changed
// body whose inertia is not finite.
rdyn::Chain apply_mismatch(const rdyn::Chain& chain, const PlantMismatch& mismatch);

}  // namespace fopid
