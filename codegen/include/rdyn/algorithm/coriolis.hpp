// The Coriolis matrix C(q, q̇) of eq. (1), the one built from the Christoffel symbols of M:
//   C_jk = Σ_i Γ_ijk q̇_i,  Γ_ijk = ½(∂M_jk/∂q_i + ∂M_ji/∂q_k − ∂M_ik/∂q_j),
// so that Ṁ − 2C is skew-symmetric — the property passivity-based and Lyapunov arguments use.
//
// Computed recursively, without differentiating M (Echeandia & Wensing 2021, "Numerical
// methods to compute the Coriolis matrix and Christoffel symbols for rigid-body systems"): with
// J_i the Jacobian of body i,
//   C = Σ_i J_iᵀ (I_i J̇_i + B_i J_i),   B(I, v) u = ½ [v ×* (I u) − I (v × u) + u ×* (I v)].
// The columns of J_i are the joint axes S_k (k ≤ i) and those of J̇_i their root-frame rates
// Ṡ_k (= v_k × S_k in body k's frame), so C_jk = S_jᵀ (Ic_m Ṡ_k + Σ_{i≥m} B_i S_k) with
// m = max(j, k) and Ic_m the composite inertia of bodies m..n−1. Every term is evaluated in
// body frames (as CRBA does), where the URDF's axis-aligned constants keep expressions small.
// O(n²) spatial transforms and applications of B.
//
// C(q, q̇) q̇ equals bias_torque − gravity_torque (rnea.hpp); prefer that for simulation.
#pragma once

#include <Eigen/Core>

#include "rdyn/model.hpp"

namespace rdyn {

// C(q, q̇), N·m·s/rad.
template <class S>
Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> coriolis_matrix(
    const Model<S>& model, const Eigen::Matrix<S, Eigen::Dynamic, 1>& q,
    const Eigen::Matrix<S, Eigen::Dynamic, 1>& qd);

}  // namespace rdyn

#include "rdyn/algorithm/coriolis.hxx"
