// The dynamics model the algorithms run on: a Chain's numbers, cast to a scalar type S.
//
//   const rdyn::Model<double> model = rdyn::make_model(chain);            // gravity −9.81 z
//   const rdyn::Model<ceres::Jet<double, 5>> jets = model.cast<ceres::Jet<double, 5>>();
//
// Per joint it keeps what the recursive algorithms need in the cheapest form: the fixed pose of
// the joint frame in the previous body, the coefficient matrices of the joint rotation
// R_J(q) = K0 + K1 cos q + K2 sin q (Rodrigues: K0 = aaᵀ, K1 = E − aaᵀ, K2 = [a]×), and the body's
// spatial inertia. Exact zeros in these constants stay exact, so a symbolic scalar drops them.
#pragma once

#include <cmath>
#include <vector>

#include "rdyn/chain.hpp"
#include "rdyn/spatial.hpp"

namespace rdyn {

inline constexpr double kStandardGravity = 9.81;  // m/s², the project's default |g|

template <class S>
struct JointModel {
  bool prismatic = false;
  Vec3<S> axis = Vec3<S>::UnitZ();  // unit, in the joint (= body) frame
  Transform<S> origin;              // joint frame in the previous body's frame
  Mat3<S> k0, k1, k2;               // R_J(q) = k0 + k1 cos q + k2 sin q (identity if prismatic)
  SpatialInertia<S> inertia;        // body moved by this joint, in its own frame
  S damping = S(0.0);               // N·m·s/rad
  S coulomb = S(0.0);               // N·m
};

template <class S>
struct Model {
  std::vector<JointModel<S>> joints;                                // root to tip
  Vec3<S> gravity = Vec3<S>(S(0.0), S(0.0), S(-kStandardGravity));  // in the root frame, m/s²

  int dof() const { return static_cast<int>(joints.size()); }

  template <class T>
  Model<T> cast() const {
    Model<T> out;
    out.gravity = gravity.template cast<T>();
    out.joints.reserve(joints.size());
    for (const JointModel<S>& j : joints) {
      JointModel<T> t;
      t.prismatic = j.prismatic;
      t.axis = j.axis.template cast<T>();
      t.origin = {j.origin.rotation.template cast<T>(), j.origin.translation.template cast<T>()};
      t.k0 = j.k0.template cast<T>();
      t.k1 = j.k1.template cast<T>();
      t.k2 = j.k2.template cast<T>();
      t.inertia = {T(j.inertia.mass), j.inertia.first_moment.template cast<T>(),
                   j.inertia.rotational.template cast<T>()};
      t.damping = T(j.damping);
      t.coulomb = T(j.coulomb);
      out.joints.push_back(t);
    }
    return out;
  }
};

// Pose of body i in body i−1 at joint position q (rad or m).
template <class S>
Transform<S> joint_pose(const JointModel<S>& joint, const S& q) {
  using std::cos;
  using std::sin;
  if (joint.prismatic) {
    return {joint.origin.rotation,
            joint.origin.translation + joint.origin.rotation * (joint.axis * q)};
  }
  const Mat3<S> rotation_joint = joint.k0 + joint.k1 * cos(q) + joint.k2 * sin(q);
  return {joint.origin.rotation * rotation_joint, joint.origin.translation};
}

// Motion subspace of the joint in its body frame: (a, 0) revolute, (0, a) prismatic.
template <class S>
Motion<S> joint_axis_motion(const JointModel<S>& joint) {
  Motion<S> s;
  (joint.prismatic ? s.linear : s.angular) = joint.axis;
  return s;
}

// Builds the double model of `chain`; `gravity` is the gravitational acceleration in the root
// frame (m/s²).
Model<double> make_model(const Chain& chain,
                         const Eigen::Vector3d& gravity = {0.0, 0.0, -kStandardGravity});

}  // namespace rdyn
