// Performance metrics of a closed-loop run (Rezali et al. 2023, eq. (22) and the usual others).
//
// Definitions (e = q_d − q is the TRUE tracking error, not the noisy measured one; t_k = k h):
//   ITAE = ∫ t Σ_i |e_i| dt  (eq. (22)),  IAE = ∫ Σ|e_i| dt,  ISE = ∫ Σ e_i² dt,
//   ITSE = ∫ t Σ e_i² dt  — trapezoidal rule over the control samples t_0 .. t_N.
//   max_abs_error_i = max_k |e_i(t_k)|.
//   settling_time_i: the earliest sample time after which |e_i| stays within the band
//     max(2 % of the joint's travel, 1e-3 rad) until the end of the run (0 if it never leaves
//     the band); if |e_i| is outside the band at the last sample the joint has not settled:
//     settled_i = false and settling_time_i = the run's end time.
//   peak_torque_commanded_i / peak_torque_applied_i = max |τ_i| over the control steps;
//   saturated_time_i = h · #{steps with |τ_cmd,i| > limit_i}.
//   torque_excess_i = Σ_k h max(0, |τ_cmd,i| − limit_i) / limit_i over the same steps: the
//     exact integral of the commanded torque beyond the limit, relative to it (s; torque held
//     over each step); 0 for a joint without a limit (<= 0 or inf); a non-finite command adds
//     nothing (the run is then flagged diverged).
//   energy = Σ_k h Σ_i |τ_applied,i q̇_i| (mechanical work of the actuators, J; each joint's
//     power counted in absolute value — no regeneration), torque held over each step.
// A run that diverges (non-finite state, |e_i| beyond the bound, M not positive definite)
// stops there: diverged = true, the integrals cover [0, t_stop], and `cost` is the finite
// penalty · (2 − t_stop / horizon) (earlier is worse); otherwise cost = ITAE.
#pragma once

#include <string>
#include <vector>

#include "fopid/dynamics.hpp"

namespace fopid {

struct Metrics {
  double itae = 0.0;                  // rad·s²
  double iae = 0.0;                   // rad·s
  double ise = 0.0;                   // rad²·s
  double itse = 0.0;                  // rad²·s²
  JointVector max_abs_error;          // rad
  JointVector settling_time;          // s
  std::vector<bool> settled;          // per joint
  JointVector peak_torque_commanded;  // N·m
  JointVector peak_torque_applied;    // N·m
  JointVector saturated_time;         // s
  JointVector torque_excess;          // s, Σ_k h max(0, |τ_cmd,i| − L_i) / L_i
  double energy = 0.0;                // J
  bool diverged = false;
  double divergence_time = 0.0;   // s (when diverged)
  std::string divergence_reason;  // empty unless diverged
  double cost = 0.0;              // ITAE, or the divergence penalty
};

// Accumulates Metrics sample by sample (no allocation per sample).
class MetricsAccumulator {
 public:
  MetricsAccumulator(const JointVector& settling_band, const JointVector& torque_limit,
                     double control_period);
  // The error at sample time t (t_0 = 0, t_1 = h, ...).
  void add_error(double t, const JointVector& e);
  // The torques of the control step starting at the last add_error sample, and q̇ there.
  void add_step(const JointVector& tau_commanded, const JointVector& tau_applied,
                const JointVector& qd);
  // Final values; `end_time` is the time of the last sample, `horizon` the planned end.
  Metrics finish(double end_time, double horizon, bool diverged, const std::string& reason,
                 double penalty) const;

 private:
  JointVector band_, limit_;
  double h_;
  Metrics m_;
  JointVector last_outside_;  // time of the last sample outside the band (−1 = none)
  bool have_previous_ = false;
  double previous_t_ = 0.0, previous_abs_ = 0.0, previous_sq_ = 0.0;
  std::vector<bool> outside_now_;
};

}  // namespace fopid
