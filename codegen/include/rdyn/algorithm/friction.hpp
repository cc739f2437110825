// Joint friction F(q̇) of eq. (1): viscous damping plus Coulomb friction,
//   F_i = d_i q̇_i + f_c,i sign(q̇_i),
// from the URDF's <dynamics damping friction>. With `velocity_scale` > 0 the sign is smoothed
// to tanh(q̇ / velocity_scale) (rad/s), which keeps the plant's right-hand side Lipschitz for
// the integrator and differentiable for the tuner; 0 gives the exact, discontinuous sign.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "rdyn/model.hpp"

namespace rdyn {

template <class S>
Eigen::Matrix<S, Eigen::Dynamic, 1> friction_torque(const Model<S>& model,
                                                    const Eigen::Matrix<S, Eigen::Dynamic, 1>& qd,
                                                    double velocity_scale = 0.0) {
  using std::tanh;
  Eigen::Matrix<S, Eigen::Dynamic, 1> f(model.dof());
  for (int i = 0; i < model.dof(); ++i) {
    const S sign = velocity_scale > 0.0 ? S(tanh(qd(i) / velocity_scale))
                                        : S(qd(i) > 0.0 ? 1.0 : (qd(i) < 0.0 ? -1.0 : 0.0));
    f(i) = model.joints[i].damping * qd(i) + model.joints[i].coulomb * sign;
  }
  return f;
}

}  // namespace rdyn
