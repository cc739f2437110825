#include "rdyn/symbolic/expr.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <ostream>
#include <stdexcept>
#include <string>
#include <utility>

namespace rdyn::sym {
namespace {

constexpr std::size_t kInitialTableSize = 1 << 12;

std::uint64_t bits(double v) {
  return std::bit_cast<std::uint64_t>(v);
}

bool same_key(const Node& x, const Node& y) {
  return x.op == y.op && x.a == y.a && x.b == y.b && bits(x.value) == bits(y.value);
}

// MurmurHash3's 64-bit finaliser.
std::uint64_t finalise(std::uint64_t h) {
  h ^= h >> 33;
  h *= 0xFF51AFD7ED558CCDull;
  h ^= h >> 33;
  h *= 0xC4CEB9FE1A85EC53ull;
  h ^= h >> 33;
  return h;
}

std::uint64_t hash_key(const Node& n) {
  return finalise(bits(n.value) ^ ((std::uint64_t{n.a} << 32 | n.b) * 0x9E3779B97F4A7C15ull) ^
                  (static_cast<std::uint64_t>(n.op) * 0xC2B2AE3D27D4EB4Full));
}

// A 64-bit mix of a hash and a word (for the structural hash of Graph::precedes).
std::uint64_t mix(std::uint64_t h, std::uint64_t word) {
  return finalise(h ^ (word + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2)));
}

bool is_zero(Expr x) {
  return x.is_constant() && x.value() == 0.0;
}

Graph& owner(Expr x, Expr y) {
  if (x.graph() && y.graph() && x.graph() != y.graph()) {
    throw std::invalid_argument("rdyn::sym: operands belong to different graphs");
  }
  return *(x.graph() ? x.graph() : y.graph());
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Expr

double Expr::value() const {
  if (graph_) throw std::logic_error("rdyn::sym::Expr::value() on a non-constant expression");
  return value_;
}

NodeId Expr::id() const {
  if (!graph_) throw std::logic_error("rdyn::sym::Expr::id() on a constant");
  return id_;
}

bool operator==(Expr x, Expr y) {
  if (x.graph_ || y.graph_) {
    throw std::logic_error("rdyn::sym: symbolic values cannot be compared (== on a non-constant)");
  }
  return x.value_ == y.value_;
}

std::ostream& operator<<(std::ostream& out, Expr x) {
  if (x.is_constant()) return out << x.value_;
  return out << '%' << x.id_;
}

namespace detail {

Expr add(Expr x, Expr y) {
  return owner(x, y).add(x, y);
}
Expr sub(Expr x, Expr y) {
  return owner(x, y).sub(x, y);
}
Expr mul(Expr x, Expr y) {
  return owner(x, y).mul(x, y);
}
Expr div(Expr x, Expr y) {
  return owner(x, y).div(x, y);
}
Expr neg(Expr x) {
  return owner(x, x).neg(x);
}
Expr apply(Op op, Expr x) {
  return owner(x, x).apply(op, x);
}

double apply(Op op, double x) noexcept {
  switch (op) {
    case Op::kNeg:
      return -x;
    case Op::kSin:
      return std::sin(x);
    case Op::kCos:
      return std::cos(x);
    case Op::kSqrt:
      return std::sqrt(x);
    case Op::kExp:
      return std::exp(x);
    case Op::kLog:
      return std::log(x);
    case Op::kTanh:
      return std::tanh(x);
    default:
      return std::numeric_limits<double>::quiet_NaN();  // not a unary operation
  }
}

}  // namespace detail

// ---------------------------------------------------------------------------------------------
// Graph: storage and hash-consing

Graph::Graph() {
  nodes_.reserve(kInitialTableSize / 2);
  shapes_.reserve(kInitialTableSize / 2);
  heights_.reserve(kInitialTableSize / 2);
  table_.assign(kInitialTableSize, Slot{});
}

Graph::~Graph() = default;

Expr Graph::variable(int index) {
  if (index < 0) throw std::invalid_argument("rdyn::sym::Graph::variable: negative index");
  return Expr(this, intern(Node{Op::kVariable, static_cast<NodeId>(index), kNoNode, 0.0}));
}

Expr Graph::expr(NodeId id) {
  const Node& n = nodes_.at(id);
  return n.op == Op::kConstant ? Expr(n.value) : Expr(this, id);
}

// The table holds (id, tag) pairs, tag being the hash's high half, so that probing past other
// nodes rarely has to load them.
NodeId Graph::intern(const Node& key) {
  if (2 * (nodes_.size() + 1) > table_.size()) grow_table();
  const std::uint64_t hash = hash_key(key);
  const auto tag = static_cast<std::uint32_t>(hash >> 32);
  const std::size_t mask = table_.size() - 1;
  for (std::size_t slot = hash & mask;; slot = (slot + 1) & mask) {
    const Slot entry = table_[slot];
    if (entry.id == kNoNode) {
      if (nodes_.size() >= kNoNode) throw std::length_error("rdyn::sym::Graph: too many nodes");
      const auto fresh = static_cast<NodeId>(nodes_.size());
      // The node's height and structural hash: of its operation and leaf data, then of its
      // arguments' hashes (never of their ids, which follow creation order).
      const int k = arity(key.op);
      std::uint64_t shape = mix(static_cast<std::uint64_t>(key.op) + 1, bits(key.value));
      if (key.op == Op::kVariable) shape = mix(shape, key.a);
      if (k >= 1) shape = mix(shape, shapes_[key.a]);
      if (k == 2) shape = mix(shape, shapes_[key.b]);
      nodes_.push_back(key);
      shapes_.push_back(shape);
      std::uint32_t height = 0;
      if (k >= 1) height = heights_[key.a] + 1;
      if (k == 2) height = std::max(height, heights_[key.b] + 1);
      heights_.push_back(height);
      table_[slot] = Slot{fresh, tag};
      return fresh;
    }
    if (entry.tag == tag && same_key(nodes_[entry.id], key)) return entry.id;
  }
}

void Graph::grow_table() {
  table_.assign(2 * table_.size(), Slot{});
  const std::size_t mask = table_.size() - 1;
  for (NodeId id = 0; id < nodes_.size(); ++id) {
    const std::uint64_t hash = hash_key(nodes_[id]);
    std::size_t slot = hash & mask;
    while (table_[slot].id != kNoNode) slot = (slot + 1) & mask;
    table_[slot] = Slot{id, static_cast<std::uint32_t>(hash >> 32)};
  }
}

NodeId Graph::operand(Expr x) {
  return x.is_constant() ? intern(Node{Op::kConstant, kNoNode, kNoNode, x.value_}) : x.id_;
}

Expr Graph::make(Op op, Expr x, Expr y) {
  const NodeId a = operand(x);
  const NodeId b = arity(op) == 2 ? operand(y) : kNoNode;
  return Expr(this, intern(Node{op, a, b, 0.0}));
}

// Constant first, otherwise the structurally smaller node first.
Expr Graph::make_commutative(Op op, Expr x, Expr y) {
  const bool swap = y.is_constant() || (!x.is_constant() && precedes(y.id_, x.id_));
  return swap ? make(op, y, x) : make(op, x, y);
}

bool Graph::precedes(NodeId x, NodeId y) const {
  return compare_structure(x, y) < 0;
}

// -1, 0, 1. Descends only while the hashes of different subexpressions collide, i.e.
// practically never; two hash-consed nodes with equal operation, leaf data and arguments are
// one node, so different nodes never compare 0.
int Graph::compare_structure(NodeId x, NodeId y) const {
  if (x == y) return 0;
  if (heights_[x] != heights_[y]) return heights_[x] < heights_[y] ? -1 : 1;
  const Node& nx = nodes_[x];
  const Node& ny = nodes_[y];
  if (heights_[x] == 0 && nx.op == ny.op) {  // two constants by value, two variables by index
    if (nx.op == Op::kVariable) return nx.a < ny.a ? -1 : 1;
    return bits(nx.value) < bits(ny.value) ? -1 : 1;
  }
  if (shapes_[x] != shapes_[y]) return shapes_[x] < shapes_[y] ? -1 : 1;
  if (nx.op != ny.op) return nx.op < ny.op ? -1 : 1;
  // Two operations of one kind (leaves were ordered above) whose hashes collide: by arguments.
  const int k = arity(nx.op);
  if (const int first = compare_structure(nx.a, ny.a); first != 0 || k == 1) return first;
  return compare_structure(nx.b, ny.b);
}

void Graph::check_owned(Expr x) const {
  if (!x.is_constant() && x.graph_ != this) {
    throw std::invalid_argument("rdyn::sym: expression belongs to a different graph");
  }
}

// ---------------------------------------------------------------------------------------------
// Graph: simplifying constructors

Graph::Signed Graph::split_sign(Expr x) {
  if (x.is_constant()) return x.value_ < 0 ? Signed{true, Expr(-x.value_)} : Signed{false, x};
  const Node& n = nodes_[x.id_];
  return n.op == Op::kNeg ? Signed{true, expr(n.a)} : Signed{false, x};
}

Graph::Scaled Graph::split_scale(Expr x) {
  const Node& n = nodes_[x.id_];
  double sign = 1.0;
  NodeId core = x.id_;
  if (n.op == Op::kNeg) {
    sign = -1.0;
    core = n.a;
  }
  const Node& c = nodes_[core];
  if (c.op == Op::kMul && nodes_[c.a].op == Op::kConstant) {
    return {sign * nodes_[c.a].value, expr(c.b)};
  }
  return {sign, expr(core)};
}

// coefficient · core with a positive constant factor: c·core or -(|c|·core).
Expr Graph::scaled(double coefficient, Expr core) {
  const double magnitude = std::abs(coefficient);
  const Expr positive = magnitude == 1.0 ? core : make(Op::kMul, Expr(magnitude), core);
  return coefficient < 0 ? neg(positive) : positive;
}

// (±x.magnitude) + (±y.magnitude), at most one node plus a negation.
Expr Graph::signed_sum(Signed x, Signed y) {
  const auto sum = [this](Expr a, Expr b) {
    return identical(a, b) ? mul(Expr(2.0), a) : make_commutative(Op::kAdd, a, b);
  };
  // a - b between two nodes is kept as Sub(smaller, larger) (precedes), b - a its negation,
  // so both never exist (the negation usually disappears into the next sum or product).
  const auto difference = [this](Expr a, Expr b) {
    if (identical(a, b)) return Expr(0.0);
    if (!a.is_constant() && !b.is_constant() && precedes(b.id_, a.id_)) {
      return make(Op::kNeg, make(Op::kSub, b, a));
    }
    return make(Op::kSub, a, b);
  };
  if (!x.negative && !y.negative) return sum(x.magnitude, y.magnitude);
  if (!x.negative) return difference(x.magnitude, y.magnitude);
  if (!y.negative) return difference(y.magnitude, x.magnitude);
  return neg(sum(x.magnitude, y.magnitude));
}

Expr Graph::add(Expr x, Expr y) {
  if (x.is_constant() && y.is_constant()) return Expr(x.value_ + y.value_);
  if (is_zero(x)) return y;
  if (is_zero(y)) return x;
  return signed_sum(split_sign(x), split_sign(y));
}

Expr Graph::sub(Expr x, Expr y) {
  if (x.is_constant() && y.is_constant()) return Expr(x.value_ - y.value_);
  if (is_zero(y)) return x;
  if (is_zero(x)) return neg(y);
  Signed minus_y = split_sign(y);
  minus_y.negative = !minus_y.negative;
  return signed_sum(split_sign(x), minus_y);
}

Expr Graph::neg(Expr x) {
  if (x.is_constant()) return Expr(-x.value_);
  const Node& n = nodes_[x.id_];
  if (n.op == Op::kNeg) return expr(n.a);
  // -(c - x) = x - c, but -(a - b) stays a negation for nodes a, b (see signed_sum).
  if (n.op == Op::kSub && (nodes_[n.a].op == Op::kConstant || nodes_[n.b].op == Op::kConstant)) {
    return make(Op::kSub, expr(n.b), expr(n.a));
  }
  return make(Op::kNeg, x);
}

Expr Graph::mul(Expr x, Expr y) {
  if (x.is_constant() && y.is_constant()) return Expr(x.value_ * y.value_);
  if (is_zero(x) || is_zero(y)) return Expr(0.0);
  if (x.is_constant() || y.is_constant()) {
    // c · (±c2 · core) = ±(c c2) · core.
    const double c = x.is_constant() ? x.value_ : y.value_;
    const Scaled other = split_scale(x.is_constant() ? y : x);
    const double coefficient = c * other.coefficient;
    // If combining the constants would underflow or overflow (or c is not finite), keep c·y.
    if (!std::isnormal(coefficient)) return make_commutative(Op::kMul, x, y);
    return scaled(coefficient, other.core);
  }
  // Between two nodes only signs move: (±a)·(±b) = ±(a·b). Constant factors stay where they
  // are, so a shared c·a is not recomputed as c·(a·b).
  const Signed sx = split_sign(x);
  const Signed sy = split_sign(y);
  const Expr product = make_commutative(Op::kMul, sx.magnitude, sy.magnitude);
  return sx.negative != sy.negative ? neg(product) : product;
}

Expr Graph::div(Expr x, Expr y) {
  if (x.is_constant() && y.is_constant()) return Expr(x.value_ / y.value_);
  if (is_zero(x)) return Expr(0.0);
  if (y.is_constant()) {
    int exponent = 0;
    const double reciprocal = 1.0 / y.value_;
    // x / 2^k and x · 2^-k round the same real number, so they are equal.
    if (std::frexp(std::abs(y.value_), &exponent) == 0.5 && std::isnormal(reciprocal)) {
      return mul(x, Expr(reciprocal));
    }
  }
  const Signed sx = split_sign(x);
  const Signed sy = split_sign(y);
  const Expr quotient = make(Op::kDiv, sx.magnitude, sy.magnitude);
  return sx.negative != sy.negative ? neg(quotient) : quotient;
}

Expr Graph::apply(Op op, Expr x) {
  if (x.is_constant()) return Expr(detail::apply(op, x.value_));
  if (op == Op::kNeg) return neg(x);
  if (arity(op) != 1) throw std::invalid_argument("rdyn::sym::Graph::apply: not a unary op");
  return make(op, x);
}

// ---------------------------------------------------------------------------------------------
// Graph: differentiation and evaluation

Expr Graph::differentiate(NodeId id, const Node& n, const DerivativeCache& cache, NodeId wrt) {
  const auto d = [&cache](NodeId k) { return cache.value[k]; };
  switch (n.op) {
    case Op::kConstant:
      return 0.0;
    case Op::kVariable:
      return id == wrt ? 1.0 : 0.0;
    case Op::kAdd:
      return d(n.a) + d(n.b);
    case Op::kSub:
      return d(n.a) - d(n.b);
    case Op::kMul:
      return d(n.a) * expr(n.b) + expr(n.a) * d(n.b);
    case Op::kDiv:  // (a' - (a/b)·b') / b
      return (d(n.a) - expr(id) * d(n.b)) / expr(n.b);
    case Op::kNeg:
      return -d(n.a);
    case Op::kSin:
      return cos(expr(n.a)) * d(n.a);
    case Op::kCos:
      return -(sin(expr(n.a)) * d(n.a));
    case Op::kSqrt:
      return (0.5 * d(n.a)) / expr(id);
    case Op::kExp:
      return expr(id) * d(n.a);
    case Op::kLog:
      return d(n.a) / expr(n.a);
    case Op::kTanh:
      return (1.0 - expr(id) * expr(id)) * d(n.a);
  }
  throw std::logic_error("rdyn::sym::Graph::derivative: unknown operation");
}

Expr Graph::derivative(Expr f, Expr wrt) {
  check_owned(wrt);
  if (wrt.is_constant() || nodes_[wrt.id_].op != Op::kVariable) {
    throw std::invalid_argument("rdyn::sym::Graph::derivative: wrt is not a variable");
  }
  if (f.is_constant()) return 0.0;
  check_owned(f);

  DerivativeCache& cache = derivatives_[wrt.id_];
  // Nodes created while differentiating get ids >= this size and are not visited by this call.
  cache.value.resize(nodes_.size());
  cache.known.resize(nodes_.size(), false);

  // Post-order walk with an explicit stack: a node is differentiated once its arguments are.
  std::vector<NodeId> stack{f.id_};
  while (!stack.empty()) {
    const NodeId id = stack.back();
    if (cache.known[id]) {
      stack.pop_back();
      continue;
    }
    const Node n = nodes_[id];  // a copy: differentiating appends to nodes_
    const int k = arity(n.op);
    bool ready = true;
    if (k >= 1 && !cache.known[n.a]) {
      stack.push_back(n.a);
      ready = false;
    }
    if (k == 2 && !cache.known[n.b]) {
      stack.push_back(n.b);
      ready = false;
    }
    if (!ready) continue;
    stack.pop_back();
    const Expr derivative = differentiate(id, n, cache, wrt.id_);
    cache.value[id] = derivative;
    cache.known[id] = true;
  }
  return cache.value[f.id_];
}

std::vector<bool> Graph::reachable(std::span<const Expr> roots) const {
  std::vector<bool> live(nodes_.size(), false);
  for (const Expr r : roots) {
    check_owned(r);
    if (!r.is_constant()) live[r.id_] = true;
  }
  // Arguments have smaller ids than their users, so one sweep downwards marks everything.
  for (std::size_t id = nodes_.size(); id-- > 0;) {
    if (!live[id]) continue;
    const Node& n = nodes_[id];
    const int k = arity(n.op);
    if (k >= 1) live[n.a] = true;
    if (k == 2) live[n.b] = true;
  }
  return live;
}

std::vector<double> Graph::evaluate(std::span<const Expr> outputs,
                                    std::span<const double> variable_values) const {
  const std::vector<bool> live = reachable(outputs);
  std::vector<double> value(nodes_.size(), 0.0);
  for (NodeId id = 0; id < nodes_.size(); ++id) {
    if (!live[id]) continue;
    const Node& n = nodes_[id];
    switch (n.op) {
      case Op::kConstant:
        value[id] = n.value;
        break;
      case Op::kVariable:
        if (n.a >= variable_values.size()) {
          throw std::out_of_range("rdyn::sym::Graph::evaluate: no value for variable " +
                                  std::to_string(n.a));
        }
        value[id] = variable_values[n.a];
        break;
      case Op::kAdd:
        value[id] = value[n.a] + value[n.b];
        break;
      case Op::kSub:
        value[id] = value[n.a] - value[n.b];
        break;
      case Op::kMul:
        value[id] = value[n.a] * value[n.b];
        break;
      case Op::kDiv:
        value[id] = value[n.a] / value[n.b];
        break;
      default:
        value[id] = detail::apply(n.op, value[n.a]);
        break;
    }
  }
  std::vector<double> result;
  result.reserve(outputs.size());
  for (const Expr e : outputs) result.push_back(e.is_constant() ? e.value_ : value[e.id_]);
  return result;
}

double Graph::evaluate(Expr e, std::span<const double> variable_values) const {
  return evaluate(std::span<const Expr>(&e, 1), variable_values).front();
}

}  // namespace rdyn::sym
