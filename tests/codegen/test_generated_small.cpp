// Tests of the generated headers (tests/codegen/CMakeLists.txt: one test binary, test_generated,
// from several translation units, one or a few models each, so that they compile in parallel).
// This one: the small models (planar 2R, fixed joints in the chain, prismatic + RPY origins),
// a general 7-DoF chain (tests/data/good_urdf/general_7dof.urdf), the add_robot_dynamics options
// (LOCK, ALLOW_NONPHYSICAL_INERTIA) and the 2R closed form.
#include "fixed_chain/fixed_chain.hpp"
#include "general_7dof/general_7dof.hpp"
#include "generated_common.hpp"
#include "gripper_locked/gripper_locked.hpp"
#include "planar_2r/planar_2r.hpp"
#include "prismatic_rpy/prismatic_rpy.hpp"
#include "triangle_allowed/triangle_allowed.hpp"

namespace generated_test {
namespace {

GENERATED_MODEL(planar_2r)
GENERATED_MODEL(fixed_chain)
GENERATED_MODEL(prismatic_rpy)
GENERATED_MODEL_IN(general_7dof, FOPID_TEST_DATA_DIR "/good_urdf", general_7dof)

using SmallModels =
    ::testing::Types<planar_2r_model, fixed_chain_model, prismatic_rpy_model, general_7dof_model>;
INSTANTIATE_TYPED_TEST_SUITE_P(Small, GeneratedTest, SmallModels);

// The general chain's functions, large enough to spill on 16 registers, on the widest vectors
// the CPU has give the bits of their portable bodies (as the Fanuc's, test_generated_fanuc.cpp).
#if defined(FOPID_TEST_WHOLE_FUNCTION_LANES)
TEST(WholeFunctionLanes, EveryInstructionSetGivesTheBitsOfThePortableCode_general_7dof) {
  EXPECT_WHOLE_FUNCTION_LANES_GIVE_PORTABLE_BITS(general_7dof);
}
#endif

// Options of add_robot_dynamics (tests/codegen/CMakeLists.txt): LOCK gives the model of the
// URDF with that joint fixed at the value, ALLOW_NONPHYSICAL_INERTIA the tensor as given.
TEST(GeneratedOptions, LockAndAllowNonphysicalInertiaReachTheGenerator) {
  const std::string good = std::string(FOPID_TEST_DATA_DIR) + "/good_urdf/";
  const rdyn::Chain fixed = rdyn::load_chain(good + "gripper_fixed.urdf", {.tip = "hand"});
  static_assert(gripper_locked::kDof == 2);
  const rdyn::Model<double> model = rdyn::make_model(fixed);
  for (int s = 0; s < 10; ++s) {
    const VectorXd q = VectorXd::LinSpaced(2, -1.0 + 0.2 * s, 0.5 - 0.1 * s);
    Eigen::Matrix<double, 2, 2, Eigen::RowMajor> m;
    gripper_locked::mass_matrix(q.data(), m.data());
    EXPECT_LT(rel_error(m, rdyn::crba(model, q)), 1e-12) << s;
  }
  // l1: 1 kg at the axis, izz = 3 (moments 1, 1, 3): M = 3 everywhere.
  const double q = 0.4;
  double m = 0.0;
  triangle_allowed::mass_matrix(&q, &m);
  EXPECT_NEAR(m, 3.0, 1e-15);
}

// Spong, Hutchinson & Vidyasagar, "Robot Modeling and Control" (2006), §7.4.2: planar elbow
// manipulator, angles from the horizontal x axis, gravity −y in the arm's plane. The model's
// parameters are documented in models/README.md and read here from the loaded chain.
TEST(PlanarTwoLink, MatchesTextbookClosedForm) {
  const rdyn::Chain chain = rdyn::load_chain(std::string(FOPID_MODELS_DIR) + "/planar_2r.urdf");
  ASSERT_EQ(chain.dof(), 2);
  // l1 = distance between the two joint axes, lc_i = distance from axis i to COM i along the
  // link, I_i = inertia about the COM, about the joint axis.
  const double l1 = chain.joints[1].origin.translation.norm();
  const double m1 = chain.bodies[0].mass, m2 = chain.bodies[1].mass;
  const double lc1 = chain.bodies[0].com.norm(), lc2 = chain.bodies[1].com.norm();
  const Eigen::Vector3d axis = chain.joints[0].axis;
  const double i1 = axis.dot(chain.bodies[0].inertia_com * axis);
  const double i2 = axis.dot(chain.bodies[1].inertia_com * axis);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  for (int s = 0; s < kStates; ++s) {
    const double q1 = angle(rng), q2 = angle(rng), qd1 = angle(rng), qd2 = angle(rng);
    const double c2 = std::cos(q2), h = -m2 * l1 * lc2 * std::sin(q2);
    Eigen::Matrix2d m;
    m(0, 0) = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * c2) + i1 + i2;
    m(0, 1) = m(1, 0) = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
    m(1, 1) = m2 * lc2 * lc2 + i2;
    Eigen::Matrix2d c;
    c << h * qd2, h * qd2 + h * qd1, -h * qd1, 0.0;
    const double g0 = 9.81;
    const Eigen::Vector2d g(
        (m1 * lc1 + m2 * l1) * g0 * std::cos(q1) + m2 * lc2 * g0 * std::cos(q1 + q2),
        m2 * lc2 * g0 * std::cos(q1 + q2));
    const VectorXd q = Eigen::Vector2d(q1, q2), qd = Eigen::Vector2d(qd1, qd2);
    ASSERT_LT(rel_error(planar_2r_model::mass(q), m), kRelTol);
    ASSERT_LT(rel_error(planar_2r_model::coriolis(q, qd), c), kRelTol);
    ASSERT_LT(rel_error(planar_2r_model::gravity(q), g), kRelTol);
  }
}

TEST(ForwardDynamics, MatchesTheSolveOfMassMatrixAndBias_prismatic_rpy) {
  check_forward_dynamics<prismatic_rpy::kDof>(&prismatic_rpy::forward_dynamics<double>,
                                              &prismatic_rpy::mass_matrix_and_bias<double>,
                                              "prismatic_rpy");
}

TEST(ForwardDynamics, MatchesTheSolveOfMassMatrixAndBias_planar_2r) {
  check_forward_dynamics<planar_2r::kDof>(&planar_2r::forward_dynamics<double>,
                                          &planar_2r::mass_matrix_and_bias<double>, "planar_2r");
}

}  // namespace
}  // namespace generated_test
