// The generated headers of every model in models/, against KDL (independent), the templated
// double algorithms (same math, not the same code path), each other (bias and
// inverse_dynamics against M, C, G) and, for the 2R arm, the textbook closed form.
#include <ceres/jet.h>
#include <gtest/gtest.h>
#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "../common/kdl_reference.hpp"
#include "../common/random_state.hpp"
#include "arm_7dof/arm_7dof.hpp"
#include "arm_7dof_split/arm_7dof_split.hpp"
#include "fanuc_m710ic70/fanuc_m710ic70.hpp"
#include "fanuc_m710ic70_split/fanuc_m710ic70_split.hpp"
#include "fixed_chain/fixed_chain.hpp"
#include "gripper_locked/gripper_locked.hpp"
#include "planar_2r/planar_2r.hpp"
#include "prismatic_rpy/prismatic_rpy.hpp"
#include "rdyn/algorithm/coriolis.hpp"
#include "rdyn/algorithm/crba.hpp"
#include "rdyn/algorithm/newton_euler.hpp"
#include "rdyn/algorithm/rnea.hpp"
#include "rdyn/symbolic/expr.hpp"
#include "rdyn/urdf_chain.hpp"
#include "triangle_allowed/triangle_allowed.hpp"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

constexpr int kStates = 1000;
constexpr double kRelTol = 1e-9;

double rel_error(const MatrixXd& a, const MatrixXd& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}

// Adapts one generated namespace, generated from models/URDF.urdf, to a common interface.
#define GENERATED_MODEL_OF(NS, URDF)                                                               \
  struct NS##_model {                                                                              \
    static constexpr const char* kName = #URDF;                                                    \
    static constexpr int kDof = NS::kDof;                                                          \
    static MatrixXd mass(const VectorXd& q) {                                                      \
      RowMajor m(kDof, kDof);                                                                      \
      NS::mass_matrix(q.data(), m.data());                                                         \
      return m;                                                                                    \
    }                                                                                              \
    static MatrixXd coriolis(const VectorXd& q, const VectorXd& qd) {                              \
      RowMajor c(kDof, kDof);                                                                      \
      NS::coriolis_matrix(q.data(), qd.data(), c.data());                                          \
      return c;                                                                                    \
    }                                                                                              \
    static VectorXd gravity(const VectorXd& q) {                                                   \
      VectorXd g(kDof);                                                                            \
      NS::gravity(q.data(), g.data());                                                             \
      return g;                                                                                    \
    }                                                                                              \
    static VectorXd bias(const VectorXd& q, const VectorXd& qd) {                                  \
      VectorXd b(kDof);                                                                            \
      NS::bias(q.data(), qd.data(), b.data());                                                     \
      return b;                                                                                    \
    }                                                                                              \
    static VectorXd inverse_dynamics(const VectorXd& q, const VectorXd& qd, const VectorXd& qdd) { \
      VectorXd tau(kDof);                                                                          \
      NS::inverse_dynamics(q.data(), qd.data(), qdd.data(), tau.data());                           \
      return tau;                                                                                  \
    }                                                                                              \
    static void inverse_dynamics_in_place(const VectorXd& q, const VectorXd& qd, VectorXd* qdd) {  \
      NS::inverse_dynamics(q.data(), qd.data(), qdd->data(), qdd->data());                         \
    }                                                                                              \
    static void bias_in_place(const VectorXd& q, VectorXd* qd) {                                   \
      NS::bias(q.data(), qd->data(), qd->data());                                                  \
    }                                                                                              \
    static void mass_and_bias(const VectorXd& q, const VectorXd& qd, MatrixXd* m, VectorXd* b) {   \
      RowMajor mm(kDof, kDof);                                                                     \
      b->resize(kDof);                                                                             \
      NS::mass_matrix_and_bias(q.data(), qd.data(), mm.data(), b->data());                         \
      *m = mm;                                                                                     \
    }                                                                                              \
    static VectorXd friction(const VectorXd& qd) {                                                 \
      VectorXd f(kDof);                                                                            \
      NS::friction(qd.data(), f.data());                                                           \
      return f;                                                                                    \
    }                                                                                              \
    template <class T>                                                                             \
    static void jet_mass(const T* q, T* m) {                                                       \
      NS::mass_matrix(q, m);                                                                       \
    }                                                                                              \
  };

#define GENERATED_MODEL(NS) GENERATED_MODEL_OF(NS, NS)

GENERATED_MODEL(fanuc_m710ic70)
GENERATED_MODEL(planar_2r)
GENERATED_MODEL(fixed_chain)
GENERATED_MODEL(prismatic_rpy)
GENERATED_MODEL(arm_7dof)
// Generated with a low --max-piece-ops (tests/codegen/CMakeLists.txt): every function of more
// than a few hundred operations is cut into pieces, so every test below also runs split code.
GENERATED_MODEL_OF(arm_7dof_split, arm_7dof)
GENERATED_MODEL_OF(fanuc_m710ic70_split, fanuc_m710ic70)

template <class Generated>
class GeneratedTest : public ::testing::Test {
 protected:
  void SetUp() override {
    chain_ = rdyn::load_chain(std::string(FOPID_MODELS_DIR) + "/" + Generated::kName + ".urdf");
    model_ = rdyn::make_model(chain_);
    ASSERT_EQ(chain_.dof(), Generated::kDof);
  }
  void random_state(std::mt19937_64& rng, VectorXd& q, VectorXd& qd, VectorXd& qdd) const {
    fopid_test::random_state(chain_, rng, q, qd, qdd);
  }
  rdyn::Chain chain_;
  rdyn::Model<double> model_;
};

using Models =
    ::testing::Types<fanuc_m710ic70_model, planar_2r_model, fixed_chain_model, prismatic_rpy_model,
                     arm_7dof_model, arm_7dof_split_model, fanuc_m710ic70_split_model>;
TYPED_TEST_SUITE(GeneratedTest, Models);

TYPED_TEST(GeneratedTest, MatchesKdl) {
  fopid_test::KdlReference kdl(this->chain_);
  std::mt19937_64 rng(1);
  for (int s = 0; s < kStates; ++s) {
    VectorXd q, qd, qdd;
    this->random_state(rng, q, qd, qdd);
    ASSERT_LT(rel_error(TypeParam::mass(q), kdl.mass(q)), kRelTol) << "state " << s;
    ASSERT_LT(rel_error(TypeParam::coriolis(q, qd) * qd, kdl.coriolis_times_velocity(q, qd)),
              kRelTol)
        << "state " << s;
    ASSERT_LT(rel_error(TypeParam::gravity(q), kdl.gravity(q)), kRelTol) << "state " << s;
  }
}

TYPED_TEST(GeneratedTest, MatchesTemplatedAlgorithms) {
  std::mt19937_64 rng(2);
  for (int s = 0; s < kStates; ++s) {
    VectorXd q, qd, qdd;
    this->random_state(rng, q, qd, qdd);
    const auto& model = this->model_;
    ASSERT_LT(rel_error(TypeParam::mass(q), rdyn::crba(model, q)), 1e-12);
    ASSERT_LT(rel_error(TypeParam::coriolis(q, qd), rdyn::coriolis_matrix(model, q, qd)), 1e-12);
    ASSERT_LT(rel_error(TypeParam::gravity(q), rdyn::gravity_torque(model, q)), 1e-12);
    ASSERT_LT(rel_error(TypeParam::bias(q, qd), rdyn::bias_torque(model, q, qd)), 1e-12);
    ASSERT_LT(rel_error(TypeParam::inverse_dynamics(q, qd, qdd), rdyn::rnea(model, q, qd, qdd)),
              1e-12);
  }
}

TYPED_TEST(GeneratedTest, BiasAndInverseDynamicsAgreeWithMassCoriolisGravity) {
  std::mt19937_64 rng(3);
  for (int s = 0; s < kStates; ++s) {
    VectorXd q, qd, qdd;
    this->random_state(rng, q, qd, qdd);
    const MatrixXd m = TypeParam::mass(q);
    const MatrixXd c = TypeParam::coriolis(q, qd);
    const VectorXd g = TypeParam::gravity(q);
    ASSERT_LT(rel_error(TypeParam::bias(q, qd), c * qd + g), kRelTol);
    ASSERT_LT(rel_error(TypeParam::inverse_dynamics(q, qd, qdd), m * qdd + c * qd + g), kRelTol);
    MatrixXd m2;
    VectorXd b2;
    TypeParam::mass_and_bias(q, qd, &m2, &b2);
    ASSERT_EQ((m2 - m).norm(), 0.0);
    ASSERT_LT(rel_error(b2, c * qd + g), kRelTol);
  }
}

// The formulations the generator emits (newton_euler.hpp), run on double, against the
// reference algorithms they replace in the generated code.
TYPED_TEST(GeneratedTest, EmittedFormulationsMatchReferenceAlgorithms) {
  std::mt19937_64 rng(6);
  const auto& model = this->model_;
  for (int s = 0; s < kStates; ++s) {
    VectorXd q, qd, qdd;
    this->random_state(rng, q, qd, qdd);
    ASSERT_LT(rel_error(rdyn::newton_euler(model, q, qd, qdd), rdyn::rnea(model, q, qd, qdd)),
              1e-12);
    const MatrixXd m = rdyn::crba_symmetric(model, q);
    ASSERT_LT(rel_error(m, rdyn::crba(model, q)), 1e-12);
    ASSERT_EQ((m - m.transpose()).norm(), 0.0);
  }
}

// Every input is read before the first output is written, so an output may share storage with
// an input (in-place use).
TYPED_TEST(GeneratedTest, OutputsMayAliasInputs) {
  std::mt19937_64 rng(7);
  VectorXd q, qd, qdd;
  this->random_state(rng, q, qd, qdd);
  const VectorXd tau = TypeParam::inverse_dynamics(q, qd, qdd);
  VectorXd in_place = qdd;  // q̈ in, τ out
  TypeParam::inverse_dynamics_in_place(q, qd, &in_place);
  EXPECT_EQ((in_place - tau).norm(), 0.0);
  VectorXd b = qd;  // q̇ in, C q̇ + G out
  TypeParam::bias_in_place(q, &b);
  EXPECT_EQ((b - TypeParam::bias(q, qd)).norm(), 0.0);
}

TYPED_TEST(GeneratedTest, FrictionFromUrdf) {
  const int n = TypeParam::kDof;
  VectorXd qd = VectorXd::LinSpaced(n, -1.0, 1.5);
  const VectorXd f = TypeParam::friction(qd);
  for (int i = 0; i < n; ++i) {
    const double sign = qd(i) > 0 ? 1.0 : (qd(i) < 0 ? -1.0 : 0.0);
    EXPECT_DOUBLE_EQ(
        f(i), this->chain_.joints[i].damping * qd(i) + this->chain_.joints[i].friction * sign);
  }
}

// The generated code compiles and runs with T = ceres::Jet: ∂M/∂q from the generated header
// equals the one from the templated algorithm.
TYPED_TEST(GeneratedTest, RunsOnJets) {
  constexpr int kMaxDof = 8;
  using Jet = ceres::Jet<double, kMaxDof>;
  const int n = TypeParam::kDof;
  std::mt19937_64 rng(4);
  VectorXd q, qd, qdd;
  this->random_state(rng, q, qd, qdd);
  std::vector<Jet> qj(n), mj(n * n);
  Eigen::Matrix<Jet, Eigen::Dynamic, 1> qv(n);
  for (int i = 0; i < n; ++i) qv(i) = qj[i] = Jet(q(i), i);
  TypeParam::jet_mass(qj.data(), mj.data());
  const auto reference = rdyn::crba(this->model_.template cast<Jet>(), qv);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      EXPECT_NEAR(mj[i * n + j].a, reference(i, j).a, 1e-12);
      EXPECT_LT((mj[i * n + j].v - reference(i, j).v).norm(), 1e-9);
    }
}

// Split against unsplit code of the same model: the pieces print the same operations in the
// same order, so the numbers agree to rounding (here: 1e-12 relative), for every function.
template <class Split, class Whole>
void expect_split_matches_whole(const char* urdf) {
  static_assert(Split::kDof == Whole::kDof);
  const rdyn::Chain chain = rdyn::load_chain(std::string(FOPID_MODELS_DIR) + "/" + urdf);
  std::mt19937_64 rng(8);
  for (int s = 0; s < kStates; ++s) {
    VectorXd q, qd, qdd;
    fopid_test::random_state(chain, rng, q, qd, qdd);
    ASSERT_LT(rel_error(Split::mass(q), Whole::mass(q)), 1e-12) << s;
    ASSERT_LT(rel_error(Split::coriolis(q, qd), Whole::coriolis(q, qd)), 1e-12) << s;
    ASSERT_LT(rel_error(Split::gravity(q), Whole::gravity(q)), 1e-12) << s;
    ASSERT_LT(rel_error(Split::bias(q, qd), Whole::bias(q, qd)), 1e-12) << s;
    ASSERT_LT(rel_error(Split::inverse_dynamics(q, qd, qdd), Whole::inverse_dynamics(q, qd, qdd)),
              1e-12)
        << s;
    MatrixXd m_split, m_whole;
    VectorXd b_split, b_whole;
    Split::mass_and_bias(q, qd, &m_split, &b_split);
    Whole::mass_and_bias(q, qd, &m_whole, &b_whole);
    ASSERT_LT(rel_error(m_split, m_whole), 1e-12) << s;
    ASSERT_LT(rel_error(b_split, b_whole), 1e-12) << s;
  }
}

TEST(SplitFunctions, AreCutIntoPiecesInTheDetailNamespace) {
  // Taking the address instantiates the pieces: they exist, and are templates on the scalar.
  EXPECT_NE(&arm_7dof_split::detail::coriolis_matrix_part0<double>, nullptr);
  EXPECT_NE(&arm_7dof_split::detail::coriolis_matrix_part9<double>, nullptr);
  EXPECT_NE(&arm_7dof_split::detail::mass_matrix_part1<float>, nullptr);
  EXPECT_NE(&fanuc_m710ic70_split::detail::inverse_dynamics_part4<double>, nullptr);
}

TEST(SplitFunctions, MatchUnsplitCode) {
  expect_split_matches_whole<arm_7dof_split_model, arm_7dof_model>("arm_7dof.urdf");
  expect_split_matches_whole<fanuc_m710ic70_split_model, fanuc_m710ic70_model>(
      "fanuc_m710ic70.urdf");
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
  arm_7dof::bias(at.data(), at.data() + n, expected);
  const std::vector<double> values = graph.evaluate(b, at);
  for (int i = 0; i < n; ++i)
    EXPECT_NEAR(values[i], expected[i], 1e-12 * (1.0 + std::abs(expected[i])));
}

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

// detail::sin_cos, which every generated function calls once for the sin and cos of all its
// joint angles: for double a vectorised reduction and polynomial (GCC, Clang), within 1 ulp of
// libm; 13 angles, so that every lane width (2, 4, 8) also has a partly filled vector.
double ulps(double got, double want) {
  if (got == want) return 0.0;
  return std::fabs(got - want) / std::ldexp(1.0, std::ilogb(want) - 52);
}

TEST(SinCos, DoubleIsWithinOneUlpOfLibm) {
  constexpr int kN = 13;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> joint(-10.0, 10.0), wide(-1e5, 1e5);
  double worst = 0.0;
  long differing = 0, total = 0;
  const auto check = [&](const double(&x)[kN]) {
    double s[kN], c[kN];
    fanuc_m710ic70::detail::sin_cos(x, s, c);
    for (int i = 0; i < kN; ++i) {
      const double ws = std::sin(x[i]), wc = std::cos(x[i]);
      worst = std::max({worst, ulps(s[i], ws), ulps(c[i], wc)});
      differing += (s[i] != ws) + (c[i] != wc);
      total += 2;
    }
  };
  double x[kN];
  for (int r = 0; r < 20000; ++r) {
    for (int i = 0; i < kN; ++i) x[i] = r % 2 ? joint(rng) : wide(rng);
    check(x);
  }
  // Next to multiples of π/2, where the reduction cancels most digits.
  for (int k = -300; k <= 300; k += 1) {
    const double a = k * M_PI_2;
    for (int i = 0; i < kN; ++i) x[i] = i % 3 == 0 ? a : std::nextafter(a, i % 3 == 1 ? 1e9 : -1e9);
    check(x);
  }
  EXPECT_LE(worst, 1.0);
  // Not libm's bits everywhere (else this test would not see the vectorised path at all).
  EXPECT_GT(differing, 0);
  EXPECT_LT(differing, total / 10);
}

TEST(SinCos, HugeNonFiniteAndZeroAnglesMatchLibm) {
  const double x[10] = {1e5 + 1.0, -3e7, 1e300, -HUGE_VAL, HUGE_VAL, NAN, 0.0, -0.0, 1e-310, 2.5};
  double s[10], c[10];
  fanuc_m710ic70::detail::sin_cos(x, s, c);
  for (int i = 0; i < 10; ++i) {
    const double ws = std::sin(x[i]), wc = std::cos(x[i]);
    if (std::isnan(ws)) {
      EXPECT_TRUE(std::isnan(s[i])) << x[i];
      EXPECT_TRUE(std::isnan(c[i])) << x[i];
      continue;
    }
    EXPECT_LE(ulps(s[i], ws), i < 6 ? 0.0 : 1.0) << x[i];  // beyond 1e5: libm itself
    EXPECT_LE(ulps(c[i], wc), i < 6 ? 0.0 : 1.0) << x[i];
    EXPECT_EQ(std::signbit(s[i]), std::signbit(ws)) << x[i];
  }
}

TEST(SinCos, OtherScalarsUseTheirOwnSinAndCos) {
  using Jet = ceres::Jet<double, 2>;
  const Jet x[3] = {Jet(0.3, 0), Jet(-2.0, 1), Jet(7.5)};
  Jet s[3], c[3];
  fanuc_m710ic70::detail::sin_cos(x, s, c);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(s[i], ceres::sin(x[i]));
    EXPECT_EQ(c[i], ceres::cos(x[i]));
  }
}

// forward_dynamics (M, C·q̇ + G and an unpivoted LDLᵀ in closed form) against Eigen's pivoted
// LDLᵀ solve of the fused call's M and C·q̇ + G; 1e-9 relative leaves room for cond(M)·eps.
template <int N>
void check_forward_dynamics(void (*fd)(const double*, const double*, const double*, double*),
                            void (*mb)(const double*, const double*, double*, double*),
                            const char* name) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int s = 0; s < 500; ++s) {
    Eigen::Matrix<double, N, 1> q, qd, tau, b, qdd;
    for (int i = 0; i < N; ++i) q(i) = u(rng), qd(i) = u(rng), tau(i) = 50.0 * u(rng);
    Eigen::Matrix<double, N, N, Eigen::RowMajor> m;
    mb(q.data(), qd.data(), m.data(), b.data());
    const Eigen::Matrix<double, N, 1> want = Eigen::Matrix<double, N, N>(m).ldlt().solve(tau - b);
    fd(q.data(), qd.data(), tau.data(), qdd.data());
    ASSERT_LT((qdd - want).norm() / std::max(1.0, want.norm()), kRelTol) << name << " state " << s;
  }
}

TEST(ForwardDynamics, MatchesTheSolveOfMassMatrixAndBias) {
  check_forward_dynamics<fanuc_m710ic70::kDof>(&fanuc_m710ic70::forward_dynamics<double>,
                                               &fanuc_m710ic70::mass_matrix_and_bias<double>,
                                               "fanuc");
  check_forward_dynamics<arm_7dof::kDof>(&arm_7dof::forward_dynamics<double>,
                                         &arm_7dof::mass_matrix_and_bias<double>, "arm_7dof");
  check_forward_dynamics<arm_7dof_split::kDof>(&arm_7dof_split::forward_dynamics<double>,
                                               &arm_7dof_split::mass_matrix_and_bias<double>,
                                               "arm_7dof_split");
  check_forward_dynamics<prismatic_rpy::kDof>(&prismatic_rpy::forward_dynamics<double>,
                                              &prismatic_rpy::mass_matrix_and_bias<double>,
                                              "prismatic_rpy");
  check_forward_dynamics<planar_2r::kDof>(&planar_2r::forward_dynamics<double>,
                                          &planar_2r::mass_matrix_and_bias<double>, "planar_2r");
}

}  // namespace
