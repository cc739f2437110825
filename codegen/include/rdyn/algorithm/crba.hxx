// Implementation of crba.hpp.
#pragma once

#include <vector>

namespace rdyn {

template <class S>
MatrixX<S> crba(const Model<S>& model, const Eigen::Matrix<S, Eigen::Dynamic, 1>& q) {
  const int n = model.dof();
  std::vector<Transform<S>> pose(n);
  std::vector<SpatialInertia<S>> composite(n);  // bodies i..n−1, in body i's frame
  for (int i = 0; i < n; ++i) {
    pose[i] = joint_pose(model.joints[i], q(i));
    composite[i] = model.joints[i].inertia;
  }
  for (int i = n - 1; i > 0; --i)
    composite[i - 1] = composite[i - 1] + composite[i].to_parent(pose[i]);

  MatrixX<S> mass_matrix(n, n);
  for (int i = 0; i < n; ++i) {
    // Force needed to accelerate the composite body i along joint i, carried to each ancestor.
    Force<S> force = composite[i] * joint_axis_motion(model.joints[i]);
    mass_matrix(i, i) = dot(joint_axis_motion(model.joints[i]), force);
    for (int j = i; j > 0; --j) {
      force = pose[j].force_to_parent(force);
      mass_matrix(i, j - 1) = dot(joint_axis_motion(model.joints[j - 1]), force);
      mass_matrix(j - 1, i) = mass_matrix(i, j - 1);
    }
  }
  return mass_matrix;
}

}  // namespace rdyn
