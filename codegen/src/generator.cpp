#include "rdyn/generator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "rdyn/algorithm/coriolis_lean.hpp"
#include "rdyn/algorithm/crba.hpp"
#include "rdyn/algorithm/newton_euler.hpp"
#include "rdyn/algorithm/rnea.hpp"
#include "rdyn/io.hpp"
#include "rdyn/model.hpp"
#include "rdyn/symbolic/balance.hpp"
#include "rdyn/symbolic/emit.hpp"
#include "rdyn/symbolic/expr.hpp"
#include "rdyn/symbolic/linear_fold.hpp"
#include "symbolic/rebuild.hpp"

namespace rdyn {
namespace {

using sym::Expr;
using SymVector = Eigen::Matrix<Expr, Eigen::Dynamic, 1>;
using SymMatrix = Eigen::Matrix<Expr, Eigen::Dynamic, Eigen::Dynamic>;

constexpr std::string_view kCppKeywords[] = {"alignas",
                                             "alignof",
                                             "and",
                                             "and_eq",
                                             "asm",
                                             "atomic_cancel",
                                             "atomic_commit",
                                             "atomic_noexcept",
                                             "auto",
                                             "bitand",
                                             "bitor",
                                             "bool",
                                             "break",
                                             "case",
                                             "catch",
                                             "char",
                                             "char8_t",
                                             "char16_t",
                                             "char32_t",
                                             "class",
                                             "compl",
                                             "concept",
                                             "const",
                                             "consteval",
                                             "constexpr",
                                             "constinit",
                                             "const_cast",
                                             "continue",
                                             "co_await",
                                             "co_return",
                                             "co_yield",
                                             "decltype",
                                             "default",
                                             "delete",
                                             "do",
                                             "double",
                                             "dynamic_cast",
                                             "else",
                                             "enum",
                                             "explicit",
                                             "export",
                                             "extern",
                                             "false",
                                             "float",
                                             "for",
                                             "friend",
                                             "goto",
                                             "if",
                                             "inline",
                                             "int",
                                             "long",
                                             "mutable",
                                             "namespace",
                                             "new",
                                             "noexcept",
                                             "not",
                                             "not_eq",
                                             "nullptr",
                                             "operator",
                                             "or",
                                             "or_eq",
                                             "private",
                                             "protected",
                                             "public",
                                             "reflexpr",
                                             "register",
                                             "reinterpret_cast",
                                             "requires",
                                             "return",
                                             "short",
                                             "signed",
                                             "sizeof",
                                             "static",
                                             "static_assert",
                                             "static_cast",
                                             "struct",
                                             "switch",
                                             "synchronized",
                                             "template",
                                             "this",
                                             "thread_local",
                                             "throw",
                                             "true",
                                             "try",
                                             "typedef",
                                             "typeid",
                                             "typename",
                                             "union",
                                             "unsigned",
                                             "using",
                                             "virtual",
                                             "void",
                                             "volatile",
                                             "wchar_t",
                                             "while",
                                             "xor",
                                             "xor_eq"};

// Names a namespace must not take because the header or the C/C++ standard headers a user
// includes beside it declare them at global scope: <cmath> functions and common globals.
// Macros (NULL, EOF, HUGE_VAL, M_PI, ...) are excluded by is_macro_style.
constexpr std::string_view kStandardNames[] = {
    "std",      "abs",     "acos",    "asin",     "atan",      "atan2",   "cbrt",    "ceil",
    "copysign", "cos",     "cosh",    "erf",      "erfc",      "exp",     "exp2",    "expm1",
    "fabs",     "floor",   "fma",     "fmax",     "fmin",      "fmod",    "frexp",   "hypot",
    "isfinite", "isinf",   "isnan",   "ldexp",    "lgamma",    "log",     "log10",   "log1p",
    "log2",     "modf",    "nan",     "pow",      "remainder", "round",   "signbit", "sin",
    "sinh",     "sqrt",    "tan",     "tanh",     "tgamma",    "trunc",   "assert",  "errno",
    "main",     "exit",    "abort",   "malloc",   "free",      "size_t",  "int8_t",  "int16_t",
    "int32_t",  "int64_t", "uint8_t", "uint16_t", "uint32_t",  "uint64_t"};

// ALL_CAPS names are the convention for macros, which a namespace name must never meet.
bool is_macro_style(const std::string& name) {
  for (const char c : name)
    if (c >= 'a' && c <= 'z') return false;
  return true;
}

bool is_ascii_alpha(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');
}
bool is_ascii_digit(char c) {
  return c >= '0' && c <= '9';
}
bool is_plain(char c) {
  return is_ascii_alpha(c) || is_ascii_digit(c) || c == '_';
}

// A floating literal that parses back to exactly `value`; ±infinity as ±HUGE_VAL (<cmath>).
// The chain holds no NaN (the front end refuses them).
std::string double_literal(double value) {
  if (std::isinf(value)) return value > 0 ? "HUGE_VAL" : "-HUGE_VAL";
  return sym::double_literal(value);
}

// Text from the URDF inside a C++ string literal: only [A-Za-z0-9_ .-] pass; every other byte
// (quotes, backslashes, '?', newlines, non-ASCII) becomes an octal escape.
std::string string_literal(std::string_view text) {
  std::string out = "\"";
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (is_plain(ch) || ch == ' ' || ch == '.' || ch == '-') {
      out += ch;
    } else {
      const char octal[] = {'\\', static_cast<char>('0' + ((c >> 6) & 7)),
                            static_cast<char>('0' + ((c >> 3) & 7)),
                            static_cast<char>('0' + (c & 7)), '\0'};
      out += octal;
    }
  }
  return out + "\"";
}

// Text from outside inside a // comment: [A-Za-z0-9_.,=-] pass, other bytes become <xx> (hex), so
// no comment terminator, line splice, trigraph or newline can appear.
std::string comment_text(std::string_view text) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    // ',' and '=' end no comment and start no line: kept, so that a regenerate command with
    // --lock j=0.5 or --gravity 0,0,-3 in the header can be run as printed.
    if (is_plain(ch) || ch == '.' || ch == '-' || ch == ',' || ch == '=') {
      out += ch;
    } else {
      out += '<';
      out += kHex[c >> 4];
      out += kHex[c & 15];
      out += '>';
    }
  }
  return out;
}

// comment_text of each space-separated word, so that a command line stays readable.
std::string comment_words(std::string_view text) {
  std::string out;
  for (std::size_t start = 0; start <= text.size();) {
    const std::size_t end = std::min(text.find(' ', start), text.size());
    out.append(start ? " " : "").append(comment_text(text.substr(start, end - start)));
    start = end + 1;
  }
  return out;
}

template <class Values>
std::string double_array(const Values& values) {
  std::string out = "{";
  for (std::size_t i = 0; i < values.size(); ++i) {
    out += (i ? ", " : "") + double_literal(values[i]);
  }
  return out + "}";
}

// One generated function: its signature, the names of its inputs and the outputs it assigns.
struct FunctionSpec {
  std::string name;
  std::string doc;                   // comment lines above it (without "// ")
  std::vector<std::string> inputs;   // C++ parameter names of the input arrays, e.g. {"q", "qd"}
  std::vector<std::string> outputs;  // parameter names of the output arrays
  // Builds the output expressions from the symbolic input vectors (one per input array).
  using Builder = std::function<std::vector<std::vector<Expr>>(const Model<Expr>&,
                                                               const std::vector<SymVector>&)>;
  Builder build;
  // Other formulations of the same outputs, by name; the generator traces `build` and each of
  // these in both sets of body frames (emit_function) and keeps the variant of fewest
  // operations (the first of equals), naming it and the others' counts in the header.
  std::string build_name = {};
  std::vector<std::pair<std::string, Builder>> alternatives = {};
  // mass_matrix only: for double, its force carries may go on vector lanes instead
  // (mass_matrix_on_lanes), where that takes fewer operations.
  bool force_lanes = false;
};

std::vector<Expr> row_major(const SymMatrix& m) {
  std::vector<Expr> out;
  out.reserve(m.size());
  for (int i = 0; i < m.rows(); ++i)
    for (int j = 0; j < m.cols(); ++j) out.push_back(m(i, j));
  return out;
}

std::vector<Expr> as_vector(const SymVector& v) {
  return {v.data(), v.data() + v.size()};
}

// `[[maybe_unused]] const T* q, [[maybe_unused]] const T* qd, T* C`, and so on.
std::string parameter_list(const FunctionSpec& spec, bool outputs_maybe_unused) {
  std::string out;
  for (const std::string& in : spec.inputs) out += "[[maybe_unused]] const T* " + in + ", ";
  for (std::size_t o = 0; o < spec.outputs.size(); ++o) {
    out += (outputs_maybe_unused ? "[[maybe_unused]] T* " : "T* ") + spec.outputs[o];
    out += o + 1 < spec.outputs.size() ? ", " : "";
  }
  return out;
}

// The public function's doc comment and opening line, `template <class T>\nvoid NAME(...) {`.
std::string public_head(const FunctionSpec& spec) {
  std::ostringstream out;
  std::istringstream doc(spec.doc);
  for (std::string line; std::getline(doc, line);) out << "// " << line << "\n";
  out << "template <class T>\nvoid " << spec.name << "(" << parameter_list(spec, false) << ") {\n";
  return out.str();
}

// The public function's parameters as call arguments, "q, qd, M"; its pieces also take w.
std::string call_arguments(const FunctionSpec& spec) {
  std::string out;
  for (const std::string& in : spec.inputs) out += in + ", ";
  for (const std::string& o : spec.outputs) out += o + ", ";
  out.resize(out.size() - 2);  // every function has an output
  return out;
}

std::string piece_arguments(const FunctionSpec& spec) {
  return call_arguments(spec) + ", w";
}

// The helpers of a split function, in NAME::detail, and the public function calling them.
std::string split_function(const FunctionSpec& spec, const sym::EmittedBody& body, long operations,
                           std::size_t limit) {
  std::ostringstream out;
  out << "// The " << body.pieces.size() << " pieces of " << spec.name << " (below), " << operations
      << " operations in all, at most " << limit << " each,\n"
      << "// called in order: an optimiser needs memory and time superlinear in the size of one\n"
      << "// function. w carries the values that one piece computes and a later one reads.\n"
      << "// noinline: so that no compiler inlines the pieces, each called once, back into one\n"
      << "// block (compilers that do not know gnu:: attributes ignore it).\n"
      << "namespace detail {\n";
  for (std::size_t p = 0; p < body.pieces.size(); ++p) {
    out << "\ntemplate <class T>\n[[gnu::noinline]] void " << spec.name << "_part" << p << "("
        << parameter_list(spec, true) << ", [[maybe_unused]] T* w) {\n"
        << "  using std::cos;\n  using std::sin;\n"
        // The one sin_cos call, in the first piece (emit.hpp), from detail::sin_cos.
        << (body.pieces[p].find("Trig::sin_cos(") != std::string::npos
                ? "  using Trig = detail::trig;\n"
                : "")
        << body.pieces[p] << "}\n";
  }
  out << "\n}  // namespace detail\n\n";
  out << public_head(spec) << "  T w[" << body.scratch_size
      << "];  // values passed from one piece to a later one\n";
  for (std::size_t p = 0; p < body.pieces.size(); ++p) {
    out << "  detail::" << spec.name << "_part" << p << "(" << piece_arguments(spec) << ");\n";
  }
  out << "}\n";
  return out.str();
}

// `text` with two more spaces before every line (a body printed inside a struct).
std::string indented(const std::string& text) {
  std::string out;
  out.reserve(text.size() + text.size() / 16);
  bool line_start = true;
  for (const char c : text) {
    if (line_start && c != '\n') out += "  ";
    out += c;
    line_start = c == '\n';
  }
  return out;
}

// The operations that computing `outputs` takes: the nodes they reach other than constants and
// variables (the emitter prints each once).
std::size_t operation_count(const sym::Graph& graph, std::span<const Expr> outputs) {
  const std::vector<bool> reachable = graph.reachable(outputs);
  std::size_t count = 0;
  for (sym::NodeId id = 0; id < graph.size(); ++id) {
    const sym::Op op = graph.node(id).op;
    count += reachable[id] && op != sym::Op::kConstant && op != sym::Op::kVariable ? 1 : 0;
  }
  return count;
}

// Functions of more operations are emitted without the sum balancing (emit_form).
constexpr std::size_t kMaxBalancedOperations = 2000;

// operation_count as the emitter prints the graph: a negation of a difference used once is
// printed as the reversed difference (emit.cpp), one operation where the graph has two.
std::size_t printed_operation_count(const sym::Graph& graph, std::span<const Expr> outputs) {
  const std::vector<bool> reachable = graph.reachable(outputs);
  const std::vector<std::size_t> uses = sym::detail::use_counts(graph, reachable, outputs);
  std::size_t reversed = 0;
  for (sym::NodeId id = 0; id < graph.size(); ++id) {
    const sym::Node& n = graph.node(id);
    if (reachable[id] && n.op == sym::Op::kNeg && graph.node(n.a).op == sym::Op::kSub &&
        uses[n.a] == 1) {
      ++reversed;
    }
  }
  return operation_count(graph, outputs) - reversed;
}

// One formulation of a function traced on the symbolic scalar and emitted as straight-line
// code, cut into pieces above max_piece_operations.
struct EmittedForm {
  sym::EmittedBody body;
  FunctionStats stats;
};

// `flat` (written to `lvalues`) folded, balanced and emitted as straight-line code in pieces of
// at most max_piece_operations; stats.name is left empty.
EmittedForm emit_graph(const sym::Graph& graph, std::vector<Expr> flat,
                       const std::vector<std::string>& lvalues, const sym::InputNames& input_names,
                       std::size_t max_piece_operations) {
  // Sums that cancel across several operations (parallel-axis terms of two inertias, a rotation
  // undone by the next) are invisible to the construction rules, which see one operation at a
  // time; the folding pass finds them on the whole graph (linear_fold.hpp). It can also cost a
  // few operations (a rebuilt difference whose negation moves outwards): on large chains with
  // little to cancel that outweighs the gain (24 DoF: M 14 364 -> 14 393), and then the
  // function is emitted unfolded.
  sym::Graph folded;
  const std::vector<Expr> folded_flat = sym::fold_linear(graph, flat, folded);
  const bool use_folded = operation_count(folded, folded_flat) <= operation_count(graph, flat);
  if (use_folded) flat = folded_flat;
  const sym::Graph& chosen = use_folded ? folded : graph;
  // Sums rebuilt to shorten the longest chain of dependent operations (balance.hpp), which is
  // what bounds the small functions' time; kept when that chain is shorter and the count is
  // not larger (hash-consing can merge a rebuilt partial sum with another node, or not). Not
  // for functions above kMaxBalancedOperations: those are bound by the core's throughput and
  // their machine code by the instruction cache, where the order of a sum gains nothing and a
  // rebuilt body only moves the code (docs/codegen.md, "Sum balancing").
  sym::Graph balanced;
  bool use_balanced = false;
  std::vector<Expr> balanced_flat;
  if (printed_operation_count(chosen, flat) <= kMaxBalancedOperations) {
    balanced_flat = sym::balance_sums(chosen, flat, balanced);
    use_balanced =
        printed_operation_count(balanced, balanced_flat) <= printed_operation_count(chosen, flat) &&
        sym::operation_depth(balanced, balanced_flat) < sym::operation_depth(chosen, flat);
  }
  if (use_balanced) flat = balanced_flat;
  const sym::Graph& emitted = use_balanced ? balanced : chosen;
  sym::EmitStats emit_stats;
  sym::EmitOptions emit_options;
  emit_options.order = sym::EmitOrder::kDepthFirst;
  emit_options.max_piece_operations = max_piece_operations;
  emit_options.sin_cos_function = "Trig::sin_cos";  // detail::trig unless a copy inlines lanes
  EmittedForm form;
  form.body =
      sym::emit_function_pieces(emitted, flat, lvalues, input_names, &emit_stats, emit_options);
  form.stats.additions = emit_stats.additions + emit_stats.subtractions;
  form.stats.multiplications = emit_stats.multiplications;
  form.stats.divisions = emit_stats.divisions;
  form.stats.negations = emit_stats.negations;
  form.stats.calls = emit_stats.calls;
  form.stats.pieces = static_cast<long>(form.body.pieces.size());
  form.stats.depth = static_cast<long>(sym::operation_depth(emitted, flat));
  return form;
}

EmittedForm emit_form(const FunctionSpec& spec, const FunctionSpec::Builder& build,
                      const Model<double>& model, std::size_t max_piece_operations) {
  const int n = model.dof();
  sym::Graph graph;
  std::vector<SymVector> inputs;
  sym::InputNames input_names;
  for (std::size_t a = 0; a < spec.inputs.size(); ++a) {
    SymVector v(n);
    for (int i = 0; i < n; ++i) {
      const int index = static_cast<int>(a) * n + i;
      v(i) = graph.variable(index);
      input_names.push_back(spec.inputs[a] + "[" + std::to_string(i) + "]");
    }
    inputs.push_back(v);
  }
  const Model<Expr> symbolic = model.cast<Expr>();
  const std::vector<std::vector<Expr>> outputs = build(symbolic, inputs);

  std::vector<Expr> flat;
  std::vector<std::string> lvalues;
  for (std::size_t o = 0; o < outputs.size(); ++o) {
    for (std::size_t k = 0; k < outputs[o].size(); ++k) {
      flat.push_back(outputs[o][k]);
      lvalues.push_back(spec.outputs[o] + "[" + std::to_string(k) + "]");
    }
  }
  EmittedForm form = emit_graph(graph, std::move(flat), lvalues, input_names, max_piece_operations);
  form.stats.name = spec.name;
  return form;
}

// ---------------------------------------------------------------------------------------------
// M(q) for double with its force carries on vector lanes (docs/codegen.md, "Force carries on
// vector lanes"). The CRBA carries the force F_i = I_i^c s_i of every body i root-wards through
// each joint below it, and M_ij (j < i) is joint j's component of F_i in body j's frame:
// n(n − 1)/2 carries, most of M's operations on a general chain. Every force crossing joint j
// takes the same steps with the same coefficients (the joint's cos and sin, its fixed
// translation and rotation), so the forces go side by side, body i's in lane i − 1 of a vector
// of doubles, and each step is one vector operation for all of them. The composite inertias,
// M's diagonal, the forces in their own bodies' frames and the joints' cos and sin stay
// straight-line code from the symbolic graph.

// A coefficient of a lane step: a constant of the model, or a scalar of the body (`symbol`,
// such as the joint's cos) times `sign`.
struct LaneCoefficient {
  double constant = 0.0;  // when symbol is empty
  std::string symbol;
  double sign = 1.0;
  bool is_zero() const { return symbol.empty() && constant == 0.0; }
  bool is_negative() const { return symbol.empty() ? constant < 0.0 : sign < 0.0; }
  bool is_unit() const { return symbol.empty() && std::abs(constant) == 1.0; }
  // |coefficient| as text, for a term `text * source`.
  std::string magnitude() const {
    return symbol.empty() ? double_literal(std::abs(constant)) : symbol;
  }
};

LaneCoefficient constant_coefficient(double value) {
  return {value, "", 1.0};
}
LaneCoefficient symbol_coefficient(const std::string& symbol, double sign) {
  return {0.0, symbol, sign};
}

// One lane vector of a step: target = Σ coefficient · source.
struct LaneAssignment {
  std::string target;
  std::vector<std::pair<LaneCoefficient, std::string>> terms;
};

struct LaneOperations {
  long additions = 0, multiplications = 0, negations = 0;
  long total() const { return additions + multiplications + negations; }
};

// The six lane vectors of the forces, angular (n) then linear (f), by their current names;
// kForceLaneNames are the variables that hold them between the steps of the carries.
using ForceLanes = std::array<std::string, 6>;
constexpr const char* kForceLaneNames[6] = {"nx", "ny", "nz", "fx", "fy", "fz"};

// The assignments of one step: `rotation` (coefficients [row][column]) on both halves.
void rotation_step(const std::array<std::array<LaneCoefficient, 3>, 3>& rotation,
                   const std::string& prefix, ForceLanes& lanes,
                   std::vector<LaneAssignment>& program) {
  ForceLanes next;
  for (int half = 0; half < 2; ++half) {
    for (int row = 0; row < 3; ++row) {
      LaneAssignment a{prefix + kForceLaneNames[3 * half + row], {}};
      for (int col = 0; col < 3; ++col) {
        if (!rotation[row][col].is_zero())
          a.terms.emplace_back(rotation[row][col], lanes[3 * half + col]);
      }
      next[3 * half + row] = a.target;
      program.push_back(a);
    }
  }
  lanes = next;
}

// n += p × f for the translation p (constants, or the slide of a prismatic joint along z).
void translation_step(const std::array<LaneCoefficient, 3>& p, const std::string& prefix,
                      ForceLanes& lanes, std::vector<LaneAssignment>& program) {
  ForceLanes next = lanes;
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;  // (p × f)_k = p_i f_j − p_j f_i
    LaneAssignment a{prefix + kForceLaneNames[k], {{constant_coefficient(1.0), lanes[k]}}};
    if (!p[i].is_zero()) a.terms.emplace_back(p[i], lanes[3 + j]);
    LaneCoefficient minus = p[j];
    minus.constant = -minus.constant;
    minus.sign = -minus.sign;
    if (!p[j].is_zero()) a.terms.emplace_back(minus, lanes[3 + i]);
    if (a.terms.size() > 1) {
      next[k] = a.target;
      program.push_back(a);
    }
  }
  lanes = next;
}

// `program` as C++ lines (`const V target = ...;`), only what reaches `needed`; a single term
// of coefficient 1 is not an assignment but another name for its source. Counts the
// operations in `ops`.
std::string lane_program_text(std::vector<LaneAssignment> program, std::vector<std::string>* needed,
                              LaneOperations* ops) {
  std::map<std::string, std::string> alias;
  const auto resolved = [&alias](std::string name) {
    for (auto it = alias.find(name); it != alias.end(); it = alias.find(name)) name = it->second;
    return name;
  };
  for (LaneAssignment& a : program) {
    for (auto& term : a.terms) term.second = resolved(term.second);
    if (a.terms.size() == 1 && a.terms[0].first.symbol.empty() && a.terms[0].first.constant == 1.0)
      alias[a.target] = a.terms[0].second;
  }
  std::set<std::string> live;
  for (std::string& name : *needed) {
    name = resolved(name);
    live.insert(name);
  }
  std::vector<bool> emitted(program.size(), false);
  for (std::size_t k = program.size(); k-- > 0;) {
    const LaneAssignment& a = program[k];
    if (alias.count(a.target) || !live.count(a.target)) continue;
    emitted[k] = true;
    for (const auto& term : a.terms) live.insert(term.second);
  }
  std::ostringstream out;
  for (std::size_t k = 0; k < program.size(); ++k) {
    if (!emitted[k]) continue;
    const LaneAssignment& a = program[k];
    std::vector<std::pair<LaneCoefficient, std::string>> terms = a.terms;
    std::stable_partition(terms.begin(), terms.end(),
                          [](const auto& t) { return !t.first.is_negative(); });
    // A first term of a negative constant factor is printed with it, `-0.5 * x` ((−0.5)·x);
    // otherwise all terms negative take one negation of their sum.
    const bool leading_constant =
        terms.front().first.symbol.empty() && !terms.front().first.is_unit();
    const bool all_negative = terms.front().first.is_negative() && !leading_constant;
    std::string sum;
    for (std::size_t t = 0; t < terms.size(); ++t) {
      const auto& [coefficient, source] = terms[t];
      const bool signed_literal = t == 0 && coefficient.is_negative() && leading_constant;
      const std::string product =
          coefficient.is_unit()
              ? source
              : (signed_literal ? "-" : "") + coefficient.magnitude() + " * " + source;
      ops->multiplications += coefficient.is_unit() ? 0 : 1;
      if (t == 0) {
        sum = product;
      } else {
        sum += (coefficient.is_negative() && !all_negative ? " - " : " + ") + product;
        ++ops->additions;
      }
    }
    if (all_negative) {
      sum = terms.size() == 1 && terms[0].first.is_unit() ? "-" + sum : "-(" + sum + ")";
      ++ops->negations;
    }
    out << "const V " << a.target << " = " << sum << ";\n";
  }
  return out.str();
}

struct LanesBody {
  std::string text;           // the double body, inside run()
  std::string frames;         // "URDF" or "joint-aligned"
  long lanes = 0;             // vector width
  long graph_operations = 0;  // the straight-line part, sin and cos calls included
  LaneOperations carries;     // vector operations
  long insertions = 0;        // forces joining their lanes, one double into a vector each
  long estimate() const { return graph_operations + carries.total() + insertions; }
};

// The mass_matrix body for double with the force carries on lanes, for `model` in `frames`;
// nothing if the model does not suit them: every joint but the first must turn or slide along
// its frame's z axis, the chain must have 2 to 9 joints (a force per lane of at most 8), and
// the straight-line part must not need splitting.
std::optional<LanesBody> mass_matrix_on_lanes(const Model<double>& model, const std::string& frames,
                                              std::size_t max_piece_operations) {
  const int n = model.dof();
  if (n < 2 || n - 1 > 8) return std::nullopt;
  for (int j = 1; j < n; ++j) {
    if (model.joints[j].axis != Eigen::Vector3d::UnitZ()) return std::nullopt;
  }
  const int width = n - 1 <= 2 ? 2 : n - 1 <= 4 ? 4 : 8;

  // The straight-line part: composite inertias by steps, M's diagonal, F_i in body i's frame
  // into lane i − 1, each revolute joint's cos and sin of q + θ₀.
  sym::Graph graph;
  SymVector q(n);
  sym::InputNames input_names;
  for (int i = 0; i < n; ++i) {
    q(i) = graph.variable(i);
    input_names.push_back("q[" + std::to_string(i) + "]");
  }
  const Model<Expr> symbolic = model.cast<Expr>();
  std::vector<std::vector<Transform<Expr>>> steps;
  const std::vector<SpatialInertia<Expr>> composite = composite_inertias(symbolic, q, true, &steps);
  // The outputs in groups, one per level of the carries: group g (g = 0 .. n − 2) is what the
  // carry across joint n − 1 − g needs, F_{n−1−g} and that joint's cos and sin, with
  // M_{n−1−g, n−1−g}; the last group is M_00. The body is printed group by group, each group's
  // straight-line code followed by its carry, so that the carries of the outer joints come
  // early in the code, beside the composite inertias of the inner ones still being computed
  // (a compiler for x86 mostly keeps the order of the source, and the core's reordering
  // reaches only a few hundred instructions ahead).
  std::vector<Expr> flat;
  std::vector<std::string> lvalues;
  std::vector<std::size_t> group_ends;                // in flat
  std::vector<std::string> constant_stores(n);        // by group: outputs that are constants
  std::vector<std::vector<int>> force_components(n);  // of F_i, those not exactly zero
  const auto add_output = [&](const Expr& value, const std::string& lvalue, int group) {
    if (value.is_constant()) {
      constant_stores[group] += lvalue + " = " + double_literal(value.value()) + ";\n";
    } else {
      flat.push_back(value);
      lvalues.push_back(lvalue);
    }
  };
  for (int i = n - 1; i >= 0; --i) {
    const int group = n - 1 - i;
    const Motion<Expr> axis = joint_axis_motion(symbolic.joints[i]);
    const Force<Expr> force = composite[i] * axis;
    add_output(dot(axis, force), "M[" + std::to_string(i * n + i) + "]", group);
    if (i > 0) {
      for (int k = 0; k < 6; ++k) {
        const Expr value = k < 3 ? force.angular(k) : force.linear(k - 3);
        if (value.is_constant() && value.value() == 0.0) continue;  // the lanes start at zero
        add_output(value, "body_force[" + std::to_string(k) + "][" + std::to_string(i - 1) + "]",
                   group);
        force_components[i].push_back(k);
      }
      if (!symbolic.joints[i].prismatic) {
        const auto [c, s] = offset_cos_sin(q(i), symbolic.joints[i].offset);
        add_output(c, "joint_cos[" + std::to_string(i) + "]", group);
        add_output(s, "joint_sin[" + std::to_string(i) + "]", group);
      }
    }
    group_ends.push_back(flat.size());
  }
  EmittedForm graph_part = emit_graph(graph, flat, lvalues, input_names, max_piece_operations);
  if (graph_part.body.pieces.size() != 1) return std::nullopt;
  // Where each group's text ends: after the line storing its last output (outputs are printed
  // in order, each as soon as it is known, emit.hpp), or where the previous group's ended.
  const std::string& graph_text = graph_part.body.pieces.front();
  std::vector<std::size_t> cuts;
  for (std::size_t g = 0, k = 0; g < group_ends.size(); ++g) {
    std::size_t cut = cuts.empty() ? 0 : cuts.back();
    for (; k < group_ends[g]; ++k) {
      const std::size_t at = graph_text.find("  " + lvalues[k] + " = ");
      if (at == std::string::npos) return std::nullopt;
      cut = std::max(cut, graph_text.find('\n', at) + 1);
    }
    cuts.push_back(cut);
  }
  if (!std::is_sorted(cuts.begin(), cuts.end())) return std::nullopt;
  cuts.back() = graph_text.size();

  LanesBody body;
  body.frames = frames;
  body.lanes = width;
  body.graph_operations = graph_part.stats.total();
  std::ostringstream out;
  const std::string lane_type = "typename detail::lane_vectors<" + std::to_string(width) + ">::V";
  out << "// Body i's force F_i = I_i s_i (I_i the composite inertia of bodies i.." << n - 1
      << ", s_i the\n// joint's axis): moment n and force f, body_force[0..5][i - 1] in its own"
         " frame. It\n// joins lane i - 1 of the vectors nx .. fz at joint i and is carried"
         " root-wards joint by\n// joint: M_ij = s_j . F_i in body j's frame. The lanes of"
         " bodies not joined yet are zero\n// and stay zero.\n"
      << "using V = " << lane_type << ";\n"
      << "[[maybe_unused]] V nx = {}, ny = {}, nz = {}, fx = {}, fy = {}, fz = {};\n"
      << "[[maybe_unused]] double body_force[6][" << n - 1 << "] = {};\n"
      << "[[maybe_unused]] double joint_cos[" << n << "] = {}, joint_sin[" << n << "] = {};\n";
  for (int j = 1; j < n; ++j) {
    if (model.joints[j].prismatic) out << "const double slide" << j << " = q[" << j << "];\n";
  }
  std::string text = indented(out.str());
  for (int j = n - 2; j >= 0; --j) {
    const int group = n - 2 - j;  // F_{j+1}'s
    out.str("");
    text += graph_text.substr(group == 0 ? 0 : cuts[group - 1],
                              cuts[group] - (group == 0 ? 0 : cuts[group - 1]));
    out << constant_stores[group];
    const JointModel<double>& joint = model.joints[j + 1];
    const std::string index = std::to_string(j + 1);
    std::vector<LaneAssignment> program;
    ForceLanes lanes;
    std::copy(std::begin(kForceLaneNames), std::end(kForceLaneNames), lanes.begin());
    if (joint.prismatic) {
      translation_step({constant_coefficient(0.0), constant_coefficient(0.0),
                        symbol_coefficient("slide" + index, 1.0)},
                       "slid_", lanes, program);
    } else {
      const LaneCoefficient c = symbol_coefficient("c", 1.0), s = symbol_coefficient("s", 1.0),
                            minus_s = symbol_coefficient("s", -1.0),
                            zero = constant_coefficient(0.0), one = constant_coefficient(1.0);
      rotation_step({{{c, minus_s, zero}, {s, c, zero}, {zero, zero, one}}}, "turned_", lanes,
                    program);
    }
    const Eigen::Vector3d& p = joint.origin_translation_local;
    translation_step(
        {constant_coefficient(p.x()), constant_coefficient(p.y()), constant_coefficient(p.z())},
        "shifted_", lanes, program);
    std::array<std::array<LaneCoefficient, 3>, 3> fixed;
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) fixed[r][k] = constant_coefficient(joint.origin.rotation(r, k));
    rotation_step(fixed, "parent_", lanes, program);
    // M_ij is s_j . F_i: the z moment for a revolute joint j, the z force for a prismatic one.
    const int component = model.joints[j].prismatic ? 5 : 2;
    std::vector<std::string> needed;
    if (j == 0) {
      needed = {lanes[component]};
    } else {
      needed.assign(lanes.begin(), lanes.end());
    }
    LaneOperations ops;
    const std::string program_text = lane_program_text(program, &needed, &ops);
    body.carries.additions += ops.additions;
    body.carries.multiplications += ops.multiplications;
    body.carries.negations += ops.negations;
    out << "{  // The forces of bodies " << j + 1 << ".." << n - 1 << " (lanes " << j << ".."
        << n - 2 << ") from body " << j + 1 << "'s frame into body " << j << "'s: joint " << j + 1
        << "'s\n   // "
        << (joint.prismatic ? "slide along z" : "rotation about z by q plus its offset")
        << ", then its fixed translation and rotation.\n";
    for (const int k : force_components[j + 1]) {
      out << "  " << kForceLaneNames[k] << "[" << j << "] = body_force[" << k << "][" << j
          << "];\n";
      ++body.insertions;
    }
    if (!joint.prismatic) {
      out << "  const double c = joint_cos[" << index << "], s = joint_sin[" << index << "];\n";
    }
    out << indented(program_text);
    std::string result;
    if (j == 0) {
      result = needed.front();
    } else {
      for (int k = 0; k < 6; ++k) {
        if (needed[k] != kForceLaneNames[k]) {
          out << "  " << kForceLaneNames[k] << " = " << needed[k] << ";\n";
        }
      }
      result = kForceLaneNames[component];
    }
    for (int i = j + 1; i < n; ++i) {
      out << "  M[" << j * n + i << "] = M[" << i * n + j << "] = " << result << "[" << i - 1
          << "];\n";
    }
    out << "}\n";
    text += indented(out.str());
  }
  text += graph_text.substr(cuts[n - 2]) + indented(constant_stores[n - 1]);
  body.text = text;
  return body;
}

// The body frames a function can be traced in (model.hpp): the URDF's and the joint-aligned
// ones. Either can need fewer operations: aligned frames make arbitrarily rotated joints sparse;
// the URDF's can be sparser already (axis-aligned joints, inertias diagonal at the joint).
struct FramedModel {
  std::string frames;  // "URDF" or "joint-aligned"
  const Model<double>* model;
};

// `line` and the items after it, separated by commas and ended by a full stop, as comment
// lines of at most 96 characters (continuations indented).
void write_comment_list(std::ostream& out, std::string line,
                        const std::vector<std::string>& items) {
  for (std::size_t k = 0; k < items.size(); ++k) {
    const std::string item = " " + items[k] + (k + 1 < items.size() ? "," : ".");
    if (line.size() + item.size() > 96) {
      out << line << "\n";
      line = "//  ";
    }
    line += item;
  }
  out << line << "\n";
}

// `text` as comment lines of at most 96 characters, broken between words (continuations
// indented).
void write_comment_words(std::ostream& out, const std::string& text) {
  std::string line = "//";
  std::istringstream words(text);
  for (std::string word; words >> word;) {
    if (line.size() + 1 + word.size() > 96) {
      out << line << "\n";
      line = "//  ";
    }
    line += " " + word;
  }
  out << line << "\n";
}

// "stepwise-pose formulation, joint-aligned frames", or "URDF frames" for a function of one
// formulation.
std::string form_label(const std::string& form, const std::string& frames) {
  return (form.empty() ? "" : form + " formulation, ") + frames + " frames";
}

std::string emit_function(const FunctionSpec& spec, std::span<const FramedModel> models,
                          std::size_t max_piece_operations,
                          GeneratorOptions::MassMatrixLanes lanes_rule, FunctionStats* stats) {
  std::vector<std::pair<std::string, FunctionSpec::Builder>> forms = {
      {spec.alternatives.empty() ? "" : spec.build_name, spec.build}};
  forms.insert(forms.end(), spec.alternatives.begin(), spec.alternatives.end());
  std::optional<EmittedForm> best;
  std::vector<std::pair<std::string, long>> tried;
  for (const FramedModel& framed : models) {
    for (const auto& [name, build] : forms) {
      EmittedForm form = emit_form(spec, build, *framed.model, max_piece_operations);
      form.stats.form = name;
      form.stats.frames = framed.frames;
      tried.emplace_back(form_label(name, framed.frames), form.stats.total());
      if (!best || form.stats.total() < best->stats.total()) best = std::move(form);
    }
  }
  const std::string chosen = form_label(best->stats.form, best->stats.frames);
  for (const auto& form : tried) {
    if (form.first != chosen) best->stats.other_forms.push_back(form);
  }
  *stats = best->stats;
  const sym::EmittedBody& body = best->body;
  if (body.pieces.size() > 1) {
    return split_function(spec, body, stats->total(), max_piece_operations);
  }
  std::optional<LanesBody> lanes;
  if (spec.force_lanes && lanes_rule != GeneratorOptions::MassMatrixLanes::kNever) {
    for (const FramedModel& framed : models) {
      std::optional<LanesBody> candidate =
          mass_matrix_on_lanes(*framed.model, framed.frames, max_piece_operations);
      if (candidate && (!lanes || candidate->estimate() < lanes->estimate())) lanes = candidate;
    }
    if (lanes && lanes->estimate() >= stats->total() &&
        lanes_rule == GeneratorOptions::MassMatrixLanes::kWhenFewer) {
      lanes.reset();
    }
  }
  if (lanes) {
    stats->lanes = lanes->lanes;
    stats->lanes_frames = lanes->frames;
    stats->lanes_graph_operations = lanes->graph_operations;
    stats->lanes_vector_operations = lanes->carries.total();
    stats->lanes_insertions = lanes->insertions;
  }

  // The body in detail::, and the public function running it (on the CPU's widest vectors for
  // double: body_on_widest_lanes in the helper above).
  const std::string arguments = call_arguments(spec);
  std::ostringstream out;
  out << "namespace detail {\n\n// The body of " << spec.name
      << " (below), for every T; Trig: where its sin and cos come from.\nstruct " << spec.name
      << "_body {\n  template <class Trig, class T>\n  [[gnu::always_inline]] static void run("
      << parameter_list(spec, false) << ") {\n"
      << "    using std::cos;\n    using std::sin;\n";
  if (lanes) {
    out << "#if defined(__GNUC__)\n    if constexpr (std::is_same_v<T, double>) {\n"
        << indented(indented(lanes->text)) << "    } else\n#endif\n    {\n"
        << indented(indented(body.pieces.front())) << "    }\n";
  } else {
    out << indented(body.pieces.front());
  }
  out << "  }\n};\n\n}  // namespace detail\n\n"
      << public_head(spec) << "  if constexpr (std::is_same_v<T, double>) {\n"
      << "    detail::body_on_widest_lanes<detail::" << spec.name << "_body>(" << arguments
      << ");\n  } else {\n    detail::" << spec.name << "_body::run<detail::trig>(" << arguments
      << ");\n  }\n}\n";
  return out.str();
}

// qdd = M⁻¹(tau − C·qd − G) in closed form (the forward_dynamics function below).
std::vector<Expr> forward_dynamics(const Model<Expr>& m, const std::vector<SymVector>& in,
                                   bool by_steps) {
  const SymVector zero = SymVector::Constant(m.dof(), Expr(0.0));
  const SymMatrix mass = crba_symmetric(m, in[0], by_steps);
  const SymVector bias = newton_euler(m, in[0], in[1], zero);
  const int n = m.dof();
  // LDLᵀ, column by column: D_j = M_jj − Σ_k L_jk² D_k, L_ij = (M_ij − Σ_k L_ik L_jk
  // D_k)/D_j.
  SymMatrix l = SymMatrix::Constant(n, n, Expr(0.0));
  SymVector d(n), y(n), x(n);
  for (int j = 0; j < n; ++j) {
    Expr dj = mass(j, j);
    for (int k = 0; k < j; ++k) dj = dj - l(j, k) * l(j, k) * d(k);
    d(j) = dj;
    for (int i = j + 1; i < n; ++i) {
      Expr v = mass(i, j);
      for (int k = 0; k < j; ++k) v = v - l(i, k) * l(j, k) * d(k);
      l(i, j) = v / dj;
    }
  }
  for (int i = 0; i < n; ++i) {  // L y = tau − b
    Expr v = in[2](i) - bias(i);
    for (int k = 0; k < i; ++k) v = v - l(i, k) * y(k);
    y(i) = v;
  }
  for (int i = n - 1; i >= 0; --i) {  // D Lᵀ x = y
    Expr v = y(i) / d(i);
    for (int k = i + 1; k < n; ++k) v = v - l(k, i) * x(k);
    x(i) = v;
  }
  return as_vector(x);
}

std::vector<FunctionSpec> function_specs() {
  return {
      {"mass_matrix",
       "Joint-space inertia matrix M(q), row-major n×n (CRBA). kg·m².",
       {"q"},
       {"M"},
       [](const Model<Expr>& m, const std::vector<SymVector>& in) {
         return std::vector<std::vector<Expr>>{row_major(crba_symmetric(m, in[0]))};
       },
       "composed-pose",
       {{"stepwise-pose",
         [](const Model<Expr>& m, const std::vector<SymVector>& in) {
           return std::vector<std::vector<Expr>>{row_major(crba_symmetric(m, in[0], true))};
         }}},
       true},
      {"coriolis_matrix",
       "Coriolis matrix C(q, qd), row-major n×n, the Christoffel-symbol one:\n"
       "Mdot − 2C is skew-symmetric. N·m·s/rad.",
       {"q", "qd"},
       {"C"},
       [](const Model<Expr>& m, const std::vector<SymVector>& in) {
         return std::vector<std::vector<Expr>>{
             row_major(coriolis_matrix_local_composites(m, in[0], in[1]))};
       },
       "local-composite",
       {{"common-frame",
         [](const Model<Expr>& m, const std::vector<SymVector>& in) {
           return std::vector<std::vector<Expr>>{
               row_major(coriolis_matrix_common_frame(m, in[0], in[1]))};
         }}}},
      {"gravity",
       "Gravity torque G(q), n. N·m.",
       {"q"},
       {"g"},
       [](const Model<Expr>& m, const std::vector<SymVector>& in) {
         const SymVector zero = SymVector::Constant(m.dof(), Expr(0.0));
         return std::vector<std::vector<Expr>>{as_vector(newton_euler(m, in[0], zero, zero))};
       }},
      {"bias",
       "Bias torque C(q, qd)·qd + G(q), n (RNEA with qdd = 0). N·m.",
       {"q", "qd"},
       {"b"},
       [](const Model<Expr>& m, const std::vector<SymVector>& in) {
         const SymVector zero = SymVector::Constant(m.dof(), Expr(0.0));
         return std::vector<std::vector<Expr>>{as_vector(newton_euler(m, in[0], in[1], zero))};
       }},
      {"inverse_dynamics",
       "Inverse dynamics tau = M(q)·qdd + C(q, qd)·qd + G(q), n (RNEA). Friction is not\n"
       "included: add friction(qd, f). N·m.",
       {"q", "qd", "qdd"},
       {"tau"},
       [](const Model<Expr>& m, const std::vector<SymVector>& in) {
         return std::vector<std::vector<Expr>>{as_vector(newton_euler(m, in[0], in[1], in[2]))};
       }},
      {"forward_dynamics",
       "Forward dynamics qdd = M(q)^-1 (tau - C(q, qd)·qd - G(q)), n: M and C·qd + G as in\n"
       "mass_matrix_and_bias, then M = L·D·Lᵀ without pivoting (M is symmetric positive\n"
       "definite) and the two triangular solves, all in closed form. Friction is not included:\n"
       "subtract friction(qd, f) from tau. rad/s² or m/s².",
       {"q", "qd", "tau"},
       {"qdd"},
       [](const Model<Expr>& m, const std::vector<SymVector>& in) {
         return std::vector<std::vector<Expr>>{forward_dynamics(m, in, false)};
       },
       "composed-pose",
       {{"stepwise-pose",
         [](const Model<Expr>& m, const std::vector<SymVector>& in) {
           return std::vector<std::vector<Expr>>{forward_dynamics(m, in, true)};
         }}}},
      {"mass_matrix_and_bias",
       "M(q) (row-major n×n) and C(q, qd)·qd + G(q) (n) in one pass: what a simulator or a\n"
       "computed-torque controller needs each step; shares the trigonometry and transforms.",
       {"q", "qd"},
       {"M", "b"},
       [](const Model<Expr>& m, const std::vector<SymVector>& in) {
         const SymVector zero = SymVector::Constant(m.dof(), Expr(0.0));
         return std::vector<std::vector<Expr>>{row_major(crba_symmetric(m, in[0])),
                                               as_vector(newton_euler(m, in[0], in[1], zero))};
       },
       "composed-pose",
       {{"stepwise-pose",
         [](const Model<Expr>& m, const std::vector<SymVector>& in) {
           const SymVector zero = SymVector::Constant(m.dof(), Expr(0.0));
           return std::vector<std::vector<Expr>>{row_major(crba_symmetric(m, in[0], true)),
                                                 as_vector(newton_euler(m, in[0], in[1], zero))};
         }}}},
  };
}

// sin and cos of the joint angles in one call, before anything else is live (a libm call
// clobbers every vector register). The generated functions call sin_cos once with every
// angle they use.
std::string sin_cos_helper() {
  return R"(// sin and cos of n angles in one call: s[i] = sin(x[i]), c[i] = cos(x[i]). Any T: sin and cos
// found by argument-dependent lookup, one angle after the other; double and SIMD batches of
// doubles with GCC or Clang: the vector code below, the same bits for every lane width.
namespace detail {

#if defined(__GNUC__)
// For double with GCC or Clang: all angles at once in vector registers (8 lanes with AVX-512,
// 4 with AVX2, else 2; on x86 the CPU's, see below) instead of one libm sincos per angle. x is
// reduced to r = x − kπ/2 (k the nearest integer to 2x/π, found by the 1.5·2^52 rounding
// trick) with π/2 in three parts (Cody–Waite, as in fdlibm's __ieee754_rem_pio2), so r is
// exact to ~1e-30 for |x| ≤ 1e5; then fdlibm's __kernel_sin and __kernel_cos polynomials on
// [−π/4, π/4], and k mod 4 swaps and negates them. Within 1 ulp of libm (measured over 1.6e7
// angles in [−1e5, 1e5]). |x| > 1e5, infinities and NaN are passed to libm. Needs IEEE double
// arithmetic without -ffast-math (which would undo the rounding trick); no multiply is fused
// with an add (the pragma below for Clang; GCC builds of the project pass -ffp-contract=off
// where FMA is enabled), which would change the bits from one instruction set to another.
template <class V, class U>
[[gnu::always_inline]] inline void sin_cos_lanes(const V& x, V& s, V& c) {
#if defined(__clang__)
#pragma clang fp contract(off)
#endif
  const V shifted = x * 0.6366197723675814 + 6755399441055744.0;
  const V k = shifted - 6755399441055744.0;
  const U quadrant = __builtin_bit_cast(U, shifted);  // low bits: k mod 4
  const V t = x - k * 1.5707963267341256;             // exact: k * (pi/2)_1 has <= 53 bits
  const V w0 = k * 6.077100506303966e-11;             // (pi/2)_2, exact
  const V r = t - w0;
  const V w = k * 2.0222662487959506e-21 - ((t - r) - w0);  // (pi/2)_3 and the rounding of r
  const V y = r - w;
  const V yl = (r - y) - w;  // r = y + yl
  const V z = y * y;
  const V zz = z * z;
  const V ps = 0.00833333333332249 + z * (-0.0001984126982985795 + z * 2.7557313707070068e-06) +
               z * zz * (-2.5050760253406863e-08 + z * 1.58969099521155e-10);
  const V v = z * y;
  const V sin_r = y - ((z * (0.5 * yl - v * ps) - yl) - v * -0.16666666666666632);
  const V pc = z * (0.0416666666666666 + z * (-0.001388888888887411 + z * 2.480158728947673e-05)) +
               zz * zz * (-2.7557314351390663e-07 + z * (2.087572321298175e-09 + z * -1.1359647557788195e-11));
  const V hz = 0.5 * z;
  const V one_hz = 1.0 - hz;
  const V cos_r = one_hz + (((1.0 - one_hz) - hz) + (z * pc - y * yl));
  const U odd = -(quadrant & 1);  // all ones in the lanes where sin and cos swap
  const U sb = __builtin_bit_cast(U, sin_r), cb = __builtin_bit_cast(U, cos_r);
  s = __builtin_bit_cast(V, ((cb & odd) | (sb & ~odd)) ^ ((quadrant & 2) << 62));
  c = __builtin_bit_cast(V, ((sb & odd) | (cb & ~odd)) ^ (((quadrant + 1) & 2) << 62));
}

// The vector types of sin_cos_lanes for 2, 4 and 8 lanes.
template <int Lanes>
struct lane_vectors {};
template <>
struct lane_vectors<2> {
  typedef double V [[gnu::vector_size(16)]];
  typedef std::uint64_t U [[gnu::vector_size(16)]];
};
template <>
struct lane_vectors<4> {
  typedef double V [[gnu::vector_size(32)]];
  typedef std::uint64_t U [[gnu::vector_size(32)]];
};
template <>
struct lane_vectors<8> {
  typedef double V [[gnu::vector_size(64)]];
  typedef std::uint64_t U [[gnu::vector_size(64)]];
};

// T is a SIMD batch of 2, 4 or 8 doubles (xsimd::batch<double, A> and the like): value_type
// double, `size` lanes, stored as `size` doubles, trivially copyable.
template <class T, class = void>
struct is_double_batch : std::false_type {};
template <class T>
struct is_double_batch<T, std::void_t<typename T::value_type, decltype(T::size)>>
    : std::bool_constant<std::is_same_v<typename T::value_type, double> &&
                         std::is_trivially_copyable_v<T> && sizeof(T) == T::size * sizeof(double) &&
                         (T::size == 2 || T::size == 4 || T::size == 8)> {};

// A batch's lanes through sin_cos_lanes, each angle as a vector of its lanes: every lane gets
// the bits the double overload gives that angle (the arithmetic is per element), so a SIMD
// evaluation of the generated functions equals the scalar one lane by lane. Lanes with
// |x| > 1e5, infinities or NaN are passed to libm, as there.
template <class T, int N>
inline void sin_cos_batch(const T (&x)[N], T (&s)[N], T (&c)[N]) {
  constexpr int kLanes = static_cast<int>(T::size);
  using V = typename lane_vectors<kLanes>::V;
  using U = typename lane_vectors<kLanes>::U;
  U beyond = {};  // sign bit set in a lane where some angle has |x| > 1e5 (or is not finite)
  for (int i = 0; i < N; ++i) {
    const V xv = __builtin_bit_cast(V, x[i]);
    V sv, cv;
    sin_cos_lanes<V, U>(xv, sv, cv);
    s[i] = __builtin_bit_cast(T, sv);
    c[i] = __builtin_bit_cast(T, cv);
    beyond |= 0x40F86A0000000000 - (__builtin_bit_cast(U, xv) & 0x7FFFFFFFFFFFFFFF);  // 1e5
  }
  std::uint64_t any = 0;
  for (int l = 0; l < kLanes; ++l) any |= beyond[l];
  if (any >> 63 == 0) return;
  for (int i = 0; i < N; ++i) {
    const V xv = __builtin_bit_cast(V, x[i]);
    V sv = __builtin_bit_cast(V, s[i]), cv = __builtin_bit_cast(V, c[i]);
    for (int l = 0; l < kLanes; ++l) {
      if (!(std::fabs(xv[l]) <= 1e5)) {
        sv[l] = std::sin(xv[l]);
        cv[l] = std::cos(xv[l]);
      }
    }
    s[i] = __builtin_bit_cast(T, sv);
    c[i] = __builtin_bit_cast(T, cv);
  }
}
#endif

template <class T, int N>
inline void sin_cos(const T (&x)[N], T (&s)[N], T (&c)[N]) {
#if defined(__GNUC__)
  if constexpr (is_double_batch<T>::value) {
    sin_cos_batch(x, s, c);
  } else
#endif
  {
    using std::cos;
    using std::sin;
    for (int i = 0; i < N; ++i) {
      s[i] = sin(x[i]);
      c[i] = cos(x[i]);
    }
  }
}

#if defined(__GNUC__)
// libm for the angles with |x| > 1e5, infinities and NaN.
template <int N>
[[gnu::always_inline]] inline void sin_cos_beyond_range(const double (&x)[N], double (&s)[N],
                                                        double (&c)[N]) {
  for (int i = 0; i < N; ++i) {
    if (!(std::fabs(x[i]) <= 1e5)) {
      s[i] = std::sin(x[i]);
      c[i] = std::cos(x[i]);
    }
  }
}

// All n angles on vectors of `Lanes` lanes.
template <int Lanes, int N>
[[gnu::always_inline]] inline void sin_cos_on_lanes(const double (&x)[N], double (&s)[N],
                                                    double (&c)[N]) {
  using V = typename lane_vectors<Lanes>::V;
  using U = typename lane_vectors<Lanes>::U;
  for (int j = 0; j < N; j += Lanes) {
    V lanes = {};
    for (int i = 0; i < Lanes && j + i < N; ++i) lanes[i] = x[j + i];
    V sv, cv;
    sin_cos_lanes<V, U>(lanes, sv, cv);
    for (int i = 0; i < Lanes && j + i < N; ++i) {
      s[j + i] = sv[i];
      c[j + i] = cv[i];
    }
  }
  sin_cos_beyond_range(x, s, c);
}

#if (defined(__x86_64__) || defined(__i386__)) && !defined(__AVX512F__)
// A build for older x86 (the default, SSE2: 2 lanes) still uses the widest lanes of the CPU it
// runs on, chosen once at run time, as glibc chooses its own sin and cos: 8 angles per vector
// with AVX-512, 4 with AVX2. The arithmetic is per element and no multiply is fused with an
// add (AVX2 has no FMA; for AVX-512, which has, contraction is turned off: the optimize
// attribute for GCC, the pragma in sin_cos_lanes for Clang), so every choice gives the same
// bits. Out of line, as code for a wider instruction set cannot be inlined into older code;
// the angles go in by value (in registers) and the results out one by one, so that no vector
// goes through memory (a store forwarded to a load of another width stalls).
// The first Count lanes' sin and cos, stored one by one into s and c.
template <int Lanes, int Count>
[[gnu::always_inline]] inline void sin_cos_to(const typename lane_vectors<Lanes>::V& lanes,
                                              double* s, double* c) {
  typename lane_vectors<Lanes>::V sv, cv;
  sin_cos_lanes<typename lane_vectors<Lanes>::V, typename lane_vectors<Lanes>::U>(lanes, sv, cv);
  for (int i = 0; i < Count; ++i) {
    s[i] = sv[i];
    c[i] = cv[i];
  }
}

template <int Count>
#if !defined(__clang__)
[[gnu::optimize("fp-contract=off")]]
#endif
[[gnu::target("avx512f"), gnu::noinline]] void sin_cos_avx512(double x0, double x1, double x2,
                                                            double x3, double x4, double x5,
                                                            double x6, double x7, double* s,
                                                            double* c) {
  sin_cos_to<8, Count>(lane_vectors<8>::V{x0, x1, x2, x3, x4, x5, x6, x7}, s, c);
}
#if !defined(__AVX__)
template <int Count>
[[gnu::target("avx2"), gnu::noinline]] void sin_cos_avx2(double x0, double x1, double x2,
                                                       double x3, double* s, double* c) {
  sin_cos_to<4, Count>(lane_vectors<4>::V{x0, x1, x2, x3}, s, c);
}
#endif

// Angles J, J + 1, ... through sin_cos_avx512 (Lanes 8) or sin_cos_avx2 (Lanes 4).
template <int Lanes, int J, int N>
[[gnu::always_inline]] inline void sin_cos_in_chunks(const double (&x)[N], double (&s)[N],
                                                     double (&c)[N]) {
  if constexpr (J < N) {
    constexpr int kCount = N - J < Lanes ? N - J : Lanes;
    const auto at = [&](int i) { return J + i < N ? x[(J + i) % N] : 0.0; };
    if constexpr (Lanes == 8) {
      sin_cos_avx512<kCount>(at(0), at(1), at(2), at(3), at(4), at(5), at(6), at(7), s + J, c + J);
    }
#if !defined(__AVX__)
    if constexpr (Lanes == 4) sin_cos_avx2<kCount>(at(0), at(1), at(2), at(3), s + J, c + J);
#endif
    sin_cos_in_chunks<Lanes, J + Lanes, N>(x, s, c);
  }
}

// All n angles on `Lanes` lanes of the instruction set that has them (8: AVX-512, 4: AVX2);
// the CPU must have it.
template <int Lanes, int N>
inline void sin_cos_with(const double (&x)[N], double (&s)[N], double (&c)[N]) {
  sin_cos_in_chunks<Lanes, 0, N>(x, s, c);
  sin_cos_beyond_range(x, s, c);
}

// 8 (AVX-512), 4 (AVX2) or 0 (neither): what this CPU and operating system support.
inline int widest_sin_cos_lanes() {
  static const int lanes = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f") ? 8 : __builtin_cpu_supports("avx2") ? 4 : 0;
  }();
  return lanes;
}
#endif

template <int N>
inline void sin_cos(const double (&x)[N], double (&s)[N], double (&c)[N]) {
#if (defined(__x86_64__) || defined(__i386__)) && !defined(__AVX512F__)
  const int widest = widest_sin_cos_lanes();
  if (widest == 8) return sin_cos_with<8>(x, s, c);
#if !defined(__AVX__)
  if (widest == 4) return sin_cos_with<4>(x, s, c);
#endif
#endif
#if defined(__AVX512F__)
  sin_cos_on_lanes<8>(x, s, c);
#elif defined(__AVX__)
  sin_cos_on_lanes<4>(x, s, c);
#else
  sin_cos_on_lanes<2>(x, s, c);
#endif
}
#endif

// Where a generated function's sin and cos come from (the Trig of its body): trig, the
// sin_cos above; trig_on_lanes<L>, its L-lane vector code inline, for the copies of a body
// compiled for AVX-512 (8) and AVX2 (4) below, which need not ask sin_cos's run-time choice.
struct trig {
  template <class T, int N>
  [[gnu::always_inline]] static void sin_cos(const T (&x)[N], T (&s)[N], T (&c)[N]) {
    detail::sin_cos(x, s, c);
  }
};
#if defined(__GNUC__)
template <int Lanes>
struct trig_on_lanes {
  template <int N>
  [[gnu::always_inline]] static void sin_cos(const double (&x)[N], double (&s)[N],
                                             double (&c)[N]) {
    sin_cos_on_lanes<Lanes>(x, s, c);
  }
};
#else
template <int Lanes>
struct trig_on_lanes : trig {};
#endif

// Whole functions on the CPU's widest vectors. For double, each function below runs its body
// (NAME_body::run, the same text for every T) through body_on_widest_lanes: with GCC on an x86
// build below AVX-512, the body as compiled for AVX-512 or AVX2 where the CPU has them (chosen
// once per process, as for sin_cos above), its sin and cos on those lanes inline; else as
// compiled. The operations are the same; the wider sets bring three-operand instructions and,
// with AVX-512, 32 registers instead of 16, so far fewer copies and spills in the large
// functions. No multiply is fused with an add in either copy (AVX2 has no FMA; for AVX-512
// contraction is turned off), so every copy gives the bits of the portable code. Clang and
// other compilers run the body as compiled.
#if defined(__GNUC__)
#if (defined(__x86_64__) || defined(__i386__)) && !defined(__AVX512F__)
#if !defined(__clang__)
template <class Body, class... A>
[[gnu::target("avx512f,avx512vl,avx512dq"), gnu::optimize("fp-contract=off"), gnu::noinline]] void
body_on_avx512(A... a) {
  Body::template run<trig_on_lanes<8>>(a...);
}
#if !defined(__AVX__)
template <class Body, class... A>
[[gnu::target("avx2"), gnu::optimize("fp-contract=off"), gnu::noinline]] void body_on_avx2(A... a) {
  Body::template run<trig_on_lanes<4>>(a...);
}
#endif
#endif
#endif
#endif

template <class Body, class... A>
inline void body_on_widest_lanes(A... a) {
#if defined(__GNUC__)
#if (defined(__x86_64__) || defined(__i386__)) && !defined(__AVX512F__)
#if !defined(__clang__)
  const int lanes = widest_sin_cos_lanes();
  if (lanes == 8) return body_on_avx512<Body>(a...);
#if !defined(__AVX__)
  if (lanes == 4) return body_on_avx2<Body>(a...);
#endif
#endif
#endif
#endif
  Body::template run<trig>(a...);
}

}  // namespace detail
)";
}

std::string friction_function(const Chain& chain) {
  std::vector<double> damping, coulomb;
  for (const Joint& j : chain.joints) {
    damping.push_back(j.damping);
    coulomb.push_back(j.friction);
  }
  std::ostringstream out;
  out << "// Joint friction F(qd) = kDamping·qd + kCoulomb·sign(qd), n. N·m.\n"
         "// velocity_scale > 0 (rad/s) smooths sign(x) to tanh(x / velocity_scale).\n"
         "template <class T>\n"
         "void friction(const T* qd, T* f, double velocity_scale = 0.0) {\n"
         "  using std::tanh;\n"
         "  for (int i = 0; i < kDof; ++i) {\n"
         "    const T sign = velocity_scale > 0.0 ? T(tanh(qd[i] / velocity_scale))\n"
         "                   : T(qd[i] > 0.0 ? 1.0 : (qd[i] < 0.0 ? -1.0 : 0.0));\n"
         "    f[i] = kDamping[i] * qd[i] + kCoulomb[i] * sign;\n"
         "  }\n"
         "}\n";
  return out.str();
}

std::string constants_block(const Chain& chain, const Eigen::Vector3d& gravity) {
  std::vector<double> lower, upper, velocity, effort, damping, coulomb;
  std::string names = "{";
  for (std::size_t i = 0; i < chain.joints.size(); ++i) {
    const Joint& j = chain.joints[i];
    const bool limited = j.limits.has_position_limits;
    lower.push_back(limited ? j.limits.lower : -HUGE_VAL);
    upper.push_back(limited ? j.limits.upper : HUGE_VAL);
    velocity.push_back(j.limits.velocity);
    effort.push_back(j.limits.effort);
    damping.push_back(j.damping);
    coulomb.push_back(j.friction);
    names += (i ? ", " : "") + string_literal(j.name);
  }
  names += "}";
  std::string types = "{";
  for (std::size_t i = 0; i < chain.joints.size(); ++i) {
    types += std::string(i ? ", " : "") +
             (chain.joints[i].type == JointType::kPrismatic ? "true" : "false");
  }
  types += "}";
  const std::vector<double> g = {gravity.x(), gravity.y(), gravity.z()};
  std::ostringstream out;
  out << "inline constexpr int kDof = " << chain.dof() << ";\n\n"
      << "// Joint names as in the URDF, root to tip (escaped).\n"
      << "inline constexpr const char* kJointNames[kDof] = " << names << ";\n"
      << "// true for a prismatic joint (m, N), false for a revolute one (rad, N·m).\n"
      << "inline constexpr bool kPrismatic[kDof] = " << types << ";\n"
      << "// Position limits (rad or m); ±infinity for continuous joints.\n"
      << "inline constexpr double kPositionLower[kDof] = " << double_array(lower) << ";\n"
      << "inline constexpr double kPositionUpper[kDof] = " << double_array(upper) << ";\n"
      << "// Velocity limits (rad/s or m/s) and effort limits (N·m or N); 0 = not given.\n"
      << "inline constexpr double kVelocityLimit[kDof] = " << double_array(velocity) << ";\n"
      << "inline constexpr double kEffortLimit[kDof] = " << double_array(effort) << ";\n"
      << "// Viscous (N·m·s/rad) and Coulomb (N·m) friction from <dynamics>.\n"
      << "inline constexpr double kDamping[kDof] = " << double_array(damping) << ";\n"
      << "inline constexpr double kCoulomb[kDof] = " << double_array(coulomb) << ";\n"
      << "// Gravitational acceleration in the root frame, m/s².\n"
      << "inline constexpr double kGravity[3] = " << double_array(g) << ";\n";
  return out.str();
}

}  // namespace

bool is_valid_identifier(const std::string& name) {
  if (name.empty() || name.size() > 128 || is_ascii_digit(name[0])) return false;
  for (const char c : name)
    if (!is_plain(c)) return false;
  if (name.find("__") != std::string::npos) return false;
  if (name[0] == '_') return false;
  if (is_macro_style(name)) return false;
  for (const std::string_view k : kCppKeywords)
    if (name == k) return false;
  for (const std::string_view k : kStandardNames)
    if (name == k) return false;
  return true;
}

std::string sanitize_identifier(const std::string& text) {
  if (is_valid_identifier(text)) return text;
  std::string out;
  for (const char c : text) {
    const bool keep = is_ascii_alpha(c) || is_ascii_digit(c);
    if (keep) out += (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
    if (!keep && !out.empty() && out.back() != '_') out += '_';
  }
  if (out.size() > 64) out.resize(64);
  while (!out.empty() && out.back() == '_') out.pop_back();  // after the cut: no "__" below
  // std::string::insert/append rather than operator+: GCC 12 warns falsely (-Wrestrict).
  if (out.empty()) out = "robot";
  if (is_ascii_digit(out[0])) out.insert(0, "robot_");
  // Distinct inputs that read alike ("a-b", "a b", "A_B") get distinct namespaces.
  out.append("_").append(sha256_hex(text).substr(0, 8));
  return out;
}

GeneratedHeader generate_header(const Chain& chain, const GeneratorOptions& options) {
  if (!is_valid_identifier(options.name)) {
    throw std::invalid_argument("name '" + comment_text(options.name) +
                                "' is not usable as a namespace: it must match "
                                "[A-Za-z][A-Za-z0-9_]* without '__', contain a lower-case "
                                "letter, and not be a keyword or a standard-library name");
  }
  if (chain.dof() > kMaxGeneratedDof) {
    throw std::invalid_argument(chain.source + ": the chain has " + std::to_string(chain.dof()) +
                                " movable joints; urdf2dyn generates code for at most " +
                                std::to_string(kMaxGeneratedDof) +
                                " (use the templated algorithms beyond that)");
  }
  const Model<double> model = make_model(chain, options.gravity);
  const Model<double> aligned = align_joint_frames(model);
  const std::array<FramedModel, 2> models = {FramedModel{"URDF", &model},
                                             FramedModel{"joint-aligned", &aligned}};

  GeneratedHeader header;
  std::string functions;
  for (const FunctionSpec& spec : function_specs()) {
    FunctionStats stats;
    functions.append("\n").append(emit_function(spec, models, options.max_piece_operations,
                                                options.mass_matrix_lanes, &stats));
    header.functions.push_back(stats);
  }
  functions.append("\n").append(friction_function(chain));

  std::ostringstream out;
  out << "// " << options.name << ".hpp: closed-form rigid-body dynamics of a " << chain.dof()
      << "-DoF serial chain,\n"
      << "//   M(q) q̈ + C(q, q̇) q̇ + G(q) + F(q̇) = τ.\n"
      << "//\n"
      << "// Generated by urdf2dyn " << kGeneratorVersion << ". Do not edit: regenerate with\n"
      << "//   urdf2dyn " << comment_text(options.source_file_name) << " --out DIR --name "
      << options.name << (options.extra_arguments.empty() ? "" : " ")
      << comment_words(options.extra_arguments) << "\n"
      << "// Source: " << comment_text(options.source_file_name) << " (SHA-256 "
      << comment_text(options.source_sha256) << ")\n"
      << "// Chain: " << comment_text(chain.root_link) << " -> " << comment_text(chain.tip_link)
      << "; gravity (" << double_literal(options.gravity.x()) << ", "
      << double_literal(options.gravity.y()) << ", " << double_literal(options.gravity.z())
      << ") m/s² in the root frame.\n"
      << "//\n"
      << "// Joint order is root to tip; matrices are row-major; SI units. Every function is\n"
      << "// straight-line code templated on the scalar T (double, float, ceres::Jet, ...), with\n"
      << "// math through unqualified calls so that argument-dependent lookup finds T's sin/cos.\n"
      << "//\n"
      << "// Operations per call (add/sub, mul, div, neg, calls = total):\n";
  for (const FunctionStats& s : header.functions) {
    std::string padded = s.name;
    padded.resize(22, ' ');
    out << "//   " << padded << s.additions << ", " << s.multiplications << ", " << s.divisions
        << ", " << s.negations << ", " << s.calls << " = " << s.total() << "\n";
  }
  std::vector<std::string> chains;
  for (const FunctionStats& s : header.functions) {
    chains.push_back(s.name + " " + std::to_string(s.depth));
  }
  write_comment_list(out, "// Longest chain of dependent operations (a call counts one):", chains);
  out << "// Each function is traced in the URDF's body frames and in joint-aligned ones "
         "(modified\n"
      << "// Denavit-Hartenberg), in each of its formulations, and the variant of fewest "
         "operations\n"
      << "// is emitted; the others' totals follow it.\n";
  for (const FunctionStats& s : header.functions) {
    std::vector<std::string> others;
    for (const auto& [label, total] : s.other_forms) {
      others.push_back(label + ": " + std::to_string(total));
    }
    write_comment_list(out,
                       "// " + s.name + ": " + form_label(s.form, s.frames) + "; not:", others);
  }
  for (const FunctionStats& s : header.functions) {
    if (s.lanes == 0) continue;
    write_comment_words(
        out,
        s.name +
            " for double with GCC or Clang: each body's force carried root-wards on a lane of " +
            std::to_string(s.lanes) + "-double vectors (" + s.lanes_frames + " frames), " +
            std::to_string(s.lanes_graph_operations) + " operations in straight-line code and " +
            std::to_string(s.lanes_vector_operations) + " on vectors, with " +
            std::to_string(s.lanes_insertions) + " doubles inserted into lanes, against " +
            std::to_string(s.total()) + ".");
  }
  if (std::any_of(header.functions.begin(), header.functions.end(),
                  [](const FunctionStats& s) { return s.pieces > 1; })) {
    out << "// Functions of more than " << options.max_piece_operations
        << " operations are cut into pieces (namespace " << options.name << "::detail)\n"
        << "// that they call in order, so that a compiler can optimise them in bounded memory.\n";
  }
  out << "// sin and cos of all joint angles come from one call of detail::sin_cos (vectorised\n"
      << "// for double with GCC and Clang, on the CPU's widest vectors, within 1 ulp of libm).\n";
  // Only the emitter names a local so (emit.hpp): an offset input, q[k] + θ₀.
  if (functions.find("_offset = ") != std::string::npos) {
    out << "// In joint-aligned frames body k turns by q[k] + θ₀, θ₀ the angle between the two\n"
        << "// common normals at q[k] = 0: that sum is i_qk_offset, its sin and cos s_qk_offset\n"
        << "// and c_qk_offset.\n";
  }
  out << "#pragma once\n\n#include <cmath>\n#include <cstdint>\n#include "
         "<type_traits>\n\nnamespace "
      << options.name << " {\n\n"
      << constants_block(chain, options.gravity) << "\n"
      << sin_cos_helper() << functions << "\n}  // namespace " << options.name << "\n";
  header.text = out.str();
  return header;
}

}  // namespace rdyn
