#include "rdyn/model.hpp"

#include <cmath>
#include <numbers>
#include <utility>

namespace rdyn {

void set_shape_facts(JointModel<double>& joint) {
  joint.axis_coordinate = -1;
  joint.origin_rotation_coordinate = -1;
  for (int k = 0; k < 3; ++k) {
    if (joint.axis == Eigen::Vector3d::Unit(k)) joint.axis_coordinate = k;
    // A rotation about e_k: row and column k are e_k, and the other 2×2 block is
    // [[c, −s], [s, c]] (rows and columns in cyclic order after k), neither c nor s zero.
    const Eigen::Matrix3d& r = joint.origin.rotation;
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    const bool about_k =
        r.row(k) == Eigen::RowVector3d::Unit(k) && r.col(k) == Eigen::Vector3d::Unit(k);
    if (about_k && r(i, i) == r(j, j) && r(i, j) == -r(j, i) && r(i, i) != 0.0 && r(j, i) != 0.0)
      joint.origin_rotation_coordinate = k;
  }
}

Model<double> make_model(const Chain& chain, const Eigen::Vector3d& gravity) {
  Model<double> model;
  model.gravity = gravity;
  model.joints.reserve(chain.joints.size());
  for (std::size_t i = 0; i < chain.joints.size(); ++i) {
    const Joint& joint = chain.joints[i];
    const Inertia& body = chain.bodies[i];
    JointModel<double> jm;
    jm.prismatic = joint.type == JointType::kPrismatic;
    jm.axis = joint.axis;
    jm.origin = {joint.origin.rotation, joint.origin.translation};
    jm.origin_translation_local = joint.origin.rotation.transpose() * joint.origin.translation;
    if (jm.prismatic) {
      jm.k0 = Eigen::Matrix3d::Identity();
      jm.k1.setZero();
      jm.k2.setZero();
    } else {
      jm.k0 = joint.axis * joint.axis.transpose();
      jm.k1 = Eigen::Matrix3d::Identity() - jm.k0;
      jm.k2 = skew<double>(joint.axis);
    }
    jm.inertia = SpatialInertia<double>::from_com(body.mass, body.com, body.inertia_com);
    jm.damping = joint.damping;
    jm.coulomb = joint.friction;
    set_shape_facts(jm);
    model.joints.push_back(jm);
  }
  return model;
}

}  // namespace rdyn

namespace rdyn {
namespace {

constexpr double kSnap = 1e-12;  // the front end's snapping tolerance: direction cosines, and m

double snapped(double value) {
  for (const double exact : {0.0, 1.0, -1.0}) {
    if (std::abs(value - exact) <= kSnap) return exact;
  }
  return value;
}

Transform<double> inverse(const Transform<double>& pose) {
  const Eigen::Matrix3d rt = pose.rotation.transpose();
  return {rt, -(rt * pose.translation)};
}

// The unit vector orthogonal to `axis` closest to the basis vector least aligned with it (the
// first of equals), so that an axis that already is z keeps x.
Eigen::Vector3d some_normal(const Eigen::Vector3d& axis) {
  int least = 0;
  for (int k = 1; k < 3; ++k) {
    if (std::abs(axis(k)) < std::abs(axis(least))) least = k;
  }
  const Eigen::Vector3d basis = Eigen::Vector3d::Unit(least);
  return (basis - basis.dot(axis) * axis).normalized();
}

// Pose, in body i's URDF frame, of its joint-aligned frame: z on joint i's axis (through the
// origin), origin at the foot of the common normal to the next joint's axis (given in the same
// frame as a point and a unit direction), x along that normal.
Transform<double> aligned_frame(const Eigen::Vector3d& axis, const Eigen::Vector3d* next_point,
                                const Eigen::Vector3d* next_axis) {
  Eigen::Vector3d foot = Eigen::Vector3d::Zero();
  Eigen::Vector3d x = some_normal(axis);
  if (next_point != nullptr) {
    const Eigen::Vector3d& p = *next_point;
    const Eigen::Vector3d normal = axis.cross(*next_axis);
    const double normal_squared = normal.squaredNorm();
    Eigen::Vector3d span;  // from the foot on this axis to the closest point of the next
    if (normal_squared > kSnap * kSnap) {
      // Closest points of the lines t·axis and p + s·next_axis.
      const double t = p.cross(*next_axis).dot(normal) / normal_squared;
      const double s = p.cross(axis).dot(normal) / normal_squared;
      foot = t * axis;
      span = p + s * *next_axis - foot;
      if (span.norm() <= kSnap) span = normal;  // the axes intersect
    } else {
      span = p - p.dot(axis) * axis;  // parallel axes: the normal through the origin
    }
    if (span.norm() > kSnap) x = span.normalized();
  }
  Transform<double> frame;
  frame.rotation.col(0) = x;
  frame.rotation.col(1) = axis.cross(x);
  frame.rotation.col(2) = axis;
  frame.translation = foot;
  return frame;
}

Eigen::Matrix3d rotation_x(double cos_alpha, double sin_alpha) {
  Eigen::Matrix3d r;
  r << 1.0, 0.0, 0.0, 0.0, cos_alpha, -sin_alpha, 0.0, sin_alpha, cos_alpha;
  return r;
}

Eigen::Matrix3d rotation_z(double cos_theta, double sin_theta) {
  Eigen::Matrix3d r;
  r << cos_theta, -sin_theta, 0.0, sin_theta, cos_theta, 0.0, 0.0, 0.0, 1.0;
  return r;
}

// (cos, sin) of an angle with either snapped to 0 or ±1 and the other then exact.
std::pair<double, double> snapped_cos_sin(double angle) {
  double c = snapped(std::cos(angle)), s = snapped(std::sin(angle));
  if (c == 0.0) s = s > 0.0 ? 1.0 : -1.0;
  if (s == 0.0) c = c > 0.0 ? 1.0 : -1.0;
  if (std::abs(c) == 1.0) s = 0.0;
  if (std::abs(s) == 1.0) c = 0.0;
  return {c, s};
}

// The angle of snapped_cos_sin's (cos, sin): exactly 0, ±π/2 or π where it snapped them, else
// `angle`.
double snapped_angle(double angle, double cos_angle, double sin_angle) {
  if (sin_angle == 0.0) return cos_angle > 0.0 ? 0.0 : std::numbers::pi;
  if (cos_angle == 0.0) return sin_angle > 0.0 ? std::numbers::pi / 2 : -std::numbers::pi / 2;
  return angle;
}

}  // namespace

Model<double> align_joint_frames(const Model<double>& model) {
  const int n = model.dof();
  // frames[i]: body i's aligned frame in its URDF frame.
  std::vector<Transform<double>> frames(n);
  for (int i = 0; i < n; ++i) {
    const JointModel<double>& joint = model.joints[i];
    if (i + 1 < n) {
      const JointModel<double>& next = model.joints[i + 1];
      const Eigen::Vector3d next_point = next.origin.translation;
      const Eigen::Vector3d next_axis = next.origin.rotation * next.axis;
      frames[i] = aligned_frame(joint.axis, &next_point, &next_axis);
    } else {
      frames[i] = aligned_frame(joint.axis, nullptr, nullptr);
    }
  }

  Model<double> out;
  out.gravity = model.gravity;
  out.joints.reserve(model.joints.size());
  for (int i = 0; i < n; ++i) {
    const JointModel<double>& joint = model.joints[i];
    JointModel<double> aligned = joint;
    aligned.axis = Eigen::Vector3d::UnitZ();
    if (joint.prismatic) {
      aligned.k0 = Eigen::Matrix3d::Identity();
      aligned.k1.setZero();
      aligned.k2.setZero();
    } else {
      aligned.k0 = aligned.axis * aligned.axis.transpose();
      aligned.k1 = Eigen::Matrix3d::Identity() - aligned.k0;
      aligned.k2 = skew<double>(aligned.axis);
    }
    // The joint moves its body about (along) the axis through the aligned origin, so
    // origin ∘ R_J(q) ∘ frame = origin ∘ frame ∘ Rz(q): the fixed part is `fixed`.
    const Transform<double> parent = i > 0 ? frames[i - 1] : Transform<double>{};
    const Transform<double> fixed = inverse(parent).compose(joint.origin).compose(frames[i]);
    // Between two aligned frames, fixed = Rx(α) Tx(a) Rz(θ₀) Tz(d) = [Rx(α), Rx(α)(a, 0, d)]
    // ∘ Rz(θ₀): θ₀ from the first row, α from the last column.
    const double theta = std::atan2(-fixed.rotation(0, 1), fixed.rotation(0, 0));
    const double alpha = std::atan2(-fixed.rotation(1, 2), fixed.rotation(2, 2));
    const auto [cos_theta, sin_theta] = snapped_cos_sin(theta);
    const auto [cos_alpha, sin_alpha] = snapped_cos_sin(alpha);
    const Eigen::Matrix3d twist = rotation_x(cos_alpha, sin_alpha);
    const Eigen::Vector3d local = twist.transpose() * fixed.translation;  // (a, ~0, d)
    const bool is_dh =
        i > 0 && (twist * rotation_z(cos_theta, sin_theta) - fixed.rotation).norm() <= kSnap &&
        std::abs(local.y()) <= kSnap;
    if (is_dh) {
      const double a = std::abs(local.x()) <= kSnap ? 0.0 : local.x();
      const double d = std::abs(local.z()) <= kSnap ? 0.0 : local.z();
      aligned.origin.translation = twist * Eigen::Vector3d(a, 0.0, d);
      aligned.origin_translation_local = Eigen::Vector3d(a, 0.0, d);
      if (joint.prismatic) {  // no angle to absorb θ₀: it stays in the fixed rotation
        aligned.origin.rotation = twist * rotation_z(cos_theta, sin_theta);
        aligned.origin_translation_local =
            rotation_z(cos_theta, sin_theta).transpose() * aligned.origin_translation_local;
      } else {
        aligned.origin.rotation = twist;
        aligned.offset = snapped_angle(theta, cos_theta, sin_theta);
      }
    } else {
      // Joint 0, whose parent is the root frame (or a pose the form above does not fit within
      // the tolerance, which the construction of the frames rules out): the full fixed pose.
      aligned.origin = fixed;
      aligned.origin.rotation = fixed.rotation.unaryExpr(&snapped);
      aligned.origin.translation =
          fixed.translation.unaryExpr([](double v) { return std::abs(v) <= kSnap ? 0.0 : v; });
      aligned.origin_translation_local =
          aligned.origin.rotation.transpose() * aligned.origin.translation;
    }
    // The body's inertia, from its URDF frame into the aligned one.
    aligned.inertia = joint.inertia.to_parent(inverse(frames[i]));
    set_shape_facts(aligned);
    out.joints.push_back(aligned);
  }
  return out;
}

}  // namespace rdyn
