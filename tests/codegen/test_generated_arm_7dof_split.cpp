// Tests of the generated headers (tests/codegen/CMakeLists.txt: one test binary, test_generated,
// from several translation units, one or a few models each, so that they compile in parallel).
// This one: the 7-DoF arm generated with --max-piece-ops 300, against the same tests, the unsplit
// code and, through the pieces, the symbolic scalar.
#include <vector>

#include "arm_7dof_split/arm_7dof_split.hpp"
#include "generated_common.hpp"
#include "rdyn/symbolic/expr.hpp"

namespace generated_test {

void expect_split_matches_whole(const DoubleFunctions& split, const DoubleFunctions& whole,
                                const char* urdf) {
  ASSERT_EQ(split.dof, whole.dof);
  const rdyn::Chain chain = rdyn::load_chain(std::string(FOPID_MODELS_DIR) + "/" + urdf);
  std::mt19937_64 rng(8);
  for (int s = 0; s < kStates; ++s) {
    VectorXd q, qd, qdd;
    fopid_test::random_state(chain, rng, q, qd, qdd);
    ASSERT_LT(rel_error(split.mass(q), whole.mass(q)), 1e-12) << s;
    ASSERT_LT(rel_error(split.coriolis(q, qd), whole.coriolis(q, qd)), 1e-12) << s;
    ASSERT_LT(rel_error(split.gravity(q), whole.gravity(q)), 1e-12) << s;
    ASSERT_LT(rel_error(split.bias(q, qd), whole.bias(q, qd)), 1e-12) << s;
    ASSERT_LT(rel_error(split.inverse_dynamics(q, qd, qdd), whole.inverse_dynamics(q, qd, qdd)),
              1e-12)
        << s;
    MatrixXd m_split, m_whole;
    VectorXd b_split, b_whole;
    split.mass_and_bias(q, qd, &m_split, &b_split);
    whole.mass_and_bias(q, qd, &m_whole, &b_whole);
    ASSERT_LT(rel_error(m_split, m_whole), 1e-12) << s;
    ASSERT_LT(rel_error(b_split, b_whole), 1e-12) << s;
  }
}

namespace {

GENERATED_MODEL_OF(arm_7dof_split, arm_7dof)

INSTANTIATE_TYPED_TEST_SUITE_P(Arm7dofSplit, GeneratedTest, ::testing::Types<arm_7dof_split_model>);

TEST(SplitFunctions, AreCutIntoPiecesInTheDetailNamespace) {
  // Taking the address instantiates the pieces: they exist, and are templates on the scalar.
  EXPECT_NE(&arm_7dof_split::detail::coriolis_matrix_part0<double>, nullptr);
  EXPECT_NE(&arm_7dof_split::detail::coriolis_matrix_part5<double>, nullptr);
  EXPECT_NE(&arm_7dof_split::detail::mass_matrix_and_bias_part1<float>, nullptr);
}

TEST(SplitFunctions, MatchUnsplitCode) {
  expect_split_matches_whole(functions_of<arm_7dof_split_model>(), arm_7dof_functions(),
                             "arm_7dof.urdf");
}

// T = rdyn::sym::Expr through the split pieces: the expression they build evaluates to what the
// double code computes.
TEST(SplitFunctions, RunOnTheSymbolicScalar) {
  using rdyn::sym::Expr;
  constexpr int n = arm_7dof_split::kDof;
  rdyn::sym::Graph graph;
  std::vector<Expr> q(n), qd(n), b(n);
  for (int i = 0; i < n; ++i) {
    q[i] = graph.variable(i);
    qd[i] = graph.variable(n + i);
  }
  arm_7dof_split::bias(q.data(), qd.data(), b.data());
  std::vector<double> at(2 * n);
  for (int i = 0; i < 2 * n; ++i) at[i] = 0.3 * i - 1.1;
  double expected[n];
  const Eigen::VectorXd whole =
      arm_7dof_functions().bias(Eigen::Map<const Eigen::VectorXd>(at.data(), n),
                                Eigen::Map<const Eigen::VectorXd>(at.data() + n, n));
  for (int i = 0; i < n; ++i) expected[i] = whole(i);
  const std::vector<double> values = graph.evaluate(b, at);
  for (int i = 0; i < n; ++i)
    EXPECT_NEAR(values[i], expected[i], 1e-12 * (1.0 + std::abs(expected[i])));
}

TEST(ForwardDynamics, MatchesTheSolveOfMassMatrixAndBias_arm_7dof_split) {
  check_forward_dynamics<arm_7dof_split::kDof>(&arm_7dof_split::forward_dynamics<double>,
                                               &arm_7dof_split::mass_matrix_and_bias<double>,
                                               "arm_7dof_split");
}

}  // namespace
}  // namespace generated_test
