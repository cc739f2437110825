// Sum-of-exponentials (SOE) kernel compression for the fractional kernel k_α(τ) = τ^(α-1)/Γ(α).
//
// What it is for
//   The history part of the product quadrature (fractional_memory.hpp) needs k_α(τ) on
//   τ ∈ [h, T]. SoeKernel builds modes (s_l, w_l), s_l >= 0, with
//       | k_α(τ) - Σ_l w_l e^(-s_l τ) | <= ε k_α(τ)    for all τ ∈ [h, T]            (S1)
//   (relative error, checked on a dense logarithmic grid at construction). Each mode's share of
//   the history then obeys a two-term recursion, so SoeQuadrature costs O(modes) per step
//   (Jiang, Zhang, Zhang & Zhang 2017, CiCP 21(3), §2.2; Baffet & Hesthaven 2017, SINUM 55(2)).
//   By (S1) the SOE output differs from the full-memory output (DirectQuadrature) by at most
//   ε · (I^α |x̃|)(t) — ε relative to the scale of the signal — for t <= T.
//
// Construction (from α, h, T, ε; β = 1 - α ∈ [0,1)):
//   k_α(τ) = sin(πβ)/π ∫_0^∞ s^(β-1) e^(-sτ) ds                                     (S2)
//   with s = exp(u − e^(−u)) (McLean 2018, "Exponential sum approximations for t^(−β)") the
//   integrand decays doubly exponentially at both ends, and the trapezoidal rule in u gives the
//   modes in closed form: s_j = exp(u_j − e^(−u_j)), w_j = sin(πβ)/π hu (1 + e^(−u_j)) s_j^β,
//   u_j = u_min + j hu, all w_j > 0. The two truncations are bounded a priori (ε/8 each: s_max =
//   z/h with Γ(β, z)/Γ(β) <= ε/8, and the left tail against k_α(T)); the step hu is the largest
//   of a 5 % ladder whose kernel meets (S1) on the check grid.
//   Where that kernel cannot be certified or needs more than 64 modes (α within ~1e-5 of 1,
//   ε near 1e-14, horizons of 1e5 steps and more), a reduced Gauss quadrature is built too and
//   kept if it is certified and smaller: Gauss–Jacobi on [0, 1/T] (weight s^(β-1)) and
//   Gauss–Legendre panels in ln s on [1/T, s_max], the node count raised until (S1) holds with
//   margin, then reduced: column-pivoted QR on the relative-error matrix selects a subset of
//   nodes and the weights are refitted by least squares (kept only if (S1) still holds and
//   Σ|w_l|e^(-s_l τ) <= 8 k_α(τ)). α = 1 gives one exact mode (s = 0).
//   Typical size (h = 1 ms, T = 10 s, ε = 1e-10): 49–52 modes; see docs/fractional.md.
//
// Beyond the horizon (t > T) the SOE kernel decays faster than k_α; the operator keeps running
// but (S1) no longer bounds the error. Choose T >= the simulated time.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "fopid/fractional_memory.hpp"

namespace fopid {

class SoeKernel {
 public:
  // Throws std::invalid_argument naming alpha/h/horizon/epsilon when out of range:
  // α ∈ (0,1], h > 0, T >= h, ε ∈ [1e-15, 1e-2].
  static SoeKernel build(double alpha, double h, double horizon, double epsilon);

  double operator()(double tau) const;  // Σ_l w_l e^(-s_l τ)
  // max over a dense grid on [h, T] of |k_α(τ) - SOE(τ)| / k_α(τ).
  double max_relative_error() const;
  std::size_t size() const { return nodes_.size(); }
  const std::vector<double>& nodes() const { return nodes_; }
  const std::vector<double>& weights() const { return weights_; }
  double alpha() const { return alpha_; }
  double h() const { return h_; }
  double horizon() const { return horizon_; }
  double epsilon() const { return epsilon_; }
  // Modes before the reduction (= size() for the trapezoidal kernel).
  std::size_t unreduced_size() const { return unreduced_size_; }

 private:
  std::vector<double> nodes_;
  std::vector<double> weights_;
  double alpha_ = 1.0, h_ = 1.0, horizon_ = 1.0, epsilon_ = 1e-10;
  std::size_t unreduced_size_ = 0;
};

// Product quadrature (T1)/(L1) of fractional_memory.hpp with the history carried by SOE modes:
//   y_n = c_now x_n + c_prev x_{n-1} + Σ_l V_l,
//   V_l <- e^(-s_l h) V_l + A_l x_{n-1} + B_l x_n     (after the output at t_n),
// where A_l, B_l integrate w_l e^(-s_l (t_{n+1} - σ)) exactly against the interpolant on
// [t_{n-1}, t_n] (closed forms with expm1 and series, no cancellation). Stored as
// Z_l = V_l − B_l x_{n-1}, the same recursion with one input term:
//   Z_l <- e^(-s_l h) Z_l + D_l x_{n-1},  D_l = e^(-s_l h) B_l + A_l,
//   y_n = c_now x_n + (c_prev + Σ_l B_l) x_{n-1} + Σ_l Z_l
// (D_l by its closed form, with expm1 for L1). Cost: one multiply-add pair per mode per step,
// contiguous arrays (vectorised).
class SoeQuadrature {
 public:
  friend class SoeQuadratureBatch;
  SoeQuadrature(ProductRule rule, const SoeKernel& kernel);
  double step(double x);
  double evaluate(double x) const;
  void reset();
  std::size_t modes() const { return modes_; }

  // The recursion's coefficients (the class comment's names), for a caller that runs the same
  // recursion on SIMD lanes (the batched simulation: one lane per candidate, each lane its own
  // kernel, the shorter ones padded with zero modes). Spans of modes() entries.
  struct Coefficients {
    double c_now = 0.0, c_prev = 0.0, sum_now = 0.0;  // c_now, c_prev, Σ_l B_l
    std::span<const double> decay, now, carry;        // e_l, B_l, D_l
  };
  Coefficients coefficients() const {
    return {c_now_,
            c_prev_,
            sum_now_,
            {decay_.data(), modes_},
            {coef_now_.data(), modes_},
            {coef_carry_.data(), modes_}};
  }

 private:
  double history() const;  // Σ_l V_l

  double c_now_, c_prev_;
  double sum_now_ = 0.0;  // Σ_l B_l
  std::size_t modes_ = 0;
  std::vector<double> decay_, coef_now_, coef_carry_, state_;  // e, B, D, Z
  double prev_ = 0.0;
  bool started_ = false;
};

// Several signals through one SoeQuadrature: the same rule and kernel, one state per channel.
//
// What it is for
//   A FOPID with one λ and one μ for all joints (the paper's gains, and what the tuner searches)
//   runs six operators per term that share one kernel. Stored mode-major, Z[l][c], each mode's
//   coefficients are loaded once for all channels and the channels' inputs stay in registers:
//   one batch step costs less than `channels` separate SoeQuadrature steps.
//
// Usage
//   fopid::SoeQuadratureBatch batch(prototype, 6);   // only prototype's coefficients are used
//   batch.step(x, y);                                // x[0..5] in, y[0..5] out, t_n = n h
//
// Each channel gives what its own SoeQuadrature would, up to the order of the sum over modes
// (one running sum per channel here, four interleaved ones there): a few ulp of the history.
class SoeQuadratureBatch {
 public:
  // At most kMaxChannels channels; throws std::invalid_argument otherwise.
  static constexpr int kMaxChannels = 16;
  SoeQuadratureBatch(const SoeQuadrature& prototype, int channels);

  // Push x[c] (channel c's sample at t_n) and write its output at t_n to y[c].
  void step(const double* x, double* y);
  void reset();
  int channels() const { return channels_; }
  std::size_t modes() const { return modes_; }

 private:
  int channels_ = 0;
  int stride_ = 0;  // channels rounded up to even: rows of the state are whole 2-wide packets
  double c_now_ = 0.0, c_prev_ = 0.0, sum_now_ = 0.0;
  std::size_t modes_ = 0;
  std::vector<double> decay_, coef_now_, coef_carry_;  // per mode: e, B, D
  std::vector<double> state_;                          // Z[l][c], modes × stride
  std::vector<double> prev_;                           // x_{n-1}[c], stride entries
  bool started_ = false;
};

}  // namespace fopid
