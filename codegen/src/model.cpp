#include "rdyn/model.hpp"

namespace rdyn {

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
    model.joints.push_back(jm);
  }
  return model;
}

}  // namespace rdyn
