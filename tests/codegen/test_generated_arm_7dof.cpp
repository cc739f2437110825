// Tests of the generated headers (tests/codegen/CMakeLists.txt: one test binary, test_generated,
// from several translation units, one or a few models each, so that they compile in parallel).
// This one: the 7-DoF arm.
#include "arm_7dof/arm_7dof.hpp"
#include "generated_common.hpp"

namespace generated_test {

namespace {

GENERATED_MODEL(arm_7dof)

}  // namespace

DoubleFunctions arm_7dof_functions() {
  return functions_of<arm_7dof_model>();
}

namespace {

INSTANTIATE_TYPED_TEST_SUITE_P(Arm7dof, GeneratedTest, ::testing::Types<arm_7dof_model>);

TEST(ForwardDynamics, MatchesTheSolveOfMassMatrixAndBias_arm_7dof) {
  check_forward_dynamics<arm_7dof::kDof>(&arm_7dof::forward_dynamics<double>,
                                         &arm_7dof::mass_matrix_and_bias<double>, "arm_7dof");
}

}  // namespace
}  // namespace generated_test
