// Internal to the symbolic passes (linear_fold.cpp, balance.cpp): one node of a source graph
// built again in a target graph from its arguments' images there.
#pragma once

#include <vector>

#include "rdyn/symbolic/expr.hpp"

namespace rdyn::sym::detail {

// Node n of the source graph in `to`, image[x] standing for source node x; the construction
// rules apply again, so the result may be simpler than n (an argument's image a constant).
inline Expr rebuild_node(const Node& n, Graph& to, const std::vector<Expr>& image) {
  const auto arg = [&](NodeId x) { return image[x]; };
  switch (n.op) {
    case Op::kConstant:
      return Expr(n.value);
    case Op::kVariable:
      return to.variable(n.variable_index());
    case Op::kAdd:
      return arg(n.a) + arg(n.b);
    case Op::kSub:
      return arg(n.a) - arg(n.b);
    case Op::kMul:
      return arg(n.a) * arg(n.b);
    case Op::kDiv:
      return arg(n.a) / arg(n.b);
    default: {  // the unary operations (−, sin, cos, sqrt, exp, log, tanh), as Expr applies them
      const Expr x = arg(n.a);
      return x.is_constant() ? Expr(apply(n.op, x.value())) : apply(n.op, x);
    }
  }
}

}  // namespace rdyn::sym::detail
