#include "rdyn/symbolic/balance.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <stdexcept>
#include <tuple>
#include <unordered_map>

#include "rebuild.hpp"

namespace rdyn::sym {
namespace {

bool is_sum(Op op) {
  return op == Op::kAdd || op == Op::kSub;
}

// Depth of every node of a graph as the emitter prints it, extended as the graph grows: a
// negated difference −(a − b) is printed as b − a (emit.cpp) when the difference has no other
// use, and so is no deeper than the difference. `single_use` tells which differences those
// are; without it (a graph still being built) every one is taken as such.
class Depths {
 public:
  explicit Depths(const Graph& graph, const std::vector<bool>* single_use = nullptr)
      : graph_(graph), single_use_(single_use) {}

  std::size_t of(Expr e) {
    if (e.is_constant()) return 0;
    while (depth_.size() < graph_.size()) {
      const Node& n = graph_.node(static_cast<NodeId>(depth_.size()));
      const int k = arity(n.op);
      std::size_t d = 0;
      if (k >= 1) d = depth_[n.a] + 1;
      if (k == 2) d = std::max(d, depth_[n.b] + 1);
      if (n.op == Op::kNeg && graph_.node(n.a).op == Op::kSub &&
          (single_use_ == nullptr || (*single_use_)[n.a])) {
        d = depth_[n.a];
      }
      depth_.push_back(d);
    }
    return depth_[e.id()];
  }

 private:
  const Graph& graph_;
  const std::vector<bool>* single_use_;
  std::vector<std::size_t> depth_;
};

// One operand of a sum being rebuilt: its value, whether it is subtracted, its depth, and its
// place in the order of the tree (partial sums get later places).
struct Operand {
  Expr value;
  bool subtracted;
  std::size_t depth;
  std::size_t place;
};

// The operand ready first on top: least depth, then earliest place.
struct ReadyLater {
  bool operator()(const Operand& x, const Operand& y) const {
    return std::tie(x.depth, x.place) > std::tie(y.depth, y.place);
  }
};

// The sum tree rooted at `root` rebuilt in `to` as it is in `from` (its inner nodes rebuilt
// in post-order with an explicit stack; the leaves' images given).
Expr rebuild_as_is(const Graph& from, NodeId root, const std::vector<bool>& inner, Graph& to,
                   std::vector<Expr>& image) {
  std::vector<std::pair<NodeId, bool>> stack{{root, false}};
  while (!stack.empty()) {
    const auto [x, expanded] = stack.back();
    const Node& n = from.node(x);
    if (!expanded) {
      stack.back().second = true;
      for (const NodeId arg : {n.b, n.a}) {
        if (inner[arg]) stack.push_back({arg, false});
      }
      continue;
    }
    stack.pop_back();
    image[x] = detail::rebuild_node(n, to, image);
  }
  return image[root];
}

}  // namespace

std::size_t operation_depth(const Graph& graph, std::span<const Expr> outputs) {
  const std::vector<std::size_t> uses =
      detail::use_counts(graph, graph.reachable(outputs), outputs);
  std::vector<bool> single_use(graph.size());
  for (NodeId id = 0; id < graph.size(); ++id) single_use[id] = uses[id] == 1;
  Depths depths(graph, &single_use);
  std::size_t deepest = 0;
  for (const Expr e : outputs) deepest = std::max(deepest, depths.of(e));
  return deepest;
}

std::vector<Expr> balance_sums(const Graph& from, std::span<const Expr> outputs, Graph& to) {
  if (&from == &to)
    throw std::invalid_argument("rdyn::sym::balance_sums: from and to are one graph");
  const std::vector<bool> reachable = from.reachable(outputs);
  // inner[id]: a sum whose one use is as an operand of a sum, so that it is part of that sum's
  // tree.
  const std::vector<std::size_t> uses = detail::use_counts(from, reachable, outputs);
  std::vector<bool> used_by_sum(from.size(), false);
  for (NodeId id = 0; id < from.size(); ++id) {
    const Node& n = from.node(id);
    if (!reachable[id] || !is_sum(n.op)) continue;
    used_by_sum[n.a] = true;
    used_by_sum[n.b] = true;
  }
  std::vector<bool> inner(from.size(), false);
  for (NodeId id = 0; id < from.size(); ++id) {
    inner[id] = reachable[id] && is_sum(from.node(id).op) && uses[id] == 1 && used_by_sum[id];
  }

  std::vector<NodeId> order;
  for (NodeId id = 0; id < from.size(); ++id) {
    if (reachable[id] && !inner[id]) order.push_back(id);
  }
  std::sort(order.begin(), order.end(), [&](NodeId x, NodeId y) { return from.precedes(x, y); });

  Depths depths(to);
  std::vector<Expr> image(from.size());
  std::vector<std::pair<NodeId, bool>> stack, leaves;
  std::unordered_map<NodeId, std::size_t> index;
  for (const NodeId id : order) {
    const Node& n = from.node(id);
    if (!is_sum(n.op)) {
      image[id] = detail::rebuild_node(n, to, image);
      continue;
    }
    // The signed leaves of the tree rooted here, first operand first.
    leaves.clear();
    stack.assign(1, {id, false});
    while (!stack.empty()) {
      const auto [x, negative] = stack.back();
      stack.pop_back();
      const Node& m = from.node(x);
      if (x == id || inner[x]) {
        stack.push_back({m.b, m.op == Op::kSub ? !negative : negative});
        stack.push_back({m.a, negative});
      } else {
        leaves.push_back({x, negative});
      }
    }
    // The leaves' values: a node added and subtracted cancels, the constants go into one. (A
    // negated leaf stays as it is: the construction rules fold its negation into the sum.)
    double constant = 0.0;
    std::vector<std::pair<Expr, long>> net;  // each node once, with (added − subtracted) count
    index.clear();
    for (const auto& [leaf, negative] : leaves) {
      const Expr value = image[leaf];
      const bool subtracted = negative;
      if (value.is_constant()) {
        constant = subtracted ? constant - value.value() : constant + value.value();
        continue;
      }
      const auto [it, inserted] = index.try_emplace(value.id(), net.size());
      if (inserted) net.push_back({value, 0});
      net[it->second].second += subtracted ? -1 : 1;
    }
    // Huffman's merge on depth: the two operands ready first are added (or the subtracted one
    // subtracted from the other; two subtracted ones are added and stay subtracted).
    std::priority_queue<Operand, std::vector<Operand>, ReadyLater> ready;
    std::size_t place = 0;
    for (const auto& [value, count] : net) {
      for (long k = 0; k < std::abs(count); ++k) {
        ready.push({value, count < 0, depths.of(value), place++});
      }
    }
    if (constant != 0.0) ready.push({Expr(std::abs(constant)), constant < 0.0, 0, place++});
    if (ready.empty()) {
      image[id] = Expr(0.0);
      continue;
    }
    while (ready.size() > 1) {
      const Operand x = ready.top();
      ready.pop();
      const Operand y = ready.top();
      ready.pop();
      Expr value;
      if (x.subtracted == y.subtracted) {
        value = x.value + y.value;
      } else {
        value = x.subtracted ? y.value - x.value : x.value - y.value;
      }
      ready.push({value, x.subtracted && y.subtracted, depths.of(value), place++});
    }
    const Operand& sum = ready.top();
    const Expr balanced = sum.subtracted ? -sum.value : sum.value;
    // A negated result (a difference of two nodes is Sub(smaller, larger) or its negation,
    // expr.hpp) is carried outwards through the products above it, to cost a level where it
    // ends; so it counts one level more, and the sum as it was is kept if that is no deeper.
    const auto cost = [&](Expr e) {
      if (e.is_constant()) return std::size_t{0};
      return depths.of(e) + (to.node(e.id()).op == Op::kNeg ? 1 : 0);
    };
    if (!balanced.is_constant() && to.node(balanced.id()).op == Op::kNeg) {
      const Expr as_is = rebuild_as_is(from, id, inner, to, image);
      image[id] = cost(as_is) <= cost(balanced) ? as_is : balanced;
    } else {
      image[id] = balanced;
    }
  }
  std::vector<Expr> result;
  result.reserve(outputs.size());
  for (const Expr out : outputs) result.push_back(out.is_constant() ? out : image[out.id()]);
  return result;
}

}  // namespace rdyn::sym
