// Sum-of-exponentials kernel construction and the SOE product quadrature (fractional_soe.hpp).
#include "fopid/fractional_soe.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace fopid {
namespace {

struct Rule {
  std::vector<double> x, w;
};

// Golub–Welsch: nodes/weights from the symmetric Jacobi matrix (diag, off) and μ0 = ∫ weight.
Rule golub_welsch(const Eigen::VectorXd& diag, const Eigen::VectorXd& off, double mu0) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig;
  eig.computeFromTridiagonal(diag, off, Eigen::ComputeEigenvectors);
  const Eigen::Index n = diag.size();
  Rule rule;
  for (Eigen::Index i = 0; i < n; ++i) {
    rule.x.push_back(eig.eigenvalues()(i));
    rule.w.push_back(mu0 * eig.eigenvectors()(0, i) * eig.eigenvectors()(0, i));
  }
  return rule;
}

// Gauss–Legendre on [-1, 1].
Rule gauss_legendre(int n) {
  Eigen::VectorXd diag = Eigen::VectorXd::Zero(n), off(n - 1);
  for (int k = 1; k < n; ++k) off(k - 1) = k / std::sqrt(4.0 * k * k - 1.0);
  return golub_welsch(diag, off, 2.0);
}

// Gauss–Jacobi for ∫_0^1 u^(β-1) g(u) du (Jacobi a = 0, b = β-1 on [-1,1], mapped to [0,1]).
Rule gauss_jacobi_unit(int n, double beta) {
  const double a = 0.0, b = beta - 1.0;
  Eigen::VectorXd diag(n), off(n - 1);
  for (int k = 0; k < n; ++k) {
    const double s = 2.0 * k + a + b;
    diag(k) = k == 0 ? (b - a) / (a + b + 2.0) : (b * b - a * a) / (s * (s + 2.0));
  }
  for (int k = 1; k < n; ++k) {
    const double s = 2.0 * k + a + b;
    off(k - 1) =
        std::sqrt(4.0 * k * (k + a) * (k + b) * (k + a + b) / (s * s * (s + 1.0) * (s - 1.0)));
  }
  const double mu0 = std::pow(2.0, beta) / beta;  // 2^(a+b+1) Γ(a+1)Γ(b+1)/Γ(a+b+2)
  Rule rule = golub_welsch(diag, off, mu0);
  for (std::size_t i = 0; i < rule.x.size(); ++i) {
    rule.x[i] = 0.5 * (1.0 + rule.x[i]);
    rule.w[i] *= std::pow(2.0, -beta);
  }
  return rule;
}

// z with Γ(β, z)/Γ(β) <= tol, from the bound z^(β-1) e^-z / Γ(β) (fixed point, z > 1).
double tail_cutoff(double beta, double tol) {
  double z = -std::log(tol);
  for (int i = 0; i < 50; ++i) z = -std::log(tol) + (beta - 1.0) * std::log(z) - std::lgamma(beta);
  return std::max(z, 1.0);
}

double exact_kernel(double alpha, double tau) {
  return std::pow(tau, alpha - 1.0) / std::tgamma(alpha);
}

std::vector<double> log_grid(double lo, double hi, int per_decade, double offset) {
  const int n = std::max(2, static_cast<int>(std::ceil(std::log10(hi / lo) * per_decade)));
  std::vector<double> tau;
  for (int i = 0; i <= n; ++i) {
    const double f = std::min(1.0, (i + offset) / n);
    tau.push_back(lo * std::pow(hi / lo, f));
  }
  return tau;
}

struct Modes {
  std::vector<double> s, w;
};

// max_τ |k - SOE| / k and max_τ Σ|w| e^(-sτ) / k over a grid.
std::pair<double, double> errors(const Modes& m, double alpha, const std::vector<double>& tau) {
  double err = 0.0, amp = 0.0;
  for (double t : tau) {
    double sum = 0.0, abs_sum = 0.0;
    for (std::size_t l = 0; l < m.s.size(); ++l) {
      const double term = m.w[l] * std::exp(-m.s[l] * t);
      sum += term;
      abs_sum += std::abs(term);
    }
    const double k = exact_kernel(alpha, t);
    err = std::max(err, std::abs(sum - k) / k);
    amp = std::max(amp, abs_sum / k);
  }
  return {err, amp};
}

// Quadrature of (S2) with n nodes per Gauss–Jacobi block and per ln-s panel.
Modes quadrature_modes(double alpha, double h, double horizon, double epsilon, int n) {
  const double beta = 1.0 - alpha;
  const double c = std::sin(std::numbers::pi * beta) / std::numbers::pi;
  const double s0 = 1.0 / horizon;
  const double s_max = std::max(tail_cutoff(beta, epsilon / 8.0) / h, 2.0 * s0);
  Modes m;
  const Rule gj = gauss_jacobi_unit(n, beta);
  for (std::size_t i = 0; i < gj.x.size(); ++i) {
    m.s.push_back(s0 * gj.x[i]);
    m.w.push_back(c * std::pow(s0, beta) * gj.w[i]);
  }
  const double x0 = std::log(s0), x1 = std::log(s_max);
  const int panels = std::max(1, static_cast<int>(std::ceil((x1 - x0) / 2.0)));
  const double width = (x1 - x0) / panels;
  const Rule gl = gauss_legendre(n);
  for (int p = 0; p < panels; ++p) {
    for (std::size_t i = 0; i < gl.x.size(); ++i) {
      const double x = x0 + width * (p + 0.5 * (1.0 + gl.x[i]));
      m.s.push_back(std::exp(x));
      m.w.push_back(c * std::exp(beta * x) * 0.5 * width * gl.w[i]);
    }
  }
  return m;
}

// Column-pivoted QR selects nodes; least squares refits the weights to the relative kernel.
Modes reduce(const Modes& full, double alpha, const std::vector<double>& fit_tau,
             const std::vector<double>& check_tau, double epsilon) {
  const Eigen::Index rows = static_cast<Eigen::Index>(fit_tau.size());
  const Eigen::Index cols = static_cast<Eigen::Index>(full.s.size());
  Eigen::MatrixXd a(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const double k = exact_kernel(alpha, fit_tau[i]);
    for (Eigen::Index j = 0; j < cols; ++j)
      a(i, j) = full.w[j] * std::exp(-full.s[j] * fit_tau[i]) / k;
  }
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(rows);
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  const auto& perm = qr.colsPermutation().indices();
  for (Eigen::Index r = 1; r < cols; ++r) {
    Eigen::MatrixXd sub(rows, r);
    for (Eigen::Index j = 0; j < r; ++j) sub.col(j) = a.col(perm(j));
    const Eigen::VectorXd coef = sub.colPivHouseholderQr().solve(ones);
    Modes cand;
    for (Eigen::Index j = 0; j < r; ++j) {
      cand.s.push_back(full.s[perm(j)]);
      cand.w.push_back(full.w[perm(j)] * coef(j));
    }
    const auto [err, amp] = errors(cand, alpha, check_tau);
    if (err <= epsilon && amp <= 8.0) return cand;
  }
  return full;
}

void require(bool ok, const char* name, const std::string& what) {
  if (!ok) throw std::invalid_argument(std::string(name) + ": " + what);
}

}  // namespace

SoeKernel SoeKernel::build(double alpha, double h, double horizon, double epsilon) {
  require(std::isfinite(alpha) && alpha > 0.0 && alpha <= 1.0, "alpha", "must be in (0, 1]");
  require(std::isfinite(h) && h > 0.0, "h", "must be finite and > 0");
  require(std::isfinite(horizon) && horizon >= h, "horizon", "must be finite and >= h");
  require(std::isfinite(epsilon) && epsilon >= 1e-15 && epsilon <= 1e-2, "epsilon",
          "must be in [1e-15, 1e-2]");
  SoeKernel kernel;
  kernel.alpha_ = alpha;
  kernel.h_ = h;
  kernel.horizon_ = horizon;
  kernel.epsilon_ = epsilon;
  if (alpha == 1.0) {  // k_1 = 1: one exact mode
    kernel.nodes_ = {0.0};
    kernel.weights_ = {1.0};
    kernel.unreduced_size_ = 1;
    return kernel;
  }
  const std::vector<double> fit_tau = log_grid(h, horizon, 60, 0.0);
  const std::vector<double> check_tau = log_grid(h, horizon, 240, 0.5);
  Modes full;
  for (int n = 4; n <= 64; n += 2) {
    full = quadrature_modes(alpha, h, horizon, epsilon, n);
    if (errors(full, alpha, check_tau).first <= 0.25 * epsilon) break;
  }
  kernel.unreduced_size_ = full.s.size();
  const Modes reduced = reduce(full, alpha, fit_tau, check_tau, epsilon);
  // Store modes by increasing rate (deterministic order, slow modes first).
  std::vector<std::size_t> order(reduced.s.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t i, std::size_t j) { return reduced.s[i] < reduced.s[j]; });
  for (std::size_t i : order) {
    kernel.nodes_.push_back(reduced.s[i]);
    kernel.weights_.push_back(reduced.w[i]);
  }
  return kernel;
}

double SoeKernel::operator()(double tau) const {
  double sum = 0.0;
  for (std::size_t l = 0; l < nodes_.size(); ++l) sum += weights_[l] * std::exp(-nodes_[l] * tau);
  return sum;
}

double SoeKernel::max_relative_error() const {
  if (alpha_ == 1.0) return 0.0;
  Modes m{nodes_, weights_};
  return errors(m, alpha_, log_grid(h_, horizon_, 240, 0.5)).first;
}

namespace {

// g0 = ∫_0^1 e^(-zρ) dρ, g1 = ∫_0^1 (1-ρ) e^(-zρ) dρ, g2 = ∫_0^1 ρ e^(-zρ) dρ (z >= 0).
struct Moments {
  double g0, g1, g2;
};

Moments exp_moments(double z) {
  if (z < 0.5) {  // series, Σ (-z)^k/k! times 1/(k+1), 1/((k+1)(k+2)), 1/(k+2)
    Moments m{0.0, 0.0, 0.0};
    double term = 1.0;
    for (int k = 0; k < 25; ++k) {
      m.g0 += term / (k + 1.0);
      m.g1 += term / ((k + 1.0) * (k + 2.0));
      m.g2 += term / (k + 2.0);
      term *= -z / (k + 1.0);
    }
    return m;
  }
  const double em1 = std::expm1(-z);  // e^-z - 1
  const double g0 = -em1 / z;
  const double g1 = (z + em1) / (z * z);
  return {g0, g1, g0 - g1};
}

}  // namespace

SoeQuadrature::SoeQuadrature(ProductRule rule, const SoeKernel& kernel)
    : c_now_(rule.c_now()), c_prev_(rule.c_prev()) {
  const std::size_t m = kernel.size();
  const std::size_t padded = (m + 3) / 4 * 4;  // zero modes pad to the unrolled width
  decay_.assign(padded, 0.0);
  coef_prev_.assign(padded, 0.0);
  coef_now_.assign(padded, 0.0);
  state_.assign(padded, 0.0);
  modes_ = m;
  for (std::size_t l = 0; l < m; ++l) {
    const double z = kernel.nodes()[l] * rule.h;
    const double w = kernel.weights()[l];
    const Moments g = exp_moments(z);
    decay_[l] = std::exp(-z);
    if (rule.rule == LocalRule::kProductTrapezoid) {
      coef_now_[l] = w * rule.h * decay_[l] * g.g1;
      coef_prev_[l] = w * rule.h * decay_[l] * g.g2;
    } else {
      coef_now_[l] = w * decay_[l] * g.g0;
      coef_prev_[l] = -coef_now_[l];
    }
  }
}

double SoeQuadrature::history() const {
  double acc[4] = {0.0, 0.0, 0.0, 0.0};
  for (std::size_t l = 0; l < state_.size(); l += 4) {
    for (std::size_t i = 0; i < 4; ++i) acc[i] += state_[l + i];
  }
  return (acc[0] + acc[1]) + (acc[2] + acc[3]);
}

double SoeQuadrature::evaluate(double x) const {
  return started_ ? c_now_ * x + c_prev_ * prev_ + history() : 0.0;
}

double SoeQuadrature::step(double x) {
  if (!started_) {
    started_ = true;
    prev_ = x;
    return 0.0;
  }
  double acc[4] = {0.0, 0.0, 0.0, 0.0};
  const std::size_t m = state_.size();
  double* s = state_.data();
  const double* e = decay_.data();
  const double* a = coef_prev_.data();
  const double* b = coef_now_.data();
  const double p = prev_;
  for (std::size_t l = 0; l < m; l += 4) {
    for (std::size_t i = 0; i < 4; ++i) {
      acc[i] += s[l + i];
      s[l + i] = e[l + i] * s[l + i] + a[l + i] * p + b[l + i] * x;
    }
  }
  const double y = c_now_ * x + c_prev_ * p + ((acc[0] + acc[1]) + (acc[2] + acc[3]));
  prev_ = x;
  return y;
}

void SoeQuadrature::reset() {
  std::fill(state_.begin(), state_.end(), 0.0);
  prev_ = 0.0;
  started_ = false;
}

}  // namespace fopid
