// Implementation of coriolis_lean.hpp.
#pragma once

#include <vector>

#include "rdyn/algorithm/newton_euler.hpp"

namespace rdyn {

namespace detail {

// Ẏ = v ×* Y − Y (v ×) of an inertia Y = (m, h, I_o) moving with v = (ω, v_o), as an inertia
// of mass 0: first moment ḣ = m v_o + ω × h (the linear part of `momentum` = Y v) and
// İ_o = [ω]× I_o − I_o [ω]× − [v_o]×[h]× − [h]×[v_o]×, symmetric: with P = [ω]× I_o (so
// −I_o [ω]× = Pᵀ) and [v_o]×[h]× = h v_oᵀ − (v_o · h) E, one triangle is formed and mirrored.
template <class S>
SpatialInertia<S> inertia_rate(const SpatialInertia<S>& inertia, const Motion<S>& velocity,
                               const Force<S>& momentum) {
  const Mat3<S> p = skew(velocity.angular) * inertia.rotational;
  const Vec3<S>& h = inertia.first_moment;
  const Vec3<S>& w = velocity.linear;
  const S twice_wh = S(2.0) * w.dot(h);
  SpatialInertia<S> rate;  // mass 0
  rate.first_moment = momentum.linear;
  for (int row = 0; row < 3; ++row) {
    for (int col = row; col < 3; ++col) {
      S entry = p(row, col) + p(col, row) - (h(row) * w(col) + w(row) * h(col));
      if (row == col) entry = entry + twice_wh;
      rate.rotational(row, col) = entry;
      rate.rotational(col, row) = entry;
    }
  }
  return rate;
}

// f_m, a_m and b_m of coriolis_lean.hpp from the sums over bodies m..n−1 (all in one frame).
template <class S>
struct CoriolisForces {
  Force<S> f, a, b;
};

template <class S>
CoriolisForces<S> coriolis_forces(const SpatialInertia<S>& composite,
                                  const SpatialInertia<S>& composite_rate,
                                  const Force<S>& composite_momentum, const Motion<S>& axis,
                                  const Motion<S>& axis_rate) {
  const Force<S> rate_term = composite_rate * axis;             // Ẏc S
  const Force<S> cross_term = cross(axis, composite_momentum);  // S ×* hc
  const Force<S> inertia_term = composite * axis_rate;          // Ic Ṡ
  CoriolisForces<S> out;
  out.f.angular = inertia_term.angular + (rate_term.angular + cross_term.angular) * S(0.5);
  out.f.linear = inertia_term.linear + (rate_term.linear + cross_term.linear) * S(0.5);
  out.a = composite * axis;
  out.b.angular = (rate_term.angular - cross_term.angular) * S(0.5);
  out.b.linear = (rate_term.linear - cross_term.linear) * S(0.5);
  return out;
}

// Row m and column m of C from the forces of joint m and the axes and axis rates of joints
// 0..m, all in the common frame (body 0's).
template <class S>
void fill_coriolis_cross(int m, const CoriolisForces<S>& forces, const std::vector<Motion<S>>& axis,
                         const std::vector<Motion<S>>& axis_rate,
                         Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>& coriolis) {
  for (int j = 0; j <= m; ++j) coriolis(j, m) = dot(axis[j], forces.f);
  for (int k = 0; k < m; ++k) {
    coriolis(m, k) = dot(axis_rate[k], forces.a) + dot(axis[k], forces.b);
  }
}

}  // namespace detail

template <class S>
Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> coriolis_matrix_local_composites(
    const Model<S>& model, const Eigen::Matrix<S, Eigen::Dynamic, 1>& q,
    const Eigen::Matrix<S, Eigen::Dynamic, 1>& qd) {
  const int n = model.dof();
  std::vector<Transform<S>> pose(n);             // body i in body i−1
  std::vector<Transform<S>> common_pose(n);      // body i in body 0's frame
  std::vector<Motion<S>> velocity(n);            // v_i in body i's frame
  std::vector<Motion<S>> axis(n), axis_rate(n);  // S_i and Ṡ_i in body 0's frame
  std::vector<SpatialInertia<S>> rate(n);        // Ẏ_i in body i's frame
  std::vector<Force<S>> momentum(n);             // h_i in body i's frame
  Motion<S> v;
  Transform<S> common;  // body i in body 0's frame
  for (int i = 0; i < n; ++i) {
    const JointModel<S>& joint = model.joints[i];
    pose[i] = joint_pose(joint, q(i));
    if (i > 0) common = common.compose(pose[i]);  // body 0 is the common frame: no q_0
    common_pose[i] = common;
    const Motion<S> s = joint_axis_motion(joint);
    v = pose[i].motion_to_child(v) + s * qd(i);
    velocity[i] = v;
    axis[i] = common.motion_to_parent(s);
    axis_rate[i] = common.motion_to_parent(cross(v, s));
    momentum[i] = joint.inertia * v;
    rate[i] = detail::inertia_rate(joint.inertia, v, momentum[i]);
  }

  // Backward pass, m = n−1..0, the sums over bodies m..n−1 in body m's frame.
  Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> coriolis(n, n);
  SpatialInertia<S> composite, composite_rate;
  Force<S> composite_momentum;
  for (int m = n - 1; m >= 0; --m) {
    const JointModel<S>& joint = model.joints[m];
    if (m + 1 < n) {
      composite = joint.inertia + symmetric_to_parent(composite, pose[m + 1]);
      composite_rate = rate[m] + symmetric_to_parent(composite_rate, pose[m + 1]);
      composite_momentum = momentum[m] + pose[m + 1].force_to_parent(composite_momentum);
    } else {
      composite = joint.inertia;
      composite_rate = rate[m];
      composite_momentum = momentum[m];
    }
    const Motion<S> s = joint_axis_motion(joint);
    detail::CoriolisForces<S> forces = detail::coriolis_forces(
        composite, composite_rate, composite_momentum, s, cross(velocity[m], s));
    forces.f = common_pose[m].force_to_parent(forces.f);
    forces.a = common_pose[m].force_to_parent(forces.a);
    forces.b = common_pose[m].force_to_parent(forces.b);
    detail::fill_coriolis_cross(m, forces, axis, axis_rate, coriolis);
  }
  return coriolis;
}

template <class S>
Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> coriolis_matrix_common_frame(
    const Model<S>& model, const Eigen::Matrix<S, Eigen::Dynamic, 1>& q,
    const Eigen::Matrix<S, Eigen::Dynamic, 1>& qd) {
  const int n = model.dof();
  std::vector<Motion<S>> axis(n), axis_rate(n);  // S_i and Ṡ_i
  std::vector<SpatialInertia<S>> inertia(n), rate(n);
  std::vector<Force<S>> momentum(n);
  Transform<S> common;  // body i in body 0's frame
  Motion<S> v;          // v_i in body 0's frame
  for (int i = 0; i < n; ++i) {
    const JointModel<S>& joint = model.joints[i];
    if (i > 0) {  // no q_0: coriolis_lean.hpp
      // Composed one step at a time: in joint-aligned frames Rx(α), (a, 0, d) and Rz(q + θ₀)
      // each touch two columns or add one vector, fewer operations than the composed pose.
      const std::array<Transform<S>, 3> steps = joint_pose_steps(joint, q(i));
      common = common.compose(steps[2]).compose(steps[1]).compose(steps[0]);
    }
    axis[i] = common.motion_to_parent(joint_axis_motion(joint));
    v = v + axis[i] * qd(i);
    axis_rate[i] = cross(v, axis[i]);
    inertia[i] = symmetric_to_parent(joint.inertia, common);
    momentum[i] = inertia[i] * v;
    rate[i] = detail::inertia_rate(inertia[i], v, momentum[i]);
  }

  // Backward pass, m = n−1..0: the sums over bodies m..n−1 are plain sums.
  Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> coriolis(n, n);
  SpatialInertia<S> composite, composite_rate;
  Force<S> composite_momentum;
  for (int m = n - 1; m >= 0; --m) {
    if (m + 1 < n) {
      composite = composite + inertia[m];
      composite_rate = composite_rate + rate[m];
      composite_momentum += momentum[m];
    } else {
      composite = inertia[m];
      composite_rate = rate[m];
      composite_momentum = momentum[m];
    }
    detail::fill_coriolis_cross(m,
                                detail::coriolis_forces(composite, composite_rate,
                                                        composite_momentum, axis[m], axis_rate[m]),
                                axis, axis_rate, coriolis);
  }
  return coriolis;
}

}  // namespace rdyn
