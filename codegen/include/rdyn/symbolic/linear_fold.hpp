// Linear folding: a graph-to-graph pass that finds the sums which cancel.
//
// The construction rules of expr.hpp are local: they see one operation and its two operands.
// Sums built by the dynamics algorithms often cancel only across several operations, e.g. on
// the Fanuc's mass matrix
//
//     t46 = 0.17·t43 − (0.9805 − 0.17·t43),  t48 = 0.9805 − 0.34·t43,  t49 = t48 + t46  (= 0)
//
// where the parallel-axis terms of two inertias meet. This pass rebuilds the outputs in a new
// graph and gives every node built from +, −, negation and products by a constant its affine
// form c₀ + Σₖ cₖ·xₖ over "atoms" xₖ (variables, products of two non-constants, quotients,
// calls). Then:
//   - a node whose form is a constant becomes that constant (t49 above becomes 0);
//   - a node whose form is one atom, c·x + c₀, becomes that expression;
//   - a node whose form equals that of a node already built is that node.
// Coefficients are added in double; one whose magnitude is at most 8 ulp of the terms that
// produced it (|c| ≤ 8ε·(|c₁| + |c₂|)) is taken as an exact cancellation and dropped, as is
// such a constant. So the folded code computes the same function up to rounding: the
// original's value of a cancelled sum is the rounding noise of its terms, the folded one's is
// 0. Forms are capped at kMaxLinearTerms atoms; a longer sum is its own atom. The result can
// also need a few more operations than the original: a difference rebuilt from folded operands
// may change its canonical orientation (Sub(x, y) or −Sub(y, x)), and its negation then moves
// outwards. The generator keeps whichever graph needs fewer.
//
// Deterministic and independent of node creation order: the nodes are rebuilt in the order of
// Graph::precedes (a topological order by structure), so where two nodes have one form, the
// one first in that order is kept.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "rdyn/symbolic/expr.hpp"

namespace rdyn::sym {

inline constexpr std::size_t kMaxLinearTerms = 48;

struct LinearFoldStats {
  std::size_t constant_folds = 0;  // nodes whose form was a constant
  std::size_t single_atom = 0;     // nodes rebuilt as c·x + c₀ from a form of one atom
  std::size_t merged = 0;          // nodes found equal to a node already built
};

// The outputs of `from` rebuilt in `to` (an empty graph, or one whose nodes the outputs may
// share), element i of the result standing for outputs[i]. Constants stay constants.
std::vector<Expr> fold_linear(const Graph& from, std::span<const Expr> outputs, Graph& to,
                              LinearFoldStats* stats = nullptr);

}  // namespace rdyn::sym
