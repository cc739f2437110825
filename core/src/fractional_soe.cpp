// Sum-of-exponentials kernel construction and the SOE product quadrature (fractional_soe.hpp).
#include "fopid/fractional_soe.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include "fopid/batch_simulator.hpp"
#include "soe_columns.hpp"

namespace fopid {

namespace detail {

void soe_columns(double s, double w, const double* tau, const double* inv_k, std::size_t rows,
                 double* out) {
  // The widest lanes the processor runs, found once (every choice gives the same bits).
  static const SimdArch arch = supported_simd_archs().back();
  switch (arch) {
    case SimdArch::kSse2:
      return soe_columns_sse2(s, w, tau, inv_k, rows, out);
    case SimdArch::kAvx2:
      return soe_columns_avx2(s, w, tau, inv_k, rows, out);
    case SimdArch::kAvx512:
      return soe_columns_avx512(s, w, tau, inv_k, rows, out);
  }
}

}  // namespace detail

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

// z >= 1 with Γ(β, z)/Γ(β) <= tol, from the bound z^(β-1) e^-z / Γ(β) (fixed point). The
// iterate is kept >= 1: for small β and a loose tol the bound holds at every z >= 1, and an
// unclamped iterate would go negative (its logarithm NaN).
// log Γ(β) as log(tgamma(β)), not std::lgamma: glibc's lgamma writes the global `signgam`, a
// data race when kernels are built on several threads (the tuner does); β ∈ (0, 1) here, where
// Γ(β) is finite and positive.
double tail_cutoff(double beta, double tol) {
  const double log_gamma = std::log(std::tgamma(beta));
  double z = std::max(-std::log(tol), 1.0);
  for (int i = 0; i < 50; ++i) {
    z = std::max(-std::log(tol) + (beta - 1.0) * std::log(z) - log_gamma, 1.0);
  }
  return z;
}

std::vector<double> log_grid(double lo, double hi, int per_decade, double offset) {
  const int n = std::max(2, static_cast<int>(std::ceil(std::log10(hi / lo) * per_decade)));
  std::vector<double> tau;
  tau.reserve(static_cast<std::size_t>(n) + 1);
  for (int i = 0; i <= n; ++i) {
    const double f = std::min(1.0, (i + offset) / n);
    tau.push_back(lo * std::pow(hi / lo, f));
  }
  return tau;
}

// The dense check grid of (S1): τ = h, then 240 points per decade on [h, T] offset by half a
// spacing, the last one τ = T.
Eigen::ArrayXd check_grid(double h, double horizon) {
  const std::vector<double> tau = log_grid(h, horizon, 240, 0.5);
  Eigen::ArrayXd grid(static_cast<Eigen::Index>(tau.size()) + 1);
  grid(0) = h;
  grid.tail(static_cast<Eigen::Index>(tau.size())) =
      Eigen::Map<const Eigen::ArrayXd>(tau.data(), static_cast<Eigen::Index>(tau.size()));
  return grid;
}

// 1 / k_α(τ) = Γ(α) τ^(1-α) on a grid.
Eigen::ArrayXd inverse_kernel(double alpha, const Eigen::ArrayXd& tau) {
  return std::tgamma(alpha) * tau.pow(1.0 - alpha);
}

struct Modes {
  std::vector<double> s, w;
};

// max_τ |k - SOE| / k over a grid (inv_k = 1/k on it), with std::exp; NaN if any term is.
double max_error(const Modes& m, const Eigen::ArrayXd& tau, const Eigen::ArrayXd& inv_k) {
  double err = 0.0;
  for (Eigen::Index i = 0; i < tau.size(); ++i) {
    double sum = 0.0;
    for (std::size_t l = 0; l < m.s.size(); ++l) sum += m.w[l] * std::exp(-m.s[l] * tau(i));
    const double e = std::abs(sum * inv_k(i) - 1.0);
    if (std::isnan(e) || e > err) err = e;  // a NaN stays (std::max would drop it)
  }
  return err;
}

// sin(πβ)/π of (S2), β = 1 − α, as sin(πα)/π from the smaller of α and β: near 0 the product
// with π is exact to the last bits, where sin(π(1 − α)) of a rounded 1 − α loses every digit
// (at α = 2^-53 it is 1.6 times the true factor, and so is the kernel).
double kernel_factor(double alpha) {
  return std::sin(std::numbers::pi * std::min(alpha, 1.0 - alpha)) / std::numbers::pi;
}

// Quadrature of (S2) with n nodes per Gauss–Jacobi block and per ln-s panel.
Modes quadrature_modes(double alpha, double h, double horizon, double epsilon, int n) {
  const double beta = 1.0 - alpha;
  const double c = kernel_factor(alpha);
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

// Relative-error matrix on a grid, E(i, l) = w_l e^(-s_l τ_i) / k_α(τ_i) > 0: the SOE with
// weights c_l w_l has relative error |(E c)_i − 1| and amplitude (E |c|)_i at τ_i. The
// exponentials are soe_columns.hpp's exp on the widest SIMD lanes (the same bits on every
// instruction set, within 2 ulp of std::exp: far below the rounding of the sums themselves,
// ~r · 8 · 1e-16 for r modes of amplitude <= 8).
Eigen::MatrixXd relative_matrix(const Modes& m, const Eigen::ArrayXd& tau,
                                const Eigen::ArrayXd& inv_k) {
  Eigen::MatrixXd e(tau.size(), static_cast<Eigen::Index>(m.s.size()));
  for (std::size_t l = 0; l < m.s.size(); ++l) {
    detail::soe_columns(m.s[l], m.w[l], tau.data(), inv_k.data(),
                        static_cast<std::size_t>(tau.size()),
                        e.col(static_cast<Eigen::Index>(l)).data());
  }
  return e;
}

// max_i |(E c)_i − 1| of the full quadrature (all c_l = 1).
double quadrature_error(const Eigen::MatrixXd& e) {
  return (e.rowwise().sum().array() - 1.0).abs().maxCoeff<Eigen::PropagateNaN>();
}

// The refit of the first r pivoted columns: max_i |Σ_j c_j E(i, p_j) − 1| and
// max_i Σ_j |c_j| E(i, p_j) over the rows of e.
std::pair<double, double> refit_errors(const Eigen::MatrixXd& e, const Eigen::VectorXi& perm,
                                       const Eigen::VectorXd& c) {
  Eigen::VectorXd sum = Eigen::VectorXd::Constant(e.rows(), -1.0);
  Eigen::VectorXd abs_sum = Eigen::VectorXd::Zero(e.rows());
  for (Eigen::Index j = 0; j < c.size(); ++j) {
    sum.noalias() += c(j) * e.col(perm(j));
    abs_sum.noalias() += std::abs(c(j)) * e.col(perm(j));
  }
  return {sum.cwiseAbs().maxCoeff<Eigen::PropagateNaN>(), abs_sum.maxCoeff<Eigen::PropagateNaN>()};
}

// Reduction. One column-pivoted QR of the relative-error matrix on the fit rows (every 4th
// check row from τ = h, 60 per decade, and τ = T), A P = Q R, orders the nodes; the least-squares
// refit on the first r pivoted columns is then R[:r,:r]⁻¹ (Qᵀ1)[:r], with residual norm
// ‖(Qᵀ1)[r:]‖. The smallest r whose refit meets ε on the whole check grid with amplitude <= 8 is
// kept. The fit rows are check rows, so an r that already fails on them (RMS residual > 2ε, or the
// max over the fit rows above ε or 8) is passed over without the full check.
Modes reduce(const Modes& full, const Eigen::MatrixXd& check, double epsilon) {
  const Eigen::Index cols = check.cols();
  std::vector<Eigen::Index> fit_rows;
  for (Eigen::Index i = 0; i < check.rows(); i += 4) fit_rows.push_back(i);
  if (fit_rows.back() != check.rows() - 1) fit_rows.push_back(check.rows() - 1);
  const Eigen::Index rows = static_cast<Eigen::Index>(fit_rows.size());
  const Eigen::Index rank_max = std::min(rows, cols);
  Eigen::MatrixXd a(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    a.row(i) = check.row(fit_rows[static_cast<std::size_t>(i)]);
  }
  const Eigen::MatrixXd fit = a;
  const Eigen::ColPivHouseholderQR<Eigen::Ref<Eigen::MatrixXd>> qr(a);  // in place
  const Eigen::VectorXi perm = qr.colsPermutation().indices().cast<int>();
  Eigen::VectorXd qtb = Eigen::VectorXd::Ones(rows);
  qtb.applyOnTheLeft(qr.householderQ().adjoint());
  // tail(r) = ‖(Qᵀ1)[r:]‖², the least-squares residual with r columns.
  Eigen::VectorXd tail(rank_max + 1);
  tail(rank_max) = qtb.tail(rows - rank_max).squaredNorm();
  for (Eigen::Index r = rank_max - 1; r >= 0; --r) tail(r) = tail(r + 1) + qtb(r) * qtb(r);
  const double rms_bound = 2.0 * epsilon * std::sqrt(static_cast<double>(rows));
  for (Eigen::Index r = 1; r < cols && r <= rank_max; ++r) {
    if (std::sqrt(tail(r)) > rms_bound) continue;
    Eigen::VectorXd coef = qtb.head(r);
    qr.matrixQR().topLeftCorner(r, r).triangularView<Eigen::Upper>().solveInPlace(coef);
    if (!coef.allFinite()) continue;
    const auto [fit_err, fit_amp] = refit_errors(fit, perm, coef);
    if (!(fit_err <= epsilon && fit_amp <= 8.0)) continue;
    const auto [err, amp] = refit_errors(check, perm, coef);
    if (!(err <= epsilon && amp <= 8.0)) continue;
    Modes cand;
    for (Eigen::Index j = 0; j < r; ++j) {
      cand.s.push_back(full.s[static_cast<std::size_t>(perm(j))]);
      cand.w.push_back(full.w[static_cast<std::size_t>(perm(j))] * coef(j));
    }
    return cand;
  }
  return full;
}

// u with u − e^(−u) = x (the map is increasing): Newton from u = x (x >= −1) or from
// u = −ln(−x) (x < −1, where −e^(−u) dominates); a few steps reach the last bit.
double exp_exp_inverse(double x) {
  double u = x >= -1.0 ? x : -std::log(-x);
  for (int i = 0; i < 60; ++i) {
    const double e = std::exp(-u);
    const double step = (u - e - x) / (1.0 + e);
    u -= step;
    if (!(std::abs(step) > 1e-15 * std::max(1.0, std::abs(u)))) break;
  }
  return u;
}

// (S2) with s = exp(u − e^(−u)) (McLean 2018, "Exponential sum approximations for t^(−β)"):
//   k_α(τ) = sin(πβ)/π ∫_(−∞)^∞ (1 + e^(−u)) e^(β(u − e^(−u))) e^(−τ e^(u − e^(−u))) du,
// whose integrand decays doubly exponentially at both ends for τ > 0, so the trapezoidal rule
// u_j = u_min + j hu (j = 0 ... ⌈(u_max − u_min)/hu⌉) converges geometrically in 1/hu with no
// special treatment of the singularity at s = 0. Nodes and weights are closed forms: no
// quadrature rule, factorisation or refit to build, and every weight is > 0 (no cancellation).
Modes trapezoid_modes(double alpha, double hu, double u_min, double u_max) {
  const double beta = 1.0 - alpha;
  const double c = kernel_factor(alpha);
  const int steps = std::max(1, static_cast<int>(std::ceil((u_max - u_min) / hu)));
  Modes m;
  for (int j = 0; j <= steps; ++j) {
    const double u = u_min + hu * j;
    const double e = std::exp(-u);
    const double x = u - e;  // ln s; s underflows to an exact constant mode far to the left
    m.s.push_back(std::exp(x));
    m.w.push_back(c * hu * (1.0 + e) * std::exp(beta * x));
  }
  return m;
}

// max_i |Σ_l E(i, l) − 1| on a grid, the sum taken mode by mode (the same bits on every
// instruction set, as relative_matrix), without storing E; NaN if any term is.
double kernel_error(const Modes& m, const Eigen::ArrayXd& tau, const Eigen::ArrayXd& inv_k) {
  Eigen::ArrayXd sum = Eigen::ArrayXd::Zero(tau.size()), column(tau.size());
  for (std::size_t l = 0; l < m.s.size(); ++l) {
    detail::soe_columns(m.s[l], m.w[l], tau.data(), inv_k.data(),
                        static_cast<std::size_t>(tau.size()), column.data());
    sum += column;
  }
  return (sum - 1.0).abs().maxCoeff<Eigen::PropagateNaN>();
}

// The trapezoidal kernel of the largest step hu that meets ε on the check grid, or nothing
// (then the Gauss–Jacobi/Legendre quadrature and its reduction are used). The two truncations
// are bounded a priori, each by ε/8:
//   right, s > s_max = z/h with Γ(β, z)/Γ(β) <= ε/8 (as the quadrature's cutoff): the tail at
//     τ >= h;
//   left, ln s < x_min: ∫_(−∞)^(x_min) e^(βx) dx = e^(β x_min)/β against Γ(β) T^(−β), the
//     kernel's smallest value, so x_min = (ln(ε/8 · β Γ(β)) − β ln T)/β.
// The discretisation error measured on this grid behaves as about 10^4 e^(−9.3/hu) for
// h = 1 ms, T = 10 s, all orders; the first hu is that estimate for ε/2, moved along a ladder
// of 5 % steps (below).
std::optional<Modes> trapezoid_kernel(double alpha, double h, double horizon, double epsilon,
                                      const Eigen::ArrayXd& check_tau, const Eigen::ArrayXd& inv_k,
                                      const Eigen::ArrayXd& coarse_tau,
                                      const Eigen::ArrayXd& coarse_inv_k) {
  const double beta = 1.0 - alpha;
  const double tail = epsilon / 8.0;
  const double s_max = std::max(tail_cutoff(beta, tail) / h, 2.0 / horizon);
  const double x_min =
      (std::log(tail * beta * std::tgamma(beta)) - beta * std::log(horizon)) / beta;
  const double u_max = exp_exp_inverse(std::log(s_max));
  const double u_min = std::min(exp_exp_inverse(x_min), u_max - 1.0);
  if (!std::isfinite(u_min) || !std::isfinite(u_max)) return std::nullopt;
  // The step: the largest of the ladder hu_0 · 1.05^k whose kernel meets ε on every 16th check
  // point (a few microseconds each), then on the whole grid, stepping down where it does not.
  constexpr int kAttempts = 24;  // 1.05^24 ≈ 3.2 either way from the estimate
  const auto coarse_ok = [&](const Modes& m) {
    return kernel_error(m, coarse_tau, coarse_inv_k) <= epsilon;
  };
  double hu = 9.3 / (std::log(2.0 / epsilon) + 9.0);
  Modes m = trapezoid_modes(alpha, hu, u_min, u_max);
  if (coarse_ok(m)) {
    // The estimate is conservative for some orders (α near 1): larger steps while they pass.
    for (int attempt = 0; attempt < kAttempts; ++attempt) {
      Modes wider = trapezoid_modes(alpha, hu * 1.05, u_min, u_max);
      if (wider.s.size() < m.s.size() && !coarse_ok(wider)) break;
      hu *= 1.05;
      m = std::move(wider);
    }
  } else {
    for (int attempt = 0; attempt < kAttempts && !coarse_ok(m); ++attempt) {
      hu /= 1.05;
      m = trapezoid_modes(alpha, hu, u_min, u_max);
    }
  }
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    if (m.s.size() > 400) return std::nullopt;  // the quadrature's own range then
    if (coarse_ok(m) && kernel_error(m, check_tau, inv_k) <= epsilon) return m;
    hu /= 1.05;
    m = trapezoid_modes(alpha, hu, u_min, u_max);
  }
  return std::nullopt;
}

// The Gauss quadrature of the smallest node count (4, 6, ... per block) that meets ε/4 on the
// check grid (every 16th point first), and its reduction; *quadrature_size: its node count.
Modes reduced_quadrature_kernel(double alpha, double h, double horizon, double epsilon,
                                const Eigen::ArrayXd& check_tau, const Eigen::ArrayXd& inv_k,
                                const Eigen::ArrayXd& coarse_tau,
                                const Eigen::ArrayXd& coarse_inv_k, std::size_t* quadrature_size) {
  constexpr int kMaxNodes = 64;
  Modes full;
  Eigen::MatrixXd check;
  for (int n = 4; n <= kMaxNodes; n += 2) {
    full = quadrature_modes(alpha, h, horizon, epsilon, n);
    if (n < kMaxNodes && !(kernel_error(full, coarse_tau, coarse_inv_k) <= 0.25 * epsilon)) {
      continue;
    }
    check = relative_matrix(full, check_tau, inv_k);
    if (quadrature_error(check) <= 0.25 * epsilon) break;
  }
  *quadrature_size = full.s.size();
  return reduce(full, check, epsilon);
}

void require(bool ok, const char* name, const std::string& what) {
  if (!ok) throw std::invalid_argument(std::string(name) + ": " + what);
}

}  // namespace

SoeKernel SoeKernel::build(double alpha, double h, double horizon, double epsilon) {
  require(std::isfinite(alpha) && alpha > 0.0 && alpha <= 1.0, "alpha", "must be in (0, 1]");
  require(std::isfinite(h) && h > 0.0, "h", "must be finite and > 0");
  require(std::isfinite(horizon) && horizon >= h, "horizon", "must be finite and >= h");
  require(horizon / h <= 1e8, "horizon", "must be at most 1e8 steps h");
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
  // The check grid of (S1), and every 16th point of it: a candidate kernel is tried there
  // first (failing there fails the grid).
  const Eigen::ArrayXd check_tau = check_grid(h, horizon);
  const Eigen::ArrayXd inv_k = inverse_kernel(alpha, check_tau);
  const Eigen::Index coarse_rows = (check_tau.size() + 15) / 16;
  const Eigen::ArrayXd coarse_tau =
      Eigen::Map<const Eigen::ArrayXd, 0, Eigen::InnerStride<16>>(check_tau.data(), coarse_rows);
  const Eigen::ArrayXd coarse_inv_k =
      Eigen::Map<const Eigen::ArrayXd, 0, Eigen::InnerStride<16>>(inv_k.data(), coarse_rows);
  // The trapezoidal kernel; where it cannot be certified, or where it needs many modes (α
  // within about 1e-5 of 1, where k_α is nearly constant and a reduction keeps a few; or a
  // tolerance near 1e-14), the Gauss quadrature and its reduction too, and the certified kernel
  // of fewer modes is kept (a NaN fails the check).
  constexpr std::size_t kFewModes = 64;
  std::optional<Modes> trapezoid =
      trapezoid_kernel(alpha, h, horizon, epsilon, check_tau, inv_k, coarse_tau, coarse_inv_k);
  Modes reduced;
  if (!trapezoid || trapezoid->s.size() > kFewModes) {
    std::size_t quadrature_size = 0;
    reduced = reduced_quadrature_kernel(alpha, h, horizon, epsilon, check_tau, inv_k, coarse_tau,
                                        coarse_inv_k, &quadrature_size);
    kernel.unreduced_size_ = quadrature_size;
    if (trapezoid && kernel_error(reduced, check_tau, inv_k) <= epsilon &&
        reduced.s.size() < trapezoid->s.size()) {
      trapezoid.reset();
    }
  }
  if (trapezoid) {
    reduced = std::move(*trapezoid);
    kernel.unreduced_size_ = reduced.s.size();  // nothing to reduce
  }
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
  const Modes m{nodes_, weights_};
  const Eigen::ArrayXd tau = check_grid(h_, horizon_);
  return max_error(m, tau, inverse_kernel(alpha_, tau));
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
  coef_now_.assign(padded, 0.0);
  coef_carry_.assign(padded, 0.0);
  state_.assign(padded, 0.0);
  modes_ = m;
  for (std::size_t l = 0; l < m; ++l) {
    const double z = kernel.nodes()[l] * rule.h;
    const double w = kernel.weights()[l];
    const Moments g = exp_moments(z);
    const double e = std::exp(-z);
    decay_[l] = e;
    if (rule.rule == LocalRule::kProductTrapezoid) {
      // B = w h e g1, A = w h e g2: D = e B + A = w h e (e g1 + g2).
      coef_now_[l] = w * rule.h * e * g.g1;
      coef_carry_[l] = w * rule.h * e * (e * g.g1 + g.g2);
    } else {
      // B = w e g0, A = −B: D = (e − 1) B.
      coef_now_[l] = w * e * g.g0;
      coef_carry_[l] = std::expm1(-z) * coef_now_[l];
    }
    sum_now_ += coef_now_[l];
  }
}

double SoeQuadrature::history() const {
  double acc[4] = {0.0, 0.0, 0.0, 0.0};
  for (std::size_t l = 0; l < state_.size(); l += 4) {
    for (std::size_t i = 0; i < 4; ++i) acc[i] += state_[l + i];
  }
  return sum_now_ * prev_ + ((acc[0] + acc[1]) + (acc[2] + acc[3]));
}

double SoeQuadrature::evaluate(double x) const {
  return started_ ? c_now_ * x + c_prev_ * prev_ + history() : 0.0;
}

double SoeQuadrature::step(double x) {
  const std::size_t m = state_.size();
  double* s = state_.data();
  if (!started_) {  // V = 0 at t_0: Z = −B x_0
    started_ = true;
    prev_ = x;
    for (std::size_t l = 0; l < m; ++l) s[l] = -coef_now_[l] * x;
    return 0.0;
  }
  double acc[4] = {0.0, 0.0, 0.0, 0.0};
  const double* e = decay_.data();
  const double* d = coef_carry_.data();
  const double p = prev_;
  for (std::size_t l = 0; l < m; l += 4) {
    for (std::size_t i = 0; i < 4; ++i) {
      acc[i] += s[l + i];
      s[l + i] = e[l + i] * s[l + i] + d[l + i] * p;
    }
  }
  const double y =
      c_now_ * x + c_prev_ * p + (sum_now_ * p + ((acc[0] + acc[1]) + (acc[2] + acc[3])));
  prev_ = x;
  return y;
}

void SoeQuadrature::reset() {
  std::fill(state_.begin(), state_.end(), 0.0);
  prev_ = 0.0;
  started_ = false;
}

namespace {

// One step of the batched recursion for C channels (C even, known at compile time so that the
// per-channel sums stay in registers): acc[c] = Σ_l Z[l][c], then Z[l][c] <- e_l Z[l][c] +
// D_l p[c].
template <int C>
void soe_batch_step(std::size_t modes, const double* e, const double* d, const double* p, double* z,
                    double* acc) {
  double sum[C] = {};
  double prev[C];
  for (int c = 0; c < C; ++c) prev[c] = p[c];
  for (std::size_t l = 0; l < modes; ++l, z += C) {
    const double el = e[l], dl = d[l];
    for (int c = 0; c < C; ++c) {
      sum[c] += z[c];
      z[c] = el * z[c] + dl * prev[c];
    }
  }
  for (int c = 0; c < C; ++c) acc[c] = sum[c];
}

template <int... C>
void soe_batch_dispatch(int stride, std::size_t modes, const double* e, const double* d,
                        const double* p, double* z, double* acc, std::integer_sequence<int, C...>) {
  ((stride == 2 * (C + 1) ? soe_batch_step<2 * (C + 1)>(modes, e, d, p, z, acc) : void()), ...);
}

}  // namespace

SoeQuadratureBatch::SoeQuadratureBatch(const SoeQuadrature& prototype, int channels)
    : channels_(channels),
      stride_((channels + 1) / 2 * 2),
      c_now_(prototype.c_now_),
      c_prev_(prototype.c_prev_),
      sum_now_(prototype.sum_now_),
      modes_(prototype.modes_),
      decay_(prototype.decay_.begin(), prototype.decay_.begin() + prototype.modes_),
      coef_now_(prototype.coef_now_.begin(), prototype.coef_now_.begin() + prototype.modes_),
      coef_carry_(prototype.coef_carry_.begin(), prototype.coef_carry_.begin() + prototype.modes_) {
  if (channels < 1 || channels > kMaxChannels) {
    throw std::invalid_argument("channels: must be in [1, " + std::to_string(kMaxChannels) +
                                "], got " + std::to_string(channels));
  }
  state_.assign(modes_ * static_cast<std::size_t>(stride_), 0.0);
  prev_.assign(static_cast<std::size_t>(stride_), 0.0);
}

void SoeQuadratureBatch::step(const double* x, double* y) {
  const std::size_t stride = static_cast<std::size_t>(stride_);
  if (!started_) {  // V = 0 at t_0: Z = −B x_0
    started_ = true;
    for (int c = 0; c < channels_; ++c) {
      prev_[static_cast<std::size_t>(c)] = x[c];
      y[c] = 0.0;
    }
    for (std::size_t l = 0; l < modes_; ++l) {
      for (int c = 0; c < channels_; ++c) {
        state_[l * stride + static_cast<std::size_t>(c)] = -coef_now_[l] * x[c];
      }
    }
    return;
  }
  double acc[kMaxChannels];
  soe_batch_dispatch(stride_, modes_, decay_.data(), coef_carry_.data(), prev_.data(),
                     state_.data(), acc, std::make_integer_sequence<int, kMaxChannels / 2>{});
  for (int c = 0; c < channels_; ++c) {
    const double p = prev_[static_cast<std::size_t>(c)];
    y[c] = c_now_ * x[c] + c_prev_ * p + (sum_now_ * p + acc[c]);
    prev_[static_cast<std::size_t>(c)] = x[c];
  }
}

void SoeQuadratureBatch::reset() {
  std::fill(state_.begin(), state_.end(), 0.0);
  std::fill(prev_.begin(), prev_.end(), 0.0);
  started_ = false;
}

}  // namespace fopid
