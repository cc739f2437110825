// The code generator behind urdf2dyn: a Chain in, one self-contained C++ header out.
//
//   rdyn::GeneratorOptions options;
//   options.name = "fanuc_m710ic70";
//   const rdyn::GeneratedHeader header = rdyn::generate_header(chain, options);
//   // header.text is the file; header.functions lists the operation count of each function.
//
// Each dynamics algorithm (CRBA, Newton–Euler, the recursive Coriolis matrix; see
// algorithm/newton_euler.hpp for the forms emitted) runs once on the symbolic scalar
// rdyn::sym::Expr; the resulting expression graph, with exact zeros and ones propagated
// and every common subexpression shared, is printed as straight-line code, one function per
// quantity, templated on the scalar T (double, ceres::Jet, ...).
//
// Security boundary: nothing taken from the URDF becomes code. The namespace is `options.name`,
// which must be a plain identifier; joint names appear only inside escaped string literals and
// escaped comments; every number is printed so that it parses back to the same double.
// Deterministic: the same chain and options give the same bytes.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "rdyn/chain.hpp"

namespace rdyn {

inline constexpr const char* kGeneratorVersion = "0.1.0";

// Largest chain urdf2dyn generates code for. Generated size grows about as n² (the Coriolis
// matrix dominates): 100 joints take seconds and a few hundred MB, 500 would take minutes and
// several GB (docs/robustness.md). Longer chains run on the templated algorithms.
inline constexpr int kMaxGeneratedDof = 100;

// Functions of more than this many operations are cut into pieces of at most this many (see
// rdyn/symbolic/emit.hpp, "Splitting"), which the public function calls in order, because
// g++'s optimiser is superlinear in the size of one function. Measured with g++ 12 -O2
// (codegen/README.md, "Large chains"): a 48-DoF header, out of memory at 10.6 GB in one block
// per function, compiles in about 5 minutes and 2 GB cut this way; lower limits compile faster
// still but also cut mid-sized functions, where the scratch traffic costs run time. Every
// model in models/ stays one block per function (the Fanuc's largest has 1 351 operations).
inline constexpr std::size_t kMaxPieceOperations = 20000;

struct GeneratorOptions {
  // Namespace of the generated code and stem of the header; must match [A-Za-z_][A-Za-z0-9_]*
  // and not be a C++ keyword (see is_valid_identifier).
  std::string name = "robot";
  // Gravitational acceleration in the root frame, m/s².
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.81);
  // Shown in the header comment: the URDF's file name (no directories) and its SHA-256.
  std::string source_file_name;
  std::string source_sha256;
  // Extra arguments of the regenerate command shown in the header (e.g. "--root a --tip b").
  std::string extra_arguments;
  // Functions above this many operations are split (kMaxPieceOperations); 0 never splits.
  std::size_t max_piece_operations = kMaxPieceOperations;
  // mass_matrix for double with GCC or Clang: carry the bodies' forces on vector lanes
  // (docs/codegen.md, "Force carries on vector lanes") where that takes fewer operations
  // (kWhenFewer), whenever the chain suits them (kAlways: for tests and comparisons), or never.
  enum class MassMatrixLanes { kWhenFewer, kAlways, kNever };
  MassMatrixLanes mass_matrix_lanes = MassMatrixLanes::kWhenFewer;
};

struct FunctionStats {
  std::string name;
  long additions = 0;  // + and −
  long multiplications = 0;
  long divisions = 0;
  long negations = 0;
  long calls = 0;   // sin, cos, ...
  long pieces = 1;  // helper functions it is split into (1: not split)
  // The longest chain of dependent operations from an input to an output (a call counts one;
  // rdyn::sym::operation_depth), what bounds a small function's time more than its count.
  long depth = 0;
  // The formulation emitted, for a function that has several (empty otherwise), and the body
  // frames it works in ("URDF" or "joint-aligned", model.hpp). Every (formulation, frames) pair
  // is traced and the one of fewest operations kept, the first of equals (URDF frames first);
  // other_forms are the others, labelled as in the header ("common-frame formulation,
  // joint-aligned frames"), with their total operation counts.
  std::string form;
  std::string frames;
  std::vector<std::pair<std::string, long>> other_forms;
  // mass_matrix for double with GCC or Clang, when its force carries go on vector lanes (0:
  // they do not): the lane width, the frames, the straight-line part's operations (sin and cos
  // calls included), the carries' operations on whole vectors, and the doubles inserted into
  // lanes (a body's force joining them).
  long lanes = 0;
  std::string lanes_frames;
  long lanes_graph_operations = 0;
  long lanes_vector_operations = 0;
  long lanes_insertions = 0;
  long total() const { return additions + multiplications + divisions + negations + calls; }
};

struct GeneratedHeader {
  std::string text;
  std::vector<FunctionStats> functions;
};

// Throws std::invalid_argument for an invalid options.name or a chain longer than
// kMaxGeneratedDof.
GeneratedHeader generate_header(const Chain& chain, const GeneratorOptions& options);

// True for a C++ identifier that is not a keyword and not reserved (no leading underscore +
// capital, no "__").
bool is_valid_identifier(const std::string& name);

// A valid identifier derived from arbitrary text (e.g. a file stem): other characters become
// '_', a leading digit gets a prefix, keywords get a trailing '_'.
std::string sanitize_identifier(const std::string& text);

}  // namespace rdyn
