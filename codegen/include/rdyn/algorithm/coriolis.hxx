// Implementation of coriolis.hpp.
#pragma once

#include <vector>

namespace rdyn {

namespace detail {

// B(I, v) u of Echeandia & Wensing (2021), with momentum = I v precomputed.
template <class S>
Force<S> coriolis_body_factor(const SpatialInertia<S>& inertia, const Motion<S>& velocity,
                              const Force<S>& momentum, const Motion<S>& u) {
  const Force<S> sum = cross(velocity, inertia * u) + cross(u, momentum);
  const Force<S> minus = inertia * cross(velocity, u);
  return {(sum.angular - minus.angular) * S(0.5), (sum.linear - minus.linear) * S(0.5)};
}

}  // namespace detail

template <class S>
Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> coriolis_matrix(
    const Model<S>& model, const Eigen::Matrix<S, Eigen::Dynamic, 1>& q,
    const Eigen::Matrix<S, Eigen::Dynamic, 1>& qd) {
  const int n = model.dof();
  std::vector<Motion<S>> axis(n);       // S_k in root coordinates
  std::vector<Motion<S>> axis_rate(n);  // Ṡ_k = v_k × S_k
  std::vector<Motion<S>> velocity(n);   // v_k
  std::vector<SpatialInertia<S>> inertia(n);
  std::vector<Force<S>> momentum(n);  // I_k v_k

  // Forward pass in root coordinates.
  Transform<S> body_in_root;
  Motion<S> v;
  for (int k = 0; k < n; ++k) {
    const JointModel<S>& joint = model.joints[k];
    body_in_root = body_in_root.compose(joint_pose(joint, q(k)));
    axis[k] = body_in_root.motion_to_parent(joint_axis_motion(joint));
    v = v + axis[k] * qd(k);
    velocity[k] = v;
    axis_rate[k] = cross(v, axis[k]);
    inertia[k] = joint.inertia.to_parent(body_in_root);
    momentum[k] = inertia[k] * v;
  }

  // Backward pass: composite inertia of bodies m..n−1 and Σ_{i≥m} B_i S_k for every k ≤ m.
  Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> coriolis(n, n);
  SpatialInertia<S> composite;
  std::vector<Force<S>> factor_sum(n);
  for (int m = n - 1; m >= 0; --m) {
    composite = composite + inertia[m];
    for (int k = 0; k <= m; ++k) {
      factor_sum[k] += detail::coriolis_body_factor(inertia[m], velocity[m], momentum[m], axis[k]);
    }
    for (int k = 0; k <= m; ++k) {
      const Force<S> f = composite * axis_rate[k] + factor_sum[k];
      coriolis(m, k) = dot(axis[m], f);
      if (k == m) {
        for (int j = 0; j < m; ++j) coriolis(j, m) = dot(axis[j], f);
      }
    }
  }
  return coriolis;
}

}  // namespace rdyn
