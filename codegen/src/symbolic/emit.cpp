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

// An identifier that cannot be one of the emitted temporaries (t<digits>, s_..., c_...) nor a
// reserved one (no "__").
bool is_output_identifier(std::string_view s) {
  if (s.empty() || !is_alpha(s[0])) return false;
  for (const char c : s) {
    if (!is_alpha(c) && !is_digit(c) && c != '_') return false;
  }
  if (s.find("__") != std::string_view::npos) return false;
  if (s.starts_with("s_") || s.starts_with("c_")) return false;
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
  std::size_t next_temporary = 0;
  for (NodeId id = 0; id < nodes.size(); ++id) {
    if (!live[id] || folded[id]) continue;
    const Node& n = nodes[id];
    if (n.op == Op::kConstant) {
      text[id] = constant_operand(n.value);
      continue;
    }
    if (n.op == Op::kVariable) {
      text[id] = input_name(n);
      continue;
    }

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
  }

  for (std::size_t k = 0; k < outputs.size(); ++k) {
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
