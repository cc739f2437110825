// Formulations the code generator emits. They compute the same quantities as crba.hpp and
// rnea.hpp (which stay the reference and verify them: tests/codegen) in fewer operations once
// the model's constants are folded in:
//
// - `newton_euler`: inverse dynamics by the classical recursive Newton–Euler algorithm in body
//   frames (Luh, Walker & Paul 1980; Khalil & Dombre 2002, §9.5): angular velocity ω,
//   angular acceleration ω̇ and the classical linear acceleration a of each body's origin,
//   so no linear velocity is ever formed. With U = [ω̇]× + [ω]×[ω]× (one matrix per body, shared
//   by the translation and the first moment),
//     a_i = R_iᵀ (a_{i−1} + U_{i−1} p_i)       (+ 2 ω_i × s_i q̇_i + s_i q̈_i if prismatic)
//     ω_i = R_iᵀ ω_{i−1} + s_i q̇_i,  ω̇_i = R_iᵀ ω̇_{i−1} + (R_iᵀ ω_{i−1}) × s_i q̇_i + s_i q̈_i
//     F_i = m_i a_i + U_i h_i,  N_i = I_i ω̇_i + ω_i × (I_i ω_i) + h_i × a_i
//   about the body origin (h = m·c, I about the origin), summed root-wards. Gravity enters as
//   the root acceleration −g, as in rnea.hpp.
// - `crba_symmetric`: CRBA (crba.hpp) with the composite inertias carried to the parent as
//   symmetric matrices: one triangle is computed and mirrored, instead of R I Rᵀ entry by entry.
//
// Templated on the scalar like the other algorithms; no branch depends on a scalar value.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "rdyn/model.hpp"

namespace rdyn {

// [ω̇]× + [ω]×[ω]×: U r is the acceleration of a point at r relative to the origin of a body
// turning at ω with angular acceleration ω̇ (ω̇ × r + ω × (ω × r)).
template <class S>
Mat3<S> angular_acceleration_matrix(const Vec3<S>& w, const Vec3<S>& wd) {
  const S xx = w.x() * w.x(), yy = w.y() * w.y(), zz = w.z() * w.z();
  const S xy = w.x() * w.y(), xz = w.x() * w.z(), yz = w.y() * w.z();
  Mat3<S> u;
  u << -(yy + zz), xy - wd.z(), xz + wd.y(),  //
      xy + wd.z(), -(xx + zz), yz - wd.x(),   //
      xz - wd.y(), yz + wd.x(), -(xx + yy);
  return u;
}

// τ = M q̈ + C q̇ + G, N·m (N for prismatic joints); equals rnea(model, q, qd, qdd).
template <class S>
Eigen::Matrix<S, Eigen::Dynamic, 1> newton_euler(const Model<S>& model,
                                                 const Eigen::Matrix<S, Eigen::Dynamic, 1>& q,
                                                 const Eigen::Matrix<S, Eigen::Dynamic, 1>& qd,
                                                 const Eigen::Matrix<S, Eigen::Dynamic, 1>& qdd) {
  const int n = model.dof();
  std::vector<Transform<S>> pose(n);
  std::vector<Vec3<S>> force(n), moment(n);  // on body i and its subtree, body frame, origin
  Vec3<S> w = Vec3<S>::Constant(S(0.0));
  Vec3<S> wd = w;
  Vec3<S> a = -model.gravity;
  Mat3<S> u = Mat3<S>::Constant(S(0.0));  // U of the previous body
  for (int i = 0; i < n; ++i) {
    const JointModel<S>& joint = model.joints[i];
    const SpatialInertia<S>& inertia = joint.inertia;
    pose[i] = joint_pose(joint, q(i));
    const Mat3<S> to_child = pose[i].rotation.transpose();
    a = to_child * (a + u * pose[i].translation);
    const Vec3<S> w_parent = to_child * w;
    const Vec3<S> joint_rate = joint.axis * qd(i);
    if (joint.prismatic) {
      w = w_parent;
      wd = to_child * wd;
      a += w.cross(joint_rate) * S(2.0) + joint.axis * qdd(i);
    } else {
      w = w_parent + joint_rate;
      wd = to_child * wd + w_parent.cross(joint_rate) + joint.axis * qdd(i);
    }
    u = angular_acceleration_matrix(w, wd);
    const Vec3<S>& h = inertia.first_moment;
    force[i] = a * inertia.mass + u * h;
    moment[i] = inertia.rotational * wd + w.cross(inertia.rotational * w) + h.cross(a);
  }
  Eigen::Matrix<S, Eigen::Dynamic, 1> tau(n);
  for (int i = n - 1; i >= 0; --i) {
    const JointModel<S>& joint = model.joints[i];
    tau(i) = joint.axis.dot(joint.prismatic ? force[i] : moment[i]);
    if (i > 0) {
      const Vec3<S> f = pose[i].rotation * force[i];
      force[i - 1] += f;
      moment[i - 1] += pose[i].rotation * moment[i] + pose[i].translation.cross(f);
    }
  }
  return tau;
}

// A composite inertia given in the child frame of `pose`, expressed in the parent frame; equals
// inertia.to_parent(pose) (spatial.hpp) but forms only the upper triangle of the rotational
// part: I_A = R I_B Rᵀ − m[p]×² − [p]×[h']× − [h']×[p]×, with [x]×[y]× = y xᵀ − (x·y) E.
template <class S>
SpatialInertia<S> symmetric_to_parent(const SpatialInertia<S>& inertia, const Transform<S>& pose) {
  const Mat3<S>& r = pose.rotation;
  const Vec3<S>& p = pose.translation;
  const Vec3<S> h_rotated = r * inertia.first_moment;
  const Vec3<S> mp = p * inertia.mass;
  const Mat3<S> ri = r * inertia.rotational;
  const S diagonal_shift = mp.dot(p) + S(2.0) * p.dot(h_rotated);
  Mat3<S> rotational;
  for (int row = 0; row < 3; ++row) {
    for (int col = row; col < 3; ++col) {
      S shift = mp(row) * p(col) + h_rotated(row) * p(col) + p(row) * h_rotated(col);
      if (row == col) shift = shift - diagonal_shift;
      rotational(row, col) = ri.row(row).dot(r.row(col)) - shift;
      rotational(col, row) = rotational(row, col);
    }
  }
  return {inertia.mass, h_rotated + mp, rotational};
}

// M(q), as crba(model, q). With `by_steps`, composite inertias and forces are carried to the
// parent through joint_pose_steps one step at a time instead of through the composed pose.
template <class S>
Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> crba_symmetric(
    const Model<S>& model, const Eigen::Matrix<S, Eigen::Dynamic, 1>& q, bool by_steps = false) {
  const int n = model.dof();
  std::vector<std::vector<Transform<S>>> steps(n);  // child to parent
  std::vector<SpatialInertia<S>> composite(n);      // bodies i..n−1, in body i's frame
  for (int i = 0; i < n; ++i) {
    if (by_steps) {
      const auto three = joint_pose_steps(model.joints[i], q(i));
      steps[i].assign(three.begin(), three.end());
    } else {
      steps[i] = {joint_pose(model.joints[i], q(i))};
    }
    composite[i] = model.joints[i].inertia;
  }
  for (int i = n - 1; i > 0; --i) {
    SpatialInertia<S> carried = composite[i];
    for (const Transform<S>& step : steps[i]) carried = symmetric_to_parent(carried, step);
    composite[i - 1] = composite[i - 1] + carried;
  }

  Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> mass_matrix(n, n);
  for (int i = 0; i < n; ++i) {
    Force<S> force = composite[i] * joint_axis_motion(model.joints[i]);
    mass_matrix(i, i) = dot(joint_axis_motion(model.joints[i]), force);
    for (int j = i; j > 0; --j) {
      for (const Transform<S>& step : steps[j]) force = step.force_to_parent(force);
      mass_matrix(i, j - 1) = dot(joint_axis_motion(model.joints[j - 1]), force);
      mass_matrix(j - 1, i) = mass_matrix(i, j - 1);
    }
  }
  return mass_matrix;
}

}  // namespace rdyn
