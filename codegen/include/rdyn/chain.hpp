// A serial kinematic chain with its inertial parameters, as loaded from a URDF.
//
// `Chain` is the value type every dynamics algorithm and the code generator start from. It is
// plain double data, independent of urdfdom, so tests can also build chains by hand.
//
// Conventions (those of URDF):
// - Joint i connects moving body i-1 (body -1 is the fixed root) to moving body i.
// - `Joint::origin` is the pose of joint i's frame in the frame of body i-1: a point x given in
//   joint i's frame is at `origin.rotation * x + origin.translation` in body i-1's frame. Fixed
//   joints between two movable joints are folded into this pose.
// - Body i's frame is joint i's frame moved by the joint: rotated by q about `axis`
//   (revolute/continuous) or translated by q along `axis` (prismatic).
// - Inertial parameters of body i are in body i's frame: COM position and the inertia tensor
//   about the COM (kg·m²), with every link attached to body i through fixed joints lumped in.
// Units: m, kg, rad, N·m (N for prismatic joints), s.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace rdyn {

enum class JointType { kRevolute, kContinuous, kPrismatic };

// Rigid transform: rotation and translation of a child frame in its parent frame.
struct Pose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
};

// Mass, centre of mass and rotational inertia about the centre of mass, in the body frame.
struct Inertia {
  double mass = 0.0;                                      // kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();          // m
  Eigen::Matrix3d inertia_com = Eigen::Matrix3d::Zero();  // kg·m², about the COM
};

struct JointLimits {
  bool has_position_limits = false;  // false for continuous joints
  double lower = 0.0;                // rad or m
  double upper = 0.0;                // rad or m
  double velocity = 0.0;             // rad/s or m/s (0 = not given)
  double effort = 0.0;               // N·m or N (0 = not given)
};

struct Joint {
  std::string name;         // as in the URDF; never becomes code
  std::string parent_link;  // URDF link the joint hangs on (may be lumped into a moving body)
  std::string child_link;   // URDF link it moves
  JointType type = JointType::kRevolute;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit vector, in the joint frame
  Pose origin;                                      // joint frame in the previous body's frame
  JointLimits limits;
  double damping = 0.0;   // viscous friction coefficient, N·m·s/rad (N·s/m)
  double friction = 0.0;  // Coulomb friction, N·m (N)
};

struct Chain {
  std::string source;           // the file (or name) it was loaded from, for messages
  std::string root_link;        // fixed root link
  std::string tip_link;         // last link of the chain
  std::vector<Joint> joints;    // movable joints, root to tip
  std::vector<Inertia> bodies;  // bodies[i] is moved by joints[i]; fixed children lumped in
  Pose tip_pose;  // pose of tip_link in the last body's frame (fixed joints after the last joint)
  std::vector<std::string> notes;     // non-fatal remarks made while loading (e.g. axis normalised,
                                      // a joint locked)
  std::vector<std::string> warnings;  // input accepted that is probably wrong (a massless link
                                      // with a tensor, urdfdom's warnings); for the user to see

  int dof() const { return static_cast<int>(joints.size()); }
};

}  // namespace rdyn
