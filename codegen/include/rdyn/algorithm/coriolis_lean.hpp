// Two formulations of the Coriolis matrix C(q, q̇) that the code generator emits. They compute
// what coriolis_matrix (coriolis.hpp) computes, the Christoffel-symbol C with Ṁ − 2C skew, and
// coriolis.hpp stays the reference that verifies them (tests/dynamics, tests/codegen). That one
// applies B_i of every body i ≥ m to every joint axis S_k, k ≤ m, carried into body m's frame:
// O(n²) spatial transforms and O(n²) applications of B. These two sum the bodies first.
//
// Both use, with Ic_m, Ẏc_m and hc_m the sums over bodies m..n−1 of the inertias Y_i, their
// rates Ẏ_i = v_i ×* Y_i − Y_i (v_i ×) (derivatives in the inertial root frame) and momenta
// h_i = Y_i v_i:
//   Σ_{i≥m} B_i u = ½ (Ẏc_m u + u ×* hc_m),   (Σ_{i≥m} B_i)ᵀ u = ½ (Ẏc_m u − u ×* hc_m),
// since B(Y, v) u = ½ [v ×* (Y u) − Y (v × u) + u ×* (Y v)] (coriolis.hpp) is ½ (Ẏ u + u ×* h),
// Ẏ symmetric and u ↦ u ×* h skew-symmetric. A rate Ẏ is itself an inertia of mass 0 (first
// moment ḣ = linear momentum, rotational part İ_o), so the sums are 9 numbers, and with
//   f_m = Ic_m Ṡ_m + ½ (Ẏc_m S_m + S_m ×* hc_m),   a_m = Ic_m S_m,
//   b_m = ½ (Ẏc_m S_m − S_m ×* hc_m):
//   C_jm = S_j · f_m (j ≤ m),   C_mk = Ṡ_k · a_m + S_k · b_m (k < m)
// (the layout of Pinocchio's computeCoriolisMatrix). Each entry is then one or two dot
// products of 6-vectors in one common frame, S_k and Ṡ_k = v_k × S_k computed once per joint.
// That frame is body 0's, not the root's: C does not depend on q_0 (turning the whole chain
// about the first joint changes no kinetic energy), and in body 0's coordinates no expression
// carries q_0's sine and cosine. Only coordinates change: velocities and rates are still those
// relative to the root, v_0 = S_0 q̇_0.
//
// - `coriolis_matrix_local_composites`: Ic, Ẏc and hc in body frames, carried to the parent
//   through the joint transforms (as CRBA does, where the URDF's axis-aligned constants keep
//   them small; the rates of a body in its own frame from its constant inertia); f_m, a_m and
//   b_m formed in body m's frame, where S_m is the constant axis, then carried to the common
//   frame.
// - `coriolis_matrix_common_frame`: every body's Y_i, Ẏ_i and h_i in the common frame, so the
//   sums are plain sums; no transform of a composite, but each body's inertia is carried
//   through its full pose in the common frame. Fewer operations on chains whose frames are
//   rotated arbitrarily.
//
// The generator emits both and keeps the one with fewer operations (generator.cpp).
#pragma once

#include <Eigen/Core>

#include "rdyn/model.hpp"

namespace rdyn {

// C(q, q̇), N·m·s/rad, as coriolis_matrix.
template <class S>
Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> coriolis_matrix_local_composites(
    const Model<S>& model, const Eigen::Matrix<S, Eigen::Dynamic, 1>& q,
    const Eigen::Matrix<S, Eigen::Dynamic, 1>& qd);

// C(q, q̇), N·m·s/rad, as coriolis_matrix.
template <class S>
Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> coriolis_matrix_common_frame(
    const Model<S>& model, const Eigen::Matrix<S, Eigen::Dynamic, 1>& q,
    const Eigen::Matrix<S, Eigen::Dynamic, 1>& qd);

}  // namespace rdyn

#include "rdyn/algorithm/coriolis_lean.hxx"
