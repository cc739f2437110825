// Forward kinematics of the Fanuc model through the front end (fixed tip frames included),
// against positions worked out by hand from the ROS-Industrial geometry (models/README.md):
// joint_1 at z = 0.565, joint_2 offset 0.150 along x, upper arm 0.870, forearm offset 0.170,
// forearm 1.016, wrist to flange 0.175; axes z, y, −y, −x, −y, −x.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "rdyn/algorithm/kinematics.hpp"
#include "rdyn/urdf_chain.hpp"

namespace {

Eigen::Vector3d flange_position(const Eigen::VectorXd& q) {
  const rdyn::Chain chain =
      rdyn::load_chain(std::string(FOPID_MODELS_DIR) + "/fanuc_m710ic70.urdf");
  const rdyn::Model<double> model = rdyn::make_model(chain);
  const rdyn::Transform<double> last = rdyn::body_poses(model, q).back();
  return last.rotation * chain.tip_pose.translation + last.translation;
}

Eigen::VectorXd pose(double q1, double q2, double q3) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q << q1, q2, q3, 0.3, 0.0, -0.7;  // q4 and q6 turn about the forearm axis: no effect on it
  return q;
}

TEST(FanucKinematics, FlangeAtZeroPose) {
  // Upper arm vertical, forearm along +x: x = 0.15 + 1.016 + 0.175, z = 0.565 + 0.87 + 0.17.
  EXPECT_LT((flange_position(pose(0, 0, 0)) - Eigen::Vector3d(1.341, 0.0, 1.605)).norm(), 1e-12);
}

TEST(FanucKinematics, FlangeWithBaseTurned) {
  // q1 = π/2 turns the zero pose about z: (1.341, 0, 1.605) → (0, 1.341, 1.605).
  EXPECT_LT((flange_position(pose(M_PI / 2, 0, 0)) - Eigen::Vector3d(0.0, 1.341, 1.605)).norm(),
            1e-12);
}

TEST(FanucKinematics, FlangeWithUpperArmForward) {
  // q2 = π/2 about +y lays the upper arm along +x: joint_3 at (0.15 + 0.87, 0, 0.565); the
  // forearm (1.191 along x, 0.17 along z in the zero pose) rotated by Ry(π/2), (x, z) → (z, −x):
  // flange at (1.02 + 0.17, 0, 0.565 − 1.191).
  EXPECT_LT((flange_position(pose(0, M_PI / 2, 0)) - Eigen::Vector3d(1.19, 0.0, -0.626)).norm(),
            1e-12);
}

TEST(FanucKinematics, FlangeWithForearmRaised) {
  // q3 = π/2 about −y raises the forearm: Ry(−π/2), (x, z) → (−z, x) on (1.191, 0.17) from
  // joint_3 at (0.15, 0, 1.435): flange at (0.15 − 0.17, 0, 1.435 + 1.191).
  EXPECT_LT((flange_position(pose(0, 0, M_PI / 2)) - Eigen::Vector3d(-0.02, 0.0, 2.626)).norm(),
            1e-12);
}

}  // namespace
