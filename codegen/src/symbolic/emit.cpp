#include "rdyn/symbolic/emit.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string_view>
#include <unordered_set>

namespace rdyn::sym {
namespace {

bool is_lower(char c) {
  return c >= 'a' && c <= 'z';
}
bool is_alpha(char c) {
  return is_lower(c) || (c >= 'A' && c <= 'Z');
}
bool is_digit(char c) {
  return c >= '0' && c <= '9';
}

// Consumes [0-9]+ at `pos`; false if there is no digit.
bool eat_digits(std::string_view s, std::size_t& pos) {
  const std::size_t start = pos;
  while (pos < s.size() && is_digit(s[pos])) ++pos;
  return pos > start;
}

bool eat(std::string_view s, std::size_t& pos, char c) {
  if (pos < s.size() && s[pos] == c) {
    ++pos;
    return true;
  }
  return false;
}

// [a-z]+(_[a-z]+)*\[[0-9]+\], e.g. "q[0]", "qd[12]", "q_ref[3]".
bool is_input_name(std::string_view s) {
  std::size_t pos = 0;
  do {
    const std::size_t start = pos;
    while (pos < s.size() && is_lower(s[pos])) ++pos;
    if (pos == start) return false;
  } while (eat(s, pos, '_'));
  return eat(s, pos, '[') && eat_digits(s, pos) && eat(s, pos, ']') && pos == s.size();
}

// An identifier that cannot be one of the emitted temporaries (t<digits>, s_..., c_...), an
// input local (i_...) nor a reserved one (no "__").
bool is_output_identifier(std::string_view s) {
  if (s.empty() || !is_alpha(s[0])) return false;
  for (const char c : s) {
    if (!is_alpha(c) && !is_digit(c) && c != '_') return false;
  }
  if (s.find("__") != std::string_view::npos) return false;
  if (s.starts_with("s_") || s.starts_with("c_") || s.starts_with("i_")) return false;
  if (s.size() > 1 && s[0] == 't' && s.find_first_not_of("0123456789", 1) == std::string::npos) {
    return false;
  }
  return true;
}

// identifier followed by ([N])+ or (N) or (N, N), e.g. "M[3]", "M(1, 2)".
bool is_output_lvalue(std::string_view s) {
  const std::size_t open = s.find_first_of("[(");
  if (open == std::string_view::npos || !is_output_identifier(s.substr(0, open))) return false;
  std::size_t pos = open;
  if (s[open] == '[') {
    while (eat(s, pos, '[')) {
      if (!eat_digits(s, pos) || !eat(s, pos, ']')) return false;
    }
    return pos == s.size();
  }
  ++pos;
  if (!eat_digits(s, pos)) return false;
  if (eat(s, pos, ',')) {
    eat(s, pos, ' ');
    if (!eat_digits(s, pos)) return false;
  }
  return eat(s, pos, ')') && pos == s.size();
}

// "q[0]" -> "q0": injective on input names, whose words contain no digits.
std::string input_identifier(std::string_view name) {
  std::string out;
  for (const char c : name) {
    if (c != '[' && c != ']') out += c;
  }
  return out;
}

// A constant as an operand: negative literals are parenthesised.
std::string constant_operand(double value) {
  std::string literal = double_literal(value);
  if (std::signbit(value)) {
    literal.insert(literal.begin(), '(');
    literal.push_back(')');
  }
  return literal;
}

const char* binary_symbol(Op op) {
  switch (op) {
    case Op::kAdd:
      return " + ";
    case Op::kSub:
      return " - ";
    case Op::kMul:
      return " * ";
    default:
      return " / ";
  }
}

const char* function_name(Op op) {
  switch (op) {
    case Op::kSin:
      return "sin";
    case Op::kCos:
      return "cos";
    case Op::kSqrt:
      return "sqrt";
    case Op::kExp:
      return "exp";
    case Op::kLog:
      return "log";
    default:
      return "tanh";
  }
}

bool is_call(Op op) {
  return op == Op::kSin || op == Op::kCos || op == Op::kSqrt || op == Op::kExp || op == Op::kLog ||
         op == Op::kTanh;
}

void count(Op op, EmitStats& s) {
  switch (op) {
    case Op::kAdd:
      ++s.additions;
      break;
    case Op::kSub:
      ++s.subtractions;
      break;
    case Op::kMul:
      ++s.multiplications;
      break;
    case Op::kDiv:
      ++s.divisions;
      break;
    case Op::kNeg:
      ++s.negations;
      break;
    default:
      ++s.calls;
      if (op == Op::kSin) ++s.sin_calls;
      if (op == Op::kCos) ++s.cos_calls;
      break;
  }
  ++s.temporaries;
  ++s.operations;
}

void check_options(const EmitOptions& options) {
  if (options.indent.find_first_not_of(" \t") != std::string::npos) {
    throw std::invalid_argument("emit_function_body: indent must be spaces and tabs");
  }
  if (options.scalar.empty()) throw std::invalid_argument("emit_function_body: empty scalar");
}

// The live nodes in the order they are printed. kCreation: id order. kDepthFirst: for each
// output in turn, its not yet printed arguments depth first (post-order), so that a value is
// computed close to where it is used and outputs can be stored as soon as they are known;
// between the two arguments of a node, the one with the larger tree goes first (Sethi–Ullman).
std::vector<NodeId> emission_order(std::span<const Node> nodes, const std::vector<bool>& live,
                                   std::span<const Expr> outputs, bool depth_first) {
  std::vector<NodeId> order;
  if (!depth_first) {
    for (NodeId id = 0; id < nodes.size(); ++id)
      if (live[id]) order.push_back(id);
    return order;
  }
  // size[id]: operations in the tree of id, saturated (shared nodes counted per use).
  std::vector<std::uint32_t> size(nodes.size(), 0);
  for (NodeId id = 0; id < nodes.size(); ++id) {
    if (!live[id]) continue;
    const Node& n = nodes[id];
    const int k = arity(n.op);
    if (k == 0) continue;
    std::uint64_t total = 1 + std::uint64_t{size[n.a]} + (k == 2 ? size[n.b] : 0);
    size[id] = static_cast<std::uint32_t>(std::min<std::uint64_t>(total, 1u << 30));
  }
  std::vector<bool> done(nodes.size(), false);
  // Function calls of an input (sin q0, cos q0, ...) come first: a call clobbers every
  // floating-point register, so it is cheapest while nothing else is live.
  for (NodeId id = 0; id < nodes.size(); ++id) {
    const Node& n = nodes[id];
    if (live[id] && is_call(n.op) && nodes[n.a].op == Op::kVariable) {
      done[id] = done[n.a] = true;
      order.push_back(n.a);
      order.push_back(id);
    }
  }
  std::vector<std::pair<NodeId, bool>> stack;  // (node, arguments already pushed)
  for (const Expr e : outputs) {
    if (e.is_constant()) continue;
    stack.push_back({e.id(), false});
    while (!stack.empty()) {
      auto [id, expanded] = stack.back();
      if (done[id]) {
        stack.pop_back();
        continue;
      }
      const Node& n = nodes[id];
      const int k = arity(n.op);
      if (expanded || k == 0) {
        stack.pop_back();
        done[id] = true;
        order.push_back(id);
        continue;
      }
      stack.back().second = true;
      NodeId first = n.a, second = k == 2 ? n.b : kNoNode;
      if (second != kNoNode && size[second] > size[first]) std::swap(first, second);
      if (second != kNoNode && !done[second]) stack.push_back({second, false});  // runs last
      if (!done[first]) stack.push_back({first, false});
    }
  }
  return order;
}

}  // namespace

std::string double_literal(double value) {
  if (!std::isfinite(value)) {
    throw std::invalid_argument("rdyn::sym::double_literal: not a finite number");
  }
  std::array<char, 64> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  std::string text(buffer.data(), result.ptr);
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return text;
}

std::string emit_function_body(const Graph& graph, std::span<const Expr> outputs,
                               std::span<const std::string> output_lvalues,
                               const InputNames& inputs, EmitStats* stats,
                               const EmitOptions& options) {
  check_options(options);
  if (outputs.size() != output_lvalues.size()) {
    throw std::invalid_argument("emit_function_body: " + std::to_string(outputs.size()) +
                                " outputs but " + std::to_string(output_lvalues.size()) +
                                " lvalues");
  }
  for (const std::string& lvalue : output_lvalues) {
    if (!is_output_lvalue(lvalue)) {
      throw std::invalid_argument("emit_function_body: bad output lvalue '" + lvalue + "'");
    }
  }
  std::unordered_set<std::string_view> seen;
  for (const std::string& name : inputs) {
    if (name.empty()) continue;
    if (!is_input_name(name)) {
      throw std::invalid_argument("emit_function_body: bad input name '" + name + "'");
    }
    if (!seen.insert(name).second) {
      throw std::invalid_argument("emit_function_body: input name '" + name + "' used twice");
    }
  }

  const std::vector<bool> live = graph.reachable(outputs);  // also checks graph membership
  const std::span<const Node> nodes = graph.nodes();
  std::vector<std::string> text(nodes.size());  // how node id is referred to
  const auto input_name = [&inputs](const Node& n) -> const std::string& {
    const auto index = static_cast<std::size_t>(n.variable_index());
    if (index >= inputs.size() || inputs[index].empty()) {
      throw std::invalid_argument("emit_function_body: variable " + std::to_string(index) +
                                  " has no input name");
    }
    return inputs[index];
  };

  // -(a - b) is printed as b - a (one operation, not dependent on a - b); a difference used
  // only by its negation is then not printed at all.
  std::vector<std::uint32_t> uses(nodes.size(), 0);
  for (NodeId id = 0; id < nodes.size(); ++id) {
    if (!live[id]) continue;
    const int k = arity(nodes[id].op);
    if (k >= 1) ++uses[nodes[id].a];
    if (k == 2) ++uses[nodes[id].b];
  }
  for (const Expr e : outputs) {
    if (!e.is_constant()) ++uses[e.id()];
  }
  std::vector<bool> folded(nodes.size(), false);  // Sub nodes printed inside their negation
  for (NodeId id = 0; id < nodes.size(); ++id) {
    const Node& n = nodes[id];
    if (live[id] && n.op == Op::kNeg && nodes[n.a].op == Op::kSub && uses[n.a] == 1) {
      folded[n.a] = true;
    }
  }

  EmitStats counts;
  std::string out;
  out.reserve(40 * static_cast<std::size_t>(std::count(live.begin(), live.end(), true)) +
              32 * outputs.size());
  const bool scheduled = options.order == EmitOrder::kDepthFirst;
  for (NodeId id = 0; id < nodes.size(); ++id) {
    if (!live[id]) continue;
    const Node& n = nodes[id];
    if (n.op == Op::kConstant) text[id] = constant_operand(n.value);
    if (n.op != Op::kVariable) continue;
    if (!scheduled) {
      text[id] = input_name(n);
      continue;
    }
    // Every input is read into a local before the first output is written, so outputs may
    // alias inputs and the compiler need not reload inputs after each store.
    text[id] = "i_" + input_identifier(input_name(n));
    out += options.indent;
    out += "const ";
    out += options.scalar;
    out += ' ';
    out += text[id];
    out += " = ";
    out += input_name(n);
    out += ";\n";
  }
  // Which outputs take node id's value, to store them as soon as it is computed (kDepthFirst).
  std::vector<std::vector<std::size_t>> stored_at(scheduled ? nodes.size() : 0);
  if (scheduled) {
    for (std::size_t k = 0; k < outputs.size(); ++k) {
      if (!outputs[k].is_constant() && nodes[outputs[k].id()].op != Op::kVariable) {
        stored_at[outputs[k].id()].push_back(k);
      }
    }
  }
  std::vector<bool> stored(outputs.size(), false);
  const std::vector<NodeId> order = emission_order(nodes, live, outputs, scheduled);
  std::size_t next_temporary = 0;
  for (const NodeId id : order) {
    if (folded[id]) continue;
    const Node& n = nodes[id];
    if (n.op == Op::kConstant || n.op == Op::kVariable) continue;

    std::string name;
    if ((n.op == Op::kSin || n.op == Op::kCos) && nodes[n.a].op == Op::kVariable) {
      name = n.op == Op::kSin ? "s_" : "c_";
      name += input_identifier(input_name(nodes[n.a]));
    } else {
      name = "t";
      name += std::to_string(next_temporary++);
    }
    out += options.indent;
    out += "const ";
    out += options.scalar;
    out += ' ';
    out += name;
    out += " = ";
    Op printed = n.op;
    if (arity(n.op) == 2) {
      out += text[n.a];
      out += binary_symbol(n.op);
      out += text[n.b];
    } else if (n.op == Op::kNeg && nodes[n.a].op == Op::kSub) {
      const Node& difference = nodes[n.a];
      out += text[difference.b];
      out += binary_symbol(Op::kSub);
      out += text[difference.a];
      printed = Op::kSub;
    } else if (n.op == Op::kNeg) {
      out += '-';
      out += text[n.a];
    } else {
      out += function_name(n.op);
      out += '(';
      out += text[n.a];
      out += ')';
    }
    out += ";\n";
    count(printed, counts);
    text[id] = std::move(name);
    if (scheduled) {
      for (const std::size_t k : stored_at[id]) {
        out += options.indent;
        out += output_lvalues[k];
        out += " = ";
        out += text[id];
        out += ";\n";
        stored[k] = true;
      }
    }
  }

  for (std::size_t k = 0; k < outputs.size(); ++k) {
    if (stored[k]) continue;
    out += options.indent;
    out += output_lvalues[k];
    out += " = ";
    if (outputs[k].is_constant()) {
      out += options.scalar;
      out += '(';
      out += double_literal(outputs[k].value());
      out += ')';
    } else {
      out += text[outputs[k].id()];
    }
    out += ";\n";
  }
  if (stats) *stats = counts;
  return out;
}

}  // namespace rdyn::sym
