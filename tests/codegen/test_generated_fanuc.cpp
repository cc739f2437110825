// Tests of the generated headers (tests/codegen/CMakeLists.txt: one test binary, test_generated,
// from several translation units, one or a few models each, so that they compile in parallel).
// This one: the Fanuc M-710iC/70 (6 DoF), and the sin_cos helper every header carries.
#include <bit>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "fanuc_m710ic70/fanuc_m710ic70.hpp"
#include "generated_common.hpp"

namespace generated_test {

namespace {

GENERATED_MODEL(fanuc_m710ic70)

}  // namespace

DoubleFunctions fanuc_m710ic70_functions() {
  return functions_of<fanuc_m710ic70_model>();
}

namespace {

INSTANTIATE_TYPED_TEST_SUITE_P(Fanuc, GeneratedTest, ::testing::Types<fanuc_m710ic70_model>);

TEST(ForwardDynamics, MatchesTheSolveOfMassMatrixAndBias_fanuc_m710ic70) {
  check_forward_dynamics<fanuc_m710ic70::kDof>(&fanuc_m710ic70::forward_dynamics<double>,
                                               &fanuc_m710ic70::mass_matrix_and_bias<double>,
                                               "fanuc");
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

// On x86 builds below AVX-512 the double overload runs on the widest lanes the CPU has (8 with
// AVX-512, 4 with AVX2, else the build's own), chosen at run time: every choice gives the
// bits of the portable 2-lane code, ordinary, huge, non-finite and signed-zero angles alike,
// in every lane position.
#if (defined(__x86_64__) || defined(__i386__)) && !defined(__AVX512F__)
TEST(SinCos, EveryInstructionSetGivesTheBitsOfThePortableCode) {
  namespace d = fanuc_m710ic70::detail;
  constexpr int kN = 11;
  const int widest = d::widest_sin_cos_lanes();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> joint(-10.0, 10.0), wide(-1e5, 1e5);
  const double special[] = {1e5 + 1.0, -3e7, 1e300, -HUGE_VAL, HUGE_VAL, NAN, 0.0, -0.0, 1e-310};
  using Variant = void (*)(const double(&)[kN], double(&)[kN], double(&)[kN]);
  std::vector<std::pair<const char*, Variant>> variants = {{"dispatched", &d::sin_cos<kN>}};
  if (widest >= 4) variants.emplace_back("AVX2", &d::sin_cos_with<4, kN>);
  if (widest == 8) variants.emplace_back("AVX-512", &d::sin_cos_with<8, kN>);
  long compared = 0;
  for (int r = 0; r < 6000; ++r) {
    double x[kN];
    for (int i = 0; i < kN; ++i) {
      x[i] = r % 2 ? joint(rng) : wide(rng);
      if (r % 7 == 0 && (i + r) % 4 == 0) x[i] = special[(i + r / 7) % 9];
    }
    double ps[kN], pc[kN];
    d::sin_cos_on_lanes<2>(x, ps, pc);
    for (const auto& [name, variant] : variants) {
      double s[kN], c[kN];
      variant(x, s, c);
      for (int i = 0; i < kN; ++i) {
        EXPECT_EQ(std::bit_cast<std::uint64_t>(s[i]), std::bit_cast<std::uint64_t>(ps[i]))
            << name << ", angle " << x[i];
        EXPECT_EQ(std::bit_cast<std::uint64_t>(c[i]), std::bit_cast<std::uint64_t>(pc[i]))
            << name << ", angle " << x[i];
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 6000L * kN * static_cast<long>(variants.size()));
  if (widest == 0) GTEST_SKIP() << "this CPU has neither AVX2 nor AVX-512";
}
#endif

// Every generated function, on double, on the widest vectors the CPU has (AVX-512, AVX2: the
// header's detail::body_on_widest_lanes), gives the bits of its portable body.
#if defined(FOPID_TEST_WHOLE_FUNCTION_LANES)
TEST(WholeFunctionLanes, EveryInstructionSetGivesTheBitsOfThePortableCode_fanuc_m710ic70) {
  EXPECT_WHOLE_FUNCTION_LANES_GIVE_PORTABLE_BITS(fanuc_m710ic70);
}
#endif

// A SIMD batch of doubles as detail::sin_cos recognises one (xsimd::batch<double, A> is one):
// value_type double, `size` lanes stored as doubles. No arithmetic is needed: sin_cos works on
// its lanes as vectors.
template <int W>
struct LaneBatch {
  using value_type = double;
  static constexpr std::size_t size = W;
  double lane[W];
};

// A batch gets, lane by lane, the bits the double overload gives the same angle (the scalar
// and the SIMD evaluations of the generated functions agree exactly): ordinary, huge,
// non-finite and signed-zero angles, in every lane position, for 2, 4 and 8 lanes.
template <int W>
void expect_batch_equals_double() {
  constexpr int kN = 7;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> joint(-10.0, 10.0), wide(-1e5, 1e5);
  const double special[] = {1e5 + 1.0, -3e7, 1e300, -HUGE_VAL, HUGE_VAL, NAN, 0.0, -0.0, 1e-310};
  long compared = 0;
  for (int r = 0; r < 3000; ++r) {
    LaneBatch<W> x[kN], s[kN], c[kN];
    double lanes[W][kN];
    for (int i = 0; i < kN; ++i) {
      for (int l = 0; l < W; ++l) {
        double v = r % 2 ? joint(rng) : wide(rng);
        if (r % 7 == 0 && (i + l + r) % 5 == 0) v = special[(i + l + r / 7) % 9];
        x[i].lane[l] = lanes[l][i] = v;
      }
    }
    static_assert(fanuc_m710ic70::detail::is_double_batch<LaneBatch<W>>::value);
    fanuc_m710ic70::detail::sin_cos(x, s, c);
    for (int l = 0; l < W; ++l) {
      double ws[kN], wc[kN];
      fanuc_m710ic70::detail::sin_cos(lanes[l], ws, wc);
      for (int i = 0; i < kN; ++i) {
        // Equal bits (NaN included: compare the representations).
        EXPECT_EQ(std::bit_cast<std::uint64_t>(s[i].lane[l]), std::bit_cast<std::uint64_t>(ws[i]))
            << W << " lanes, angle " << lanes[l][i];
        EXPECT_EQ(std::bit_cast<std::uint64_t>(c[i].lane[l]), std::bit_cast<std::uint64_t>(wc[i]))
            << W << " lanes, angle " << lanes[l][i];
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 3000L * kN * W);
}

TEST(SinCos, BatchesGetTheBitsOfTheDoubleOverload) {
  expect_batch_equals_double<2>();
  expect_batch_equals_double<4>();
  expect_batch_equals_double<8>();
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

}  // namespace
}  // namespace generated_test
