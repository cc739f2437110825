// The closed loop of Rezali et al. (2023): FOPID computed-torque controller (eq. (12)) with
// torque saturation (eq. (23)) driving the plant of eq. (1), and the feasibility check of the
// reference under the torque limits.
//
// Loop (control period h, RK4 step h_p dividing h; k = 0 .. N, t_k = k h, N = horizon / h):
//   1. e = q_d(t_k) − q (true error → metrics; divergence check);
//   2. measurement q_m = q + noise (positions only), q̇_m = q̇ or, for joints whose noise entry
//      says `velocity: differentiated`, the filtered backward difference of q_m
//      (VelocitySensor, disturbance.hpp);
//   3. v = q̈_d + kp e_m + ki I^λ x + kd D^μ e_m, τ_cmd = M̂(q_m) v + Ĉ q̇_m + Ĝ + F̂ (model),
//      x = e_m, or the anti-windup's integrator input from step k−1's clamp (controller.hpp);
//   4. τ = clamp(τ_cmd, ±limit), fed back to the law for anti-windup; τ_d = disturbances at t_k;
//   5. plant: h/h_p RK4 steps of M q̈ = τ + τ_d − C q̇ − G − F (plant model), τ and τ_d held
//      (zero-order hold); q̈ from an LDLᵀ solve (6×6 written out; Eigen LLT otherwise), never M⁻¹.
//   Armature (reflected rotor inertia, scenario key) is added to the diagonal of M in both.
//   The plant's friction uses tanh(q̇ / velocity_scale) for sign(q̇) so the right-hand side is
//   smooth and RK4 keeps its order.
//
// Usage (a tuner's hot path)
//   const fopid::Scenario sc = fopid::load_scenario("scenarios/paper.yaml");
//   const fopid::OperatorBank bank = fopid::OperatorBank::build(gains, sc.operators);  // once
//   fopid::SimulationResult r = fopid::simulate(sc, gains, {.operators = &bank});
//   r.metrics.cost  // ITAE, or a finite penalty when diverged
// simulate() reads the scenario only, allocates O(1) per run outside the optional log, and has
// no shared mutable state: call it from many threads at once. Without a matching bank it builds
// the operators itself (soe kernels: ~1 ms per distinct order).
#pragma once

#include <string>
#include <vector>

#include "fopid/controller.hpp"
#include "fopid/metrics.hpp"
#include "fopid/scenario.hpp"

namespace fopid {

struct SimulationOptions {
  const OperatorBank* operators = nullptr;  // prebuilt operators; rebuilt if null or mismatched
  bool record = false;                      // fill SimulationResult::log
  int decimation = 0;                       // log every n-th sample; 0 = scenario's choice
};

// One logged control sample (torques are those held over [t, t + h)).
struct LogRow {
  double t = 0.0;
  JointVector q, qd, q_desired, error, tau_commanded, tau_applied;
  JointVector q_measured;   // q + sensor noise: the position the controller used
  JointVector qd_measured;  // the velocity the controller used (q̇, or differentiated q_m)
};

struct SimulationResult {
  Metrics metrics;
  std::vector<LogRow> log;  // when options.record
  long steps = 0;           // control steps simulated
};

// Validates its inputs once per call: ScenarioError from validate(scenario) (sizes, finite
// initial state, step sizes, operator step); std::invalid_argument (naming the gain) for gains
// of the wrong size, not finite or out of range (validate(gains, dof)), and for a negative
// decimation. A bank that does not match the gains is not used (rebuilt).
SimulationResult simulate(const Scenario& scenario, const Gains& gains,
                          const SimulationOptions& options = {});

// Torque needed to follow the reference exactly with the plant's model,
// τ_ref = M q̈_d + C q̇_d + G + F (smooth friction), sampled every control period.
struct FeasibilityReport {
  JointVector peak_torque;  // max |τ_ref,i|, N·m
  JointVector peak_time;    // s, where it occurs
  JointVector limit;        // N·m
  JointVector margin;       // limit − peak (negative = infeasible)
  bool feasible = true;
  std::vector<std::string> warnings;  // also position / velocity limit violations
};

// The torque the reference needs (inverse dynamics of the plant along it, armature and the
// plant's friction included) against the limits, every control period. Throws ScenarioError
// as simulate() does when the scenario is not valid (validate in scenario.hpp).
FeasibilityReport check_feasibility(const Scenario& scenario);

}  // namespace fopid
