// Forward kinematics: pose of every moving body in the root frame.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "rdyn/model.hpp"

namespace rdyn {

// poses[i] = pose of body i (the frame of joint i, moved by q_i) in the root frame.
template <class S>
std::vector<Transform<S>> body_poses(const Model<S>& model,
                                     const Eigen::Matrix<S, Eigen::Dynamic, 1>& q) {
  std::vector<Transform<S>> poses;
  poses.reserve(model.joints.size());
  Transform<S> pose;
  for (int i = 0; i < model.dof(); ++i) {
    pose = pose.compose(joint_pose(model.joints[i], q(i)));
    poses.push_back(pose);
  }
  return poses;
}

}  // namespace rdyn
