// Sum balancing: a graph-to-graph pass that shortens the longest chain of dependent operations.
//
// The dynamics algorithms accumulate as they recurse, so their sums come out as chains: on the
// Fanuc's mass matrix, M[0] = 7.48 + (t126 + (t105 + t117)) with t105 itself the end of a
// chain through every joint, and a constant added last waits for everything before it. A core
// that runs the small functions (the Fanuc's M: about 240 operations) in a few dozen ns is
// bound by that chain, not by the operation count (docs/benchmarks.md, "What bounds the
// generated M").
//
// The pass rebuilds the outputs in a new graph. Every maximal tree of + and − whose inner
// nodes have one use each (so that nothing shared is duplicated) is taken as a signed list of
// its leaves; a node both added and subtracted cancels (x − x = 0, as expr.hpp assumes), the
// constant leaves are added into one, and the sum is rebuilt by combining the two operands
// that are ready first, by depth (operations on the longest path from an input; a call counts
// one): Huffman's merge, which gives the least depth. Two added operands give their sum, an
// added and a subtracted one their difference, two subtracted ones their sum, still to be
// subtracted. A tree whose rebuilt value comes out negated (a difference of two nodes is
// Sub(smaller, larger) or its negation, and that negation moves outwards through the products
// above it, to cost a level where it ends) keeps its old form unless the new one is shallower
// counting that level. The operation count does not grow by more than such a negation (n
// leaves, n − 1 operations), and the result is the same sum in another order: it differs from
// the original by rounding.
//
// Deterministic and independent of node creation order: nodes are rebuilt in Graph::precedes
// order, leaves listed in the order of the tree (first operand first), ties broken by that.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "rdyn/symbolic/expr.hpp"

namespace rdyn::sym {

// The outputs of `from` rebuilt in `to` (an empty graph, or one whose nodes the outputs may
// share), element i of the result standing for outputs[i]. Constants stay constants. Throws
// std::invalid_argument if from and to are one graph.
std::vector<Expr> balance_sums(const Graph& from, std::span<const Expr> outputs, Graph& to);

// The largest number of operations on a path from an input to one of the outputs, as the
// emitter prints them (every operation and call counts one, constants and variables 0, and a
// negated difference used once, printed as the reversed difference, none).
std::size_t operation_depth(const Graph& graph, std::span<const Expr> outputs);

}  // namespace rdyn::sym
