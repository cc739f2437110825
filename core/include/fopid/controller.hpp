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
//   fopid::saturate(tau_cmd, limit, tau);                  // eq. (23)
//   law.saturation_feedback(tau_cmd, tau, terms.mass);     // anti-windup: used by the next step
//
// Anti-windup (AntiWindup, off by default as in the paper) acts on the integrator's input, so
// it works alike for I^λ (λ < 1) and the trapezoidal integral (λ = 1), per-joint operators or
// a batch. The saturation of step k reaches the integrator at step k + 1 (one-step delay: the
// integrator's output at step k is needed to compute τ_cmd,k, whose clamp is known only after).
// With v_i the acceleration command, Δτ_i = τ_i − τ_cmd,i the clamp's correction and
// Δv_i = Δτ_i / M̂_ii the change of v_i alone that makes joint i's command feasible, the input
// of joint i's integrator at step k is
//   none:             x_i = e_i
//   conditional:      x_i = 0 if ki_i e_i (τ_cmd,i − τ_i) > 0 at the previous step's clamp
//                     (saturated and the error drives the command further out), else e_i
//   back-calculation: x_i = e_i + Δv_i / (ki_i T_t^λ_i)   (Åström & Hägglund's tracking; λ = 1:
//                     d/dt (ki I e) = ki e + Δv / T_t), nothing added when ki_i = 0
// Derivation and the choice of M̂_ii: docs/simulator.md, "Anti-windup".
//
// The bank is immutable and can be shared between threads and runs; a FopidLaw holds the
// operators' state of one run. Gains are per joint (Gains::uniform for the paper's scalars).
#pragma once

#include <optional>
#include <span>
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

// Anti-windup of the integral term (see the header comment). The methods are a registry
// (kAntiWindup in controller.cpp): parse_anti_windup, to_string, anti_windup_names follow it.
enum class AntiWindupMethod { kNone, kConditional, kBackCalculation };

struct AntiWindup {
  AntiWindupMethod method = AntiWindupMethod::kNone;
  double tracking_time = 0.0;  // s, T_t of back-calculation (> 0 there, unused otherwise)
};

struct AntiWindupDescription {
  AntiWindupMethod method = AntiWindupMethod::kNone;
  std::string_view name;  // YAML `anti_windup.method`
  std::string_view description;
  bool needs_tracking_time = false;
};

// Every registered method, in enum order.
std::span<const AntiWindupDescription> registered_anti_windup();
// "none, conditional, back-calculation" (joined by `separator`).
std::string anti_windup_names(std::string_view separator = ", ");
// A registered name; throws std::invalid_argument("anti_windup.method: unknown name 'x'
// (expected none, conditional, back-calculation)") otherwise.
AntiWindupMethod parse_anti_windup(std::string_view name);
std::string_view to_string(AntiWindupMethod method);
// Why `a` cannot run (e.g. "anti_windup.tracking_time: must be > 0 and finite for
// back-calculation, got 0"), or an empty string.
std::string anti_windup_violation(const AntiWindup& a);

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
  // Also throws std::invalid_argument (anti_windup_violation's words) for an anti-windup that
  // cannot run.
  FopidLaw(const Gains& gains, const OperatorBank& bank, const AntiWindup& anti_windup = {});

  // One control step at the next sample time: returns v = q̈_d + kp e + ki I^λ x + kd D^μ e
  // with e = q_d − q_measured, ė = q̇_d − q̇_measured and x the integrator's input (x = e
  // without anti-windup; else from the last saturation_feedback, see the header comment).
  void step(const ReferenceSample& reference, const JointVector& q_measured,
            const JointVector& qd_measured, JointVector& v);

  // The clamp of the step just taken (eq. (23)): commanded and applied torque and the M̂
  // (armature included) that mapped v to τ_cmd. Read by the next step() when anti-windup is on;
  // a no-op otherwise. Non-finite corrections are ignored (the run is stopped anyway).
  void saturation_feedback(const JointVector& tau_commanded, const JointVector& tau_applied,
                           const JointMatrix& model_mass);

  bool anti_windup_active() const { return anti_windup_.method != AntiWindupMethod::kNone; }

 private:
  Gains gains_;
  bool velocity_input_;
  AntiWindup anti_windup_;
  // The registry row's rule for the integrator input; null: x = e (none, the hot default).
  double (*integrator_input_)(double, double, double, double, double) = nullptr;
  // Per joint: 1 / (ki T_t^λ) (back-calculation; 0 when ki = 0), and the last step's clamp.
  double tracking_gain_[kMaxDof] = {};
  double excess_torque_[kMaxDof] = {};  // τ_cmd − τ (> 0: clamped from above)
  double excess_accel_[kMaxDof] = {};   // Δv = (τ − τ_cmd) / M̂_ii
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
// N: the number of joints when the caller knows it at compile time (the simulator's run<6> and
// run<7>),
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
// runtime-sized; the simulator's results depend on this exact evaluation order, which the
// batched loop repeats on its lanes: per row, Σ_k M_ik v_k in order of k, then + b_i (Eigen's
// unrolled 6×6 product sums so; for other sizes the loop is written out, as Eigen's dynamic
// product sums in blocks and its fixed-size 7×7 one in packets).
template <int N>
inline void multiply_add(const JointMatrix& M, const JointVector& v, const JointVector& b,
                         JointVector& tau) {
  tau.resize(v.size());
  if constexpr (N != 6) {
    const int n = N == Eigen::Dynamic ? static_cast<int>(v.size()) : N;
    for (int i = 0; i < n; ++i) {
      double s = M(i, 0) * v(0);
      for (int k = 1; k < n; ++k) s = M(i, k) * v(k) + s;
      tau(i) = s + b(i);
    }
  } else {
    const Eigen::Map<const Eigen::Matrix<double, N, N>> m(M.data(), M.rows(), M.cols());
    Eigen::Map<Eigen::Matrix<double, N, 1>> t(tau.data(), tau.size());
    t.noalias() = m * Eigen::Map<const Eigen::Matrix<double, N, 1>>(v.data(), v.size());
    t += Eigen::Map<const Eigen::Matrix<double, N, 1>>(b.data(), b.size());
  }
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
