// KDL (orocos-kdl via kdl_parser) as the independent reference for M(q), C(q, q̇)q̇ and G(q):
// the library's reference of urdf2dyn verify (rdyn/verify.hpp), KDL's tree recursive
// Newton–Euler solver on the whole tree below the chain's root, bodies off the chain included
// and joints that are not degrees of freedom at their lock values. G = ID(q, 0, 0),
// C q̇ = ID(q, q̇, 0) without gravity, column i of M = ID(q, 0, e_i) without gravity.
#pragma once

#include <Eigen/Core>

#include "rdyn/chain.hpp"
#include "rdyn/urdf_chain.hpp"
#include "rdyn/verify.hpp"

namespace fopid_test {

// For a chain loaded from chain.source with `options`; gravity −`gravity` z in the root frame.
class KdlReference : public rdyn::verify::KdlReference {
 public:
  explicit KdlReference(const rdyn::Chain& chain, double gravity = 9.81,
                        const rdyn::ChainOptions& options = {})
      : rdyn::verify::KdlReference(chain.source, chain, options,
                                   Eigen::Vector3d(0.0, 0.0, -gravity)) {}
};

}  // namespace fopid_test
