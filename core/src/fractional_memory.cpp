// Product-quadrature weights, integer operators and full-memory schemes (fractional_memory.hpp).
#include "fopid/fractional_memory.hpp"

#include <cmath>

namespace fopid {
namespace {

// Σ_{m >= m0, step} C(p, m) x^m for |x| <= 1/8 (converges geometrically; no cancellation).
double binomial_tail(double p, double x, int m0, int step) {
  double coeff = 1.0;  // C(p, m) x^m, built up from m = 0
  double sum = 0.0;
  for (int m = 1; m <= 200; ++m) {
    coeff *= (p - (m - 1)) / m * x;
    if (m >= m0 && (m - m0) % step == 0) {
      sum += coeff;
      if (std::abs(coeff) <= 1e-18 * std::abs(sum)) break;
    }
  }
  return sum;
}

constexpr std::size_t kSeriesFrom = 8;

}  // namespace

double ProductRule::scale() const {
  return rule == LocalRule::kProductTrapezoid ? std::pow(h, alpha) / std::tgamma(alpha + 2.0)
                                              : std::pow(h, alpha - 1.0) / std::tgamma(alpha + 1.0);
}

double ProductRule::c_now() const {
  return scale();
}

double ProductRule::c_prev() const {
  return rule == LocalRule::kProductTrapezoid ? alpha * scale() : -scale();
}

// a_k = (k+1)^p - 2k^p + (k-1)^p, p = α+1 = k^p (Σ_{m even >= 2} 2 C(p,m) k^-m) for large k.
double trapezoid_interior_weight(double alpha, std::size_t k) {
  const double p = alpha + 1.0;
  const double kd = static_cast<double>(k);
  if (k < kSeriesFrom) return std::pow(kd + 1.0, p) - 2.0 * std::pow(kd, p) + std::pow(kd - 1.0, p);
  return 2.0 * std::pow(kd, p) * binomial_tail(p, 1.0 / kd, 2, 2);
}

// a_{0,n} = (n-1)^p - (n-1-α) n^α = n^p Σ_{m >= 2} C(p,m) (-1/n)^m for large n.
double trapezoid_initial_weight(double alpha, std::size_t n) {
  const double p = alpha + 1.0;
  const double nd = static_cast<double>(n);
  if (n < kSeriesFrom) return std::pow(nd - 1.0, p) - (nd - 1.0 - alpha) * std::pow(nd, alpha);
  return std::pow(nd, p) * binomial_tail(p, -1.0 / nd, 2, 1);
}

// b_k = (k+1)^α - k^α = k^α expm1(α log1p(1/k)).
double l1_weight(double alpha, std::size_t k) {
  if (k == 0) return 1.0;
  const double kd = static_cast<double>(k);
  return std::pow(kd, alpha) * std::expm1(alpha * std::log1p(1.0 / kd));
}

double TrapezoidIntegrator::evaluate(double x) const {
  return started_ ? sum_ + 0.5 * h_ * (prev_ + x) : 0.0;
}

double TrapezoidIntegrator::step(double x) {
  sum_ = evaluate(x);
  prev_ = x;
  started_ = true;
  return sum_;
}

void TrapezoidIntegrator::reset() {
  *this = TrapezoidIntegrator(h_);
}

double BackwardDifference::evaluate(double x) const {
  return started_ ? (x - prev_) / h_ : 0.0;
}

double BackwardDifference::step(double x) {
  const double y = evaluate(x);
  prev_ = x;
  started_ = true;
  return y;
}

void BackwardDifference::reset() {
  *this = BackwardDifference(h_);
}

DirectQuadrature::DirectQuadrature(ProductRule rule, std::size_t expected_steps) : rule_(rule) {
  history_.reserve(expected_steps);
  kernel_.reserve(expected_steps);
}

void DirectQuadrature::grow_weights(std::size_t n) {
  while (kernel_.size() <= n) {
    const std::size_t k = kernel_.size();
    kernel_.push_back(rule_.rule == LocalRule::kL1 ? l1_weight(rule_.alpha, k)
                      : k == 0                     ? 1.0
                                                   : trapezoid_interior_weight(rule_.alpha, k));
  }
}

double DirectQuadrature::evaluate(double x) const {
  const std::size_t n = history_.size();  // x is x_n
  if (n == 0) return 0.0;
  double sum = 0.0;
  if (rule_.rule == LocalRule::kProductTrapezoid) {
    sum = trapezoid_initial_weight(rule_.alpha, n) * history_[0] + x;
    for (std::size_t j = 1; j < n; ++j) sum += kernel_[n - j] * history_[j];
  } else {
    sum = x - history_[n - 1];
    for (std::size_t j = 1; j < n; ++j) sum += kernel_[n - j] * (history_[j] - history_[j - 1]);
  }
  return rule_.scale() * sum;
}

double DirectQuadrature::step(double x) {
  grow_weights(history_.size());
  const double y = evaluate(x);
  history_.push_back(x);
  return y;
}

void DirectQuadrature::reset() {
  history_.clear();
}

GrunwaldLetnikov::GrunwaldLetnikov(double alpha, double h, std::size_t expected_steps)
    : alpha_(alpha), scale_(std::pow(h, -alpha)) {
  history_.reserve(expected_steps);
  weights_.reserve(expected_steps);
  weights_.push_back(1.0);
}

double GrunwaldLetnikov::evaluate(double x) const {
  const std::size_t n = history_.size();
  double sum = x;  // g_0 x_n
  for (std::size_t j = 1; j <= n; ++j) sum += weights_[j] * history_[n - j];
  return scale_ * sum;
}

double GrunwaldLetnikov::step(double x) {
  while (weights_.size() <= history_.size() + 1) {
    const double j = static_cast<double>(weights_.size());
    weights_.push_back(weights_.back() * (1.0 - (alpha_ + 1.0) / j));
  }
  const double y = evaluate(x);
  history_.push_back(x);
  return y;
}

void GrunwaldLetnikov::reset() {
  history_.clear();
}

}  // namespace fopid
