// Fractional-order operators for the FOPID controller u = -kp e - ki I^λ e - kd D^μ e
// (Rezali et al. 2023, eq. (11)): one online, causal operator per joint and per term.
//
// What it is
//   A FractionalOperator turns a uniformly sampled signal x_n = x(n h) into y_n ≈ (Op x)(n h),
//   one sample at a time (`step`), with constant cost per step for the default method.
//     * Integral   I^λ x(t) = 1/Γ(λ) ∫_0^t (t-s)^(λ-1) x(s) ds          (Riemann–Liouville), λ ∈
//     (0,1]
//     * Derivative D^μ x(t) = I^(m-μ) x^(m)(t), m = ⌈μ⌉                 (Caputo, default),   μ ∈
//     (0,2)
//       or the Riemann–Liouville / Grünwald–Letnikov derivative d^m/dt^m I^(m-μ) x (option).
//   Units: if x is in [X] and h in seconds, I^λ x is in [X·s^λ] and D^μ x in [X·s^-μ].
//
// Methods (Method, selectable by name with parse_method):
//   "soe"   (default) product quadrature (trapezoid for I^λ, L1 for D^μ) whose history is carried
//           by a sum-of-exponentials kernel (fractional_soe.hpp): O(modes) per step, error against
//           the full-memory scheme below ε relative to the signal scale over [0, horizon].
//   "direct" the same product quadrature with the exact full-memory history sum (O(n) per step);
//           the reference for "soe".
//   "gl"    full-memory Grünwald–Letnikov (first order, O(n) per step).
//   "oustaloup", "refined-oustaloup"  band-limited rational approximation of s^α (FOMCON defaults:
//           1e-3..1e3 rad/s, N = 5) discretised by Tustin and run as an IIR cascade.
//   Integer orders (λ = 1, μ = 1) bypass the method and give exactly an integer PID's operators:
//   the trapezoidal integral and the backward difference (x_n - x_{n-1})/h.
//   The methods are a registry (kMethods in fractional.cpp): parse_method, to_string,
//   method_names, registered_methods, validate and make_operator are derived from it, so the
//   scenario loader, the CLI messages and the fuzzers know a method as soon as it is registered.
//
// Adding a method
//   1. an enumerator at the end of `Method` below;
//   2. one row of kMethods in fractional.cpp: {{enumerator, "name", "one-line description"},
//      quadrature?, uses_band?, I^λ core factory, Caputo D^ν core factory (ν ∈ (0,1)),
//      optional any-order signal-derivative factory or nullptr}; the core type must be one of
//      FractionalOperator::Core (a new core class is added to that variant and to Core in
//      fractional.cpp). A static_assert checks the rows follow the enum.
//   The YAML key `operator.method`, parse_method/to_string, the error messages and the fuzzers
//   follow from the row; what remains by hand is a row in docs/fractional.md's method table
//   and the method's accuracy tests in tests/runtime.
//
// Where the velocity ė is measured (the simulator knows it), use make_velocity_derivative: it
// returns D^μ e computed from ė with no numerical differentiation, Caputo by construction:
//   μ ∈ (0,1): D^μ e = I^(1-μ) ė;   μ = 1: D^1 e = ė;   μ ∈ (1,2): D^μ e = D^(μ-1) ė (Caputo L1).
//
// Usage
//   auto ki_term = fopid::make_operator({.kind = fopid::OperatorKind::kIntegral, .order = 0.106,
//                                        .step = 1e-3});
//   auto kd_term = fopid::make_velocity_derivative(0.99, fopid::Method::kSoe, 1e-3);
//   for (...) { double I = ki_term.step(e); double D = kd_term.step(e_dot); ... }
//   The first step is t = 0. Operators are values: copy them to clone the state, reset() to
//   restart at t = 0. Everything is deterministic. Bad parameters throw std::invalid_argument
//   whose message names the parameter. See docs/fractional.md for accuracy and speed.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <variant>

#include "fopid/fractional_memory.hpp"
#include "fopid/fractional_oustaloup.hpp"
#include "fopid/fractional_soe.hpp"

namespace fopid {

enum class OperatorKind { kIntegral, kDerivative };

// One enumerator per row of the registry (fractional.cpp, kMethods), in the same order.
enum class Method { kSoe, kDirect, kGrunwaldLetnikov, kOustaloup, kRefinedOustaloup };

// Which fractional derivative is meant when x(0) != 0 (integrals are unaffected). For μ ∈ (0,1)
// the two differ by x(0) t^-μ / Γ(1-μ) (the RL derivative of a constant is not zero).
enum class Definition { kCaputo, kRiemannLiouville };

// What a derivative operator is fed: the signal e itself, or its measured derivative ė
// (then the operator returns D^μ e from ė, Caputo by construction; see make_velocity_derivative).
enum class DerivativeInput { kSignal, kVelocity };

// A registered method: its enumerator, its name (YAML `operator.method`) and what it is.
struct MethodDescription {
  Method method = Method::kSoe;
  std::string_view name;
  std::string_view description;
};

// Every registered method, in registration (= enum) order.
std::span<const MethodDescription> registered_methods();
// The registered names joined by `separator`: "soe, direct, gl, oustaloup, refined-oustaloup".
std::string method_names(std::string_view separator = ", ");
// A registered name (case-sensitive); throws std::invalid_argument("method: unknown name 'x'
// (expected <method_names()>)") otherwise.
Method parse_method(std::string_view name);
// The registered name; throws std::invalid_argument for a value that is no enumerator.
std::string_view to_string(Method method);

struct OperatorSpec {
  OperatorKind kind = OperatorKind::kIntegral;
  double order = 0.5;  // λ ∈ (0,1] for integrals, μ ∈ (0,2) for derivatives
  Method method = Method::kSoe;
  double step = 1e-3;      // sampling period h [s]
  double horizon = 10.0;   // soe: kernel accuracy guaranteed for t <= horizon [s]
  double epsilon = 1e-10;  // soe: relative kernel accuracy ε
  Definition definition = Definition::kCaputo;
  OustaloupBand band{};                              // oustaloup methods: band and order N
  DerivativeInput input = DerivativeInput::kSignal;  // derivatives only
};

// Validates a spec; throws std::invalid_argument naming the offending field.
void validate(const OperatorSpec& spec);

// One online operator with value semantics (copyable, no heap ownership besides std::vector).
class FractionalOperator {
 public:
  // Push x_n (n = 0, 1, ...; t_n = n h) and return the operator's value at t_n.
  double step(double input);
  // What step(input) would return, without changing the state. Every method is affine in the
  // current input, so implicit schemes can solve y = f(op(y)) exactly (see input_weight).
  double evaluate(double input) const;
  // d step(input) / d input at the current step (evaluate(1) - evaluate(0)).
  double input_weight() const { return evaluate(1.0) - evaluate(0.0); }
  void reset();

  const OperatorSpec& spec() const { return spec_; }
  // The soe quadrature this operator is, when it is nothing more (no input conditioning, no
  // Riemann–Liouville term: step(x) is the quadrature's step(x)); else null. Lets a caller run
  // operators of one order as a SoeQuadratureBatch.
  const SoeQuadrature* bare_soe() const;
  // The same for any core type: bare<TrapezoidIntegrator>() for λ = 1, bare<Identity>() for
  // D^1 e on a measured ė (what the batched simulation runs on lanes besides the soe).
  template <class CoreType>
  const CoreType* bare() const;
  // soe: number of exponential modes; oustaloup: number of first-order sections; else 0.
  std::size_t modes() const;
  std::size_t steps_taken() const { return n_; }

 private:
  friend FractionalOperator make_operator(const OperatorSpec& spec);
  using Core = std::variant<Identity, TrapezoidIntegrator, BackwardDifference, SoeQuadrature,
                            DirectQuadrature, GrunwaldLetnikov, IirCascade>;

  // Input conditioning before the core (applied in this order):
  //   difference: the core sees the backward-difference velocity v_n = (x_n - x_{n-1})/h, with
  //               v_0 := v_1 (used for derivatives of order in (1,2) without a measured ė);
  //   subtract_initial: the core sees u_n - u_0 (Caputo for the filters and GL; u is x or v);
  //   subtract_slope: the core also loses v_0 t_n (Caputo GL of order in (1,2)).
  // Output correction: rl_order > 0 adds the Riemann–Liouville term x_0 t^-μ / Γ(1-μ)
  // (and v_0 t^(1-μ)/Γ(2-μ) for μ > 1) to a Caputo core.
  struct Conditioning {
    bool difference = false;
    bool subtract_initial = false;
    bool subtract_slope = false;
    double rl_order = 0.0;
    double h = 1.0;
  };

  FractionalOperator(OperatorSpec spec, Core core, Conditioning conditioning);
  double rl_term(std::size_t n) const;

  OperatorSpec spec_;
  Core core_;
  Conditioning cond_;
  std::size_t n_ = 0;
  double x0_ = 0.0;  // x_0
  double v0_ = 0.0;  // v_0 = (x_1 - x_0)/h, the initial-slope estimate
  double u0_ = 0.0;  // first core input before subtract_initial
  double prev_input_ = 0.0;
};

template <class CoreType>
const CoreType* FractionalOperator::bare() const {
  const bool plain = !cond_.difference && !cond_.subtract_initial && !cond_.subtract_slope &&
                     cond_.rl_order == 0.0;
  return plain ? std::get_if<CoreType>(&core_) : nullptr;
}

FractionalOperator make_operator(const OperatorSpec& spec);

// D^μ e from measured samples of ė (Caputo by construction), μ ∈ (0,2); see the header comment.
// The method applies to the inner operator (I^(1-μ) or D^(μ-1)).
FractionalOperator make_velocity_derivative(double mu, Method method = Method::kSoe,
                                            double step = 1e-3, double horizon = 10.0,
                                            double epsilon = 1e-10);

}  // namespace fopid
