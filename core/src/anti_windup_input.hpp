// Anti-windup (fopid/controller.hpp) as FopidLaw runs it, for the batched loop to run lane by
// lane with the very same functions (batch_simulator_impl.hpp). Defined in controller.cpp, by
// the anti-windup registry. Internal to the core.
#pragma once

#include "fopid/controller.hpp"

namespace fopid::detail {

// The registry's integrator input x_i(e_i, ki_i, τ_cmd,i − τ_i, Δv_i, tracking gain) of a method
// (null: x_i = e_i), and back-calculation's tracking gain 1 / (ki_i T_t^λ_i) (0 otherwise).
using AntiWindupInput = double (*)(double e, double ki, double excess_torque, double excess_accel,
                                   double tracking_gain);
AntiWindupInput anti_windup_input(AntiWindupMethod method);
double anti_windup_tracking_gain(const AntiWindup& anti_windup, double ki, double lambda);

}  // namespace fopid::detail
