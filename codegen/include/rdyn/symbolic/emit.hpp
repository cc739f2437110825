// C++ emitter for expression graphs: prints a set of outputs of a rdyn::sym::Graph as the body
// of a straight-line function templated on the scalar type T.
//
//   rdyn::sym::InputNames inputs = {"q[0]", "q[1]", "qd[0]", "qd[1]"};  // variable i -> text
//   std::vector<Expr> outputs = {...};
//   std::vector<std::string> lvalues = {"M[0]", "M[1]", ...};
//   rdyn::sym::EmitStats stats;
//   std::string body = rdyn::sym::emit_function_body(graph, outputs, lvalues, inputs, &stats);
//
// gives, for example,
//
//     const T s_q0 = sin(q[0]);
//     const T c_q0 = cos(q[0]);
//     const T t0 = 0.25 * s_q0;
//     const T t1 = c_q0 - t0;
//     M[0] = t1;
//     M[1] = T(0.0);
//
// Only nodes reachable from the outputs are printed, one `const T` per operation node, by
// default in id order (a topological order) with every output assigned at the end;
// EmitOrder::kDepthFirst (what urdf2dyn uses) reads the inputs into locals i_<input> first and
// prints each output's operations depth first, storing it as soon as it is known. Temporaries
// are named t0, t1, ... in order of appearance, except sin/cos of an input, which are
// s_<input>/c_<input> (q[0] -> s_q0). A negated difference -(a - b) is printed as b - a, and
// a - b is left out if nothing else uses it. Constants are printed as the shortest text that
// parses back to the same double, always as a floating literal ("2.0", "1e+300"; negative ones
// parenthesised), because T = ceres::Jet accepts `jet * 2.0` but not `jet * 2`. Functions are
// called unqualified (sin, cos, sqrt, exp, log, tanh); the caller puts the matching
// `using std::sin;` etc. at the top of the function. The same graph and arguments always give
// the same bytes.
//
// The names come from the code generator, never from a model file, and are still checked:
// inputs must look like `q[0]` (lower-case words joined by single underscores, then an index),
// output lvalues like `M[3]`, `tau[0]` or `M(1, 2)` (an identifier that cannot clash with the
// temporaries or the input locals: not t<digits>, s_..., c_..., i_...; then an index).
// Anything else throws std::invalid_argument.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "rdyn/symbolic/expr.hpp"

namespace rdyn::sym {

// names[i] is the C++ text of variable i, e.g. "q[0]". Only variables the outputs use need one.
using InputNames = std::vector<std::string>;

// Operation counts of one emitted body (each `const T` line is one operation).
struct EmitStats {
  std::size_t additions = 0;
  std::size_t subtractions = 0;
  std::size_t multiplications = 0;
  std::size_t divisions = 0;
  std::size_t negations = 0;
  std::size_t calls = 0;  // sin, cos, sqrt, exp, log, tanh
  std::size_t sin_calls = 0;
  std::size_t cos_calls = 0;
  std::size_t temporaries = 0;  // `const T` lines (= operations)
  std::size_t operations = 0;   // additions + subtractions + ... + calls
};

// The order in which the operations are printed.
enum class EmitOrder {
  // Node creation (id) order; every output assigned at the end.
  kCreation,
  // Inputs first read into locals (`const T i_q0 = q[0];`), then each output's operations depth
  // first, the larger argument tree first, and each output stored as soon as it is computed:
  // shorter live ranges, so less spilling in large functions. Outputs may alias inputs.
  kDepthFirst,
};

struct EmitOptions {
  std::string indent = "  ";  // put before every line; spaces and tabs only
  std::string scalar = "T";   // the scalar type's name in the emitted code
  EmitOrder order = EmitOrder::kCreation;
};

// Emits `output_lvalues[k] = <outputs[k]>;` for every k, preceded by the temporaries it needs.
// outputs and output_lvalues must have the same size; every Expr is a constant or belongs to
// `graph`. If `stats` is given it is overwritten with the counts of this body.
std::string emit_function_body(const Graph& graph, std::span<const Expr> outputs,
                               std::span<const std::string> output_lvalues,
                               const InputNames& inputs, EmitStats* stats = nullptr,
                               const EmitOptions& options = {});

// The literal for a finite double: shortest round-trip text, always floating ("1.0", "0.1",
// "1e-300", "-0.0"); not parenthesised. Throws std::invalid_argument for NaN and infinities.
std::string double_literal(double value);

}  // namespace rdyn::sym
