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
  std::vector<Transform<S>> pose(n);   // body i in body i−1
  std::vector<Motion<S>> velocity(n);  // v_i in body i's frame
  std::vector<Force<S>> momentum(n);   // I_i v_i in body i's frame
  Motion<S> v;
  for (int i = 0; i < n; ++i) {
    pose[i] = joint_pose(model.joints[i], q(i));
    v = pose[i].motion_to_child(v) + joint_axis_motion(model.joints[i]) * qd(i);
    velocity[i] = v;
    momentum[i] = model.joints[i].inertia * v;
  }

  // axis[k][i] = S_k and axis_rate[k][i] = Ṡ_k (its root-frame derivative), both in body i's
  // coordinates, for i ≥ k. In body k's own frame Ṡ_k = v_k × S_k.
  std::vector<std::vector<Motion<S>>> axis(n, std::vector<Motion<S>>(n));
  std::vector<std::vector<Motion<S>>> axis_rate(n, std::vector<Motion<S>>(n));
  for (int k = 0; k < n; ++k) {
    axis[k][k] = joint_axis_motion(model.joints[k]);
    axis_rate[k][k] = cross(velocity[k], axis[k][k]);
    for (int i = k + 1; i < n; ++i) {
      axis[k][i] = pose[i].motion_to_child(axis[k][i - 1]);
      axis_rate[k][i] = pose[i].motion_to_child(axis_rate[k][i - 1]);
    }
  }

  // Backward pass, m = n−1..0, everything in body m's frame: the composite inertia Ic_m of
  // bodies m..n−1 and factor_sum[k] = Σ_{i≥m} B_i S_k for k ≤ m.
  Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> coriolis(n, n);
  SpatialInertia<S> composite;
  std::vector<Force<S>> factor_sum(n);
  for (int m = n - 1; m >= 0; --m) {
    const JointModel<S>& joint = model.joints[m];
    if (m + 1 < n) {
      composite = joint.inertia + composite.to_parent(pose[m + 1]);
      for (int k = 0; k <= m; ++k) factor_sum[k] = pose[m + 1].force_to_parent(factor_sum[k]);
    } else {
      composite = joint.inertia;
    }
    for (int k = 0; k <= m; ++k) {
      factor_sum[k] +=
          detail::coriolis_body_factor(joint.inertia, velocity[m], momentum[m], axis[k][m]);
    }
    const Motion<S> axis_m = joint_axis_motion(joint);
    for (int k = 0; k <= m; ++k) {
      Force<S> f = composite * axis_rate[k][m] + factor_sum[k];
      coriolis(m, k) = dot(axis_m, f);
      if (k == m) {  // C_jm for j < m: the same force carried to each ancestor's frame
        for (int j = m - 1; j >= 0; --j) {
          f = pose[j + 1].force_to_parent(f);
          coriolis(j, m) = dot(joint_axis_motion(model.joints[j]), f);
        }
      }
    }
  }
  return coriolis;
}

}  // namespace rdyn
