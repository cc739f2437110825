// Shared by the test_generated_*.cpp files (tests/codegen/CMakeLists.txt): the adapter of a
// generated namespace to a common interface, and the typed test suite every model runs
// (instantiated once per model, each in the translation unit that includes its header, so that
// the models' generated code compiles in parallel and each model's only once).
#pragma once

#include <ceres/jet.h>
#include <gtest/gtest.h>
#include <Eigen/Cholesky>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "../common/kdl_reference.hpp"
#include "../common/random_state.hpp"
#include "rdyn/algorithm/coriolis.hpp"
#include "rdyn/algorithm/crba.hpp"
#include "rdyn/algorithm/newton_euler.hpp"
#include "rdyn/algorithm/rnea.hpp"
#include "rdyn/urdf_chain.hpp"

namespace generated_test {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

inline constexpr int kStates = 1000;
inline constexpr double kRelTol = 1e-9;

inline double rel_error(const MatrixXd& a, const MatrixXd& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}

// The double functions of one generated model behind plain function pointers, so that a test in
// one translation unit can compare two models without compiling the other's code again.
struct DoubleFunctions {
  int dof;
  MatrixXd (*mass)(const VectorXd& q);
  MatrixXd (*coriolis)(const VectorXd& q, const VectorXd& qd);
  VectorXd (*gravity)(const VectorXd& q);
  VectorXd (*bias)(const VectorXd& q, const VectorXd& qd);
  VectorXd (*inverse_dynamics)(const VectorXd& q, const VectorXd& qd, const VectorXd& qdd);
  void (*mass_and_bias)(const VectorXd& q, const VectorXd& qd, MatrixXd* m, VectorXd* b);
};

template <class G>
DoubleFunctions functions_of() {
  return {G::kDof,          &G::mass, &G::coriolis, &G::gravity, &G::bias, &G::inverse_dynamics,
          &G::mass_and_bias};
}

// Defined in test_generated_arm_7dof.cpp and test_generated_fanuc.cpp.
DoubleFunctions arm_7dof_functions();
DoubleFunctions fanuc_m710ic70_functions();

// Split against unsplit code of the same model: the pieces print the same operations in the
// same order, so the numbers agree to rounding (here: 1e-12 relative), for every function.
void expect_split_matches_whole(const DoubleFunctions& split, const DoubleFunctions& whole,
                                const char* urdf);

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

// Whole functions on the CPU's widest vectors (the header's detail::body_on_widest_lanes):
// with GCC on an x86 build below AVX-512 a function's body runs, on double, as compiled for
// AVX-512 or AVX2 where the CPU has them. FOPID_TEST_WHOLE_FUNCTION_LANES: this build has those
// copies (the header's own condition).
#if defined(__GNUC__) && !defined(__clang__) && (defined(__x86_64__) || defined(__i386__)) && \
    !defined(__AVX512F__) && !defined(__AVX__)
#define FOPID_TEST_WHOLE_FUNCTION_LANES 1
#endif

// Every copy (avx512, avx2: callables with the body's parameters) that this CPU runs (`widest`:
// detail::widest_sin_cos_lanes()) gives every output bit of `portable`, the body as this
// translation unit compiles it, on 3000 states of N joints: ordinary values, large ones
// (beyond the vectorised sin/cos range, 1e6) and signed zeros. Inputs and outputs are arrays
// of N·N doubles (the largest output, M). Returns the doubles compared.
template <int N, int Inputs, int Outputs, class Portable, class Avx512, class Avx2>
long expect_lanes_give_portable_bits(const char* name, int widest, Portable portable, Avx512 avx512,
                                     Avx2 avx2) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  long compared = 0;
  for (int s = 0; s < 3000; ++s) {
    std::array<std::array<double, N * N>, Inputs> in{};
    for (auto& a : in) {
      for (int i = 0; i < N; ++i) a[i] = s % 50 == 0 && i == 1 ? 1e6 * u(rng) : u(rng);
      if (s % 97 == 0) a[0] = -0.0;
    }
    std::array<std::array<double, N * N>, Outputs> want{}, got{};
    const auto call = [&in](auto f, auto& out) {
      [&]<std::size_t... I, std::size_t... O>(std::index_sequence<I...>,
                                              std::index_sequence<O...>) {
        f(static_cast<const double*>(in[I].data())..., out[O].data()...);
      }
      (std::make_index_sequence<Inputs>(), std::make_index_sequence<Outputs>());
    };
    call(portable, want);
    for (int variant = 0; variant < 2; ++variant) {
      if (widest < (variant == 0 ? 8 : 4)) continue;
      got = {};
      if (variant == 0) call(avx512, got);
      if (variant == 1) call(avx2, got);
      for (int o = 0; o < Outputs; ++o) {
        for (int k = 0; k < N * N; ++k) {
          EXPECT_EQ(std::bit_cast<std::uint64_t>(got[o][k]),
                    std::bit_cast<std::uint64_t>(want[o][k]))
              << name << (variant == 0 ? " AVX-512" : " AVX2") << ", state " << s << ", output "
              << o << "[" << k << "]";
          ++compared;
        }
      }
    }
  }
  return compared;
}

}  // namespace generated_test

// The portable body of function NAME of the namespace aliased `d` and its AVX-512 and AVX2
// copies, as the three callables expect_lanes_give_portable_bits takes.
#define WHOLE_FUNCTION_VARIANTS(NAME)                             \
  [](auto... a) { d::NAME##_body::run<d::trig>(a...); },          \
      [](auto... a) { d::body_on_avx512<d::NAME##_body>(a...); }, \
      [](auto... a) { d::body_on_avx2<d::NAME##_body>(a...); }

// The seven functions of namespace NS through expect_lanes_give_portable_bits (inside a TEST).
#define EXPECT_WHOLE_FUNCTION_LANES_GIVE_PORTABLE_BITS(NS)                                        \
  do {                                                                                            \
    namespace d = NS::detail;                                                                     \
    using generated_test::expect_lanes_give_portable_bits;                                        \
    const int widest = d::widest_sin_cos_lanes();                                                 \
    constexpr int kN = NS::kDof;                                                                  \
    long compared = 0;                                                                            \
    compared += expect_lanes_give_portable_bits<kN, 1, 1>("mass_matrix", widest,                  \
                                                          WHOLE_FUNCTION_VARIANTS(mass_matrix));  \
    compared += expect_lanes_give_portable_bits<kN, 2, 1>(                                        \
        "coriolis_matrix", widest, WHOLE_FUNCTION_VARIANTS(coriolis_matrix));                     \
    compared += expect_lanes_give_portable_bits<kN, 1, 1>("gravity", widest,                      \
                                                          WHOLE_FUNCTION_VARIANTS(gravity));      \
    compared +=                                                                                   \
        expect_lanes_give_portable_bits<kN, 2, 1>("bias", widest, WHOLE_FUNCTION_VARIANTS(bias)); \
    compared += expect_lanes_give_portable_bits<kN, 3, 1>(                                        \
        "inverse_dynamics", widest, WHOLE_FUNCTION_VARIANTS(inverse_dynamics));                   \
    compared += expect_lanes_give_portable_bits<kN, 3, 1>(                                        \
        "forward_dynamics", widest, WHOLE_FUNCTION_VARIANTS(forward_dynamics));                   \
    compared += expect_lanes_give_portable_bits<kN, 2, 2>(                                        \
        "mass_matrix_and_bias", widest, WHOLE_FUNCTION_VARIANTS(mass_matrix_and_bias));           \
    if (widest == 0) GTEST_SKIP() << "this CPU has neither AVX2 nor AVX-512";                     \
    EXPECT_GT(compared, 0);                                                                       \
  } while (false)

// Adapts one generated namespace, generated from DIR/URDF.urdf, to a common interface.
#define GENERATED_MODEL_IN(NS, DIR, URDF)                                                          \
  struct NS##_model {                                                                              \
    static constexpr const char* kUrdf = DIR "/" #URDF ".urdf";                                    \
    static constexpr int kDof = NS::kDof;                                                          \
    using MatrixXd = Eigen::MatrixXd;                                                              \
    using VectorXd = Eigen::VectorXd;                                                              \
    using RowMajor = generated_test::RowMajor;                                                     \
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

#define GENERATED_MODEL_OF(NS, URDF) GENERATED_MODEL_IN(NS, FOPID_MODELS_DIR, URDF)
#define GENERATED_MODEL(NS) GENERATED_MODEL_OF(NS, NS)

namespace generated_test {

template <class Generated>
class GeneratedTest : public ::testing::Test {
 protected:
  void SetUp() override {
    chain_ = rdyn::load_chain(Generated::kUrdf);
    model_ = rdyn::make_model(chain_);
    ASSERT_EQ(chain_.dof(), Generated::kDof);
  }
  void random_state(std::mt19937_64& rng, VectorXd& q, VectorXd& qd, VectorXd& qdd) const {
    fopid_test::random_state(chain_, rng, q, qd, qdd);
  }
  rdyn::Chain chain_;
  rdyn::Model<double> model_;
};

TYPED_TEST_SUITE_P(GeneratedTest);

TYPED_TEST_P(GeneratedTest, MatchesKdl) {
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

TYPED_TEST_P(GeneratedTest, MatchesTemplatedAlgorithms) {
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

TYPED_TEST_P(GeneratedTest, BiasAndInverseDynamicsAgreeWithMassCoriolisGravity) {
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
    // The fused call and mass_matrix are each emitted in their own cheapest variant (body
    // frames, formulation), so their M agree to rounding, not bit for bit: at most 4.1e-16
    // relative measured (the Fanuc); where they are the same variant, exactly.
    ASSERT_LT(rel_error(m2, m), 2e-15);
    ASSERT_LT(rel_error(b2, c * qd + g), kRelTol);
  }
}

// The formulations the generator emits (newton_euler.hpp), run on double, against the
// reference algorithms they replace in the generated code.
TYPED_TEST_P(GeneratedTest, EmittedFormulationsMatchReferenceAlgorithms) {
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
TYPED_TEST_P(GeneratedTest, OutputsMayAliasInputs) {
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

TYPED_TEST_P(GeneratedTest, FrictionFromUrdf) {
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
TYPED_TEST_P(GeneratedTest, RunsOnJets) {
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

REGISTER_TYPED_TEST_SUITE_P(GeneratedTest, MatchesKdl, MatchesTemplatedAlgorithms,
                            BiasAndInverseDynamicsAgreeWithMassCoriolisGravity,
                            EmittedFormulationsMatchReferenceAlgorithms, OutputsMayAliasInputs,
                            FrictionFromUrdf, RunsOnJets);

}  // namespace generated_test
