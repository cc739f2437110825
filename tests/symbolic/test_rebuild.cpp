// rdyn::sym::rebuild: an expression rebuilt in another graph with sin/cos of its variables
// replaced by new variables computes the same values when those are fed sin q and cos q.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

#include "rdyn/symbolic/expr.hpp"

namespace {

using rdyn::sym::Expr;
using rdyn::sym::Graph;
using rdyn::sym::Node;
using rdyn::sym::NodeId;
using rdyn::sym::Op;

TEST(Rebuild, TrigOfVariablesBecomeInputs) {
  Graph from;
  const Expr q0 = from.variable(0), q1 = from.variable(1);
  const std::vector<Expr> outputs = {sin(q0) * cos(q1) + q0 * q1 - sin(q0) * sin(q0),
                                     cos(q0 + q1) / (2.0 + cos(q1)), Expr(3.5), q1};
  Graph to;
  // sin q_i -> variable 2 + i, cos q_i -> variable 4 + i.
  auto replace = [&](NodeId, const Node& n) -> std::optional<Expr> {
    const bool trig = (n.op == Op::kSin || n.op == Op::kCos) && from.node(n.a).op == Op::kVariable;
    if (!trig) return std::nullopt;
    const int i = from.node(n.a).variable_index();
    return to.variable((n.op == Op::kSin ? 2 : 4) + i);
  };
  const std::vector<Expr> rebuilt = rdyn::sym::rebuild(from, outputs, to, replace);
  ASSERT_EQ(rebuilt.size(), outputs.size());
  EXPECT_TRUE(rebuilt[2].is_constant());
  EXPECT_EQ(rebuilt[2].value(), 3.5);

  // No sin/cos of a variable is left; cos(q0 + q1) is not of a variable and stays a call.
  const std::vector<bool> live = to.reachable(rebuilt);
  int calls = 0;
  for (NodeId id = 0; id < to.size(); ++id) {
    if (!live[id]) continue;
    const Node& n = to.node(id);
    if (n.op == Op::kSin || n.op == Op::kCos) {
      EXPECT_NE(to.node(n.a).op, Op::kVariable);
      ++calls;
    }
  }
  EXPECT_EQ(calls, 1);

  for (const auto& [a, b] : {std::pair{0.3, -1.2}, std::pair{2.0, 0.7}}) {
    const std::vector<double> x = {a, b};
    const std::vector<double> y = {a, b, std::sin(a), std::sin(b), std::cos(a), std::cos(b)};
    const std::vector<double> expected = from.evaluate(outputs, x);
    const std::vector<double> got = to.evaluate(rebuilt, y);
    for (std::size_t k = 0; k < outputs.size(); ++k) EXPECT_EQ(got[k], expected[k]) << k;
  }
  EXPECT_THROW((void)rdyn::sym::rebuild(from, outputs, from, replace), std::invalid_argument);
}

}  // namespace
