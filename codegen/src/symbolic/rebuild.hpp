// Internal to the symbolic passes (linear_fold.cpp, balance.cpp, the emitter and the generator's
// counts): one node of a source graph built again in a target graph from its arguments' images
// there, and the uses of a graph's nodes.
#pragma once

#include <cstddef>
#include <span>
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

// uses[id]: the arguments of reachable nodes and the outputs that refer to node id
// (`reachable` as Graph::reachable(outputs) gives it).
inline std::vector<std::size_t> use_counts(std::span<const Node> nodes,
                                           const std::vector<bool>& reachable,
                                           std::span<const Expr> outputs) {
  std::vector<std::size_t> uses(nodes.size(), 0);
  for (NodeId id = 0; id < nodes.size(); ++id) {
    if (!reachable[id]) continue;
    const Node& n = nodes[id];
    const int k = arity(n.op);
    if (k >= 1) ++uses[n.a];
    if (k == 2) ++uses[n.b];
  }
  for (const Expr e : outputs) {
    if (!e.is_constant()) ++uses[e.id()];
  }
  return uses;
}

inline std::vector<std::size_t> use_counts(const Graph& graph, const std::vector<bool>& reachable,
                                           std::span<const Expr> outputs) {
  return use_counts(graph.nodes(), reachable, outputs);
}

}  // namespace rdyn::sym::detail
