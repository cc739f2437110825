// Every model in models/ loads with urdfdom and kdl_parser, carries what the tool chain needs
// (limits, efforts, damping/friction, physical inertials), and the small test models behave
// as documented: planar_2r equals the textbook closed form, fixed_chain's side branch counts.
#include <cmath>
#include <map>
#include <ostream>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>
#include <Eigen/Dense>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>
#include <kdl/tree.hpp>
#include <kdl/treefksolverpos_recursive.hpp>
#include <kdl/treeidsolver_recursive_newton_euler.hpp>
#include <kdl_parser/kdl_parser.hpp>

namespace {

constexpr double kG = 9.81;  // m/s^2

std::string path_of(const std::string& name) {
  return std::string(FOPID_MODELS_DIR) + "/" + name + ".urdf";
}

struct ModelCase {
  const char* name;
  unsigned dof;
  unsigned prismatic;
};

// Names the case in test listings (instead of a byte dump).
void PrintTo(const ModelCase& c, std::ostream* os) {
  *os << c.name;
}

class EveryModel : public ::testing::TestWithParam<ModelCase> {};

TEST_P(EveryModel, LoadsAndIsComplete) {
  const ModelCase& c = GetParam();
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(path_of(c.name));
  ASSERT_TRUE(model) << path_of(c.name);

  unsigned movable = 0, prismatic = 0;
  for (const auto& [name, joint] : model->joints_) {
    if (joint->type == urdf::Joint::FIXED) continue;
    ++movable;
    prismatic += joint->type == urdf::Joint::PRISMATIC;
    ASSERT_TRUE(joint->limits) << name;
    EXPECT_GT(joint->limits->effort, 0) << name;
    EXPECT_GT(joint->limits->velocity, 0) << name;
    EXPECT_LT(joint->limits->lower, joint->limits->upper) << name;
    ASSERT_TRUE(joint->dynamics) << name;
    EXPECT_GT(joint->dynamics->damping, 0) << name;
    EXPECT_GT(joint->dynamics->friction, 0) << name;
    const auto& a = joint->axis;
    EXPECT_NEAR(std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z), 1.0, 1e-12) << name;
  }
  EXPECT_EQ(movable, c.dof);
  EXPECT_EQ(prismatic, c.prismatic);

  // Inertials about the COM: positive definite, principal moments obey the triangle inequality.
  for (const auto& [name, link] : model->links_) {
    if (!link->inertial) continue;
    const auto& in = *link->inertial;
    EXPECT_GT(in.mass, 0) << name;
    Eigen::Matrix3d i;
    i << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const Eigen::Vector3d e = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(i).eigenvalues();
    EXPECT_GT(e[0], 0) << name;
    EXPECT_GE(e[0] + e[1], e[2]) << name;
  }

  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromFile(path_of(c.name), tree));
  KDL::Chain chain;
  ASSERT_TRUE(tree.getChain("base_link", "tool0", chain));
  ASSERT_EQ(chain.getNrOfJoints(), c.dof);

  // M(q) symmetric positive definite on random q (limits ignored: dynamics is global).
  KDL::ChainDynParam dyn(chain, KDL::Vector(0, 0, -kG));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int k = 0; k < 50; ++k) {
    KDL::JntArray q(c.dof);
    for (unsigned j = 0; j < c.dof; ++j) q(j) = u(rng);
    KDL::JntSpaceInertiaMatrix h(c.dof);
    ASSERT_GE(dyn.JntToMass(q, h), 0);
    EXPECT_LT((h.data - h.data.transpose()).norm(), 1e-12 * h.data.norm());
    EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(h.data).info(), Eigen::Success);
  }
}

INSTANTIATE_TEST_SUITE_P(ModelFiles, EveryModel,
                         ::testing::Values(ModelCase{"fanuc_m710ic70", 6, 0},
                                           ModelCase{"planar_2r", 2, 0},
                                           ModelCase{"fixed_chain", 4, 0},
                                           ModelCase{"prismatic_rpy", 4, 2},
                                           ModelCase{"arm_7dof", 7, 0}),
                         [](const auto& info) { return std::string(info.param.name); });

// planar_2r against Spong, Hutchinson & Vidyasagar, "Robot Modeling and Control", sec. 7.4;
// parameters as documented in models/README.md and the URDF.
TEST(ModelFiles, Planar2RMatchesTextbookClosedForm) {
  constexpr double l1 = 1.0, lc1 = 0.5, lc2 = 0.4, m1 = 5.0, m2 = 3.0, i1 = 0.05, i2 = 0.03;
  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromFile(path_of("planar_2r"), tree));
  KDL::Chain chain;
  ASSERT_TRUE(tree.getChain("base_link", "tool0", chain));
  KDL::ChainDynParam dyn(chain, KDL::Vector(0, 0, -kG));
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-3.14, 3.14);
  for (int k = 0; k < 200; ++k) {
    KDL::JntArray q(2), g(2);
    q(0) = u(rng);
    q(1) = u(rng);
    KDL::JntSpaceInertiaMatrix h(2);
    ASSERT_GE(dyn.JntToMass(q, h), 0);
    ASSERT_GE(dyn.JntToGravity(q, g), 0);
    const double c2 = std::cos(q(1)), c1 = std::cos(q(0)), c12 = std::cos(q(0) + q(1));
    const double m11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * c2) + i1 + i2;
    const double m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
    const double m22 = m2 * lc2 * lc2 + i2;
    const double g1 = (m1 * lc1 + m2 * l1) * kG * c1 + m2 * lc2 * kG * c12;
    const double g2 = m2 * lc2 * kG * c12;
    EXPECT_NEAR(h(0, 0), m11, 1e-12);
    EXPECT_NEAR(h(0, 1), m12, 1e-12);
    EXPECT_NEAR(h(1, 0), m12, 1e-12);
    EXPECT_NEAR(h(1, 1), m22, 1e-12);
    EXPECT_NEAR(g(0), g1, 1e-11);
    EXPECT_NEAR(g(1), g2, 1e-11);
  }
}

// KDL::Tree::getChain keeps only the base -> tool0 path, so fixed_chain's side branch
// (valve_pack 0.9 kg + sensor 0.2 kg on link_2) is missing from a KDL::Chain. The tree solver
// keeps it; the difference must be exactly the branch's gravity load, computed here by hand:
// tau_j = -sum_b m_b (z_j x (c_b - o_j)) . g for the joints upstream of link_2.
TEST(ModelFiles, FixedChainSideBranchCarriesItsWeight) {
  KDL::Tree tree;
  ASSERT_TRUE(kdl_parser::treeFromFile(path_of("fixed_chain"), tree));
  KDL::Chain chain;
  ASSERT_TRUE(tree.getChain("base_link", "tool0", chain));
  ASSERT_EQ(tree.getNrOfJoints(), 4u);

  // Tree joint index of each movable joint, by name.
  std::map<std::string, unsigned> tree_index;
  for (const auto& [name, element] : tree.getSegments()) {
    const KDL::Joint& j = GetTreeElementSegment(element).getJoint();
    if (j.getType() != KDL::Joint::None) tree_index[j.getName()] = GetTreeElementQNr(element);
  }
  const char* names[] = {"joint_1", "joint_2", "joint_3", "joint_4"};

  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  KDL::TreeIdSolver_RNE rne(tree, KDL::Vector(0, 0, -kG));
  KDL::TreeFkSolverPos_recursive fk(tree);
  KDL::ChainDynParam dyn(chain, KDL::Vector(0, 0, -kG));
  for (int k = 0; k < 50; ++k) {
    KDL::JntArray q_chain(4), g_chain(4), q_tree(4), zero(4), tau_tree(4);
    for (unsigned j = 0; j < 4; ++j) q_tree(tree_index.at(names[j])) = q_chain(j) = u(rng);
    ASSERT_GE(dyn.JntToGravity(q_chain, g_chain), 0);
    ASSERT_GE(rne.CartToJnt(q_tree, zero, zero, {}, tau_tree), 0);

    KDL::Frame f1, f2, fv, fs;
    fk.JntToCart(q_tree, f1, "link_1");
    fk.JntToCart(q_tree, f2, "link_2");
    fk.JntToCart(q_tree, fv, "valve_pack");
    fk.JntToCart(q_tree, fs, "sensor");
    struct Body {
      double m;
      KDL::Vector c;
    };
    const Body branch[] = {{0.9, fv * KDL::Vector(-0.03, 0.01, 0)},
                           {0.2, fs * KDL::Vector(0, 0, 0.01)}};
    const KDL::Vector axes[] = {f1.M * KDL::Vector(0, 0, 1), f2.M * KDL::Vector(0, 1, 0)};
    const KDL::Vector origins[] = {f1.p, f2.p};
    const KDL::Vector g(0, 0, -kG);
    double extra[4] = {0, 0, 0, 0};
    for (const Body& b : branch)
      for (int j = 0; j < 2; ++j) extra[j] -= b.m * KDL::dot(axes[j] * (b.c - origins[j]), g);

    for (unsigned j = 0; j < 4; ++j)
      EXPECT_NEAR(tau_tree(tree_index.at(names[j])), g_chain(j) + extra[j], 1e-11) << names[j];
  }
}

}  // namespace
