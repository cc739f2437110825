// Symbolic scalar for code generation: a hash-consed expression graph (`Graph`) and the value
// type `Expr` that records arithmetic into it and works as an Eigen scalar.
//
// The dynamics algorithms are written once as templates over a scalar S. Instantiated with
// S = Expr they do not compute numbers but build a graph of the operations they would perform,
// which the emitter (emit.hpp) then prints as straight-line C++:
//
//   rdyn::sym::Graph graph;
//   Eigen::Matrix<Expr, 3, 1> q(graph.variable(0), graph.variable(1), graph.variable(2));
//   Eigen::Matrix<Expr, 3, 3> M = crba(model.cast<Expr>(), q);   // any template over S
//   double m00 = graph.evaluate(M(0, 0), std::vector{0.1, 0.2, 0.3});  // check numerically
//   std::string body = emit_function_body(graph, outputs, lvalues, input_names);
//
// `Expr` is a 16-byte, trivially copyable handle: either a constant held inline (no graph) or a
// reference to a node of a Graph. Doubles convert implicitly, so `S(0.5)`, `x * 2.0` and Eigen's
// `Scalar(0)` work; operations on two constants just compute. The Graph must outlive every Expr
// that refers to it and cannot move (Exprs hold its address).
//
// Nodes are hash-consed: building an expression that already exists returns the existing node,
// so common subexpressions are shared by construction and ids increase in creation order (id
// order is a topological order: arguments always have smaller ids than their users).
//
// The graph's shape does not depend on the order in which nodes are created. C++ leaves the
// evaluation order of most operands unspecified (in `a*b + c*d` a compiler may build c*d
// first), so creation order differs between compilers; every rule below that has to pick an
// order between two nodes therefore compares their structure (`Graph::precedes`: a hash of
// the whole subexpression, ties broken by comparing the subexpressions), never their ids.
// The emitter orders by structure as well, so a generator built by any compiler prints the
// same code.
//
// Construction simplifies, exactly: no rule changes a result beyond the rounding of the one
// reassociation c1·(c2·x), except that x-x = 0, x·0 = 0 and 0/x = 0 assume a finite x and the
// sign of a zero may differ:
//   constants fold;  x+0 = 0+x = x-0 = x;  0-x = -x;  x-x = 0;  x+x = 2·x;  -(-x) = x;
//   -(c-x) = x-c;  x+(-y) = x-y;  x-(-y) = x+y;  (-x)+y = y-x;  (-x)±(-y) likewise;
//   x·0 = 0;  x·1 = x;  x·(-1) = -x;  (-x)·y = -(x·y);  (-x)·(-y) = x·y;  c1·(c2·x) = (c1c2)·x
//   and c1·(-(c2·x)) = -((c1c2)·x) (unless c1c2 would under- or overflow);  x/1 = x;
//   0/x = 0;  x/2^k = 2^-k·x;  (-x)/y = x/(-y) = -(x/y).
// Canonical forms: a product's constant factor is positive and comes first (a negative one
// becomes an outer negation); for + and · the constant operand comes first, otherwise the
// structurally smaller one (`precedes`); a difference of two nodes is Sub(smaller, larger) or
// its negation; so a·b and b·a, x-2y and x+(-2)·y, -(2x) and (-2)·x, x-y and -(y-x) are each
// one node. Constant factors are not pulled out of products of two nodes ((2a)·b stays as
// written), so a shared 2a is never recomputed.
//
// Symbolic values cannot be compared: there are no ordering operators, so code that branches on
// a scalar's value does not compile with S = Expr; == and != (which Eigen needs) throw
// std::logic_error unless both sides are constants.
//
// Not thread-safe: one Graph is built by one thread.
#pragma once

#include <Eigen/Core>
#include <bit>
#include <cstdint>
#include <iosfwd>
#include <limits>
#include <span>
#include <type_traits>
#include <unordered_map>
#include <vector>

namespace rdyn::sym {

class Graph;
class Expr;

using NodeId = std::uint32_t;
inline constexpr NodeId kNoNode = std::numeric_limits<NodeId>::max();

enum class Op : std::uint8_t {
  kConstant,  // Node::value
  kVariable,  // input number Node::a
  kAdd,       // a + b
  kSub,       // a - b
  kMul,       // a * b
  kDiv,       // a / b
  kNeg,       // -a
  kSin,
  kCos,
  kSqrt,
  kExp,
  kLog,
  kTanh,
};

// Number of node arguments an operation takes (0, 1 or 2).
constexpr int arity(Op op) noexcept {
  switch (op) {
    case Op::kConstant:
    case Op::kVariable:
      return 0;
    case Op::kAdd:
    case Op::kSub:
    case Op::kMul:
    case Op::kDiv:
      return 2;
    default:
      return 1;
  }
}

// One graph node. Arguments not used by `op` are kNoNode; `value` is 0 unless op is kConstant.
struct Node {
  Op op = Op::kConstant;
  NodeId a = kNoNode;  // first argument; for kVariable the variable index
  NodeId b = kNoNode;  // second argument
  double value = 0.0;  // for kConstant

  int variable_index() const noexcept { return static_cast<int>(a); }
};

namespace detail {
// Out-of-line halves of Expr's operators (the graph-building path).
Expr add(Expr x, Expr y);
Expr sub(Expr x, Expr y);
Expr mul(Expr x, Expr y);
Expr div(Expr x, Expr y);
Expr neg(Expr x);
Expr apply(Op op, Expr x);
double apply(Op op, double x) noexcept;
}  // namespace detail

class Expr {
 public:
  constexpr Expr() noexcept : graph_(nullptr), value_(0.0) {}
  constexpr Expr(double value) noexcept : graph_(nullptr), value_(value) {}  // NOLINT: implicit

  // A constant carries its value inline; otherwise the Expr names node `id()` of `graph()`.
  bool is_constant() const noexcept { return graph_ == nullptr; }
  double value() const;  // throws std::logic_error unless is_constant()
  NodeId id() const;     // throws std::logic_error if is_constant()
  Graph* graph() const noexcept { return graph_; }

  // Structural identity: the same node, or constants with the same bits.
  friend bool identical(Expr x, Expr y) noexcept {
    if (x.graph_ != y.graph_) return false;
    return x.graph_
               ? x.id_ == y.id_
               : std::bit_cast<std::uint64_t>(x.value_) == std::bit_cast<std::uint64_t>(y.value_);
  }

  // Only constants compare (Eigen's dynamic-size products test scalar factors that are always
  // constants). Comparing a non-constant throws std::logic_error: generated code must not
  // depend on branches taken on the state. There is deliberately no <, <=, >, >=.
  friend bool operator==(Expr x, Expr y);

  friend Expr operator+(Expr x, Expr y) {
    return both_constant(x, y) ? Expr(x.value_ + y.value_) : detail::add(x, y);
  }
  friend Expr operator-(Expr x, Expr y) {
    return both_constant(x, y) ? Expr(x.value_ - y.value_) : detail::sub(x, y);
  }
  friend Expr operator*(Expr x, Expr y) {
    return both_constant(x, y) ? Expr(x.value_ * y.value_) : detail::mul(x, y);
  }
  friend Expr operator/(Expr x, Expr y) {
    return both_constant(x, y) ? Expr(x.value_ / y.value_) : detail::div(x, y);
  }
  friend Expr operator-(Expr x) { return x.is_constant() ? Expr(-x.value_) : detail::neg(x); }
  friend Expr operator+(Expr x) { return x; }

  Expr& operator+=(Expr y) { return *this = *this + y; }
  Expr& operator-=(Expr y) { return *this = *this - y; }
  Expr& operator*=(Expr y) { return *this = *this * y; }
  Expr& operator/=(Expr y) { return *this = *this / y; }

  // Found by ADL, also after `using std::sin;` (an exact match beats the double overloads).
  friend Expr sin(Expr x) { return unary(Op::kSin, x); }
  friend Expr cos(Expr x) { return unary(Op::kCos, x); }
  friend Expr sqrt(Expr x) { return unary(Op::kSqrt, x); }
  friend Expr exp(Expr x) { return unary(Op::kExp, x); }
  friend Expr log(Expr x) { return unary(Op::kLog, x); }
  friend Expr tanh(Expr x) { return unary(Op::kTanh, x); }

  // For debugging and Eigen's operator<<: the value of a constant, "%<id>" for a node.
  friend std::ostream& operator<<(std::ostream& out, Expr x);

 private:
  friend class Graph;
  constexpr Expr(Graph* graph, NodeId id) noexcept : graph_(graph), id_(id) {}

  static bool both_constant(Expr x, Expr y) noexcept { return !x.graph_ && !y.graph_; }
  static Expr unary(Op op, Expr x) {
    return x.is_constant() ? Expr(detail::apply(op, x.value_)) : detail::apply(op, x);
  }

  Graph* graph_;
  union {
    double value_;  // when graph_ == nullptr
    NodeId id_;     // otherwise
  };
};

static_assert(std::is_trivially_copyable_v<Expr>);
static_assert(sizeof(Expr) == 16);

class Graph {
 public:
  Graph();
  Graph(const Graph&) = delete;
  Graph& operator=(const Graph&) = delete;
  ~Graph();

  // Input variable number `index` (>= 0); the emitter maps it to a C++ expression such as q[0].
  Expr variable(int index);

  std::size_t size() const noexcept { return nodes_.size(); }
  const Node& node(NodeId id) const { return nodes_.at(id); }
  std::span<const Node> nodes() const noexcept { return nodes_; }
  // The Expr for node `id`: a constant node comes back as an inline constant.
  Expr expr(NodeId id);

  // ∂f/∂wrt, where `wrt` is a variable of this graph. Memoised per variable: derivatives of
  // nodes already differentiated are reused, also across calls. Iterative (no recursion).
  Expr derivative(Expr f, Expr wrt);

  // Values of expressions at the given variable values (variable i = variable_values[i]), by
  // the same double operations the emitted code performs. Throws std::out_of_range if a needed
  // variable has no value.
  double evaluate(Expr e, std::span<const double> variable_values) const;
  std::vector<double> evaluate(std::span<const Expr> outputs,
                               std::span<const double> variable_values) const;

  // reachable[id]: node id is an argument, directly or not, of some non-constant root (or a
  // root itself). Size size(). Throws std::invalid_argument for roots from another graph.
  std::vector<bool> reachable(std::span<const Expr> roots) const;

  // A strict total order on nodes by structure alone, the same whatever order they were created
  // in: by height (the longest path down to a leaf; the lower node first, which is what creation
  // order mostly gave and keeps the op counts of the generated code where they were); two
  // variables by index; otherwise by a 64-bit hash of the whole subexpression (operation,
  // constant bits, variable index, the arguments' hashes), ties between different nodes broken
  // by comparing operation, constant, then the arguments in turn. False for x == y.
  bool precedes(NodeId x, NodeId y) const;

 private:
  friend Expr detail::add(Expr, Expr);
  friend Expr detail::sub(Expr, Expr);
  friend Expr detail::mul(Expr, Expr);
  friend Expr detail::div(Expr, Expr);
  friend Expr detail::neg(Expr);
  friend Expr detail::apply(Op, Expr);

  // x = ±magnitude.
  struct Signed {
    bool negative;
    Expr magnitude;
  };
  // x = coefficient · core, for a node x (core has no constant factor and no outer negation).
  struct Scaled {
    double coefficient;
    Expr core;
  };
  struct Slot {
    NodeId id = kNoNode;  // kNoNode: empty
    std::uint32_t tag = 0;
  };
  struct DerivativeCache {
    std::vector<Expr> value;
    std::vector<bool> known;
  };

  // Simplifying constructors (at least one operand is a node of this graph).
  Expr add(Expr x, Expr y);
  Expr sub(Expr x, Expr y);
  Expr mul(Expr x, Expr y);
  Expr div(Expr x, Expr y);
  Expr neg(Expr x);
  Expr apply(Op op, Expr x);

  Signed split_sign(Expr x);
  Scaled split_scale(Expr x);
  Expr signed_sum(Signed x, Signed y);
  Expr scaled(double coefficient, Expr core);

  // Raw construction: the node (op, x, y) without simplification, hash-consed.
  Expr make(Op op, Expr x, Expr y = Expr());
  Expr make_commutative(Op op, Expr x, Expr y);
  NodeId operand(Expr x);  // node id of x, interning a constant node if x is constant
  NodeId intern(const Node& key);
  void grow_table();
  void check_owned(Expr x) const;
  int compare_structure(NodeId x, NodeId y) const;
  Expr differentiate(NodeId id, const Node& n, const DerivativeCache& cache, NodeId wrt);

  std::vector<Node> nodes_;
  std::vector<std::uint64_t> shapes_;
  std::vector<std::uint32_t> heights_;  // per node: structural hash (precedes)
  std::vector<Slot> table_;             // hash set of node ids: open addressing, linear probing
  std::unordered_map<NodeId, DerivativeCache> derivatives_;  // by variable node id
};

}  // namespace rdyn::sym

namespace Eigen {

template <>
struct NumTraits<rdyn::sym::Expr> : NumTraits<double> {
  using Real = rdyn::sym::Expr;
  using NonInteger = rdyn::sym::Expr;
  using Literal = rdyn::sym::Expr;
  using Nested = rdyn::sym::Expr;

  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1,
    AddCost = 1,
    MulCost = 1,
  };

  static Real epsilon() { return NumTraits<double>::epsilon(); }
  static Real dummy_precision() { return NumTraits<double>::dummy_precision(); }
  static Real highest() { return NumTraits<double>::highest(); }
  static Real lowest() { return NumTraits<double>::lowest(); }
  static Real infinity() { return NumTraits<double>::infinity(); }
  static Real quiet_NaN() { return NumTraits<double>::quiet_NaN(); }
  static int digits10() { return NumTraits<double>::digits10(); }
  static int digits() { return NumTraits<double>::digits(); }
};

// Expr combined with double (e.g. Matrix3d * Expr, Matrix3d * Matrix<Expr, 3, 3>) gives Expr.
template <typename BinaryOp>
struct ScalarBinaryOpTraits<rdyn::sym::Expr, double, BinaryOp> {
  using ReturnType = rdyn::sym::Expr;
};
template <typename BinaryOp>
struct ScalarBinaryOpTraits<double, rdyn::sym::Expr, BinaryOp> {
  using ReturnType = rdyn::sym::Expr;
};

}  // namespace Eigen
