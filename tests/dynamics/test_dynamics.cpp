// The templated double algorithms (RNEA, CRBA, Coriolis matrix) on every model in models/,
// checked against KDL (an independent implementation) and against the defining properties of
// M, C and G: M symmetric positive definite, C the Christoffel-symbol matrix of M (so Ṁ − 2C is
// skew-symmetric), C linear in q̇, C q̇ + G = RNEA(q, q̇, 0), G = ∂V/∂q.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "../common/kdl_reference.hpp"
#include "../common/random_state.hpp"
#include "rdyn/algorithm/coriolis.hpp"
#include "rdyn/algorithm/coriolis_lean.hpp"
#include "rdyn/algorithm/crba.hpp"
#include "rdyn/algorithm/kinematics.hpp"
#include "rdyn/algorithm/rnea.hpp"
#include "rdyn/symbolic/expr.hpp"
#include "rdyn/urdf_chain.hpp"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr int kStates = 1000;
constexpr double kRelTol = 1e-9;

std::string model_path(const std::string& name) {
  return std::string(FOPID_MODELS_DIR) + "/" + name + ".urdf";
}

// Relative error ‖a − b‖ / max(1, ‖b‖), norm-wise.
double rel_error(const MatrixXd& a, const MatrixXd& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}

class DynamicsTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    chain_ = rdyn::load_chain(model_path(GetParam()));
    model_ = rdyn::make_model(chain_);
  }
  void random_state(std::mt19937_64& rng, VectorXd& q, VectorXd& qd, VectorXd& qdd) const {
    fopid_test::random_state(chain_, rng, q, qd, qdd);
  }
  rdyn::Chain chain_;
  rdyn::Model<double> model_;
};

TEST_P(DynamicsTest, MatchesKdl) {
  fopid_test::KdlReference kdl(chain_);
  std::mt19937_64 rng(42);
  double worst_m = 0.0, worst_c = 0.0, worst_g = 0.0;
  for (int s = 0; s < kStates; ++s) {
    VectorXd q, qd, qdd;
    random_state(rng, q, qd, qdd);
    const VectorXd g = rdyn::gravity_torque(model_, q);
    worst_m = std::max(worst_m, rel_error(rdyn::crba(model_, q), kdl.mass(q)));
    worst_c = std::max(worst_c, rel_error(rdyn::bias_torque(model_, q, qd) - g,
                                          kdl.coriolis_times_velocity(q, qd)));
    worst_g = std::max(worst_g, rel_error(g, kdl.gravity(q)));
  }
  EXPECT_LT(worst_m, kRelTol);
  EXPECT_LT(worst_c, kRelTol);
  EXPECT_LT(worst_g, kRelTol);
}

TEST_P(DynamicsTest, RneaIsMassMatrixPlusBias) {
  std::mt19937_64 rng(7);
  for (int s = 0; s < kStates; ++s) {
    VectorXd q, qd, qdd;
    random_state(rng, q, qd, qdd);
    const MatrixXd m = rdyn::crba(model_, q);
    const MatrixXd c = rdyn::coriolis_matrix(model_, q, qd);
    const VectorXd g = rdyn::gravity_torque(model_, q);
    const VectorXd tau = rdyn::rnea(model_, q, qd, qdd);
    ASSERT_LT(rel_error(m * qdd + c * qd + g, tau), kRelTol) << "state " << s;
    ASSERT_LT(rel_error(c * qd + g, rdyn::bias_torque(model_, q, qd)), kRelTol) << "state " << s;
  }
}

TEST_P(DynamicsTest, MassMatrixSymmetricPositiveDefinite) {
  std::mt19937_64 rng(8);
  for (int s = 0; s < kStates; ++s) {
    VectorXd q, qd, qdd;
    random_state(rng, q, qd, qdd);
    const MatrixXd m = rdyn::crba(model_, q);
    ASSERT_EQ((m - m.transpose()).norm(), 0.0);
    ASSERT_EQ(Eigen::LLT<MatrixXd>(m).info(), Eigen::Success) << "state " << s;
  }
}

// ∂M/∂q_k by forward-mode differentiation of CRBA (ceres::Jet), independent of the recursive
// Coriolis algorithm. Then C_jk = Σ_i Γ_ijk q̇_i must equal coriolis_matrix, and with it
// Ṁ − 2C is skew-symmetric.
TEST_P(DynamicsTest, CoriolisIsChristoffelAndSkew) {
  constexpr int kMaxDof = 8;
  using Jet = ceres::Jet<double, kMaxDof>;
  const int n = chain_.dof();
  ASSERT_LE(n, kMaxDof);
  const rdyn::Model<Jet> jet_model = model_.cast<Jet>();
  std::mt19937_64 rng(9);
  for (int s = 0; s < 200; ++s) {
    VectorXd q, qd, qdd;
    random_state(rng, q, qd, qdd);
    Eigen::Matrix<Jet, Eigen::Dynamic, 1> qj(n);
    for (int i = 0; i < n; ++i) qj(i) = Jet(q(i), i);
    const auto mj = rdyn::crba(jet_model, qj);
    auto dm = [&](int j, int k, int i) { return mj(j, k).v[i]; };  // ∂M_jk/∂q_i
    MatrixXd christoffel = MatrixXd::Zero(n, n);
    MatrixXd m_dot = MatrixXd::Zero(n, n);
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        for (int i = 0; i < n; ++i) {
          christoffel(j, k) += 0.5 * (dm(j, k, i) + dm(j, i, k) - dm(i, k, j)) * qd(i);
          m_dot(j, k) += dm(j, k, i) * qd(i);
        }
    const MatrixXd c = rdyn::coriolis_matrix(model_, q, qd);
    ASSERT_LT(rel_error(c, christoffel), kRelTol) << "state " << s;
    const MatrixXd n_skew = m_dot - 2.0 * c;
    ASSERT_LT((n_skew + n_skew.transpose()).norm() / std::max(1.0, m_dot.norm()), kRelTol);
  }
}

// The two formulations the generator chooses between (coriolis_lean.hpp) against the reference
// algorithm (norm-wise relative difference). Largest difference measured over
// 1000 states of each model: 3.8e-15 (the Fanuc, common frame), so 2e-14.
TEST_P(DynamicsTest, LeanCoriolisFormsEqualTheReference) {
  std::mt19937_64 rng(12);
  double worst_local = 0.0, worst_common = 0.0;
  for (int s = 0; s < kStates; ++s) {
    VectorXd q, qd, qdd;
    random_state(rng, q, qd, qdd);
    const MatrixXd reference = rdyn::coriolis_matrix(model_, q, qd);
    worst_local = std::max(
        worst_local, rel_error(rdyn::coriolis_matrix_local_composites(model_, q, qd), reference));
    worst_common = std::max(
        worst_common, rel_error(rdyn::coriolis_matrix_common_frame(model_, q, qd), reference));
  }
  EXPECT_LT(worst_local, 2e-14);
  EXPECT_LT(worst_common, 2e-14);
}

TEST_P(DynamicsTest, CoriolisLinearInVelocity) {
  std::mt19937_64 rng(10);
  for (int s = 0; s < 200; ++s) {
    VectorXd q, qd1, qd2, unused;
    random_state(rng, q, qd1, unused);
    random_state(rng, unused, qd2, unused);
    const MatrixXd lhs = rdyn::coriolis_matrix(model_, q, VectorXd(2.0 * qd1 - 3.0 * qd2));
    const MatrixXd rhs =
        2.0 * rdyn::coriolis_matrix(model_, q, qd1) - 3.0 * rdyn::coriolis_matrix(model_, q, qd2);
    ASSERT_LT(rel_error(lhs, rhs), kRelTol);
  }
}

// Potential energy V(q) = −Σ m_i gᵀ c_i(q) from forward kinematics; G = ∂V/∂q by Jet.
TEST_P(DynamicsTest, GravityIsGradientOfPotential) {
  constexpr int kMaxDof = 8;
  using Jet = ceres::Jet<double, kMaxDof>;
  const int n = chain_.dof();
  const rdyn::Model<Jet> jet_model = model_.cast<Jet>();
  std::mt19937_64 rng(11);
  for (int s = 0; s < 200; ++s) {
    VectorXd q, qd, qdd;
    random_state(rng, q, qd, qdd);
    Eigen::Matrix<Jet, Eigen::Dynamic, 1> qj(n);
    for (int i = 0; i < n; ++i) qj(i) = Jet(q(i), i);
    const auto poses = rdyn::body_poses(jet_model, qj);
    Jet potential(0.0);
    for (int i = 0; i < n; ++i) {
      const rdyn::Inertia& b = chain_.bodies[i];
      const rdyn::Vec3<Jet> com_world =
          poses[i].rotation * b.com.cast<Jet>() + poses[i].translation;
      potential -= Jet(b.mass) * jet_model.gravity.dot(com_world);
    }
    const VectorXd g = rdyn::gravity_torque(model_, q);
    VectorXd grad(n);
    for (int i = 0; i < n; ++i) grad(i) = potential.v[i];
    ASSERT_LT(rel_error(g, grad), kRelTol);
  }
}

INSTANTIATE_TEST_SUITE_P(Models, DynamicsTest,
                         ::testing::Values("fanuc_m710ic70", "planar_2r", "fixed_chain",
                                           "prismatic_rpy", "arm_7dof"));

// align_joint_frames (model.hpp): the same chain in joint-aligned (modified DH) body frames.
// Every joint-space quantity is frame-independent, so the reference algorithms must give the
// same M, C, G and inverse dynamics in both; and the aligned constants must have the sparse
// form the generator relies on. Largest error measured on the models below: 6.3e-15 relative
// (the general chain).
class JointFramesTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    chain_ = rdyn::load_chain(GetParam());
    model_ = rdyn::make_model(chain_);
    aligned_ = rdyn::align_joint_frames(model_);
  }
  rdyn::Chain chain_;
  rdyn::Model<double> model_, aligned_;
};

TEST_P(JointFramesTest, GiveTheSameDynamics) {
  std::mt19937_64 rng(13);
  double worst = 0.0;
  for (int s = 0; s < kStates; ++s) {
    VectorXd q, qd, qdd;
    fopid_test::random_state(chain_, rng, q, qd, qdd);
    worst = std::max(worst, rel_error(rdyn::crba(aligned_, q), rdyn::crba(model_, q)));
    worst = std::max(worst, rel_error(rdyn::coriolis_matrix(aligned_, q, qd),
                                      rdyn::coriolis_matrix(model_, q, qd)));
    worst = std::max(worst,
                     rel_error(rdyn::rnea(aligned_, q, qd, qdd), rdyn::rnea(model_, q, qd, qdd)));
  }
  EXPECT_LT(worst, 2e-14);
}

TEST_P(JointFramesTest, TurnEveryJointAboutZThroughSparseFixedPoses) {
  std::mt19937_64 rng(14);
  for (int i = 0; i < aligned_.dof(); ++i) {
    SCOPED_TRACE(i);
    const rdyn::JointModel<double>& joint = aligned_.joints[i];
    EXPECT_EQ(joint.axis, Eigen::Vector3d::UnitZ());
    const Eigen::Matrix3d& r = joint.origin.rotation;
    if (i > 0) {
      EXPECT_EQ(r(0, 2), 0.0);  // z ⊥ the previous frame's x, the common normal
    }
    if (i > 0 && !joint.prismatic) {  // Rx(α), and the translation (a, 0, d) before it
      EXPECT_EQ(r(0, 0), 1.0);
      EXPECT_EQ(r(0, 1), 0.0);
      EXPECT_EQ(r(1, 0), 0.0);
      EXPECT_EQ(r(2, 0), 0.0);
      EXPECT_EQ(joint.origin_translation_local.y(), 0.0);
    }  // a prismatic joint keeps θ₀ in its fixed rotation: Rx(α) Rz(θ₀)
    // The three steps compose to the pose, in both frame choices.
    for (const rdyn::Model<double>* model : {&model_, &aligned_}) {
      const double q = std::uniform_real_distribution<double>(-3.0, 3.0)(rng);
      const auto steps = rdyn::joint_pose_steps(model->joints[i], q);
      const rdyn::Transform<double> composed = steps[2].compose(steps[1]).compose(steps[0]);
      const rdyn::Transform<double> pose = rdyn::joint_pose(model->joints[i], q);
      EXPECT_LT((composed.rotation - pose.rotation).norm(), 1e-15);
      EXPECT_LT((composed.translation - pose.translation).norm(), 1e-15);
    }
  }
}

// θ₀ of a joint-aligned frame is exactly a quarter turn or 0 where it snapped, and then swaps
// and negates cos q and sin q exactly; any other θ₀ is added to the angle (one addition on a
// symbolic scalar, the argument of sin and cos), and agrees with turning (cos q, sin q) by θ₀.
TEST_P(JointFramesTest, OffsetsAreQuarterTurnsExactlyOrGoIntoTheAngle) {
  std::mt19937_64 rng(15);
  constexpr double kHalfPi = std::numbers::pi / 2;
  for (int i = 0; i < aligned_.dof(); ++i) {
    SCOPED_TRACE(i);
    const double offset = aligned_.joints[i].offset;
    EXPECT_EQ(model_.joints[i].offset, 0.0);
    if (aligned_.joints[i].prismatic || i == 0) {
      EXPECT_EQ(offset, 0.0);
    }
    const bool quarter_turn =
        offset == 0.0 || offset == kHalfPi || offset == -kHalfPi || offset == std::numbers::pi;
    for (int s = 0; s < 20; ++s) {
      const double q = std::uniform_real_distribution<double>(-3.0, 3.0)(rng);
      const auto [cos_angle, sin_angle] = rdyn::offset_cos_sin(q, offset);
      const double turned_cos = std::cos(q) * std::cos(offset) - std::sin(q) * std::sin(offset);
      const double turned_sin = std::sin(q) * std::cos(offset) + std::cos(q) * std::sin(offset);
      if (quarter_turn) {  // exact: cos θ₀ and sin θ₀ are 0 and ±1 there
        const double c = std::round(std::cos(offset)), sn = std::round(std::sin(offset));
        EXPECT_EQ(cos_angle, std::cos(q) * c - std::sin(q) * sn);
        EXPECT_EQ(sin_angle, std::sin(q) * c + std::cos(q) * sn);
      } else {  // rounding of q + θ₀ (|q + θ₀| < 7) and of the products: a few 1e-16
        EXPECT_NEAR(cos_angle, turned_cos, 2e-15);
        EXPECT_NEAR(sin_angle, turned_sin, 2e-15);
      }
    }
    if (!quarter_turn) {  // on a symbolic scalar: sin and cos of one sum
      rdyn::sym::Graph g;
      const rdyn::sym::Expr q = g.variable(0);
      const auto [cos_angle, sin_angle] = rdyn::offset_cos_sin(q, offset);
      EXPECT_EQ(g.node(sin_angle.id()).op, rdyn::sym::Op::kSin);
      EXPECT_EQ(g.node(cos_angle.id()).op, rdyn::sym::Op::kCos);
      EXPECT_EQ(g.node(sin_angle.id()).a, g.node(cos_angle.id()).a);
      const rdyn::sym::Op sum = g.node(g.node(sin_angle.id()).a).op;
      EXPECT_TRUE(sum == rdyn::sym::Op::kAdd || sum == rdyn::sym::Op::kSub);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Models, JointFramesTest,
    ::testing::Values(model_path("fanuc_m710ic70"), model_path("planar_2r"),
                      model_path("fixed_chain"), model_path("prismatic_rpy"),
                      model_path("arm_7dof"),
                      std::string(FOPID_TEST_DATA_DIR) + "/good_urdf/general_7dof.urdf",
                      std::string(FOPID_TEST_DATA_DIR) + "/good_urdf/prismatic.urdf"));

}  // namespace
