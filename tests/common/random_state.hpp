// Random joint states for tests: q uniform within each joint's position limits (±π where there
// are none), |q̇| ≤ 2 rad/s, |q̈| ≤ 5 rad/s², from a seeded generator.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <random>

#include "rdyn/chain.hpp"

namespace fopid_test {

inline void random_state(const rdyn::Chain& chain, std::mt19937_64& rng, Eigen::VectorXd& q,
                         Eigen::VectorXd& qd, Eigen::VectorXd& qdd) {
  const int n = chain.dof();
  q.resize(n);
  qd.resize(n);
  qdd.resize(n);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    const rdyn::JointLimits& lim = chain.joints[i].limits;
    const double lo = lim.has_position_limits ? lim.lower : -M_PI;
    const double hi = lim.has_position_limits ? lim.upper : M_PI;
    q(i) = lo + (hi - lo) * unit(rng);
    qd(i) = -2.0 + 4.0 * unit(rng);
    qdd(i) = -5.0 + 10.0 * unit(rng);
  }
}

}  // namespace fopid_test
