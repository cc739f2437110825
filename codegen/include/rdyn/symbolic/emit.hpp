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
// s_<input>/c_<input> (q[0] -> s_q0), and an input plus or minus a constant that sin, cos, ...
// read (a joint angle and its frame's offset): i_<input>_offset, then i_<input>_offset2, ...,
// its sin and cos s_<input>_offset, c_<input>_offset. A negated difference -(a - b) is printed as b
// - a, and a - b is left out if nothing else uses it. Constants are printed as the shortest text
// that parses back to the same double, always as a floating literal ("2.0", "1e+300"; negative ones
// parenthesised), because T = ceres::Jet accepts `jet * 2.0` but not `jet * 2`. Functions are
// called unqualified (sin, cos, sqrt, exp, log, tanh); the caller puts the matching
// `using std::sin;` etc. at the top of the function. The same graph and arguments always give
// the same bytes.
//
// Splitting (EmitOptions::max_piece_operations, used by emit_function_pieces): g++ -O2 needs
// memory and time superlinear in the size of one function (a 48-DoF Coriolis matrix, 433 574
// operations in one block, exhausts 10 GB), so a body of more than max_piece_operations
// operations is cut, between statements, into pieces of at most that many operations, printed
// in the same order and with the same temporaries. A value that one piece computes and a later
// one reads goes through a scratch array `w` that the caller passes to every piece: the piece
// that computes it stores `w[k] = t7;` right after computing it, each later piece that reads it
// loads `const T t7 = w[k];` just before its first use there, so what is live in a register
// never crosses a piece boundary. Slots are reused once the last piece reading them is done
// (lowest free slot first), so the scratch array holds only what is live across a boundary.
// Inputs are read into their i_ locals in the first piece only, so outputs may still alias
// inputs. Bodies at or below the limit are exactly what emit_function_body prints. urdf2dyn's
// limit is rdyn::kMaxPieceOperations (generator.hpp; why that value: codegen/README.md).
//
// The names come from the code generator, never from a model file, and are still checked:
// inputs must look like `q[0]` (lower-case words joined by single underscores, then an index),
// output lvalues like `M[3]`, `tau[0]` or `M(1, 2)` (an identifier that cannot clash with the
// temporaries, the input locals or the scratch array: not t<digits>, s_..., c_..., i_..., w;
// then an index). EmitOptions::sin_cos_function must be identifiers joined by `::`. Anything
// else throws std::invalid_argument.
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
  // emit_function_pieces only: a body of more than this many operations is split into pieces
  // of at most this many (see the top of this file); 0 never splits.
  std::size_t max_piece_operations = 0;
  // kDepthFirst only. Empty: each sin/cos of an input is its own call, `const T s_q1 =
  // sin(i_q1);`. Else the name of a function (identifiers joined by ::, e.g.
  // "detail::sin_cos") that computes the sin and cos of all of them in one call:
  //
  //     const T i_q2_offset = 0.5 + i_q2;  // an offset input, computed first
  //     const T i_all[2] = {i_q1, i_q2_offset};  // every (offset) input whose sin or cos is
  //     T s_all[2], c_all[2];                    // used, by index (the input first)
  //     detail::sin_cos(i_all, s_all, c_all);  // s_all[k] = sin(i_all[k]), c_all[k] = cos(...)
  //     const T s_q1 = s_all[0];
  //     const T c_q1 = c_all[0];
  //     ...
  //
  // so that the caller can give it a vectorised implementation for some T (urdf2dyn does
  // for double). EmitStats still count each sin and cos as a call.
  std::string sin_cos_function;
};

// A function body, possibly split: pieces[i] is the body of the i-th helper, to be called in
// order with the function's own parameters followed by `T* w`, a scratch array of
// scratch_size elements owned by the caller. One piece (scratch_size 0) means not split: the
// body is the function's own, as emit_function_body prints it.
struct EmittedBody {
  std::vector<std::string> pieces;
  std::size_t scratch_size = 0;
};

// Emits `output_lvalues[k] = <outputs[k]>;` for every k, preceded by the temporaries it needs.
// outputs and output_lvalues must have the same size; every Expr is a constant or belongs to
// `graph`. If `stats` is given it is overwritten with the counts of this body. Never splits
// (options.max_piece_operations is ignored).
std::string emit_function_body(const Graph& graph, std::span<const Expr> outputs,
                               std::span<const std::string> output_lvalues,
                               const InputNames& inputs, EmitStats* stats = nullptr,
                               const EmitOptions& options = {});

// emit_function_body with splitting (options.max_piece_operations); stats counts the whole
// function's operations, not the scratch loads and stores.
EmittedBody emit_function_pieces(const Graph& graph, std::span<const Expr> outputs,
                                 std::span<const std::string> output_lvalues,
                                 const InputNames& inputs, EmitStats* stats = nullptr,
                                 const EmitOptions& options = {});

// The literal for a finite double: shortest round-trip text, always floating ("1.0", "0.1",
// "1e-300", "-0.0"); not parenthesised. Throws std::invalid_argument for NaN and infinities.
std::string double_literal(double value);

}  // namespace rdyn::sym
