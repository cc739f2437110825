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

// A composite inertia turned by the rotation about coordinate axis e_k by the angle whose cosine
// and sine are (c, s); equals symmetric_to_parent(inertia, {rotation, 0}) to rounding. With
// (i, j, k) cyclic, I_kk stays, (I_ik, I_jk) and (h_i, h_j) turn as vectors, and the (i, j)
// block by the double angle: Y = s²(I_ii − I_jj) + 2cs·I_ij, I_ii − Y, I_jj + Y and
// (c² − s²)·I_ij + cs·(I_ii − I_jj): 15 operations and the angle's s², cs, 2cs, c² − s²,
// where R I Rᵀ entry by entry takes 27 (a joint's rotation) to 33 (a fixed one).
template <class S>
SpatialInertia<S> turned_about_coordinate_axis(const SpatialInertia<S>& inertia, int k, const S& c,
                                               const S& s) {
  const int i = (k + 1) % 3, j = (k + 2) % 3;
  const Vec3<S>& h = inertia.first_moment;
  const Mat3<S>& in = inertia.rotational;
  SpatialInertia<S> out = inertia;
  out.first_moment(i) = c * h(i) - s * h(j);
  out.first_moment(j) = s * h(i) + c * h(j);
  Mat3<S>& r = out.rotational;
  r(i, k) = r(k, i) = c * in(i, k) - s * in(j, k);
  r(j, k) = r(k, j) = s * in(i, k) + c * in(j, k);
  const S ss = s * s, cs = c * s;
  const S difference = in(i, i) - in(j, j);
  const S shift = ss * difference + (cs + cs) * in(i, j);
  r(i, i) = in(i, i) - shift;
  r(j, j) = in(j, j) + shift;
  r(i, j) = r(j, i) = (c * c - ss) * in(i, j) + cs * difference;
  return out;
}

// A composite inertia moved by the pure translation p (its origin goes to −p in the new frame,
// the axes stay); equals symmetric_to_parent(inertia, {E, p}) to rounding, entry by entry
// without the terms that cancel: I_kk + m Σ_{l≠k} p_l² + Σ_{l≠k} 2p_l h_l on the diagonal,
// I_kl − m p_k p_l − (h_k p_l + p_k h_l) off it, h + m p. A translation (a, 0, d) by constants
// then takes 20 operations instead of 25.
template <class S>
SpatialInertia<S> symmetric_translated(const SpatialInertia<S>& inertia, const Vec3<S>& p) {
  const S& m = inertia.mass;
  const Vec3<S>& h = inertia.first_moment;
  const Mat3<S>& in = inertia.rotational;
  SpatialInertia<S> out = inertia;
  out.first_moment = h + p * m;
  const Vec3<S> twice_p_h(S(2.0) * p(0) * h(0), S(2.0) * p(1) * h(1), S(2.0) * p(2) * h(2));
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    out.rotational(k, k) =
        in(k, k) + m * (p(i) * p(i) + p(j) * p(j)) + (twice_p_h(i) + twice_p_h(j));
    out.rotational(i, j) = out.rotational(j, i) =
        in(i, j) - m * (p(i) * p(j)) - (h(i) * p(j) + p(i) * h(j));
  }
  return out;
}

// A composite inertia in body frame `joint`'s frame carried to the parent through `steps`,
// joint_pose_steps(joint, q) (the joint's motion, the fixed translation, the fixed rotation) or
// the one composed pose: each translation by symmetric_translated, each rotation about a
// coordinate axis by its double angle (turned_about_coordinate_axis), any other rotation by
// symmetric_to_parent.
template <class S>
SpatialInertia<S> symmetric_to_parent_by_steps(SpatialInertia<S> inertia,
                                               const JointModel<S>& joint,
                                               const std::vector<Transform<S>>& steps) {
  if (steps.size() != 3) {
    for (const Transform<S>& step : steps) inertia = symmetric_to_parent(inertia, step);
    return inertia;
  }
  // A rotation about e_k holds its angle's cos and sin at (i, i) and (j, i), exactly (the
  // joint's R_J = K0 + K1 cos + K2 sin has 0, 1 and 0 there and 0, 0 and 1 below).
  const auto rotated = [&inertia](const Transform<S>& step, int k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    return turned_about_coordinate_axis(inertia, k, step.rotation(i, i), step.rotation(j, i));
  };
  if (joint.prismatic) {
    inertia = symmetric_translated(inertia, steps[0].translation);
  } else if (joint.axis_coordinate >= 0) {
    inertia = rotated(steps[0], joint.axis_coordinate);
  } else {
    inertia = symmetric_to_parent(inertia, steps[0]);
  }
  inertia = symmetric_translated(inertia, steps[1].translation);
  return joint.origin_rotation_coordinate >= 0 ? rotated(steps[2], joint.origin_rotation_coordinate)
                                               : symmetric_to_parent(inertia, steps[2]);
}

// The composite inertia of bodies i..n−1 in body i's frame, for every i, and in `steps[i]` the
// pose of body i in body i−1 (joint_pose_steps with `by_steps`, else the composed pose alone)
// that crba_symmetric carries the forces through.
template <class S>
std::vector<SpatialInertia<S>> composite_inertias(const Model<S>& model,
                                                  const Eigen::Matrix<S, Eigen::Dynamic, 1>& q,
                                                  bool by_steps,
                                                  std::vector<std::vector<Transform<S>>>* steps) {
  const int n = model.dof();
  steps->assign(n, {});  // child to parent
  std::vector<SpatialInertia<S>> composite(n);
  for (int i = 0; i < n; ++i) {
    if (by_steps) {
      const auto three = joint_pose_steps(model.joints[i], q(i));
      (*steps)[i].assign(three.begin(), three.end());
    } else {
      (*steps)[i] = {joint_pose(model.joints[i], q(i))};
    }
    composite[i] = model.joints[i].inertia;
  }
  for (int i = n - 1; i > 0; --i) {
    const SpatialInertia<S> carried =
        symmetric_to_parent_by_steps(composite[i], model.joints[i], (*steps)[i]);
    composite[i - 1] = composite[i - 1] + carried;
  }
  return composite;
}

// M(q), as crba(model, q). With `by_steps`, composite inertias and forces are carried to the
// parent through joint_pose_steps one step at a time instead of through the composed pose.
template <class S>
Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> crba_symmetric(
    const Model<S>& model, const Eigen::Matrix<S, Eigen::Dynamic, 1>& q, bool by_steps = false) {
  const int n = model.dof();
  std::vector<std::vector<Transform<S>>> steps;
  const std::vector<SpatialInertia<S>> composite = composite_inertias(model, q, by_steps, &steps);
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
