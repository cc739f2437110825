// Tests of the generated headers (see test_generated_small.cpp): mass_matrix with the bodies'
// forces carried on vector lanes for double (urdf2dyn --mass-matrix-lanes always; docs/codegen.md,
// "Force carries on vector lanes"), on models where urdf2dyn would not choose them by itself:
// 1 force (2-lane vectors), 3 (4 lanes, a prismatic joint in prismatic_rpy), 5 and 6 (8 lanes).
// Every test of GeneratedTest applies (its references: KDL, the templated algorithms), and the
// lanes give the bits of the portable body on every instruction set.
#include "arm_7dof_lanes/arm_7dof_lanes.hpp"
#include "fanuc_m710ic70_lanes/fanuc_m710ic70_lanes.hpp"
#include "fixed_chain_lanes/fixed_chain_lanes.hpp"
#include "generated_common.hpp"
#include "planar_2r_lanes/planar_2r_lanes.hpp"
#include "prismatic_rpy_lanes/prismatic_rpy_lanes.hpp"

namespace generated_test {
namespace {

GENERATED_MODEL_OF(planar_2r_lanes, planar_2r)
GENERATED_MODEL_OF(fixed_chain_lanes, fixed_chain)
GENERATED_MODEL_OF(prismatic_rpy_lanes, prismatic_rpy)
GENERATED_MODEL_OF(fanuc_m710ic70_lanes, fanuc_m710ic70)
GENERATED_MODEL_OF(arm_7dof_lanes, arm_7dof)

using LaneModels =
    ::testing::Types<planar_2r_lanes_model, fixed_chain_lanes_model, prismatic_rpy_lanes_model,
                     fanuc_m710ic70_lanes_model, arm_7dof_lanes_model>;
INSTANTIATE_TYPED_TEST_SUITE_P(Lanes, GeneratedTest, LaneModels);

// For double, mass_matrix runs its lanes body; for T = long double, the scalar body of the same
// function, in more precision: the two agree to rounding, and the lanes' M is symmetric.
template <class Model, int N>
void expect_lanes_agree_with_the_scalar_body() {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  double worst = 0.0;
  for (int s = 0; s < 500; ++s) {
    double q[N], m[N * N];
    long double ql[N], ml[N * N];
    for (int i = 0; i < N; ++i) ql[i] = q[i] = u(rng);
    Model::mass_matrix(q, m);
    Model::mass_matrix(ql, ml);
    double scale = 0.0;
    for (int k = 0; k < N * N; ++k) scale = std::max(scale, std::abs(static_cast<double>(ml[k])));
    for (int k = 0; k < N * N; ++k) {
      worst = std::max(worst, std::abs(m[k] - static_cast<double>(ml[k])) / scale);
      EXPECT_EQ(m[k], m[(k % N) * N + k / N]) << "state " << s << ", M[" << k << "]";
    }
  }
  // Of the largest |M_ij|: 4.6e-16 measured on the Fanuc, 6.0e-16 on prismatic_rpy.
  EXPECT_LT(worst, 3e-15);
}

TEST(MassMatrixLanes, AgreeWithTheScalarBodyAndAreSymmetric) {
  struct Fanuc {
    static void mass_matrix(const double* q, double* m) { fanuc_m710ic70_lanes::mass_matrix(q, m); }
    static void mass_matrix(const long double* q, long double* m) {
      fanuc_m710ic70_lanes::mass_matrix(q, m);
    }
  };
  struct Prismatic {
    static void mass_matrix(const double* q, double* m) { prismatic_rpy_lanes::mass_matrix(q, m); }
    static void mass_matrix(const long double* q, long double* m) {
      prismatic_rpy_lanes::mass_matrix(q, m);
    }
  };
  expect_lanes_agree_with_the_scalar_body<Fanuc, fanuc_m710ic70_lanes::kDof>();
  expect_lanes_agree_with_the_scalar_body<Prismatic, prismatic_rpy_lanes::kDof>();
}

#if defined(FOPID_TEST_WHOLE_FUNCTION_LANES)
TEST(WholeFunctionLanes, EveryInstructionSetGivesTheBitsOfThePortableCode_force_lanes) {
  EXPECT_WHOLE_FUNCTION_LANES_GIVE_PORTABLE_BITS(fanuc_m710ic70_lanes);
  EXPECT_WHOLE_FUNCTION_LANES_GIVE_PORTABLE_BITS(prismatic_rpy_lanes);
  EXPECT_WHOLE_FUNCTION_LANES_GIVE_PORTABLE_BITS(planar_2r_lanes);
}
#endif

}  // namespace
}  // namespace generated_test
