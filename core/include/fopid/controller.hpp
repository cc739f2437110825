// The FOPID computed-torque controller of Rezali et al. (2023), eqs. (11)–(12):
//   τ = M̂(q)(q̈_d + kp e + ki I^λ e + kd D^μ e) + N̂(q, q̇),  N̂ = Ĉ q̇ + Ĝ + F̂,  e = q_d − q,  (12)
// where M̂, N̂ are the controller's model (which may differ from the plant's) evaluated at the
// measured state, and I^λ, D^μ are the fractional operators of fopid/fractional.hpp.
//
// What it is for
//   `FopidLaw` is the outer loop (eq. (11)): per joint an I^λ operator on e and a D^μ operator,
//   by default computed from the measured velocity error ė (D^μ e = I^(1−μ) ė for μ < 1, ė for
//   μ = 1, Caputo by construction; see docs/fractional.md), advanced once per control step.
//   `computed_torque` closes eq. (12) with the model, the armature (reflected rotor inertia) on
//   M̂'s diagonal; it is the one implementation of eq. (12), the simulator's hot loop calls it.
//   λ = μ = 1 is exactly the integer PID
//   (trapezoidal integral, D e = ė). When all joints share one λ (one μ) and the operators are
//   plain soe quadratures, the six joints' operators of a term run as one SoeQuadratureBatch.
//
// Usage
//   const fopid::OperatorBank bank = fopid::OperatorBank::build(gains, options);  // ~1 ms/order
//   fopid::FopidLaw law(gains, bank);            // cheap: copies the prototypes
//   law.step(ref_sample, q_meas, qd_meas, v);     // v = q̈_d + kp e + ki I^λ e + kd D^μ e
//   fopid::ModelTerms terms;                     // scratch, reused every step (no allocation)
//   fopid::computed_torque(*model, armature, q_meas, qd_meas, v, friction_scale, terms, tau);
//
// The bank is immutable and can be shared between threads and runs; a FopidLaw holds the
// operators' state of one run. Gains are per joint (Gains::uniform for the paper's scalars).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fopid/dynamics.hpp"
#include "fopid/fractional.hpp"
#include "fopid/trajectory.hpp"

namespace fopid {

// FOPID gains (eq. (11)), one entry per joint.
struct Gains {
  JointVector kp;      // 1/s²
  JointVector ki;      // 1/s^(2+λ)
  JointVector kd;      // 1/s^(2−μ)
  JointVector lambda;  // integral order λ ∈ (0, 1]
  JointVector mu;      // derivative order μ ∈ (0, 2)

  static Gains uniform(int dof, double kp, double ki, double kd, double lambda, double mu);
  int dof() const { return static_cast<int>(kp.size()); }
};

// The rule for gains a user gives (a scenario's `gains:` and `fopid simulate --gains`, so that
// both refuse the same values with the same words): kp, ki, kd >= 0, λ ∈ (0, 1], μ ∈ (0, 2).
// Returns why gain `name` ("kp", "ki", "kd", "lambda" or "mu") cannot be `value`, e.g.
// "must be >= 0", or an empty string when it can. NaN is refused by every rule.
std::string gain_rule_violation(std::string_view name, double value);

// Throws std::invalid_argument naming the gain if sizes differ from dof, or a value is not
// finite, or λ ∉ (0, 1], μ ∉ (0, 2) (gain_rule_violation's words). Negative kp, ki, kd pass:
// the simulator runs them (to a divergence), only user input refuses them.
void validate(const Gains& gains, int dof);

// How the fractional operators are realised.
struct OperatorOptions {
  Method method = Method::kSoe;                 // "soe", "direct", "gl", "oustaloup", ...
  Definition definition = Definition::kCaputo;  // of D^μ when fed the signal e
  DerivativeInput derivative_input = DerivativeInput::kVelocity;  // D^μ e from ė (default) or e
  double control_period = 1e-3;                                   // s, the operators' step h
  double horizon = 10.0;                                          // s, soe kernel accuracy horizon
  double epsilon = 1e-10;                                         // soe relative kernel accuracy
};

// One I^λ and one D^μ prototype per joint (operators of equal order are built once).
class OperatorBank {
 public:
  static OperatorBank build(const Gains& gains, const OperatorOptions& options);
  // True if built for these orders and options (the bank can then be reused).
  bool matches(const Gains& gains, const OperatorOptions& options) const;

  const std::vector<FractionalOperator>& integrals() const { return integrals_; }
  const std::vector<FractionalOperator>& derivatives() const { return derivatives_; }
  const OperatorOptions& options() const { return options_; }

 private:
  OperatorOptions options_;
  JointVector lambda_, mu_;
  std::vector<FractionalOperator> integrals_, derivatives_;
};

// Eq. (11) with its state (the operators' memory).
class FopidLaw {
 public:
  // Throws std::invalid_argument if the gains are invalid (validate(gains, gains.dof())) or the
  // bank was not built for them: one I^λ and one D^μ operator per joint, of orders λ_i and μ_i
  // (a bank built for other gains would silently run other operators).
  FopidLaw(const Gains& gains, const OperatorBank& bank);

  // One control step at the next sample time: returns v = q̈_d + kp e + ki I^λ e + kd D^μ e
  // with e = q_d − q_measured, ė = q̇_d − q̇_measured.
  void step(const ReferenceSample& reference, const JointVector& q_measured,
            const JointVector& qd_measured, JointVector& v);

 private:
  Gains gains_;
  bool velocity_input_;
  // Per joint, or (one order for all joints, soe) a batch per term; the unused form is empty.
  std::vector<FractionalOperator> integrals_, derivatives_;
  std::optional<SoeQuadratureBatch> integral_batch_, derivative_batch_;
};

// The controller model's terms at the measured state, as left by computed_torque: M̂ with the
// armature on its diagonal and b̂ = Ĉ q̇ + Ĝ (F̂ not included). The caller owns them so the hot
// loop does not allocate (fixed-capacity storage) and can reuse M̂, b̂ (the simulator's plant
// does when it is the controller's model at the same state).
struct ModelTerms {
  JointMatrix mass;      // M̂(q) + diag(armature)
  JointVector bias;      // Ĉ(q, q̇) q̇ + Ĝ(q)
  JointVector friction;  // F̂(q̇), when friction_scale >= 0
};

// Eq. (12): τ = (M̂(q) + diag(armature)) v + Ĉ(q, q̇) q̇ + Ĝ(q) + F̂(q̇) with `model`;
// friction_scale < 0 leaves F̂ out, 0 uses the exact sign, > 0 the tanh smoothing (rad/s).
// armature, q, qd, v have model.dof() entries (not checked here: this is the per-step path;
// simulate() validates once per run). Unrolled for 6 joints, the study's arm.
// N: the number of joints when the caller knows it at compile time (the simulator's run<6>),
// else Eigen::Dynamic, where 6 joints still take the unrolled path, chosen at run time; both
// evaluate exactly the same operations. Inline (defined below) so that the simulator's loop
// compiles it in place, as when the loop had its own copy of eq. (12).
template <int N = Eigen::Dynamic>
void computed_torque(const RobotDynamics& model, const JointVector& armature, const JointVector& q,
                     const JointVector& qd, const JointVector& v, double friction_scale,
                     ModelTerms& terms, JointVector& tau);

// τ = clamp(τ_cmd, −limit, limit) per joint (eq. (23)); a limit <= 0 or inf means none.
// NaN commands become 0 (the run is then flagged diverged by the simulator).
void saturate(const JointVector& tau_commanded, const JointVector& limit, JointVector& tau);

namespace detail {

// tau = M v + b with M, v, b seen as compile-time N-sized (6: Eigen unrolls the product) or
// runtime-sized; the simulator's results depend on this exact evaluation order.
template <int N>
inline void multiply_add(const JointMatrix& M, const JointVector& v, const JointVector& b,
                         JointVector& tau) {
  tau.resize(v.size());
  const Eigen::Map<const Eigen::Matrix<double, N, N>> m(M.data(), M.rows(), M.cols());
  Eigen::Map<Eigen::Matrix<double, N, 1>> t(tau.data(), tau.size());
  t.noalias() = m * Eigen::Map<const Eigen::Matrix<double, N, 1>>(v.data(), v.size());
  t += Eigen::Map<const Eigen::Matrix<double, N, 1>>(b.data(), b.size());
}

}  // namespace detail

template <int N>
inline void computed_torque(const RobotDynamics& model, const JointVector& armature,
                            const JointVector& q, const JointVector& qd, const JointVector& v,
                            double friction_scale, ModelTerms& terms, JointVector& tau) {
  model.mass_and_bias(q, qd, terms.mass, terms.bias);
  terms.mass.diagonal() += armature;  // reflected rotor inertia: M̂ + diag(armature), eq. (12)
  if constexpr (N != Eigen::Dynamic) {
    detail::multiply_add<N>(terms.mass, v, terms.bias, tau);
  } else if (v.size() == 6) {
    detail::multiply_add<6>(terms.mass, v, terms.bias, tau);
  } else {
    detail::multiply_add<Eigen::Dynamic>(terms.mass, v, terms.bias, tau);
  }
  if (friction_scale >= 0.0) {
    model.friction(qd, friction_scale, terms.friction);
    tau += terms.friction;
  }
}

}  // namespace fopid
