// Building blocks of fractional.hpp: the product-quadrature rules, the integer-order operators
// and the two full-memory (O(n) per step) reference schemes.
//
// Product quadrature (Diethelm, "The Analysis of Fractional Differential Equations", 2010, §7.2;
// Jiang et al. 2017, eq. (2.3)): both rules are I^α applied to an interpolant of the samples,
// with kernel k_α(τ) = τ^(α-1)/Γ(α), α ∈ (0,1]:
//   * kProductTrapezoid: I^α x̃ with x̃ the piecewise-linear interpolant of x_0..x_n.
//       y_n = h^α/Γ(α+2) [ a_{0,n} x_0 + Σ_{j=1}^{n-1} a_{n-j} x_j + x_n ],            (T1)
//       a_k = (k+1)^(α+1) - 2k^(α+1) + (k-1)^(α+1),  a_{0,n} = (n-1)^(α+1) - (n-1-α) n^α.
//     Error O(h^2) for x ∈ C^2. For α = 1 it is the trapezoidal rule.
//   * kL1: Caputo D^μ x = I^(1-μ) x' with x' replaced by the piecewise-constant slopes
//     (x_j - x_{j-1})/h, α = 1 - μ:
//       y_n = h^-μ/Γ(2-μ) Σ_{j=1}^{n} b_{n-j} (x_j - x_{j-1}),  b_k = (k+1)^(1-μ) - k^(1-μ).  (L1)
//     Error O(h^(2-μ)) for x ∈ C^2 (Lin & Xu 2007; Sun & Wu 2006).
// Both split into a local part over [t_{n-1}, t_n], c_now x_n + c_prev x_{n-1}, and a history
// over [0, t_{n-1}] where the kernel is evaluated at τ >= h only; fractional_soe.hpp replaces
// the exact history sum below by a sum of exponentials.
//
// The weights a_k, b_k are computed without cancellation (binomial series for large k), so the
// full-memory reference stays accurate to ~1e-15 relative over 10^4+ steps.
#pragma once

#include <cstddef>
#include <vector>

namespace fopid {

enum class LocalRule { kProductTrapezoid, kL1 };

struct ProductRule {
  double alpha = 0.5;  // kernel order α ∈ (0,1]: λ for I^λ, 1-μ for the L1 Caputo D^μ
  LocalRule rule = LocalRule::kProductTrapezoid;
  double h = 1e-3;  // step [s]

  double scale() const;   // h^α/Γ(α+2) (trapezoid) or h^(α-1)/Γ(α+1) (L1)
  double c_now() const;   // weight of x_n in the local part
  double c_prev() const;  // weight of x_{n-1} in the local part
};

// Weights of (T1) and (L1) in units of scale(); exposed for tests.
double trapezoid_interior_weight(double alpha, std::size_t k);  // a_k, k >= 1
double trapezoid_initial_weight(double alpha, std::size_t n);   // a_{0,n}, n >= 1
double l1_weight(double alpha, std::size_t k);                  // b_k with 1-μ = α

// y_n = x_n (used for D^1 e = ė).
class Identity {
 public:
  double step(double x) { return x; }
  double evaluate(double x) const { return x; }
  void reset() {}
};

// Integer integral by the trapezoidal rule: y_0 = 0, y_n = y_{n-1} + h/2 (x_{n-1} + x_n).
class TrapezoidIntegrator {
 public:
  explicit TrapezoidIntegrator(double h) : h_(h) {}
  double step_size() const { return h_; }  // h [s]
  double step(double x);
  double evaluate(double x) const;
  void reset();

 private:
  double h_;
  double sum_ = 0.0;
  double prev_ = 0.0;
  bool started_ = false;
};

// Integer derivative by the backward difference: y_0 = 0, y_n = (x_n - x_{n-1})/h.
class BackwardDifference {
 public:
  explicit BackwardDifference(double h) : h_(h) {}
  double step_size() const { return h_; }  // h [s]
  double step(double x);
  double evaluate(double x) const;
  void reset();

 private:
  double h_;
  double prev_ = 0.0;
  bool started_ = false;
};

// Product quadrature (T1)/(L1) with the exact history: O(n) work and memory per step.
class DirectQuadrature {
 public:
  explicit DirectQuadrature(ProductRule rule, std::size_t expected_steps = 0);
  double step(double x);
  double evaluate(double x) const;
  void reset();

 private:
  double weight(std::size_t n, std::size_t j) const;  // coefficient of x_j in y_n, j < n
  void grow_weights(std::size_t n);

  ProductRule rule_;
  std::vector<double> history_;
  std::vector<double> kernel_;  // a_k (trapezoid) or b_k (L1), k = 0..n
};

// Grünwald–Letnikov: y_n = h^-α Σ_{j=0}^{n} g_j x_{n-j}, g_0 = 1, g_j = g_{j-1} (1 - (α+1)/j),
// α = μ for D^μ and α = -λ for I^λ (Podlubny 1999, eq. (2.54)). First order in h; the
// Riemann–Liouville operator for the raw signal.
class GrunwaldLetnikov {
 public:
  GrunwaldLetnikov(double alpha, double h, std::size_t expected_steps = 0);
  double step(double x);
  double evaluate(double x) const;
  void reset();

 private:
  double alpha_;
  double scale_;
  std::vector<double> history_;
  std::vector<double> weights_;
};

}  // namespace fopid
