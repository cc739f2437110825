// KDL (orocos-kdl via kdl_parser) as the independent reference for M(q), C(q, q̇)q̇ and G(q).
//
// When the chain root→tip holds every segment of the URDF tree, KDL::ChainDynParam is used
// (JntToMass, JntToCoriolis, JntToGravity). When the tree has links off the chain (bodies on
// fixed side branches, which the project lumps into the chain), a KDL::Chain would drop them,
// so the tree's recursive Newton–Euler solver is used instead: G = ID(q, 0, 0),
// C q̇ = ID(q, q̇, 0) − G, and column i of M = ID(q, 0, e_i) without gravity.
#pragma once

#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>
#include <kdl/chaindynparam.hpp>
#include <kdl/treeidsolver_recursive_newton_euler.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <Eigen/Core>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "rdyn/chain.hpp"

namespace fopid_test {

class KdlReference {
 public:
  explicit KdlReference(const rdyn::Chain& chain, double gravity = 9.81)
      : n_(chain.dof()), gravity_(gravity) {
    const auto urdf = urdf::parseURDFFile(chain.source);
    if (!urdf || !kdl_parser::treeFromUrdfModel(*urdf, tree_) ||
        !tree_.getChain(chain.root_link, chain.tip_link, chain_)) {
      throw std::runtime_error("KDL cannot load " + chain.source);
    }
    if (static_cast<int>(chain_.getNrOfJoints()) != n_) {
      throw std::runtime_error("KDL chain has a different number of joints");
    }
    uses_tree_ = tree_.getNrOfSegments() != chain_.getNrOfSegments();
    if (uses_tree_) {
      // Map the chain's joints to the tree's joint indices.
      for (const rdyn::Joint& joint : chain.joints) {
        int index = -1;
        for (const auto& [name, element] : tree_.getSegments()) {
          if (GetTreeElementSegment(element).getJoint().getName() == joint.name) {
            index = static_cast<int>(GetTreeElementQNr(element));
          }
        }
        if (index < 0) throw std::runtime_error("joint not in KDL tree: " + joint.name);
        tree_index_.push_back(index);
      }
      if (static_cast<int>(tree_.getNrOfJoints()) != n_) {
        throw std::runtime_error("KDL tree has movable joints off the chain");
      }
      with_gravity_ = std::make_unique<KDL::TreeIdSolver_RNE>(tree_, KDL::Vector(0, 0, -gravity_));
      without_gravity_ = std::make_unique<KDL::TreeIdSolver_RNE>(tree_, KDL::Vector::Zero());
    } else {
      dyn_ = std::make_unique<KDL::ChainDynParam>(chain_, KDL::Vector(0, 0, -gravity_));
    }
  }

  bool uses_tree() const { return uses_tree_; }

  Eigen::MatrixXd mass(const Eigen::VectorXd& q) {
    if (!uses_tree_) {
      KDL::JntSpaceInertiaMatrix m(n_);
      check(dyn_->JntToMass(array(q), m));
      return m.data;
    }
    Eigen::MatrixXd m(n_, n_);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n_);
    for (int i = 0; i < n_; ++i) {
      m.col(i) = tree_id(*without_gravity_, q, zero, Eigen::VectorXd::Unit(n_, i));
    }
    return m;
  }

  Eigen::VectorXd coriolis_times_velocity(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
    if (!uses_tree_) {
      KDL::JntArray c(n_);
      check(dyn_->JntToCoriolis(array(q), array(qd), c));
      return c.data;
    }
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n_);
    return tree_id(*with_gravity_, q, qd, zero) - tree_id(*with_gravity_, q, zero, zero);
  }

  Eigen::VectorXd gravity(const Eigen::VectorXd& q) {
    if (!uses_tree_) {
      KDL::JntArray g(n_);
      check(dyn_->JntToGravity(array(q), g));
      return g.data;
    }
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n_);
    return tree_id(*with_gravity_, q, zero, zero);
  }

 private:
  static void check(int status) {
    if (status < 0) throw std::runtime_error("KDL solver failed");
  }
  KDL::JntArray array(const Eigen::VectorXd& v) const {
    KDL::JntArray a(n_);
    a.data = v;
    return a;
  }
  // Tree inverse dynamics in chain order.
  Eigen::VectorXd tree_id(KDL::TreeIdSolver_RNE& solver, const Eigen::VectorXd& q,
                          const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd) const {
    KDL::JntArray tq(n_), tqd(n_), tqdd(n_), tau(n_);
    for (int i = 0; i < n_; ++i) {
      tq(tree_index_[i]) = q(i);
      tqd(tree_index_[i]) = qd(i);
      tqdd(tree_index_[i]) = qdd(i);
    }
    check(solver.CartToJnt(tq, tqd, tqdd, KDL::WrenchMap(), tau));
    Eigen::VectorXd out(n_);
    for (int i = 0; i < n_; ++i) out(i) = tau(tree_index_[i]);
    return out;
  }

  int n_;
  double gravity_;
  KDL::Tree tree_;
  KDL::Chain chain_;
  bool uses_tree_ = false;
  std::vector<int> tree_index_;
  std::unique_ptr<KDL::ChainDynParam> dyn_;
  std::unique_ptr<KDL::TreeIdSolver_RNE> with_gravity_, without_gravity_;
};

}  // namespace fopid_test
