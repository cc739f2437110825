#include "rdyn/symbolic/emit.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <stdexcept>
#include <string_view>
#include <tuple>
#include <unordered_set>

#include "rebuild.hpp"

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
// input local (i_...), the scratch array (w) nor a reserved one (no "__").
bool is_output_identifier(std::string_view s) {
  if (s.empty() || !is_alpha(s[0])) return false;
  for (const char c : s) {
    if (!is_alpha(c) && !is_digit(c) && c != '_') return false;
  }
  if (s.find("__") != std::string_view::npos) return false;
  if (s.starts_with("s_") || s.starts_with("c_") || s.starts_with("i_")) return false;
  if (s == "w") return false;  // the scratch array of split bodies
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

// Identifiers joined by "::", e.g. "detail::sin_cos".
bool is_qualified_name(std::string_view s) {
  std::size_t pos = 0;
  while (true) {
    const std::size_t start = pos;
    if (pos == s.size() || !(is_alpha(s[pos]) || s[pos] == '_')) return false;
    while (pos < s.size() && (is_alpha(s[pos]) || is_digit(s[pos]) || s[pos] == '_')) ++pos;
    if (pos == s.size()) return pos > start;
    if (s.substr(pos, 2) != "::") return false;
    pos += 2;
  }
}

void check_options(const EmitOptions& options) {
  if (options.indent.find_first_not_of(" \t") != std::string::npos) {
    throw std::invalid_argument("emit_function_body: indent must be spaces and tabs");
  }
  if (options.scalar.empty()) throw std::invalid_argument("emit_function_body: empty scalar");
  if (!options.sin_cos_function.empty() && !is_qualified_name(options.sin_cos_function)) {
    throw std::invalid_argument("emit_function_body: bad sin_cos_function '" +
                                options.sin_cos_function + "'");
  }
}

// The variable whose value node `arg` is, or is offset from: the variable itself, or the
// variable plus or minus a constant (a joint angle and its frame's offset, q + θ₀); kNoNode
// for anything else.
NodeId offset_input(std::span<const Node> nodes, NodeId arg) {
  const Node& n = nodes[arg];
  if (n.op == Op::kVariable) return arg;
  if (n.op != Op::kAdd && n.op != Op::kSub) return kNoNode;
  const Op a = nodes[n.a].op, b = nodes[n.b].op;
  if (a == Op::kVariable && b == Op::kConstant) return n.a;
  if (n.op == Op::kAdd && a == Op::kConstant && b == Op::kVariable) return n.b;
  return kNoNode;
}

// The structure of an input call's argument, for ordering: the input's index, then the
// variable itself before an offset one, offsets by form and value.
std::tuple<int, Op, std::uint64_t> input_argument_key(std::span<const Node> nodes, NodeId arg) {
  const Node& n = nodes[arg];
  const NodeId input = offset_input(nodes, arg);
  if (input == arg) return {n.variable_index(), Op::kConstant, 0};
  const NodeId constant = nodes[n.a].op == Op::kConstant ? n.a : n.b;
  return {nodes[input].variable_index(), n.op, std::bit_cast<std::uint64_t>(nodes[constant].value)};
}

// The live calls of an input or of an offset input (sin q0, cos q0, sin(q1 + 0.5), sqrt q1,
// ...), by input index, then argument, then operation: an order of structure, not of node ids,
// which follow creation order (expr.hpp).
std::vector<NodeId> input_calls(std::span<const Node> nodes, const std::vector<bool>& live) {
  std::vector<NodeId> calls;
  for (NodeId id = 0; id < nodes.size(); ++id) {
    if (live[id] && is_call(nodes[id].op) && offset_input(nodes, nodes[id].a) != kNoNode) {
      calls.push_back(id);
    }
  }
  const auto key = [nodes](NodeId id) {
    return std::pair{input_argument_key(nodes, nodes[id].a), nodes[id].op};
  };
  std::sort(calls.begin(), calls.end(), [&key](NodeId x, NodeId y) { return key(x) < key(y); });
  return calls;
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
  for (const NodeId id : input_calls(nodes, live)) {
    const NodeId angle = nodes[id].a;
    const NodeId input = offset_input(nodes, angle);
    if (!done[input]) order.push_back(input);
    if (!done[angle] && angle != input) order.push_back(angle);
    done[id] = done[angle] = done[input] = true;
    order.push_back(id);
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

// One printed line, without indent and newline: `const T name = ...;` or `out[k] = name;`.
struct Line {
  std::string text;
  NodeId defines = kNoNode;                      // the node this line names, if a `const T` line
  std::array<NodeId, 2> uses{kNoNode, kNoNode};  // named nodes it reads
  bool operation = false;                        // counted in EmitStats::operations
};

// The whole body as lines, in print order, and what they count.
struct Listing {
  std::vector<Line> lines;
  std::vector<std::string> names;  // per node: how it is referred to
  EmitStats counts;
};

void check_arguments(std::span<const Expr> outputs, std::span<const std::string> output_lvalues,
                     const InputNames& inputs, const EmitOptions& options) {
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
}

// Sub nodes printed inside their negation: -(a - b) is printed as b - a (one operation, not
// dependent on a - b); a difference used only by its negation is then not printed at all.
std::vector<bool> folded_differences(std::span<const Node> nodes, const std::vector<bool>& live,
                                     std::span<const Expr> outputs) {
  const std::vector<std::size_t> uses = detail::use_counts(nodes, live, outputs);
  std::vector<bool> folded(nodes.size(), false);
  for (NodeId id = 0; id < nodes.size(); ++id) {
    const Node& n = nodes[id];
    if (live[id] && n.op == Op::kNeg && nodes[n.a].op == Op::kSub && uses[n.a] == 1) {
      folded[n.a] = true;
    }
  }
  return folded;
}

// Builds the lines of the body; see the header for the order and the naming.
class Lister {
 public:
  Lister(const Graph& graph, std::span<const Expr> outputs,
         std::span<const std::string> output_lvalues, const InputNames& inputs,
         const EmitOptions& options)
      : nodes_(graph.nodes()),
        outputs_(outputs),
        lvalues_(output_lvalues),
        inputs_(inputs),
        options_(options),
        live_(graph.reachable(outputs)),  // also checks graph membership
        scheduled_(options.order == EmitOrder::kDepthFirst) {
    listing_.names.resize(nodes_.size());
    named_.assign(nodes_.size(), false);
    name_offset_inputs();
  }

  Listing run() {
    listing_.lines.reserve(static_cast<std::size_t>(std::count(live_.begin(), live_.end(), true)) +
                           outputs_.size());
    name_leaves();
    const std::vector<bool> folded = folded_differences(nodes_, live_, outputs_);
    const std::vector<std::vector<std::size_t>> stored_at = early_stores();
    std::vector<bool> stored(outputs_.size(), false);
    const std::vector<bool> batched = batch_sin_cos();
    for (const NodeId id : emission_order(nodes_, live_, outputs_, scheduled_)) {
      const Op op = nodes_[id].op;
      if (folded[id] || op == Op::kConstant || op == Op::kVariable) continue;
      if (!batched[id]) add_operation(id);
      if (!scheduled_) continue;
      for (const std::size_t k : stored_at[id]) {
        add_store(k);
        stored[k] = true;
      }
    }
    for (std::size_t k = 0; k < outputs_.size(); ++k) {
      if (!stored[k]) add_store(k);
    }
    return std::move(listing_);
  }

 private:
  const std::string& input_name(const Node& n) const {
    const auto index = static_cast<std::size_t>(n.variable_index());
    if (index >= inputs_.size() || inputs_[index].empty()) {
      throw std::invalid_argument("emit_function_body: variable " + std::to_string(index) +
                                  " has no input name");
    }
    return inputs_[index];
  }

  // Constants are printed in place; inputs too (kCreation) or read into locals first
  // (kDepthFirst): then every input is read before the first output is written, so outputs
  // may alias inputs and the compiler need not reload inputs after each store.
  void name_leaves() {
    std::vector<NodeId> variables;
    for (NodeId id = 0; id < nodes_.size(); ++id) {
      if (!live_[id]) continue;
      if (nodes_[id].op == Op::kConstant) listing_.names[id] = constant_operand(nodes_[id].value);
      if (nodes_[id].op == Op::kVariable) variables.push_back(id);
    }
    // By input index, whatever order the variables were created in.
    std::sort(variables.begin(), variables.end(), [this](NodeId x, NodeId y) {
      return nodes_[x].variable_index() < nodes_[y].variable_index();
    });
    for (const NodeId id : variables) {
      const Node& n = nodes_[id];
      std::string& name = listing_.names[id];
      if (!scheduled_) {
        name = input_name(n);
        continue;
      }
      name = "i_" + input_identifier(input_name(n));
      add_line("const " + options_.scalar + ' ' + name + " = " + input_name(n) + ';', id, {},
               false);
    }
  }

  // The offset inputs that sin, cos, ... read (q[1] + 0.5: a joint angle and its frame's
  // offset) are named after their input: i_q1_offset, then i_q1_offset2, ... in the order of
  // input_calls; their sin and cos s_q1_offset, c_q1_offset. No input's own names end so (an
  // input identifier ends in its index).
  void name_offset_inputs() {
    offset_names_.assign(nodes_.size(), std::string());
    std::vector<int> offsets_of(inputs_.size(), 0);
    for (const NodeId id : input_calls(nodes_, live_)) {
      const NodeId arg = nodes_[id].a;
      const NodeId input = offset_input(nodes_, arg);
      if (arg == input || !offset_names_[arg].empty()) continue;
      const int k = ++offsets_of.at(static_cast<std::size_t>(nodes_[input].variable_index()));
      offset_names_[arg] = "i_" + input_identifier(input_name(nodes_[input])) + "_offset" +
                           (k > 1 ? std::to_string(k) : std::string());
    }
  }

  // The name of a call of an input or offset input: s_q1, c_q1_offset, ...
  std::string input_call_name(const Node& call) const {
    const std::string prefix = call.op == Op::kSin ? "s_" : "c_";
    if (nodes_[call.a].op == Op::kVariable) {
      return prefix + input_identifier(input_name(nodes_[call.a]));
    }
    return prefix + offset_names_[call.a].substr(2);
  }

  // `a + b` for a binary node, with the names its operands have.
  std::string binary_text(const Node& n) const {
    std::string text = listing_.names[n.a];
    return text.append(binary_symbol(n.op)).append(listing_.names[n.b]);
  }

  // EmitOptions::sin_cos_function: the sin and cos of every input (or offset input, printed
  // just before) in one call (emit.hpp); true for the nodes printed here. Their lines are not
  // operation lines, so that a split never separates them from the arrays they read: they all
  // stay in the first piece.
  std::vector<bool> batch_sin_cos() {
    std::vector<bool> batched(nodes_.size(), false);
    if (!scheduled_ || options_.sin_cos_function.empty()) return batched;
    std::vector<NodeId> calls;
    std::vector<NodeId> angles;  // arguments, in the order of input_calls
    std::vector<std::size_t> slot(nodes_.size(), 0);
    for (const NodeId id : input_calls(nodes_, live_)) {
      const Node& n = nodes_[id];
      if (n.op != Op::kSin && n.op != Op::kCos) continue;
      calls.push_back(id);
      if (std::find(angles.begin(), angles.end(), n.a) == angles.end()) angles.push_back(n.a);
    }
    if (calls.empty()) return batched;
    const std::string& t = options_.scalar;
    for (const NodeId angle : angles) {
      if (offset_names_[angle].empty()) continue;
      const Node& n = nodes_[angle];
      listing_.names[angle] = offset_names_[angle];
      add_line("const " + t + ' ' + offset_names_[angle] + " = " + binary_text(n) + ';', angle,
               {n.a, n.b}, false);
      count(n.op, listing_.counts);
      batched[angle] = true;
    }
    const std::string size = "[" + std::to_string(angles.size()) + "]";
    std::string init = "const " + t + " i_all" + size + " = {";
    for (std::size_t k = 0; k < angles.size(); ++k) {
      init.append(k ? ", " : "").append(listing_.names[angles[k]]);
      slot[angles[k]] = k;
    }
    add_line(init + "};", kNoNode, {kNoNode, kNoNode}, false);
    add_line(t + " s_all" + size + ", c_all" + size + ";", kNoNode, {kNoNode, kNoNode}, false);
    add_line(options_.sin_cos_function + "(i_all, s_all, c_all);", kNoNode, {kNoNode, kNoNode},
             false);
    for (const NodeId id : calls) {
      const Node& n = nodes_[id];
      const bool is_sin = n.op == Op::kSin;
      std::string name = input_call_name(n);
      add_line("const " + t + ' ' + name + " = " + (is_sin ? "s_all[" : "c_all[") +
                   std::to_string(slot[n.a]) + "];",
               id, {kNoNode, kNoNode}, false);
      listing_.names[id] = std::move(name);
      count(n.op, listing_.counts);
      batched[id] = true;
    }
    return batched;
  }

  // Which outputs take node id's value, to store them as soon as it is computed (kDepthFirst).
  std::vector<std::vector<std::size_t>> early_stores() const {
    std::vector<std::vector<std::size_t>> stored_at(scheduled_ ? nodes_.size() : 0);
    if (!scheduled_) return stored_at;
    for (std::size_t k = 0; k < outputs_.size(); ++k) {
      if (!outputs_[k].is_constant() && nodes_[outputs_[k].id()].op != Op::kVariable) {
        stored_at[outputs_[k].id()].push_back(k);
      }
    }
    return stored_at;
  }

  void add_line(std::string text, NodeId defines, std::array<NodeId, 2> reads, bool operation) {
    Line line{std::move(text), defines, {kNoNode, kNoNode}, operation};
    for (std::size_t i = 0; i < reads.size(); ++i) {
      if (reads[i] != kNoNode && named_[reads[i]]) line.uses[i] = reads[i];
    }
    if (defines != kNoNode) named_[defines] = true;
    listing_.lines.push_back(std::move(line));
  }

  void add_operation(NodeId id) {
    const Node& n = nodes_[id];
    const std::vector<std::string>& names = listing_.names;
    std::string name;
    if ((n.op == Op::kSin || n.op == Op::kCos) &&
        (nodes_[n.a].op == Op::kVariable || !offset_names_[n.a].empty())) {
      name = input_call_name(n);
    } else if (!offset_names_[id].empty()) {
      name = offset_names_[id];
    } else {
      name = "t";
      name += std::to_string(next_temporary_++);
    }
    std::string text = "const " + options_.scalar + ' ' + name + " = ";
    Op printed = n.op;
    std::array<NodeId, 2> reads{n.a, kNoNode};
    if (arity(n.op) == 2) {
      text.append(names[n.a]).append(binary_symbol(n.op)).append(names[n.b]);
      reads[1] = n.b;
    } else if (n.op == Op::kNeg && nodes_[n.a].op == Op::kSub) {
      const Node& difference = nodes_[n.a];
      text.append(names[difference.b]).append(binary_symbol(Op::kSub)).append(names[difference.a]);
      reads = {difference.b, difference.a};
      printed = Op::kSub;
    } else if (n.op == Op::kNeg) {
      text.append("-").append(names[n.a]);
    } else {
      text.append(function_name(n.op)).append("(").append(names[n.a]).append(")");
    }
    text += ';';
    count(printed, listing_.counts);
    listing_.names[id] = std::move(name);
    add_line(std::move(text), id, reads, true);
  }

  void add_store(std::size_t k) {
    const Expr e = outputs_[k];
    std::string text = lvalues_[k] + " = ";
    if (e.is_constant()) {
      text.append(options_.scalar).append("(").append(double_literal(e.value())).append(")");
    } else {
      text += listing_.names[e.id()];
    }
    text += ';';
    add_line(std::move(text), kNoNode, {e.is_constant() ? kNoNode : e.id(), kNoNode}, false);
  }

  std::span<const Node> nodes_;
  std::span<const Expr> outputs_;
  std::span<const std::string> lvalues_;
  const InputNames& inputs_;
  const EmitOptions& options_;
  std::vector<bool> live_;
  bool scheduled_;
  std::vector<bool> named_;                // has a `const T` line already
  std::vector<std::string> offset_names_;  // per node: i_q1_offset, ... (name_offset_inputs)
  std::size_t next_temporary_ = 0;
  Listing listing_;
};

void append_line(std::string& out, const std::string& indent, std::string_view text) {
  out.append(indent).append(text).append("\n");
}

std::string join(const Listing& listing, const EmitOptions& options) {
  std::string out;
  std::size_t size = 0;
  for (const Line& line : listing.lines) size += options.indent.size() + line.text.size() + 1;
  out.reserve(size);
  for (const Line& line : listing.lines) append_line(out, options.indent, line.text);
  return out;
}

// Index of the first line of each piece: about equal operation counts, at most `limit` each.
// A cut goes before an operation line, so that outputs stay with the line that computes them.
std::vector<std::size_t> piece_starts(const std::vector<Line>& lines, std::size_t operations,
                                      std::size_t limit) {
  const std::size_t pieces = (operations + limit - 1) / limit;
  const std::size_t per_piece = (operations + pieces - 1) / pieces;
  std::vector<std::size_t> starts{0};
  std::size_t in_piece = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (!lines[i].operation) continue;
    if (in_piece == per_piece) {
      starts.push_back(i);
      in_piece = 0;
    }
    ++in_piece;
  }
  return starts;
}

// Prints the pieces of a split body with their scratch stores and loads (emit.hpp, Splitting).
class Splitter {
 public:
  Splitter(const Listing& listing, std::size_t node_count, const EmitOptions& options)
      : listing_(listing),
        options_(options),
        piece_of_(node_count, 0),
        last_piece_(node_count, 0),
        slot_(node_count, 0),
        loaded_in_(node_count, kNone) {}

  EmittedBody run(const std::vector<std::size_t>& starts) {
    find_ranges(starts);
    EmittedBody body;
    std::vector<std::vector<NodeId>> released(starts.size());  // slots free after piece p
    for (std::uint32_t p = 0; p < starts.size(); ++p) {
      if (p > 0) {
        for (const NodeId v : released[p - 1]) free_slots_.insert(slot_[v]);
      }
      const std::size_t end = p + 1 < starts.size() ? starts[p + 1] : listing_.lines.size();
      std::string out;
      for (std::size_t i = starts[p]; i < end; ++i) print(listing_.lines[i], p, out, released);
      body.pieces.push_back(std::move(out));
    }
    body.scratch_size = std::max<std::size_t>(scratch_size_, 1);
    return body;
  }

 private:
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

  // The piece each named node is computed in and the last piece that reads it.
  void find_ranges(const std::vector<std::size_t>& starts) {
    std::uint32_t p = 0;
    for (std::size_t i = 0; i < listing_.lines.size(); ++i) {
      while (p + 1 < starts.size() && starts[p + 1] == i) ++p;
      const Line& line = listing_.lines[i];
      for (const NodeId u : line.uses) {
        if (u != kNoNode) last_piece_[u] = p;
      }
      if (line.defines != kNoNode) piece_of_[line.defines] = last_piece_[line.defines] = p;
    }
  }

  void print(const Line& line, std::uint32_t p, std::string& out,
             std::vector<std::vector<NodeId>>& released) {
    for (const NodeId u : line.uses) {
      if (u == kNoNode || piece_of_[u] == p || loaded_in_[u] == p) continue;
      loaded_in_[u] = p;
      append_line(out, options_.indent,
                  "const " + options_.scalar + ' ' + listing_.names[u] + " = w[" +
                      std::to_string(slot_[u]) + "];");
    }
    append_line(out, options_.indent, line.text);
    const NodeId v = line.defines;
    if (v == kNoNode || last_piece_[v] == p) return;
    slot_[v] = take_slot();
    released[last_piece_[v]].push_back(v);
    append_line(out, options_.indent,
                "w[" + std::to_string(slot_[v]) + "] = " + listing_.names[v] + ";");
  }

  std::size_t take_slot() {
    if (free_slots_.empty()) return scratch_size_++;
    const std::size_t slot = *free_slots_.begin();
    free_slots_.erase(free_slots_.begin());
    return slot;
  }

  const Listing& listing_;
  const EmitOptions& options_;
  std::vector<std::uint32_t> piece_of_;
  std::vector<std::uint32_t> last_piece_;
  std::vector<std::size_t> slot_;
  std::vector<std::uint32_t> loaded_in_;  // the last piece that loaded the node from w
  std::set<std::size_t> free_slots_;
  std::size_t scratch_size_ = 0;
};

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

EmittedBody emit_function_pieces(const Graph& graph, std::span<const Expr> outputs,
                                 std::span<const std::string> output_lvalues,
                                 const InputNames& inputs, EmitStats* stats,
                                 const EmitOptions& options) {
  check_arguments(outputs, output_lvalues, inputs, options);
  const Listing listing = Lister(graph, outputs, output_lvalues, inputs, options).run();
  if (stats) *stats = listing.counts;
  const std::size_t limit = options.max_piece_operations;
  if (limit == 0 || listing.counts.operations <= limit) {
    return EmittedBody{{join(listing, options)}, 0};
  }
  const std::vector<std::size_t> starts =
      piece_starts(listing.lines, listing.counts.operations, limit);
  return Splitter(listing, graph.nodes().size(), options).run(starts);
}

std::string emit_function_body(const Graph& graph, std::span<const Expr> outputs,
                               std::span<const std::string> output_lvalues,
                               const InputNames& inputs, EmitStats* stats,
                               const EmitOptions& options) {
  EmitOptions unsplit = options;
  unsplit.max_piece_operations = 0;
  return emit_function_pieces(graph, outputs, output_lvalues, inputs, stats, unsplit)
      .pieces.front();
}

}  // namespace rdyn::sym
