// The dynamics model the algorithms run on: a Chain's numbers, cast to a scalar type S.
//
//   const rdyn::Model<double> model = rdyn::make_model(chain);            // gravity −9.81 z
//   const rdyn::Model<ceres::Jet<double, 5>> jets = model.cast<ceres::Jet<double, 5>>();
//
// Per joint it keeps what the recursive algorithms need in the cheapest form: the fixed pose of
// the joint frame in the previous body, the coefficient matrices of the joint rotation
// R_J(q) = K0 + K1 cos q + K2 sin q (Rodrigues: K0 = aaᵀ, K1 = E − aaᵀ, K2 = [a]×), and the body's
// spatial inertia. Exact zeros in these constants stay exact, so a symbolic scalar drops them.
//
// The body frames are the URDF's (make_model) or joint-aligned ones (align_joint_frames): the
// same dynamics in frames where every joint turns about z, which makes the transforms sparse
// on chains whose URDF frames are rotated arbitrarily.
#pragma once

#include <array>
#include <cmath>
#include <numbers>
#include <utility>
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
  // origin.translation in the axes of the joint frame, origin.rotationᵀ · origin.translation:
  // the translation of joint_pose_steps. (a, 0, d) in joint-aligned frames, exactly.
  Vec3<S> origin_translation_local = Vec3<S>::Zero();
  Mat3<S> k0, k1, k2;  // R_J(q) = k0 + k1 cos q + k2 sin q (identity if prismatic)
  // A revolute joint turns its body by q + θ₀: θ₀ in rad, 0 in URDF frames; in joint-aligned
  // frames the angle between the two common normals at q = 0, exactly 0, ±π/2 or π when within
  // 1e-12 rad of them. A number of the model's shape, not of the scalar.
  double offset = 0.0;
  // Shape facts (numbers of the model's shape, not of the scalar), for the formulations that
  // carry an inertia through a rotation about a coordinate axis by its double angle
  // (newton_euler.hpp): k if `axis` is exactly +e_k (a revolute joint then turns about it),
  // else −1; k if origin.rotation is exactly a rotation about e_k by an angle that is not a
  // multiple of π/2, else −1 (a quarter turn only permutes and negates, which folds away).
  int axis_coordinate = -1;
  int origin_rotation_coordinate = -1;
  SpatialInertia<S> inertia;  // body moved by this joint, in its own frame
  S damping = S(0.0);         // N·m·s/rad
  S coulomb = S(0.0);         // N·m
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
      t.origin_translation_local = j.origin_translation_local.template cast<T>();
      t.k0 = j.k0.template cast<T>();
      t.k1 = j.k1.template cast<T>();
      t.k2 = j.k2.template cast<T>();
      t.offset = j.offset;
      t.axis_coordinate = j.axis_coordinate;
      t.origin_rotation_coordinate = j.origin_rotation_coordinate;
      t.inertia = {T(j.inertia.mass), j.inertia.first_moment.template cast<T>(),
                   j.inertia.rotational.template cast<T>()};
      t.damping = T(j.damping);
      t.coulomb = T(j.coulomb);
      out.joints.push_back(t);
    }
    return out;
  }
};

// cos and sin of q + θ₀ (rad). A quarter turn swaps and negates cos q and sin q, exactly; any
// other θ₀ goes into the angle: one addition before the sin and cos, where turning (cos q,
// sin q) by θ₀ afterwards would take six operations (and on a symbolic scalar the sum stays
// the argument of the one vectorised sin_cos call of the generated code).
template <class S>
std::pair<S, S> offset_cos_sin(const S& q, double offset) {
  using std::cos;
  using std::sin;
  constexpr double kHalfPi = std::numbers::pi / 2;
  if (offset == 0.0) return {cos(q), sin(q)};
  if (offset == kHalfPi) return {-sin(q), cos(q)};
  if (offset == -kHalfPi) return {sin(q), -cos(q)};
  if (offset == std::numbers::pi) return {-cos(q), -sin(q)};
  const S angle = q + S(offset);
  return {cos(angle), sin(angle)};
}

// Rotation R_J of a revolute joint at angle q (rad), about its axis.
template <class S>
Mat3<S> joint_rotation(const JointModel<S>& joint, const S& q) {
  const auto [cos_angle, sin_angle] = offset_cos_sin(q, joint.offset);
  return joint.k0 + joint.k1 * cos_angle + joint.k2 * sin_angle;
}

// Pose of body i in body i−1 at joint position q (rad or m).
template <class S>
Transform<S> joint_pose(const JointModel<S>& joint, const S& q) {
  if (joint.prismatic) {
    return {joint.origin.rotation,
            joint.origin.translation + joint.origin.rotation * (joint.axis * q)};
  }
  return {joint.origin.rotation * joint_rotation(joint, q), joint.origin.translation};
}

// The pose of joint_pose as three steps, child to parent: the joint's own motion (R_J(q)
// about the axis through the joint frame's origin, or the slide along it), the fixed
// translation in the joint frame's axes, then the fixed rotation; steps[2] ∘ steps[1] ∘
// steps[0] = joint_pose. Carrying an inertia or a force through them one by one takes fewer
// operations than through the composed pose when the rotations are sparse (joint-aligned
// frames: Rz(q + θ₀), (a, 0, d), Rx(α)); the identity parts fold away on a symbolic scalar.
template <class S>
std::array<Transform<S>, 3> joint_pose_steps(const JointModel<S>& joint, const S& q) {
  Transform<S> motion, translation, rotation;
  if (joint.prismatic) {
    motion.translation = joint.axis * q;
  } else {
    motion.rotation = joint_rotation(joint, q);
  }
  translation.translation = joint.origin_translation_local;
  rotation.rotation = joint.origin.rotation;
  return {motion, translation, rotation};
}

// Motion subspace of the joint in its body frame: (a, 0) revolute, (0, a) prismatic.
template <class S>
Motion<S> joint_axis_motion(const JointModel<S>& joint) {
  Motion<S> s;
  (joint.prismatic ? s.linear : s.angular) = joint.axis;
  return s;
}

// Sets joint.axis_coordinate and joint.origin_rotation_coordinate from its axis and fixed
// rotation (make_model and align_joint_frames call it).
void set_shape_facts(JointModel<double>& joint);

// Builds the double model of `chain`; `gravity` is the gravitational acceleration in the root
// frame (m/s²).
Model<double> make_model(const Chain& chain,
                         const Eigen::Vector3d& gravity = {0.0, 0.0, -kStandardGravity});

// The same chain in joint-aligned body frames, the modified Denavit–Hartenberg ones (Craig
// 1986; Khalil & Dombre 2002, §3.2): body i's frame has its z axis on joint i's axis, its
// origin at the foot of the common normal to joint i+1's axis and its x axis along that
// normal. The pose of body i in body i−1 is then Rx(α)·(a, −d sin α, d cos α) followed by the
// joint's Rz(q + θ₀): a rotation with exact zeros and ones instead of a dense one. Joint 0
// keeps its full fixed pose in the root frame (gravity stays there), and the last body keeps
// the direction of its URDF x axis as far as it can (none follows it).
//
// M(q), C(q, q̇), G(q) and every joint-space quantity are unchanged, up to rounding; body
// poses (kinematics.hpp) are those of the aligned frames. α, θ₀ and the rotation entries
// within 1e-12 of 0 or ±1 are snapped to exact values, and lengths within 1e-12 m of 0 to 0,
// as the front end snaps the URDF's rotations.
Model<double> align_joint_frames(const Model<double>& model);

}  // namespace rdyn
