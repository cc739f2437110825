#include "rdyn/symbolic/linear_fold.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include "rebuild.hpp"

namespace rdyn::sym {
namespace {

// c₀ + Σ c_k x_k over atoms x_k (node ids of the target graph, increasing), every c_k ≠ 0.
struct Form {
  double constant = 0.0;
  std::vector<std::pair<NodeId, double>> terms;

  bool operator==(const Form& other) const {
    if (std::bit_cast<std::uint64_t>(constant) != std::bit_cast<std::uint64_t>(other.constant) ||
        terms.size() != other.terms.size()) {
      return false;
    }
    for (std::size_t k = 0; k < terms.size(); ++k) {
      if (terms[k].first != other.terms[k].first ||
          std::bit_cast<std::uint64_t>(terms[k].second) !=
              std::bit_cast<std::uint64_t>(other.terms[k].second)) {
        return false;
      }
    }
    return true;
  }
};

struct FormHash {
  std::size_t operator()(const Form& f) const noexcept {
    std::uint64_t h = std::bit_cast<std::uint64_t>(f.constant) * 0x9E3779B97F4A7C15ull;
    for (const auto& [atom, coefficient] : f.terms) {
      h ^=
          (std::uint64_t{atom} * 0xC2B2AE3D27D4EB4Full) ^
          (std::bit_cast<std::uint64_t>(coefficient) + 0x165667B19E3779F9ull + (h << 6) + (h >> 2));
    }
    return static_cast<std::size_t>(h);
  }
};

constexpr double kCancellation = 8.0 * std::numeric_limits<double>::epsilon();

// k1·x + k2·y, taken as 0 when it is within 8 ulp of the magnitudes that produced it.
double combine(double k1, double x, double k2, double y) {
  const double a = k1 * x, b = k2 * y;
  const double sum = a + b;
  return std::abs(sum) <= kCancellation * (std::abs(a) + std::abs(b)) ? 0.0 : sum + 0.0;
}

class Folder {
 public:
  explicit Folder(Graph& to) : to_(to) {}

  // The node (or constant) that stands for e, which is built in `to`: e itself unless its
  // form is a constant or one atom, or a node with its form was built before.
  Expr canonical(Expr e, LinearFoldStats& stats) {
    if (e.is_constant()) return e;
    const Form form = form_of(e.id());
    if (form.terms.empty()) {
      ++stats.constant_folds;
      return Expr(form.constant);
    }
    if (form.terms.size() == 1 && !is_atom(e.id())) {
      const auto [atom, coefficient] = form.terms.front();
      const Expr rebuilt = Expr(coefficient) * expr(atom) + Expr(form.constant);
      // Not for a negation that e is not: the construction rules move a negation outwards
      // through products and quotients, and so a rebuilt −(x + c) can cost more than it saves.
      const bool adds_negation = !rebuilt.is_constant() && to_.node(rebuilt.id()).op == Op::kNeg &&
                                 to_.node(e.id()).op != Op::kNeg;
      if (!identical(rebuilt, e) && !adds_negation) {
        ++stats.single_atom;
        e = rebuilt;
        if (e.is_constant()) return e;
      }
    }
    const auto [it, inserted] = by_form_.try_emplace(form_of(e.id()), e);
    if (!inserted && !identical(it->second, e)) {
      ++stats.merged;
      return it->second;
    }
    return e;
  }

 private:
  Expr expr(NodeId id) { return to_.expr(id); }

  bool is_atom(NodeId id) {
    const Form& f = form_of(id);
    return f.constant == 0.0 && f.terms.size() == 1 && f.terms.front().first == id &&
           f.terms.front().second == 1.0;
  }

  const Form& form_of(NodeId id) {
    while (forms_.size() < to_.size())
      forms_.push_back(compute(static_cast<NodeId>(forms_.size())));
    return forms_.at(id);
  }

  Form atom(NodeId id) const { return Form{0.0, {{id, 1.0}}}; }

  Form scaled(const Form& f, double k) const {
    Form out{k * f.constant + 0.0, {}};  // + 0.0: a constant −0 is 0 (forms compare by bits)
    for (const auto& [x, c] : f.terms) {
      const double kc = k * c;
      if (kc != 0.0) out.terms.emplace_back(x, kc);
    }
    return out;
  }

  Form sum(const Form& f, double kf, const Form& g, double kg, NodeId self) const {
    Form out{combine(kf, f.constant, kg, g.constant), {}};
    std::size_t i = 0, j = 0;
    while (i < f.terms.size() || j < g.terms.size()) {
      if (j == g.terms.size() || (i < f.terms.size() && f.terms[i].first < g.terms[j].first)) {
        out.terms.emplace_back(f.terms[i].first, kf * f.terms[i].second);
        ++i;
      } else if (i == f.terms.size() || g.terms[j].first < f.terms[i].first) {
        out.terms.emplace_back(g.terms[j].first, kg * g.terms[j].second);
        ++j;
      } else {
        const double c = combine(kf, f.terms[i].second, kg, g.terms[j].second);
        if (c != 0.0) out.terms.emplace_back(f.terms[i].first, c);
        ++i;
        ++j;
      }
    }
    if (out.terms.size() > kMaxLinearTerms) return atom(self);
    return out;
  }

  Form compute(NodeId id) const {
    const Node& n = to_.node(id);
    auto constant_operand = [&](NodeId x, double* value) {
      if (to_.node(x).op != Op::kConstant) return false;
      *value = to_.node(x).value;
      return true;
    };
    double k = 0.0;
    switch (n.op) {
      case Op::kConstant:
        return Form{n.value, {}};
      case Op::kAdd:
        return sum(forms_[n.a], 1.0, forms_[n.b], 1.0, id);
      case Op::kSub:
        return sum(forms_[n.a], 1.0, forms_[n.b], -1.0, id);
      case Op::kNeg:
        return scaled(forms_[n.a], -1.0);
      case Op::kMul:
        if (constant_operand(n.a, &k)) return scaled(forms_[n.b], k);
        if (constant_operand(n.b, &k)) return scaled(forms_[n.a], k);
        return atom(id);
      default:
        return atom(id);
    }
  }

  Graph& to_;
  std::vector<Form> forms_;  // by node id of to_
  std::unordered_map<Form, Expr, FormHash> by_form_;
};

}  // namespace

std::vector<Expr> fold_linear(const Graph& from, std::span<const Expr> outputs, Graph& to,
                              LinearFoldStats* stats) {
  if (&from == &to)
    throw std::invalid_argument("rdyn::sym::fold_linear: from and to are one graph");
  const std::vector<bool> reachable = from.reachable(outputs);
  std::vector<NodeId> order;
  for (NodeId id = 0; id < from.size(); ++id) {
    if (reachable[id]) order.push_back(id);
  }
  std::sort(order.begin(), order.end(), [&](NodeId x, NodeId y) { return from.precedes(x, y); });

  LinearFoldStats local;
  Folder folder(to);
  std::vector<Expr> image(from.size());
  for (const NodeId id : order) {
    image[id] = folder.canonical(detail::rebuild_node(from.node(id), to, image), local);
  }
  std::vector<Expr> result;
  result.reserve(outputs.size());
  for (const Expr out : outputs) result.push_back(out.is_constant() ? out : image[out.id()]);
  if (stats) *stats = local;
  return result;
}

}  // namespace rdyn::sym
