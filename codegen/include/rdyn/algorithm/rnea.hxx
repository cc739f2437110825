// Implementation of rnea.hpp.
#pragma once

#include <vector>

namespace rdyn {

template <class S>
VectorX<S> rnea(const Model<S>& model, const VectorX<S>& q, const VectorX<S>& qd,
                const VectorX<S>& qdd) {
  const int n = model.dof();
  std::vector<Transform<S>> pose(n);  // body i in body i−1
  std::vector<Force<S>> force(n);     // net force on body i and its subtree, body frame

  // Forward pass: velocities and accelerations, root to tip. The root accelerates at −g.
  Motion<S> velocity;
  Motion<S> acceleration;
  acceleration.linear = -model.gravity;
  for (int i = 0; i < n; ++i) {
    const JointModel<S>& joint = model.joints[i];
    const Motion<S> axis = joint_axis_motion(joint);
    pose[i] = joint_pose(joint, q(i));
    const Motion<S> joint_velocity = axis * qd(i);
    velocity = pose[i].motion_to_child(velocity) + joint_velocity;
    acceleration =
        pose[i].motion_to_child(acceleration) + axis * qdd(i) + cross(velocity, joint_velocity);
    const Force<S> momentum = joint.inertia * velocity;
    force[i] = joint.inertia * acceleration + cross(velocity, momentum);
  }

  // Backward pass: project on the joint axis, pass the rest to the parent.
  VectorX<S> tau(n);
  for (int i = n - 1; i >= 0; --i) {
    tau(i) = dot(joint_axis_motion(model.joints[i]), force[i]);
    if (i > 0) force[i - 1] += pose[i].force_to_parent(force[i]);
  }
  return tau;
}

template <class S>
VectorX<S> bias_torque(const Model<S>& model, const VectorX<S>& q, const VectorX<S>& qd) {
  const VectorX<S> zero = VectorX<S>::Constant(model.dof(), S(0.0));
  return rnea(model, q, qd, zero);
}

template <class S>
VectorX<S> gravity_torque(const Model<S>& model, const VectorX<S>& q) {
  const VectorX<S> zero = VectorX<S>::Constant(model.dof(), S(0.0));
  return rnea(model, q, zero, zero);
}

}  // namespace rdyn
