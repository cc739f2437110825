// Two per-step formulas of the closed loop, written once over the scalar T: double for
// simulate() (VelocitySensor, FopidLaw) and a SIMD batch of lanes for simulate_batch()
// (batch_simulator_impl.hpp), so that a lane computes bit for bit what the scalar loop does by
// running the same code, as plant.hpp does for the plant. Internal to the core.
//
// The batched translation units instantiate these on batches only (a double instantiation
// compiled for AVX-512 could be the copy the linker keeps for the baseline code).
#pragma once

#include <cmath>

namespace fopid::detail {

// For T = double; a batch's select is xsimd's, found by argument-dependent lookup.
inline double select(bool condition, double if_true, double if_false) {
  return condition ? if_true : if_false;
}

// One step of the first-order filter of a differentiated position measurement
// (VelocitySensor): y_k = y_{k−1} + α (Δq_m / h − y_{k−1}), with Δq_m = q_m,k − q_m,k−1 in rad,
// h the control period in s, α = 1 − e^{−2π f_c h}.
template <class T>
T filtered_velocity(const T& previous_output, const T& position, const T& previous_position,
                    double alpha, double period) {
  return previous_output + alpha * ((position - previous_position) / period - previous_output);
}

// The clamp's feedback for anti-windup (FopidLaw::saturation_feedback): the excess torque
// Δτ_i = τ_cmd,i − τ_i (N·m) and Δv_i = −Δτ_i / M̂_ii (rad/s²), the change of v_i alone that
// brings τ_cmd,i to the limit; both 0 where either is not finite.
template <class T>
void clamp_feedback(const T& commanded, const T& applied, const T& mass_diagonal, T& excess_torque,
                    T& excess_accel) {
  using std::isfinite;
  const T excess = commanded - applied;
  const T accel = -excess / mass_diagonal;
  const auto excess_finite = isfinite(excess);  // bool, or a batch's mask
  const auto accel_finite = isfinite(accel);
  const auto finite = excess_finite & accel_finite;
  excess_torque = select(finite, excess, T(0.0));
  excess_accel = select(finite, accel, T(0.0));
}

}  // namespace fopid::detail
