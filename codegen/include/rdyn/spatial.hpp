// Spatial vector algebra (Featherstone, "Rigid Body Dynamics Algorithms", 2008, ch. 2), templated
// on the scalar so the same code runs on double, ceres::Jet and the symbolic rdyn::sym::Expr.
//
// Motion vectors (velocity, acceleration) and force vectors are stored as an angular and a
// linear 3-vector, both expressed in one frame and referred to that frame's origin. Transforms
// are kept as (R, p) pairs and applied with the cheap 3×3 formulas rather than as 6×6 matrices.
// Rigid-body inertia is kept as (m, h = m·c, I_o): mass, first moment and rotational inertia about
// the frame origin; this form adds without division and transforms without knowing the COM.
//
// Nothing here branches on a scalar value, so symbolic scalars build straight-line graphs.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rdyn {

template <class S>
using Vec3 = Eigen::Matrix<S, 3, 1>;
template <class S>
using Mat3 = Eigen::Matrix<S, 3, 3>;

// Skew-symmetric matrix [v]× with [v]× x = v × x.
template <class S>
Mat3<S> skew(const Vec3<S>& v) {
  Mat3<S> m;
  m << S(0.0), -v.z(), v.y(), v.z(), S(0.0), -v.x(), -v.y(), v.x(), S(0.0);
  return m;
}

// Spatial motion vector (ω, v): angular velocity and velocity of the point at the frame origin.
template <class S>
struct Motion {
  Vec3<S> angular = Vec3<S>::Zero();
  Vec3<S> linear = Vec3<S>::Zero();

  Motion operator+(const Motion& o) const { return {angular + o.angular, linear + o.linear}; }
  Motion operator*(const S& k) const { return {angular * k, linear * k}; }
};

// Spatial force vector (n, f): moment about the frame origin and force.
template <class S>
struct Force {
  Vec3<S> angular = Vec3<S>::Zero();
  Vec3<S> linear = Vec3<S>::Zero();

  Force operator+(const Force& o) const { return {angular + o.angular, linear + o.linear}; }
  Force& operator+=(const Force& o) {
    angular += o.angular;
    linear += o.linear;
    return *this;
  }
};

// Scalar product of a motion and a force (power): m · f.
template <class S>
S dot(const Motion<S>& m, const Force<S>& f) {
  return m.angular.dot(f.angular) + m.linear.dot(f.linear);
}

// Motion cross product m × u (Featherstone eq. 2.31), the derivative of u moving with velocity m.
template <class S>
Motion<S> cross(const Motion<S>& m, const Motion<S>& u) {
  return {m.angular.cross(u.angular), m.angular.cross(u.linear) + m.linear.cross(u.angular)};
}

// Force cross product m ×* f (Featherstone eq. 2.32).
template <class S>
Force<S> cross(const Motion<S>& m, const Force<S>& f) {
  return {m.angular.cross(f.angular) + m.linear.cross(f.linear), m.angular.cross(f.linear)};
}

// Pose of a child frame B in a parent frame A: x_A = R x_B + p.
template <class S>
struct Transform {
  Mat3<S> rotation = Mat3<S>::Identity();
  Vec3<S> translation = Vec3<S>::Zero();

  // Parent-frame motion expressed in the child frame: ω_B = Rᵀω_A, v_B = Rᵀ(v_A + ω_A × p).
  Motion<S> motion_to_child(const Motion<S>& m) const {
    return {rotation.transpose() * m.angular,
            rotation.transpose() * (m.linear + m.angular.cross(translation))};
  }
  // Child-frame motion expressed in the parent frame (inverse of motion_to_child).
  Motion<S> motion_to_parent(const Motion<S>& m) const {
    const Vec3<S> angular = rotation * m.angular;
    return {angular, rotation * m.linear + translation.cross(angular)};
  }
  // Child-frame force expressed in the parent frame: f_A = R f_B, n_A = R n_B + p × f_A.
  Force<S> force_to_parent(const Force<S>& f) const {
    const Vec3<S> linear = rotation * f.linear;
    return {rotation * f.angular + translation.cross(linear), linear};
  }
  // this ∘ child: pose of a grandchild frame C in A, given the pose of C in B.
  Transform compose(const Transform& child) const {
    return {rotation * child.rotation, rotation * child.translation + translation};
  }
};

// Rigid-body (or composite) inertia about a frame's origin, in that frame's axes.
template <class S>
struct SpatialInertia {
  S mass = S(0.0);                         // kg
  Vec3<S> first_moment = Vec3<S>::Zero();  // h = m·c, kg·m
  Mat3<S> rotational = Mat3<S>::Zero();    // I_o = I_c − m[c]×², kg·m²

  // From mass, COM and inertia about the COM (all in this frame).
  static SpatialInertia from_com(const S& mass, const Vec3<S>& com, const Mat3<S>& inertia_com) {
    const Mat3<S> c = skew(com);
    return {mass, com * mass, inertia_com - (c * c) * mass};
  }

  // Momentum I·v of a body moving with v: linear m·v + ω × h, angular I_o ω + h × v.
  Force<S> operator*(const Motion<S>& v) const {
    return {rotational * v.angular + first_moment.cross(v.linear),
            v.linear * mass + v.angular.cross(first_moment)};
  }

  SpatialInertia operator+(const SpatialInertia& o) const {
    return {mass + o.mass, first_moment + o.first_moment, rotational + o.rotational};
  }

  // This inertia, given in the child frame of `pose`, expressed in the parent frame:
  // h_A = R h_B + m p, I_A = R I_B Rᵀ − m[p]×² − [p]×[h']× − [h']×[p]× with h' = R h_B.
  SpatialInertia to_parent(const Transform<S>& pose) const {
    const Vec3<S> h_rotated = pose.rotation * first_moment;
    const Mat3<S> p = skew(pose.translation);
    const Mat3<S> h = skew(h_rotated);
    const Mat3<S> shift = (p * p) * mass + p * h + h * p;
    return {mass, h_rotated + pose.translation * mass,
            pose.rotation * rotational * pose.rotation.transpose() - shift};
  }
};

}  // namespace rdyn
