// The symbolic core: hash-consing, the construction-time simplifications, constant folding,
// differentiation (against hand results and finite differences), evaluation against plain double
// arithmetic, use as an Eigen scalar, and the C++ emitter (golden text that is also compiled
// below for T = double and T = ceres::Jet, exact constant round trip, determinism, name checks).
// Deep chains (10^6 nodes) check that nothing recurses.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "rdyn/symbolic/balance.hpp"
#include "rdyn/symbolic/emit.hpp"
#include "rdyn/symbolic/expr.hpp"
#include "rdyn/symbolic/linear_fold.hpp"

namespace {

using rdyn::sym::balance_sums;
using rdyn::sym::emit_function_body;
using rdyn::sym::EmitStats;
using rdyn::sym::Expr;
using rdyn::sym::fold_linear;
using rdyn::sym::Graph;
using rdyn::sym::LinearFoldStats;
using rdyn::sym::Node;
using rdyn::sym::Op;
using rdyn::sym::operation_depth;

template <int R, int C>
using SymMatrix = Eigen::Matrix<Expr, R, C>;

bool is_constant(Expr e, double v) {
  return e.is_constant() && e.value() == v;
}

const Node& node_of(Expr e) {
  return e.graph()->node(e.id());
}

// ---------------------------------------------------------------------------------------------
// Expr basics and hash-consing

TEST(Expr, IsASmallTriviallyCopyableValue) {
  static_assert(std::is_trivially_copyable_v<Expr>);
  EXPECT_TRUE(is_constant(Expr(), 0.0));
  EXPECT_TRUE(is_constant(Expr(2.5), 2.5));
  const Expr from_int = 3;
  EXPECT_TRUE(is_constant(from_int, 3.0));
}

TEST(HashConsing, CommutativeOperandsGiveOneNode) {
  Graph g;
  const Expr a = g.variable(0);
  const Expr b = g.variable(1);
  EXPECT_TRUE(identical(a * b, b * a));
  EXPECT_TRUE(identical(a + b, b + a));
  EXPECT_TRUE(identical(2.0 * a, a * 2.0));
  EXPECT_TRUE(identical(a + 1.5, 1.5 + a));
  EXPECT_FALSE(identical(a - b, b - a));
  EXPECT_TRUE(identical(g.variable(0), a));
  EXPECT_TRUE(identical(sin(a), sin(a)));
  EXPECT_TRUE(identical(cos(a + b), cos(b + a)));
}

TEST(HashConsing, RebuildingAnExpressionAddsNoNodes) {
  Graph g;
  const Expr x = g.variable(0);
  const Expr y = g.variable(1);
  const auto build = [&] { return sin(x * y + 0.5) / (cos(x) - y) * sqrt(x * x + 1.0); };
  const Expr first = build();
  const std::size_t size = g.size();
  const Expr second = build();
  EXPECT_EQ(g.size(), size);
  EXPECT_TRUE(identical(first, second));
}

TEST(HashConsing, ConstantsAreDistinguishedByBits) {
  Graph g;
  const Expr x = g.variable(0);
  EXPECT_FALSE(identical(x / 3.0, x / 3.0000000000000004));
  EXPECT_TRUE(identical(x / 3.0, x / 3.0));
}

TEST(Graph, OperandsFromDifferentGraphsThrow) {
  Graph g;
  Graph h;
  EXPECT_THROW(g.variable(0) + h.variable(0), std::invalid_argument);
  EXPECT_THROW(g.variable(-1), std::invalid_argument);
}

TEST(Expr, OnlyConstantsCompare) {
  Graph g;
  EXPECT_TRUE(Expr(1.0) == 1.0);
  EXPECT_TRUE(Expr(1.0) != 2.0);
  EXPECT_THROW((void)(g.variable(0) == 0.0), std::logic_error);
  EXPECT_THROW((void)g.variable(0).value(), std::logic_error);
  EXPECT_THROW((void)Expr(1.0).id(), std::logic_error);
}

// ---------------------------------------------------------------------------------------------
// Simplification at construction

TEST(Simplify, ConstantFolding) {
  Graph g;
  EXPECT_TRUE(is_constant(Expr(2.0) + 3.0, 5.0));
  EXPECT_TRUE(is_constant(Expr(2.0) * 3.0 - 1.0, 5.0));
  EXPECT_TRUE(is_constant(Expr(1.0) / 4.0, 0.25));
  EXPECT_TRUE(is_constant(-Expr(2.0), -2.0));
  EXPECT_TRUE(is_constant(sin(Expr(0.0)), 0.0));
  EXPECT_TRUE(is_constant(cos(Expr(0.0)), 1.0));
  EXPECT_TRUE(is_constant(sqrt(Expr(2.0)), std::sqrt(2.0)));
  EXPECT_TRUE(is_constant(exp(Expr(1.0)) + log(Expr(2.0)) + tanh(Expr(0.5)),
                          std::exp(1.0) + std::log(2.0) + std::tanh(0.5)));
  EXPECT_EQ(g.size(), 0u);  // constants never touch a graph
}

TEST(Simplify, ZerosAndOnes) {
  Graph g;
  const Expr x = g.variable(0);
  EXPECT_TRUE(is_constant(x * 0.0, 0.0));
  EXPECT_TRUE(is_constant(0.0 * x, 0.0));
  EXPECT_TRUE(is_constant(x * -0.0, 0.0));
  EXPECT_TRUE(identical(x * 1.0, x));
  EXPECT_TRUE(identical(1.0 * x, x));
  EXPECT_TRUE(identical(x * -1.0, -x));
  EXPECT_EQ(node_of(x * -1.0).op, Op::kNeg);
  EXPECT_TRUE(identical(x + 0.0, x));
  EXPECT_TRUE(identical(0.0 + x, x));
  EXPECT_TRUE(identical(x - 0.0, x));
  EXPECT_TRUE(identical(0.0 - x, -x));
  EXPECT_TRUE(is_constant(x - x, 0.0));
  EXPECT_TRUE(identical(x / 1.0, x));
  EXPECT_TRUE(identical(x / -1.0, -x));
  EXPECT_TRUE(is_constant(0.0 / x, 0.0));
}

TEST(Simplify, Signs) {
  Graph g;
  const Expr x = g.variable(0);
  const Expr y = g.variable(1);
  EXPECT_TRUE(identical(-(-x), x));
  EXPECT_TRUE(identical(x + (-y), x - y));
  EXPECT_TRUE(identical((-y) + x, x - y));
  EXPECT_TRUE(identical(x - (-y), x + y));
  EXPECT_TRUE(identical((-x) - y, -(x + y)));
  EXPECT_TRUE(identical((-x) - (-y), y - x));
  EXPECT_TRUE(identical((-x) + (-y), -(x + y)));
  EXPECT_TRUE(identical(-(x - y), y - x));
  // x - y and y - x share one Sub node (the structurally smaller operand first), the other is
  // its negation.
  const bool x_first = g.precedes(x.id(), y.id());
  EXPECT_NE(x_first, g.precedes(y.id(), x.id()));
  const Expr sub = x_first ? x - y : y - x;
  const Expr negated = x_first ? y - x : x - y;
  EXPECT_EQ(node_of(sub).op, Op::kSub);
  EXPECT_EQ(node_of(negated).op, Op::kNeg);
  EXPECT_EQ(node_of(negated).a, sub.id());
  EXPECT_TRUE(identical(-(1.0 - x), x - 1.0));
  EXPECT_TRUE(identical(-(x - 1.0), 1.0 - x));
  EXPECT_TRUE(identical((-x) * (-y), x * y));
  EXPECT_TRUE(identical((-x) * y, -(x * y)));
  EXPECT_TRUE(identical(x * (-y), -(x * y)));
  EXPECT_TRUE(identical((-x) / y, -(x / y)));
  EXPECT_TRUE(identical(x / (-y), -(x / y)));
  EXPECT_TRUE(identical((-x) / (-y), x / y));
  EXPECT_TRUE(is_constant(x + (-x), 0.0));
  EXPECT_TRUE(identical(x + x, 2.0 * x));
  EXPECT_TRUE(identical(x - (-x), 2.0 * x));
  // Negative constants become subtractions, so x - 2 and x + (-2) are one node.
  EXPECT_TRUE(identical(x + -2.0, x - 2.0));
  EXPECT_TRUE(identical(x - -2.0, x + 2.0));
  EXPECT_TRUE(identical(-2.0 - x, -(x + 2.0)));
}

TEST(Simplify, ConstantFactorsCombineAndArePositive) {
  Graph g;
  const Expr x = g.variable(0);
  const Expr y = g.variable(1);
  const Expr six_x = 6.0 * x;
  const Node& n = node_of(six_x);
  ASSERT_EQ(n.op, Op::kMul);
  EXPECT_EQ(g.node(n.a).op, Op::kConstant);
  EXPECT_EQ(g.node(n.a).value, 6.0);
  EXPECT_EQ(n.b, x.id());

  EXPECT_TRUE(identical(2.0 * (3.0 * x), six_x));
  EXPECT_TRUE(identical((x * 2.0) * 3.0, six_x));
  // Between two nodes only signs move, constant factors stay (a shared 2x is not recomputed).
  const Expr two_x = 2.0 * x;
  const Expr three_y = 3.0 * y;
  const Node& p = node_of(two_x * three_y);
  EXPECT_EQ(p.op, Op::kMul);
  EXPECT_EQ(std::minmax(p.a, p.b), std::minmax(two_x.id(), three_y.id()));
  EXPECT_TRUE(identical(-2.0 * x, -(2.0 * x)));
  EXPECT_TRUE(identical(2.0 * (-x), -(2.0 * x)));
  EXPECT_TRUE(identical(-2.0 * (-3.0 * x), six_x));
  EXPECT_TRUE(identical((-2.0 * x) * y, -(two_x * y)));
  EXPECT_TRUE(identical(0.5 * (2.0 * x), x));
  EXPECT_TRUE(identical(-0.5 * (2.0 * x), -x));
  EXPECT_TRUE(identical(x - 2.0 * y, x + (-2.0) * y));
  EXPECT_TRUE(identical(x / 4.0, 0.25 * x));  // division by a power of two is exact
  EXPECT_EQ(node_of(x / 3.0).op, Op::kDiv);   // other divisions are kept

  // Constants whose product would underflow are not combined.
  const Expr tiny = 1e-300 * x;
  const Expr product = 1e-300 * tiny;
  ASSERT_EQ(node_of(product).op, Op::kMul);
  EXPECT_EQ(node_of(product).b, tiny.id());
  const std::vector<double> at{1e300};
  EXPECT_EQ(g.evaluate(product, at), 1e-300 * (1e-300 * 1e300));
}

TEST(Simplify, TrigOfOneArgumentIsOneNodeEach) {
  Graph g;
  const Expr q = g.variable(0);
  const std::size_t before = g.size();
  const Expr s = sin(q);
  const Expr c = cos(q);
  const Expr r = s * s + c * c + sin(q) * cos(q);
  (void)r;
  EXPECT_TRUE(identical(sin(q), s));
  EXPECT_TRUE(identical(cos(q), c));
  EXPECT_EQ(g.size(), before + 7);  // sin, cos, three products, two sums
}

// ---------------------------------------------------------------------------------------------
// Evaluation

// Random expression trees built twice, on double and on Expr, from the same choices.
struct Pair {
  double d;
  Expr e;
};

class RandomExpressions {
 public:
  // dyadic: keep every constant a short binary fraction (no sin or division of constants), so
  // that reassociating constant factors is exact.
  RandomExpressions(Graph& g, std::span<const double> values, std::vector<double> constants,
                    unsigned seed, bool dyadic)
      : g_(g), values_(values), constants_(std::move(constants)), rng_(seed), dyadic_(dyadic) {}

  Pair build(int depth) {
    std::uniform_int_distribution<int> pick(0, depth <= 0 ? 1 : 9);
    switch (pick(rng_)) {
      case 0: {
        const int i = std::uniform_int_distribution<int>(0, int(values_.size()) - 1)(rng_);
        return {values_[i], g_.variable(i)};
      }
      case 1: {
        const double c =
            constants_[std::uniform_int_distribution<std::size_t>(0, constants_.size() - 1)(rng_)];
        return {c, Expr(c)};
      }
      case 2:
      case 3: {
        const Pair x = build(depth - 1), y = build(depth - 1);
        return {x.d + y.d, x.e + y.e};
      }
      case 4: {
        const Pair x = build(depth - 1), y = build(depth - 1);
        return {x.d - y.d, x.e - y.e};
      }
      case 5:
      case 6: {
        const Pair x = build(depth - 1), y = build(depth - 1);
        return {x.d * y.d, x.e * y.e};
      }
      case 7: {
        const Pair x = build(depth - 1);
        return {-x.d, -x.e};
      }
      case 8: {
        const Pair x = build(depth - 1);
        if (dyadic_ && x.e.is_constant()) return x;
        return {std::sin(x.d), sin(x.e)};
      }
      default: {
        const Pair x = build(depth - 1), y = build(depth - 1);
        if (dyadic_ && (x.e.is_constant() || y.e.is_constant())) return {x.d / 2.0, x.e / 2.0};
        // Divisor bounded away from zero: 2 + cos(y) in [1, 3].
        return {x.d / (2.0 + std::cos(y.d)), x.e / (2.0 + cos(y.e))};
      }
    }
  }

 private:
  Graph& g_;
  std::span<const double> values_;
  std::vector<double> constants_;
  std::mt19937 rng_;
  bool dyadic_;
};

TEST(Evaluate, MatchesDoubleArithmeticExactlyWithPowerOfTwoConstants) {
  // With constants ±2^k every simplification is exact, so the graph reproduces the double
  // computation bit for bit (up to the sign of zero).
  const std::vector<double> values{0.3, -1.7, 2.9};
  for (unsigned seed = 0; seed < 300; ++seed) {
    Graph g;
    RandomExpressions random(g, values, {0.0, 1.0, -1.0, 2.0, 0.5, -4.0, 0.25}, seed,
                             /*dyadic=*/true);
    const Pair p = random.build(7);
    EXPECT_EQ(p.e.is_constant() ? p.e.value() : g.evaluate(p.e, values), p.d) << "seed " << seed;
  }
}

TEST(Evaluate, MatchesDoubleArithmeticWithArbitraryConstants) {
  const std::vector<double> values{0.3, -1.7, 2.9};
  for (unsigned seed = 0; seed < 300; ++seed) {
    Graph g;
    RandomExpressions random(g, values, {0.0, 1.0, -1.0, 0.1, -0.37, 3.3, 1e-3}, seed,
                             /*dyadic=*/false);
    const Pair p = random.build(7);
    const double v = p.e.is_constant() ? p.e.value() : g.evaluate(p.e, values);
    EXPECT_NEAR(v, p.d, 1e-12 * (1.0 + std::abs(p.d))) << "seed " << seed;
  }
}

TEST(Evaluate, BatchAndMissingVariables) {
  Graph g;
  const Expr x = g.variable(0);
  const Expr y = g.variable(1);
  const std::vector<Expr> outputs{x * y, Expr(4.0), x - 1.0};
  const std::vector<double> values{3.0, 5.0};
  EXPECT_EQ(g.evaluate(outputs, values), (std::vector<double>{15.0, 4.0, 2.0}));
  const std::vector<double> too_few{3.0};
  EXPECT_THROW(g.evaluate(x * y, too_few), std::out_of_range);
  EXPECT_EQ(g.evaluate(x - 1.0, too_few), 2.0);  // only needed variables are read
}

// ---------------------------------------------------------------------------------------------
// Differentiation

TEST(Derivative, Polynomial) {
  Graph g;
  const Expr x = g.variable(0);
  const Expr y = g.variable(1);
  const Expr f = x * x * x + 2.0 * x * y - 5.0 * y + 7.0;
  const Expr dfdx = g.derivative(f, x);
  const Expr dfdy = g.derivative(f, y);
  for (const auto& [xv, yv] : {std::pair{0.5, -1.5}, std::pair{-2.0, 3.0}}) {
    const std::vector<double> at{xv, yv};
    EXPECT_DOUBLE_EQ(g.evaluate(dfdx, at), 3.0 * xv * xv + 2.0 * yv);
    EXPECT_DOUBLE_EQ(g.evaluate(dfdy, at), 2.0 * xv - 5.0);
  }
  EXPECT_TRUE(is_constant(g.derivative(g.derivative(dfdy, y), x), 0.0));
  EXPECT_TRUE(is_constant(g.derivative(dfdy, x), 2.0));
  EXPECT_TRUE(is_constant(g.derivative(Expr(3.0), x), 0.0));
  EXPECT_TRUE(is_constant(g.derivative(y, x), 0.0));
  EXPECT_TRUE(is_constant(g.derivative(x, x), 1.0));
  EXPECT_THROW(g.derivative(f, x * y), std::invalid_argument);
}

TEST(Derivative, TrigMatchesHandResult) {
  Graph g;
  const Expr q = g.variable(0);
  // d/dq [sin q cos q] = cos²q − sin²q.
  const Expr d = g.derivative(sin(q) * cos(q), q);
  for (const double qv : {0.0, 0.3, -1.2, 2.5}) {
    const std::vector<double> at{qv};
    EXPECT_NEAR(g.evaluate(d, at), std::cos(2.0 * qv), 1e-15);
  }
  // Structure: d sin q / dq is the cos q node itself, d cos q / dq is −sin q.
  EXPECT_TRUE(identical(g.derivative(sin(q), q), cos(q)));
  EXPECT_TRUE(identical(g.derivative(cos(q), q), -sin(q)));
}

TEST(Derivative, MatchesFiniteDifferences) {
  Graph g;
  const Expr x = g.variable(0);
  const Expr y = g.variable(1);
  const Expr f =
      sqrt(1.0 + x * x) * exp(0.3 * y) / (2.0 + sin(x * y)) + log(2.0 + cos(x)) - tanh(x - y) * 0.7;
  const Expr gradient[2] = {g.derivative(f, x), g.derivative(f, y)};
  const double h = 1e-6;
  for (const auto& [xv, yv] : {std::pair{0.4, -0.9}, std::pair{1.3, 0.2}}) {
    for (int i = 0; i < 2; ++i) {
      std::vector<double> plus{xv, yv}, minus{xv, yv};
      plus[i] += h;
      minus[i] -= h;
      const double fd = (g.evaluate(f, plus) - g.evaluate(f, minus)) / (2.0 * h);
      const std::vector<double> at{xv, yv};
      EXPECT_NEAR(g.evaluate(gradient[i], at), fd, 1e-8);
    }
  }
}

TEST(Derivative, IsMemoisedAcrossCalls) {
  Graph g;
  const Expr x = g.variable(0);
  const Expr f = sin(x) * cos(x) + x * x;
  const Expr d1 = g.derivative(f, x);
  const std::size_t size = g.size();
  const Expr d2 = g.derivative(f, x);
  EXPECT_TRUE(identical(d1, d2));
  EXPECT_EQ(g.size(), size);
  // A larger expression reuses the derivative of its part f.
  const Expr d3 = g.derivative(f * 3.0, x);
  EXPECT_TRUE(identical(d3, 3.0 * d1));
}

// ---------------------------------------------------------------------------------------------
// Eigen

std::vector<double> random_values(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<double> v(n);
  for (double& x : v) x = u(rng);
  return v;
}

// A matrix of fresh variables (numbered from `first`) with their values in `numeric`.
template <int R, int C>
SymMatrix<R, C> variables(Graph& g, int first, const std::vector<double>& values,
                          Eigen::Matrix<double, R, C>* numeric) {
  SymMatrix<R, C> m;
  for (int k = 0; k < R * C; ++k) {
    m(k / C, k % C) = g.variable(first + k);
    (*numeric)(k / C, k % C) = values[first + k];
  }
  return m;
}

template <int R, int C>
Eigen::Matrix<double, R, C> evaluate(const Graph& g, const SymMatrix<R, C>& m,
                                     const std::vector<double>& values) {
  const std::vector<Expr> flat(m.data(), m.data() + m.size());
  const std::vector<double> v = g.evaluate(flat, values);
  return Eigen::Map<const Eigen::Matrix<double, R, C>>(v.data());
}

TEST(Eigen, ProductsCrossTransposeMatchDouble) {
  Graph g;
  const std::vector<double> values = random_values(200, 1);
  Eigen::Matrix3d a_d, b_d;
  Eigen::Vector3d u_d, v_d;
  const SymMatrix<3, 3> a = variables<3, 3>(g, 0, values, &a_d);
  const SymMatrix<3, 3> b = variables<3, 3>(g, 9, values, &b_d);
  const SymMatrix<3, 1> u = variables<3, 1>(g, 18, values, &u_d);
  const SymMatrix<3, 1> v = variables<3, 1>(g, 21, values, &v_d);

  EXPECT_TRUE((evaluate<3, 3>(g, a * b, values)).isApprox(a_d * b_d, 1e-14));
  EXPECT_TRUE(
      (evaluate<3, 3>(g, a.transpose() * b, values)).isApprox(a_d.transpose() * b_d, 1e-14));
  EXPECT_TRUE((evaluate<3, 1>(g, u.cross(v), values)).isApprox(u_d.cross(v_d), 1e-14));
  EXPECT_TRUE(
      (evaluate<3, 1>(g, a * u + v * Expr(2.0), values)).isApprox(a_d * u_d + v_d * 2.0, 1e-14));
  EXPECT_NEAR(g.evaluate(u.dot(v), values), u_d.dot(v_d), 1e-14);

  Eigen::Matrix<double, 6, 6> c_d, d_d;
  const SymMatrix<6, 6> c = variables<6, 6>(g, 24, values, &c_d);
  const SymMatrix<6, 6> d = variables<6, 6>(g, 60, values, &d_d);
  EXPECT_TRUE((evaluate<6, 6>(g, c * d, values)).isApprox(c_d * d_d, 1e-13));
}

TEST(Eigen, MixedDoubleAndExprAndDynamicSizes) {
  Graph g;
  const std::vector<double> values = random_values(20, 2);
  Eigen::Matrix3d a_d;
  const SymMatrix<3, 3> a = variables<3, 3>(g, 0, values, &a_d);
  const Eigen::Matrix3d k = Eigen::Matrix3d::Random();
  const SymMatrix<3, 3> mixed = k * a + a * k.transpose();
  const Eigen::Matrix3d mixed_d = k * a_d + a_d * k.transpose();
  EXPECT_TRUE((evaluate<3, 3>(g, mixed, values).isApprox(mixed_d, 1e-14)));

  using Dynamic = Eigen::Matrix<Expr, Eigen::Dynamic, Eigen::Dynamic>;
  Dynamic big = Dynamic::Identity(12, 12);
  big(3, 4) = a(0, 0);
  const Dynamic square = big * big;  // general (not coefficient-based) product path
  EXPECT_TRUE(is_constant(square(0, 0), 1.0));
  EXPECT_TRUE(is_constant(square(0, 1), 0.0));
  EXPECT_TRUE(identical(square(3, 4), 2.0 * a(0, 0)));
}

TEST(Eigen, RodriguesWithExactZeroAxisEntries) {
  Graph g;
  const Expr q = g.variable(0);
  const Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  const Eigen::Matrix3d k0 = axis * axis.transpose();
  const Eigen::Matrix3d k1 = Eigen::Matrix3d::Identity() - k0;
  Eigen::Matrix3d k2;
  k2 << 0, -axis.z(), axis.y(), axis.z(), 0, -axis.x(), -axis.y(), axis.x(), 0;
  const SymMatrix<3, 3> r = k0 + k1 * cos(q) + k2 * sin(q);
  EXPECT_TRUE(is_constant(r(2, 2), 1.0));
  EXPECT_TRUE(is_constant(r(0, 2), 0.0));
  EXPECT_TRUE(is_constant(r(2, 0), 0.0));
  EXPECT_TRUE(identical(r(0, 0), cos(q)));
  EXPECT_TRUE(identical(r(0, 1), -sin(q)));
  EXPECT_TRUE(identical(r(1, 0), sin(q)));
  // The same through casts (how the dynamics model stores its constants).
  const SymMatrix<3, 3> r2 = k0.cast<Expr>() + k1.cast<Expr>() * cos(q) + k2.cast<Expr>() * sin(q);
  for (int i = 0; i < 9; ++i) EXPECT_TRUE(identical(r2(i), r(i)));
  const std::vector<double> at{0.7};
  const Eigen::Matrix3d r_d = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_TRUE((evaluate<3, 3>(g, r, at).isApprox(r_d, 1e-15)));
  // R Rᵀ: the z row/column stays exact.
  const SymMatrix<3, 3> rrt = r * r.transpose();
  EXPECT_TRUE(is_constant(rrt(2, 2), 1.0));
  EXPECT_TRUE(is_constant(rrt(0, 2), 0.0));
}

// ---------------------------------------------------------------------------------------------
// Emitter

std::string emit(const Graph& g, const std::vector<Expr>& outputs,
                 const rdyn::sym::InputNames& inputs, EmitStats* stats = nullptr,
                 const rdyn::sym::EmitOptions& options = {}) {
  std::vector<std::string> lvalues;
  for (std::size_t k = 0; k < outputs.size(); ++k)
    lvalues.push_back("out[" + std::to_string(k) + "]");
  return emit_function_body(g, outputs, lvalues, inputs, stats, options);
}

// The tiny function of the golden test, built symbolically ...
std::vector<Expr> golden_outputs(Graph& g) {
  const Expr q = g.variable(0);
  const Expr qd = g.variable(1);
  const Expr kinetic = 0.5 * 2.5 * qd * qd;
  const Expr potential = 9.81 * (1.0 - cos(q));
  const Expr unused = sin(q * q);  // not an output: must not be emitted
  (void)unused;
  return {kinetic + potential, g.derivative(potential, q), Expr(0.0), -qd / 3.0, Expr(-1.5), qd};
}

// ... the text the emitter must print for it ...
constexpr const char* kGolden =
    "  const T t0 = 1.25 * qd[0];\n"
    "  const T t1 = qd[0] * t0;\n"
    "  const T c_q0 = cos(q[0]);\n"
    "  const T t2 = 1.0 - c_q0;\n"
    "  const T t3 = 9.81 * t2;\n"
    "  const T t4 = t1 + t3;\n"
    "  const T s_q0 = sin(q[0]);\n"
    "  const T t5 = 9.81 * s_q0;\n"
    "  const T t6 = qd[0] / 3.0;\n"
    "  const T t7 = -t6;\n"
    "  out[0] = t4;\n"
    "  out[1] = t5;\n"
    "  out[2] = T(0.0);\n"
    "  out[3] = t7;\n"
    "  out[4] = T(-1.5);\n"
    "  out[5] = qd[0];\n";

// ... and that text compiled, to check it is valid C++ for double and for ceres::Jet.
template <class T>
void golden_function(const T* q, const T* qd, T* out) {
  using std::cos;
  using std::sin;
  const T t0 = 1.25 * qd[0];
  const T t1 = qd[0] * t0;
  const T c_q0 = cos(q[0]);
  const T t2 = 1.0 - c_q0;
  const T t3 = 9.81 * t2;
  const T t4 = t1 + t3;
  const T s_q0 = sin(q[0]);
  const T t5 = 9.81 * s_q0;
  const T t6 = qd[0] / 3.0;
  const T t7 = -t6;
  out[0] = t4;
  out[1] = t5;
  out[2] = T(0.0);
  out[3] = t7;
  out[4] = T(-1.5);
  out[5] = qd[0];
}

TEST(Emit, GoldenTinyFunction) {
  Graph g;
  const std::vector<Expr> outputs = golden_outputs(g);
  EmitStats stats;
  const std::string body = emit(g, outputs, {"q[0]", "qd[0]"}, &stats);
  EXPECT_EQ(body, kGolden);
  EXPECT_EQ(stats.additions, 1u);
  EXPECT_EQ(stats.subtractions, 1u);
  EXPECT_EQ(stats.multiplications, 4u);
  EXPECT_EQ(stats.divisions, 1u);
  EXPECT_EQ(stats.negations, 1u);
  EXPECT_EQ(stats.calls, 2u);
  EXPECT_EQ(stats.sin_calls, 1u);
  EXPECT_EQ(stats.cos_calls, 1u);
  EXPECT_EQ(stats.operations, 10u);
  EXPECT_EQ(stats.temporaries, 10u);
}

TEST(Emit, CompiledGoldenMatchesTheGraphForDoubleAndJet) {
  Graph g;
  const std::vector<Expr> outputs = golden_outputs(g);
  const std::vector<double> at{0.8, -1.3};
  const std::vector<double> expected = g.evaluate(outputs, at);
  double out[6];
  golden_function(&at[0], &at[1], out);
  for (int k = 0; k < 6; ++k) EXPECT_EQ(out[k], expected[k]) << k;

  using Jet = ceres::Jet<double, 2>;
  const Jet q(at[0], 0);
  const Jet qd(at[1], 1);
  Jet jets[6];
  golden_function(&q, &qd, jets);
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(jets[k].a, expected[k]) << k;
    for (int i = 0; i < 2; ++i) {
      const Expr d = g.derivative(outputs[k], g.variable(i));
      EXPECT_NEAR(jets[k].v[i], g.evaluate(d, at), 1e-14) << k << " " << i;
    }
  }
}

TEST(Emit, NegativeConstantOperandsAreParenthesised) {
  Graph g;
  const Expr x = g.variable(0);
  const Expr product = -1e-300 * (1e-300 * x);  // the constants are not combined (underflow)
  EXPECT_EQ(emit(g, {product}, {"x[0]"}),
            "  const T t0 = 1e-300 * x[0];\n"
            "  const T t1 = (-1e-300) * t0;\n"
            "  out[0] = t1;\n");
}

TEST(Emit, NegatedDifferencesAreSwapped) {
  Graph g;
  const Expr x = g.variable(0);
  const Expr y = g.variable(1);
  const rdyn::sym::InputNames names{"x[0]", "y[0]"};
  EXPECT_EQ(emit(g, {y - x}, names),
            "  const T t0 = y[0] - x[0];\n"
            "  out[0] = t0;\n");
  EmitStats stats;
  EXPECT_EQ(emit(g, {y - x, x - y}, names, &stats),
            "  const T t0 = x[0] - y[0];\n"
            "  const T t1 = y[0] - x[0];\n"
            "  out[0] = t1;\n"
            "  out[1] = t0;\n");
  EXPECT_EQ(stats.subtractions, 2u);
  EXPECT_EQ(stats.negations, 0u);
}

// Built one statement at a time, so that node ids (and with them operand order) do not depend
// on the compiler's order of evaluation.
std::vector<Expr> depth_first_outputs(Expr x, Expr y) {
  const Expr yy = y * y;
  const Expr x1 = x + 1.0;
  const Expr difference = x - y;
  const Expr big = x1 * difference;
  const Expr sine = sin(x);
  const Expr product = sine * big;
  const Expr xy = x * y;
  const Expr negated = -(y - xy);
  return {yy + product, yy, x, Expr(2.0), negated};
}

// kDepthFirst: inputs read into locals first, then calls of inputs, then each output's tree
// depth first (larger argument first), each output stored as soon as it is known; outputs
// that are constants or inputs at the end. The same values as kCreation.
TEST(Emit, DepthFirstOrderReadsInputsFirstAndStoresOutputsEarly) {
  Graph g;
  const Expr x = g.variable(0);
  const Expr y = g.variable(1);
  const std::vector<Expr> outputs = depth_first_outputs(x, y);
  rdyn::sym::EmitOptions options;
  options.order = rdyn::sym::EmitOrder::kDepthFirst;
  EmitStats depth_first, creation;
  const rdyn::sym::InputNames names{"x[0]", "y[0]"};
  EXPECT_EQ(emit(g, outputs, names, &depth_first, options),
            "  const T i_x0 = x[0];\n"
            "  const T i_y0 = y[0];\n"
            "  const T s_x0 = sin(i_x0);\n"
            "  const T t0 = 1.0 + i_x0;\n"
            "  const T t1 = i_x0 - i_y0;\n"
            "  const T t2 = t0 * t1;\n"
            "  const T t3 = s_x0 * t2;\n"
            "  const T t4 = i_y0 * i_y0;\n"
            "  out[1] = t4;\n"
            "  const T t5 = t4 + t3;\n"
            "  out[0] = t5;\n"
            "  const T t6 = i_x0 * i_y0;\n"
            "  const T t7 = t6 - i_y0;\n"
            "  out[4] = t7;\n"
            "  out[2] = i_x0;\n"
            "  out[3] = T(2.0);\n");
  emit(g, outputs, names, &creation);
  EXPECT_EQ(depth_first.operations, creation.operations);
  EXPECT_EQ(depth_first.negations, 0u);
  // The emitted locals' prefix is not available to outputs.
  const std::vector<std::string> lvalue{"i_x[0]"};
  const std::vector<Expr> one{x + 1.0};
  EXPECT_THROW(emit_function_body(g, one, lvalue, {"x[0]"}, nullptr, options),
               std::invalid_argument);
}

// The kDepthFirst text above, compiled: the same values as the graph.
template <class T>
void depth_first_function(const T* x, const T* y, T* out) {
  using std::sin;
  const T i_x0 = x[0];
  const T i_y0 = y[0];
  const T s_x0 = sin(i_x0);
  const T t0 = 1.0 + i_x0;
  const T t1 = i_x0 - i_y0;
  const T t2 = t0 * t1;
  const T t3 = t2 * s_x0;
  const T t4 = i_y0 * i_y0;
  out[1] = t4;
  const T t5 = t4 + t3;
  out[0] = t5;
  const T t6 = i_x0 * i_y0;
  const T t7 = t6 - i_y0;
  out[4] = t7;
  out[2] = i_x0;
  out[3] = T(2.0);
}

TEST(Emit, DepthFirstTextComputesTheGraphsValues) {
  Graph g;
  const Expr x = g.variable(0);
  const Expr y = g.variable(1);
  const std::vector<Expr> outputs = depth_first_outputs(x, y);
  const std::vector<double> at{0.7, -1.3};
  double out[5];
  depth_first_function(&at[0], &at[1], out);
  const std::vector<double> expected = g.evaluate(outputs, at);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(out[k], expected[k]) << k;
  // In place: the output array is also the input array.
  double buffer[5] = {0.7, -1.3};
  depth_first_function(&buffer[0], &buffer[1], buffer);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(buffer[k], expected[k]) << k;
}

// A joint angle and its frame's offset, q + θ₀: the sum is named after its input and goes into
// the one sin_cos call with the plain inputs; two offsets of one input get two names.
std::vector<Expr> offset_input_outputs(Expr x, Expr y) {
  return {sin(x + 0.5) * cos(x + 0.5), sin(x - 0.25) + cos(y), cos(x) * x};
}

TEST(Emit, OffsetInputsAreNamedAndGoIntoTheOneSinCosCall) {
  Graph g;
  const std::vector<Expr> outputs = offset_input_outputs(g.variable(0), g.variable(1));
  rdyn::sym::EmitOptions options;
  options.order = rdyn::sym::EmitOrder::kDepthFirst;
  options.sin_cos_function = "detail::sin_cos";
  EmitStats batched, unbatched, creation;
  const rdyn::sym::InputNames names{"q[0]", "q[1]"};
  EXPECT_EQ(emit(g, outputs, names, &batched, options),
            "  const T i_q0 = q[0];\n"
            "  const T i_q1 = q[1];\n"
            "  const T i_q0_offset = 0.5 + i_q0;\n"
            "  const T i_q0_offset2 = i_q0 - 0.25;\n"
            "  const T i_all[4] = {i_q0, i_q0_offset, i_q0_offset2, i_q1};\n"
            "  T s_all[4], c_all[4];\n"
            "  detail::sin_cos(i_all, s_all, c_all);\n"
            "  const T c_q0 = c_all[0];\n"
            "  const T s_q0_offset = s_all[1];\n"
            "  const T c_q0_offset = c_all[1];\n"
            "  const T s_q0_offset2 = s_all[2];\n"
            "  const T c_q1 = c_all[3];\n"
            "  const T t0 = c_q0_offset * s_q0_offset;\n"
            "  out[0] = t0;\n"
            "  const T t1 = c_q1 + s_q0_offset2;\n"
            "  out[1] = t1;\n"
            "  const T t2 = i_q0 * c_q0;\n"
            "  out[2] = t2;\n");
  options.sin_cos_function.clear();
  EXPECT_EQ(emit(g, outputs, names, &unbatched, options),
            "  const T i_q0 = q[0];\n"
            "  const T i_q1 = q[1];\n"
            "  const T c_q0 = cos(i_q0);\n"
            "  const T i_q0_offset = 0.5 + i_q0;\n"
            "  const T s_q0_offset = sin(i_q0_offset);\n"
            "  const T c_q0_offset = cos(i_q0_offset);\n"
            "  const T i_q0_offset2 = i_q0 - 0.25;\n"
            "  const T s_q0_offset2 = sin(i_q0_offset2);\n"
            "  const T c_q1 = cos(i_q1);\n"
            "  const T t0 = c_q0_offset * s_q0_offset;\n"
            "  out[0] = t0;\n"
            "  const T t1 = c_q1 + s_q0_offset2;\n"
            "  out[1] = t1;\n"
            "  const T t2 = i_q0 * c_q0;\n"
            "  out[2] = t2;\n");
  emit(g, outputs, names, &creation);
  // The offsets count as operations however they are printed: x + 0.5, x − 0.25 and the sum.
  EXPECT_EQ(batched.operations, unbatched.operations);
  EXPECT_EQ(batched.operations, creation.operations);
  EXPECT_EQ(batched.additions + batched.subtractions, 3u);
  EXPECT_EQ(batched.sin_calls + batched.cos_calls, 5u);
}

// The batched text above, compiled (sin_cos here one angle after the other): the same values
// as the graph.
namespace offset_input {
template <class T, int N>
void sin_cos(const T (&x)[N], T (&s)[N], T (&c)[N]) {
  for (int k = 0; k < N; ++k) s[k] = std::sin(x[k]), c[k] = std::cos(x[k]);
}
template <class T>
void function(const T* q, T* out) {
  namespace detail = offset_input;
  const T i_q0 = q[0];
  const T i_q1 = q[1];
  const T i_q0_offset = 0.5 + i_q0;
  const T i_q0_offset2 = i_q0 - 0.25;
  const T i_all[4] = {i_q0, i_q0_offset, i_q0_offset2, i_q1};
  T s_all[4], c_all[4];
  detail::sin_cos(i_all, s_all, c_all);
  const T c_q0 = c_all[0];
  const T s_q0_offset = s_all[1];
  const T c_q0_offset = c_all[1];
  const T s_q0_offset2 = s_all[2];
  const T c_q1 = c_all[3];
  const T t0 = c_q0_offset * s_q0_offset;
  out[0] = t0;
  const T t1 = c_q1 + s_q0_offset2;
  out[1] = t1;
  const T t2 = i_q0 * c_q0;
  out[2] = t2;
}
}  // namespace offset_input

TEST(Emit, OffsetInputTextComputesTheGraphsValues) {
  Graph g;
  const std::vector<Expr> outputs = offset_input_outputs(g.variable(0), g.variable(1));
  const std::vector<double> at{0.7, -1.3};
  double out[3];
  offset_input::function(at.data(), out);
  const std::vector<double> expected = g.evaluate(outputs, at);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(out[k], expected[k]) << k;
}

TEST(Emit, OptionsChangeIndentAndScalar) {
  Graph g;
  const Expr x = g.variable(0);
  rdyn::sym::EmitOptions options;
  options.indent = "    ";
  options.scalar = "Scalar";
  EXPECT_EQ(emit(g, {x * x, Expr(2.0)}, {"x[0]"}, nullptr, options),
            "    const Scalar t0 = x[0] * x[0];\n"
            "    out[0] = t0;\n"
            "    out[1] = Scalar(2.0);\n");
  options.indent = "  ;";
  EXPECT_THROW(emit(g, {x}, {"x[0]"}, nullptr, options), std::invalid_argument);
}

TEST(Emit, ConstantsRoundTripExactly) {
  const double cases[] = {0.1,
                          1e-300,
                          1e300,
                          5e-324,
                          -0.0,
                          0.0,
                          1.0,
                          -2.0,
                          100.0,
                          1e22,
                          0.30000000000000004,
                          1.0 / 3.0,
                          std::numeric_limits<double>::max(),
                          std::numeric_limits<double>::min(),
                          -std::numeric_limits<double>::denorm_min()};
  for (const double v : cases) {
    const std::string text = rdyn::sym::double_literal(v);
    EXPECT_NE(text.find_first_of(".e"), std::string::npos) << text;  // a floating literal
    double back = 0.0;
    const auto result = std::from_chars(text.data(), text.data() + text.size(), back);
    EXPECT_EQ(result.ptr, text.data() + text.size()) << text;
    EXPECT_EQ(std::bit_cast<std::uint64_t>(back), std::bit_cast<std::uint64_t>(v)) << text;
  }
  EXPECT_EQ(rdyn::sym::double_literal(1.0), "1.0");
  EXPECT_EQ(rdyn::sym::double_literal(-0.0), "-0.0");
  EXPECT_EQ(rdyn::sym::double_literal(1e300), "1e+300");
  EXPECT_THROW(rdyn::sym::double_literal(std::numeric_limits<double>::quiet_NaN()),
               std::invalid_argument);
  EXPECT_THROW(rdyn::sym::double_literal(std::numeric_limits<double>::infinity()),
               std::invalid_argument);
}

TEST(Emit, IsDeterministic) {
  const auto build_and_emit = [] {
    Graph g;
    const std::vector<double> values = random_values(40, 3);
    Eigen::Matrix<double, 6, 6> numeric;
    const SymMatrix<6, 6> a = variables<6, 6>(g, 0, values, &numeric);
    const SymMatrix<6, 6> p = a * a.transpose();
    std::vector<Expr> outputs(p.data(), p.data() + p.size());
    outputs.push_back(sin(a(0, 0)) * cos(a(1, 1)));
    rdyn::sym::InputNames names;
    for (int i = 0; i < 36; ++i) names.push_back("p[" + std::to_string(i) + "]");
    return emit(g, outputs, names);
  };
  const std::string first = build_and_emit();
  EXPECT_EQ(build_and_emit(), first);
  Graph g;
  const Expr x = g.variable(0);
  const std::vector<Expr> outputs{sin(x) * x + 1.0};
  EXPECT_EQ(emit(g, outputs, {"x[0]"}), emit(g, outputs, {"x[0]"}));
}

// C++ leaves the order in which the operands of `a*b + c*d` are evaluated to the compiler, so
// the generator built by g++ and by clang creates the same nodes in different orders. The graph
// and the emitted text must not depend on it: the same random expressions built in two
// different creation orders (variables created backwards, each expression's arguments built in
// a random topological order, the second operand of a pair first) give the same text, with the
// sin/cos batch, negated differences and constant factors in play.
TEST(Emit, DoesNotDependOnTheOrderNodesWereCreatedIn) {
  struct Recipe {
    int op;  // 0 +, 1 -, 2 *, 3 /, 4 neg, 5 sin, 6 cos, 7 constant times
    int a, b;
    double constant;
  };
  constexpr int kVariables = 5;
  std::mt19937 random(11);
  std::vector<Recipe> recipes;  // recipe k refers to earlier ones; 0..kVariables-1: variables
  for (int k = 0; k < kVariables; ++k) recipes.push_back({-1, k, 0, 0.0});
  for (int k = kVariables; k < 400; ++k) {
    const int op = std::uniform_int_distribution<int>(0, 7)(random);
    // sin and cos of inputs only (the emitter's batch), otherwise any earlier recipe.
    const int limit = (op == 5 || op == 6) ? kVariables - 1 : k - 1;
    const int a = std::uniform_int_distribution<int>(0, limit)(random);
    const int b = std::uniform_int_distribution<int>(0, k - 1)(random);
    const double constant = std::uniform_int_distribution<int>(-3, 3)(random) * 0.75 + 0.5;
    recipes.push_back({op, a, b, constant});
  }
  const auto build = [&recipes](Graph& g, bool shuffled, std::uint32_t seed) {
    std::vector<Expr> value(recipes.size());
    std::vector<bool> done(recipes.size(), false);
    std::mt19937 order(seed);
    if (shuffled) {
      for (int k = kVariables; k-- > 0;) value[k] = g.variable(k);
    } else {
      for (int k = 0; k < kVariables; ++k) value[k] = g.variable(k);
    }
    for (int k = 0; k < kVariables; ++k) done[k] = true;
    // Depth first from every recipe, visiting the two arguments in a random order.
    const auto make = [&](int root) {
      std::vector<std::pair<int, bool>> stack{{root, false}};
      while (!stack.empty()) {
        const auto [k, expanded] = stack.back();
        if (done[k]) {
          stack.pop_back();
          continue;
        }
        const Recipe& r = recipes[k];
        if (!expanded) {
          stack.back().second = true;
          int first = r.a, second = r.b;
          if (shuffled && order() % 2) std::swap(first, second);
          stack.push_back({second, false});
          stack.push_back({first, false});
          continue;
        }
        stack.pop_back();
        const Expr x = value[r.a], y = value[r.b];
        switch (r.op) {
          case 0:
            value[k] = x + y;
            break;
          case 1:
            value[k] = x - y;
            break;
          case 2:
            value[k] = x * y;
            break;
          case 3:
            value[k] = x / (y * y + 1.0);
            break;
          case 4:
            value[k] = -x;
            break;
          case 5:
            value[k] = sin(x);
            break;
          case 6:
            value[k] = cos(x);
            break;
          default:
            value[k] = r.constant * x;
            break;
        }
        done[k] = true;
      }
    };
    std::vector<int> roots(recipes.size());
    for (std::size_t k = 0; k < roots.size(); ++k) roots[k] = static_cast<int>(k);
    if (shuffled) std::shuffle(roots.begin(), roots.end(), order);
    for (const int k : roots) make(k);
    return std::vector<Expr>(value.end() - 40, value.end());  // the last 40 as outputs
  };
  rdyn::sym::EmitOptions options;
  options.order = rdyn::sym::EmitOrder::kDepthFirst;
  options.sin_cos_function = "detail::sin_cos";
  rdyn::sym::InputNames names;
  for (int k = 0; k < kVariables; ++k) names.push_back("q[" + std::to_string(k) + "]");
  const std::vector<double> point = random_values(kVariables, 5);
  Graph reference_graph;
  const std::vector<Expr> reference = build(reference_graph, false, 0);
  const std::string reference_text = emit(reference_graph, reference, names, nullptr, options);
  const std::vector<double> reference_values = reference_graph.evaluate(reference, point);
  for (std::uint32_t seed = 1; seed <= 4; ++seed) {
    Graph g;
    const std::vector<Expr> outputs = build(g, true, seed);
    EXPECT_EQ(emit(g, outputs, names, nullptr, options), reference_text) << "seed " << seed;
    EXPECT_EQ(g.evaluate(outputs, point), reference_values) << "seed " << seed;
  }
  // The linear folding pass too: it rebuilds in structural order, so its output does not
  // depend on the creation order either.
  Graph folded_reference_graph;
  const std::vector<Expr> folded_reference =
      fold_linear(reference_graph, reference, folded_reference_graph);
  const std::string folded_text =
      emit(folded_reference_graph, folded_reference, names, nullptr, options);
  for (std::uint32_t seed = 1; seed <= 4; ++seed) {
    Graph g, folded_graph;
    const std::vector<Expr> outputs = build(g, true, seed);
    const std::vector<Expr> folded = fold_linear(g, outputs, folded_graph);
    EXPECT_EQ(emit(folded_graph, folded, names, nullptr, options), folded_text) << "seed " << seed;
  }
}

TEST(Emit, RejectsBadNamesAndMismatchedOutputs) {
  Graph g;
  const Expr x = g.variable(0);
  const std::vector<Expr> one{x + 1.0};
  for (const char* bad : {"q", "q[]", "Q[0]", "q[0]]", "q[0];", "q0[1]", "_q[0]", "q__d[0]",
                          "q[0] + 1", "q[-1]", "q [0]", "q_[0]"}) {
    EXPECT_THROW(emit(g, one, {bad}), std::invalid_argument) << bad;
  }
  EXPECT_NO_THROW(emit(g, one, {"q_ref[12]"}));
  EXPECT_THROW(emit(g, {x, x}, {"q[0]", "q[0]"}), std::invalid_argument);  // duplicate
  EXPECT_THROW(emit(g, one, {}), std::invalid_argument);                   // unnamed variable

  const std::vector<std::string> good{"x[0]"};
  for (const char* bad : {"out", "t3[0]", "s_q[0]", "c_x[1]", "out[0] = 1; x", "out[a]", "M(1,",
                          "M(1, 2, 3)", "1M[0]", "o__ut[0]", "w[0]"}) {
    const std::vector<std::string> lvalue{bad};
    EXPECT_THROW(emit_function_body(g, one, lvalue, good, nullptr), std::invalid_argument) << bad;
  }
  for (const char* ok : {"M[3]", "tau[0]", "M(1, 2)", "M(1,2)", "v(4)", "A[1][2]", "t[0]"}) {
    const std::vector<std::string> lvalue{ok};
    EXPECT_NO_THROW(emit_function_body(g, one, lvalue, good, nullptr)) << ok;
  }
  const std::vector<std::string> two{"out[0]", "out[1]"};
  EXPECT_THROW(emit_function_body(g, one, two, good, nullptr), std::invalid_argument);
  Graph other;
  const std::vector<Expr> foreign{other.variable(0)};
  EXPECT_THROW(emit_function_body(g, foreign, good, good, nullptr), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Splitting a body into pieces (EmitOptions::max_piece_operations)

// Runs emitted pieces as text, one scope per piece in call order, with a shared scratch array,
// and fails the test if a name is read before it is defined in its piece, defined twice, or
// loaded from a scratch slot that does not hold it. Understands exactly what the emitter
// prints: `const T a = b op c;`, `-b`, `f(b)`, `b`, and `lvalue = b;`.
class PieceRunner {
 public:
  PieceRunner(std::map<std::string, double> inputs, std::size_t outputs, std::size_t scratch)
      : inputs_(std::move(inputs)), out_(outputs, std::nan("")), w_(scratch), held_(scratch) {}

  void run(const std::string& piece) {
    locals_.clear();
    std::istringstream lines(piece);
    for (std::string line; std::getline(lines, line);) statement(line.substr(2));
  }
  const std::vector<double>& outputs() const { return out_; }
  std::size_t operation_lines = 0;  // in the last piece run

 private:
  static std::size_t index_of(const std::string& lvalue) {
    return std::stoul(lvalue.substr(lvalue.find('[') + 1));
  }

  void statement(const std::string& line) {
    ASSERT_EQ(line.back(), ';') << line;
    const std::size_t eq = line.find(" = ");
    ASSERT_NE(eq, std::string::npos) << line;
    std::string lhs = line.substr(0, eq);
    const std::string rhs = line.substr(eq + 3, line.size() - eq - 4);
    if (lhs.starts_with("const T ")) {
      lhs = lhs.substr(8);
      ASSERT_EQ(locals_.count(lhs), 0u) << "defined twice: " << line;
      if (rhs.starts_with("w[")) {
        ASSERT_EQ(held_[index_of(rhs)], lhs) << "slot does not hold it: " << line;
      } else if (inputs_.count(rhs) == 0) {
        ++operation_lines;
      }
      locals_[lhs] = value(rhs);
    } else if (lhs.starts_with("w[")) {
      held_[index_of(lhs)] = rhs;
      w_[index_of(lhs)] = operand(rhs);
    } else {
      out_[index_of(lhs)] = value(rhs);
    }
  }

  double value(const std::string& e) {
    if (e.starts_with("T(")) return operand(e.substr(2, e.size() - 3));
    const std::size_t space = e.find(' ');
    if (space != std::string::npos) {
      const double a = operand(e.substr(0, space)), b = operand(e.substr(space + 3));
      switch (e[space + 1]) {
        case '+':
          return a + b;
        case '-':
          return a - b;
        case '*':
          return a * b;
        default:
          return a / b;
      }
    }
    if (e[0] == '-' && !std::isdigit(static_cast<unsigned char>(e[1])))
      return -operand(e.substr(1));
    if (e.starts_with("sin(")) return std::sin(operand(e.substr(4, e.size() - 5)));
    if (e.starts_with("cos(")) return std::cos(operand(e.substr(4, e.size() - 5)));
    return operand(e);
  }

  double operand(const std::string& e) {
    if (e.starts_with("w[")) return w_[index_of(e)];
    if (e[0] == '(') return std::stod(e.substr(1, e.size() - 2));
    if (std::isdigit(static_cast<unsigned char>(e[0]))) return std::stod(e);
    if (inputs_.count(e)) return inputs_.at(e);
    EXPECT_EQ(locals_.count(e), 1u) << "used before it is defined in this piece: " << e;
    return locals_[e];
  }

  std::map<std::string, double> inputs_;
  std::vector<double> out_, w_;
  std::vector<std::string> held_;  // which name each scratch slot holds
  std::map<std::string, double> locals_;
};

// A graph with plenty of sharing across outputs: the 6×6 product A Aᵀ, sin and cos of inputs.
std::vector<Expr> shared_outputs(Graph& g, std::vector<double>* at) {
  std::vector<Expr> a;
  for (int i = 0; i < 12; ++i) {
    a.push_back(g.variable(i));
    at->push_back(0.1 * i - 0.45);
  }
  std::vector<Expr> outputs;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      Expr sum(0.0);
      for (int k = 0; k < 2; ++k) sum = sum + sin(a[i + 6 * k]) * cos(a[j + 6 * k]) * a[i];
      outputs.push_back(sum);
    }
  outputs.push_back(a[3]);       // an input
  outputs.push_back(Expr(2.0));  // a constant
  outputs.push_back(-(a[0] - outputs[5]));
  return outputs;
}

rdyn::sym::EmittedBody emit_pieces(const Graph& g, const std::vector<Expr>& outputs,
                                   const rdyn::sym::InputNames& inputs, EmitStats* stats,
                                   const rdyn::sym::EmitOptions& options) {
  std::vector<std::string> lvalues;
  for (std::size_t k = 0; k < outputs.size(); ++k)
    lvalues.push_back("out[" + std::to_string(k) + "]");
  return rdyn::sym::emit_function_pieces(g, outputs, lvalues, inputs, stats, options);
}

TEST(EmitSplit, PiecesComputeTheGraphsValuesAndDefineEveryNameBeforeUse) {
  Graph g;
  std::vector<double> at;
  const std::vector<Expr> outputs = shared_outputs(g, &at);
  rdyn::sym::InputNames names;
  std::map<std::string, double> inputs;
  for (int i = 0; i < 12; ++i) {
    names.push_back("x[" + std::to_string(i) + "]");
    inputs[names.back()] = at[i];
  }
  const std::vector<double> expected = g.evaluate(outputs, at);
  for (const auto order : {rdyn::sym::EmitOrder::kDepthFirst, rdyn::sym::EmitOrder::kCreation}) {
    rdyn::sym::EmitOptions options;
    options.order = order;
    options.max_piece_operations = 7;
    EmitStats split_stats, whole_stats;
    const rdyn::sym::EmittedBody body = emit_pieces(g, outputs, names, &split_stats, options);
    emit(g, outputs, names, &whole_stats, options);
    EXPECT_EQ(split_stats.operations, whole_stats.operations);  // the whole function's count
    ASSERT_EQ(body.pieces.size(), (whole_stats.operations + 6) / 7);
    EXPECT_GT(body.scratch_size, 0u);
    PieceRunner runner(inputs, outputs.size(), body.scratch_size);
    std::size_t operations = 0;
    for (const std::string& piece : body.pieces) {
      runner.operation_lines = 0;
      runner.run(piece);
      EXPECT_LE(runner.operation_lines, 7u);
      operations += runner.operation_lines;
    }
    EXPECT_EQ(operations, whole_stats.operations);
    for (std::size_t k = 0; k < outputs.size(); ++k) EXPECT_EQ(runner.outputs()[k], expected[k]);
  }
}

// The inputs are read in the first piece only (so outputs may alias them); at or below the limit
// the body is emit_function_body's, byte for byte.
TEST(EmitSplit, InputsAreReadFirstAndSmallBodiesAreNotSplit) {
  Graph g;
  std::vector<double> at;
  const std::vector<Expr> outputs = shared_outputs(g, &at);
  rdyn::sym::InputNames names;
  for (int i = 0; i < 12; ++i) names.push_back("x[" + std::to_string(i) + "]");
  rdyn::sym::EmitOptions options;
  options.order = rdyn::sym::EmitOrder::kDepthFirst;
  options.max_piece_operations = 10;
  const rdyn::sym::EmittedBody body = emit_pieces(g, outputs, names, nullptr, options);
  ASSERT_GT(body.pieces.size(), 2u);
  EXPECT_NE(body.pieces[0].find("const T i_x0 = x[0];"), std::string::npos);
  for (std::size_t p = 1; p < body.pieces.size(); ++p) {
    EXPECT_EQ(body.pieces[p].find(" = x["), std::string::npos) << body.pieces[p];
  }
  EmitStats stats;
  const std::string whole = emit(g, outputs, names, &stats, options);
  EXPECT_EQ(emit(g, outputs, names, nullptr, options), whole);  // emit_function_body never splits
  for (const std::size_t limit : {stats.operations, stats.operations + 1, std::size_t{0}}) {
    options.max_piece_operations = limit;
    const rdyn::sym::EmittedBody one = emit_pieces(g, outputs, names, nullptr, options);
    ASSERT_EQ(one.pieces.size(), 1u);
    EXPECT_EQ(one.pieces[0], whole);
    EXPECT_EQ(one.scratch_size, 0u);
  }
  // Deterministic.
  options.max_piece_operations = 10;
  const rdyn::sym::EmittedBody again = emit_pieces(g, outputs, names, nullptr, options);
  EXPECT_EQ(again.pieces, body.pieces);
  EXPECT_EQ(again.scratch_size, body.scratch_size);
}

// ---------------------------------------------------------------------------------------------
// Linear folding (linear_fold.hpp)

std::size_t operations(const Graph& g, const std::vector<Expr>& outputs) {
  rdyn::sym::InputNames names;
  for (int k = 0; k < 8; ++k) names.push_back("x[" + std::to_string(k) + "]");
  EmitStats stats;
  emit(g, outputs, names, &stats);
  return stats.operations;
}

TEST(LinearFold, FindsASumThatCancelsAcrossSeveralOperations) {
  // The shape found in the Fanuc's mass matrix, where the parallel-axis terms of two inertias
  // meet: t46 = 0.17·x − (0.9805 − 0.17·x), t48 = 0.9805 − 0.34·x, t48 + t46 = 0.
  Graph g;
  const Expr x = sin(g.variable(0));
  const Expr t46 = 0.17 * x - (0.9805 - 0.17 * x);
  const Expr t48 = 0.9805 - 0.34 * x;
  const Expr cancelled = t48 + t46;
  ASSERT_FALSE(cancelled.is_constant());  // the construction rules do not see it
  const Expr y = g.variable(1);
  const std::vector<Expr> outputs{cancelled * y + y, t46};
  Graph to;
  LinearFoldStats stats;
  const std::vector<Expr> folded = fold_linear(g, outputs, to, &stats);
  EXPECT_TRUE(identical(folded[0], to.variable(1)));  // 0·y + y = y
  EXPECT_GE(stats.constant_folds, 1u);
  // t46 = 0.34·x − 0.9805 (one atom), in two operations instead of four.
  EXPECT_EQ(operations(to, {folded[1]}), 3u);  // sin, the product, the difference
  const std::vector<double> at{0.7, -1.3};
  EXPECT_NEAR(to.evaluate(folded[1], at), g.evaluate(t46, at), 1e-15);
}

TEST(LinearFold, MergesNodesOfOneFormAndRewritesSingleAtoms) {
  Graph g;
  const Expr x = g.variable(0), y = g.variable(1), z = g.variable(2);
  const Expr a = x + y;
  const Expr b = (x + 2.0 * y) - y;                  // = x + y
  const Expr c = (x * z + y) - y;                    // = x·z
  const Expr d = (3.0 * x + 1.0) - (2.0 * x + 1.0);  // = x
  ASSERT_FALSE(identical(a, b));
  LinearFoldStats stats;
  Graph to;
  const std::vector<Expr> folded = fold_linear(g, std::vector<Expr>{a, b, c, d}, to, &stats);
  EXPECT_TRUE(identical(folded[0], folded[1]));
  EXPECT_TRUE(identical(folded[2], to.variable(0) * to.variable(2)));
  EXPECT_TRUE(identical(folded[3], to.variable(0)));
  EXPECT_GE(stats.merged, 1u);
  EXPECT_GE(stats.single_atom, 2u);
}

// Four random expressions of depth 7 over `values`, with arbitrary constants, and their values
// computed in double alongside (the graph passes' random tests).
std::pair<std::vector<Expr>, std::vector<double>> random_outputs(Graph& g,
                                                                 std::span<const double> values,
                                                                 unsigned seed) {
  RandomExpressions random(g, values, {0.0, 1.0, -1.0, 0.1, -0.37, 3.3, 1e-3}, seed,
                           /*dyadic=*/false);
  std::vector<Expr> outputs;
  std::vector<double> expected;
  for (int k = 0; k < 4; ++k) {
    const Pair p = random.build(7);
    outputs.push_back(p.e);
    expected.push_back(p.d);
  }
  return {outputs, expected};
}

TEST(LinearFold, KeepsTheValuesAndNeverAddsOperations) {
  // Random graphs with arbitrary constants: the folded outputs equal the originals up to
  // rounding (the 8-ulp cancellation rule and reassociated sums), and the emitted code is
  // shorter overall. A graph can get one operation longer: a difference rebuilt from folded
  // operands may change its canonical orientation (Sub(smaller, larger) or its negation), and
  // the negation moves outwards (seed 193).
  const std::vector<double> values{0.3, -1.7, 2.9};
  std::size_t before = 0, after = 0, longer = 0;
  for (unsigned seed = 0; seed < 300; ++seed) {
    Graph g;
    const auto [outputs, expected] = random_outputs(g, values, seed);
    Graph to;
    const std::vector<Expr> folded = fold_linear(g, outputs, to);
    for (int k = 0; k < 4; ++k) {
      const double v = folded[k].is_constant() ? folded[k].value() : to.evaluate(folded[k], values);
      EXPECT_NEAR(v, expected[k], 1e-12 * (1.0 + std::abs(expected[k]))) << "seed " << seed;
    }
    const std::size_t n_before = operations(g, outputs), n_after = operations(to, folded);
    EXPECT_LE(n_after, n_before + 1) << "seed " << seed;
    longer += n_after > n_before;
    before += n_before;
    after += n_after;
  }
  EXPECT_LT(after, before);  // and on some graphs it finds something
  EXPECT_LE(longer, 3u);
  std::cout << "operations before and after folding, 300 graphs: " << before << ", " << after
            << "; longer: " << longer << "\n";
}

TEST(LinearFold, RefusesOneGraphAsSourceAndTarget) {
  Graph g;
  const std::vector<Expr> outputs{g.variable(0) + 1.0};
  EXPECT_THROW(fold_linear(g, outputs, g), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Sum balancing (balance.hpp)

double value_of(Graph& g, Expr e, std::span<const double> at) {
  return e.is_constant() ? e.value() : g.evaluate(e, at);
}

TEST(BalanceSums, ShortensAChainOfAdditionsToATree) {
  // s = ((x0·y + x1·y) + x2·y) + ... : seven additions in a row after the products; balanced,
  // the eight products go in pairs, three levels.
  Graph g;
  const Expr y = sin(g.variable(7));
  Expr s = g.variable(0) * y;
  for (int k = 1; k < 7; ++k) s = s + g.variable(k) * y;
  s = s + 0.25;
  const std::vector<Expr> outputs{s};
  EXPECT_EQ(operation_depth(g, outputs), 1u + 1u + 7u);  // sin, product, seven additions
  Graph to;
  const std::vector<Expr> balanced = balance_sums(g, outputs, to);
  EXPECT_EQ(operation_depth(to, balanced), 1u + 1u + 3u);
  EXPECT_EQ(operations(to, balanced), operations(g, outputs));
  const std::vector<double> at{0.3, -1.1, 2.5, 0.7, -0.2, 1.9, -3.1, 0.45};
  EXPECT_NEAR(value_of(to, balanced[0], at), value_of(g, s, at), 1e-15 * 8.0);
}

TEST(BalanceSums, FoldsTheConstantsAndKeepsTheSigns) {
  Graph g;
  const Expr a = g.variable(0), b = g.variable(1), c = g.variable(2), d = g.variable(3);
  // a − (b − (c − (d + 2))) + 3: the constants 3 and −2 meet (one addition fewer), signs
  // alternate down the tree.
  const Expr e = (a - (b - (c - (d + 2.0)))) + 3.0;
  const Expr all_negative = -(a + b);  // a root whose leaves are both subtracted: kept negated
  const std::vector<Expr> outputs{e, 2.0 - (a + (b + c)), all_negative};
  Graph to;
  const std::vector<Expr> balanced = balance_sums(g, outputs, to);
  EXPECT_EQ(operations(to, {balanced[0]}), operations(g, {e}) - 1);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 100; ++trial) {
    const std::vector<double> at{u(rng), u(rng), u(rng), u(rng)};
    for (std::size_t k = 0; k < outputs.size(); ++k) {
      const double expected = value_of(g, outputs[k], at);
      EXPECT_NEAR(value_of(to, balanced[k], at), expected, 1e-14 * (1.0 + std::abs(expected)));
    }
  }
}

TEST(BalanceSums, DoesNotDuplicateASharedSum) {
  // s = a + b is used twice: it stays one node, a leaf of both sums, not split into them.
  Graph g;
  const Expr a = sin(g.variable(0)), b = cos(g.variable(1)), c = g.variable(2);
  const Expr s = a + b;
  const std::vector<Expr> outputs{(s + c) + a * c, s * c};
  Graph to;
  const std::vector<Expr> balanced = balance_sums(g, outputs, to);
  EXPECT_LE(operations(to, balanced), operations(g, outputs));
  const std::vector<double> at{0.4, -0.8, 1.3};
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    EXPECT_NEAR(value_of(to, balanced[k], at), value_of(g, outputs[k], at), 1e-15);
  }
}

TEST(BalanceSums, KeepsTheValuesAndShortensTheChains) {
  // Random graphs: the balanced outputs equal the originals up to rounding (the sums are the
  // same, reassociated) and are shallower overall, with no more operations overall. A graph
  // can get one level deeper (2 of these 300, seeds 145 and 239): a rebuilt difference of two
  // nodes can come out as the negation of the reversed one (Sub(smaller, larger), expr.hpp),
  // and that negation moves outwards through a product or quotient above it. The generator
  // keeps the balanced graph of a function only when it is shallower.
  const std::vector<double> values{0.3, -1.7, 2.9};
  std::size_t depth_before = 0, depth_after = 0, ops_before = 0, ops_after = 0, deeper = 0;
  for (unsigned seed = 0; seed < 300; ++seed) {
    Graph g;
    const auto [outputs, expected] = random_outputs(g, values, seed);
    Graph to;
    const std::vector<Expr> balanced = balance_sums(g, outputs, to);
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(value_of(to, balanced[k], values), expected[k],
                  1e-12 * (1.0 + std::abs(expected[k])))
          << "seed " << seed;
    }
    const std::size_t d0 = operation_depth(g, outputs), d1 = operation_depth(to, balanced);
    EXPECT_LE(d1, d0 + 1) << "seed " << seed;
    deeper += d1 > d0;
    const std::size_t n0 = operations(g, outputs), n1 = operations(to, balanced);
    EXPECT_LE(n1, n0 + 2) << "seed " << seed;
    depth_before += d0;
    depth_after += d1;
    ops_before += n0;
    ops_after += n1;
  }
  EXPECT_LT(depth_after, depth_before);
  EXPECT_LE(ops_after, ops_before);
  EXPECT_LE(deeper, 3u);
  std::cout << "depth before and after balancing, 300 graphs: " << depth_before << ", "
            << depth_after << "; operations " << ops_before << ", " << ops_after
            << "; deeper: " << deeper << "\n";
}

TEST(BalanceSums, RefusesOneGraphAsSourceAndTarget) {
  Graph g;
  const std::vector<Expr> outputs{g.variable(0) + 1.0};
  EXPECT_THROW(balance_sums(g, outputs, g), std::invalid_argument);
}

TEST(BalanceSums, LongChainWithoutRecursing) {
  // 200 000 additions in a row: balanced to about log2 of that, with an explicit stack.
  Graph g;
  Expr s = g.variable(0);
  for (int k = 1; k <= 200'000; ++k) s = s + static_cast<double>(k) * g.variable(k % 8);
  const std::vector<Expr> outputs{s};
  Graph to;
  const std::vector<Expr> balanced = balance_sums(g, outputs, to);
  EXPECT_EQ(operation_depth(g, outputs), 200'000u);
  EXPECT_LE(operation_depth(to, balanced), 20u);
  std::vector<double> at(8);
  for (int k = 0; k < 8; ++k) at[k] = 0.1 * (k + 1);
  const double expected = value_of(g, s, at);
  EXPECT_NEAR(value_of(to, balanced[0], at), expected, 1e-12 * std::abs(expected));
}

// ---------------------------------------------------------------------------------------------
// Deep graphs: nothing may recurse over the graph

TEST(DeepGraph, MillionNodeChainDifferentiatesEvaluatesAndEmits) {
  Graph g;
  const Expr x0 = g.variable(0);
  Expr x = x0;
  constexpr int kSteps = 500'000;  // two nodes per step: sin, add
  for (int i = 0; i < kSteps; ++i) x = sin(x) + x;
  EXPECT_GE(g.size(), 1'000'000u);

  // Forward-mode reference in double.
  const double start = 1e-3;
  double value = start, slope = 1.0;
  for (int i = 0; i < kSteps; ++i) {
    slope = std::cos(value) * slope + slope;
    value = std::sin(value) + value;
  }
  const std::vector<double> at{start};
  EXPECT_EQ(g.evaluate(x, at), value);

  const Expr dx = g.derivative(x, x0);
  EXPECT_NEAR(g.evaluate(dx, at), slope, 1e-9 * std::abs(slope));

  EmitStats stats;
  const std::string body = emit(g, {x, dx}, {"x[0]"}, &stats);
  EXPECT_EQ(stats.sin_calls, static_cast<std::size_t>(kSteps));
  EXPECT_GE(stats.operations, 4u * kSteps);
  EXPECT_NE(body.find("  out[1] = t"), std::string::npos);

  Graph folded_graph;
  const std::vector<Expr> folded = fold_linear(g, std::vector<Expr>{x, dx}, folded_graph);
  EXPECT_EQ(folded_graph.evaluate(folded[0], at), value);
}

}  // namespace
