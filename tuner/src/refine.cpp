// See fopid/tuner/refine.hpp.
#include "fopid/tuner/refine.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

#include <ceres/ceres.h>

#include "fopid/tuner/parallel.hpp"

namespace fopid::tuner {
namespace {

// The residual vector of refine.hpp at x; false if the run diverged or is not finite.
class Residuals {
 public:
  Residuals(const TuningProblem& problem, double smoothing)
      : problem_(problem), smoothing_(smoothing) {
    const Scenario& sc = problem.scenario();
    dof_ = sc.dof();
    samples_ = static_cast<int>(std::llround(sc.horizon / sc.control_period)) + 1;
    penalty_residuals_ = problem.options().penalty == Penalty::kExcess ? dof_ : 1;
  }
  int count() const { return samples_ * dof_ + penalty_residuals_; }

  bool operator()(const double* x, double* r, std::atomic<int>& simulations) const {
    const pagmo::vector_double v(x, x + problem_.dimension());
    SimulationResult sim;
    const Evaluation e = problem_.evaluate(v, nullptr, &sim);
    ++simulations;
    if (e.diverged || !std::isfinite(e.cost)) return false;
    const double h = problem_.scenario().control_period;
    const double delta = smoothing_;
    std::fill(r, r + count(), 0.0);
    const int rows = std::min<int>(samples_, static_cast<int>(sim.log.size()));
    for (int k = 0; k < rows; ++k) {
      const LogRow& row = sim.log[static_cast<std::size_t>(k)];
      const double w = (k == 0 || k == samples_ - 1) ? 0.5 * h : h;
      for (int i = 0; i < dof_; ++i) {
        const double ei = row.error[i];
        const double a = std::sqrt(ei * ei + delta * delta) - delta;
        r[k * dof_ + i] = std::sqrt(std::max(0.0, w * row.t * a));
      }
    }
    double* p = r + samples_ * dof_;
    if (problem_.options().penalty == Penalty::kExcess) {
      // The exact per-joint excess the simulator accumulates every step (the same as J's).
      const JointVector& ex = sim.metrics.torque_excess;
      for (int i = 0; i < dof_; ++i) {
        p[i] = std::sqrt(problem_.options().penalty_weight * std::max(0.0, ex(i)));
      }
    } else {
      p[0] = std::sqrt(std::max(0.0, e.penalty));
    }
    return true;
  }

 private:
  const TuningProblem& problem_;
  double smoothing_;
  int dof_ = 0, samples_ = 0, penalty_residuals_ = 0;
};

// Central differences of Residuals, the 1 + 2n simulations in parallel.
class SimulationCost final : public ceres::CostFunction {
 public:
  SimulationCost(const Residuals& residuals, pagmo::vector_double lower, pagmo::vector_double upper,
                 const RefineOptions& options, std::atomic<int>& simulations)
      : residuals_(residuals),
        lower_(std::move(lower)),
        upper_(std::move(upper)),
        options_(options),
        simulations_(simulations) {
    set_num_residuals(residuals.count());
    mutable_parameter_block_sizes()->push_back(static_cast<int>(lower_.size()));
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const int n = static_cast<int>(lower_.size());
    const int m = num_residuals();
    // Projection onto the box: the residuals are those of clamp(x); the Jacobian is that of the
    // residuals at clamp(x) in the coordinates strictly inside [lower, upper] (or on a bound),
    // zero in coordinates outside it (the clamp is flat there).
    std::vector<double> xc(parameters[0], parameters[0] + n);
    std::vector<char> outside(static_cast<std::size_t>(n), 0);
    for (int j = 0; j < n; ++j) {
      const std::size_t u = static_cast<std::size_t>(j);
      outside[u] = (xc[u] < lower_[u] || xc[u] > upper_[u]) ? 1 : 0;
      xc[u] = std::clamp(xc[u], lower_[u], upper_[u]);
    }
    const double* x = xc.data();
    if (jacobians == nullptr || jacobians[0] == nullptr) {
      return residuals_(x, residuals, simulations_);
    }
    // Points: 0 = x, 2j+1 = x + h_j e_j, 2j+2 = x − h_j e_j.
    std::vector<std::vector<double>> points(1 + 2 * static_cast<std::size_t>(n),
                                            std::vector<double>(x, x + n));
    std::vector<double> hp(static_cast<std::size_t>(n)), hm(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) {
      const double scale = std::max(std::abs(x[j]), j < 3 ? 1.0 : 0.1);
      const double h = options_.relative_step * scale;
      hp[static_cast<std::size_t>(j)] = std::min(h, upper_[static_cast<std::size_t>(j)] - x[j]);
      hm[static_cast<std::size_t>(j)] = std::min(h, x[j] - lower_[static_cast<std::size_t>(j)]);
      points[static_cast<std::size_t>(2 * j + 1)][static_cast<std::size_t>(j)] +=
          hp[static_cast<std::size_t>(j)];
      points[static_cast<std::size_t>(2 * j + 2)][static_cast<std::size_t>(j)] -=
          hm[static_cast<std::size_t>(j)];
    }
    std::vector<std::vector<double>> values(points.size(),
                                            std::vector<double>(static_cast<std::size_t>(m)));
    std::vector<char> ok(points.size(), 0);
    parallel_for(points.size(), options_.threads, [&](std::size_t p) {
      ok[p] = residuals_(points[p].data(), values[p].data(), simulations_) ? 1 : 0;
    });
    if (!ok[0]) return false;
    std::copy(values[0].begin(), values[0].end(), residuals);
    double* J = jacobians[0];  // row-major m × n
    for (int j = 0; j < n; ++j) {
      const std::size_t jp = static_cast<std::size_t>(2 * j + 1), jm = jp + 1;
      const double a = hp[static_cast<std::size_t>(j)], b = hm[static_cast<std::size_t>(j)];
      const std::vector<double>& plus = (ok[jp] && a > 0.0) ? values[jp] : values[0];
      const std::vector<double>& minus = (ok[jm] && b > 0.0) ? values[jm] : values[0];
      const double span = ((ok[jp] && a > 0.0) ? a : 0.0) + ((ok[jm] && b > 0.0) ? b : 0.0);
      for (int i = 0; i < m; ++i) {
        J[i * n + j] =
            span > 0.0
                ? (plus[static_cast<std::size_t>(i)] - minus[static_cast<std::size_t>(i)]) / span
                : 0.0;
      }
    }
    return true;
  }

 private:
  const Residuals& residuals_;
  pagmo::vector_double lower_, upper_;
  RefineOptions options_;
  std::atomic<int>& simulations_;
};

}  // namespace

void Refine(const RefineOptions& options, const TuningProblem& problem,
            const pagmo::vector_double& x0, RefineSummary* summary) {
  if (summary == nullptr) throw std::invalid_argument("Refine: null summary");
  if (x0.size() != problem.dimension()) throw std::invalid_argument("Refine: wrong dimension");
  *summary = {};
  const auto start = std::chrono::steady_clock::now();
  auto [lower, upper] = problem.get_bounds();
  pagmo::vector_double x = x0;
  for (std::size_t j = 0; j < x.size(); ++j) x[j] = std::clamp(x[j], lower[j], upper[j]);

  std::atomic<int> simulations{0};
  const Evaluation e0 = problem.evaluate(x0);
  ++simulations;
  summary->x_start = x0;
  summary->cost_start = e0.cost;
  summary->itae_start = e0.itae;

  const Residuals residuals(problem, options.smoothing);
  ceres::Problem ceres_problem;
  ceres_problem.AddResidualBlock(
      std::make_unique<SimulationCost>(residuals, lower, upper, options, simulations).release(),
      nullptr, x.data());  // Ceres takes ownership
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.function_tolerance;
  so.minimizer_progress_to_stdout = options.verbose;
  so.logging_type = options.verbose ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  so.num_threads = 1;  // the cost function parallelises its own simulations
  ceres::Solver::Summary cs;
  ceres::Solve(so, &ceres_problem, &cs);
  summary->brief_report = cs.BriefReport();
  for (std::size_t j = 0; j < x.size(); ++j) x[j] = std::clamp(x[j], lower[j], upper[j]);

  const Evaluation e1 = problem.evaluate(x);
  ++simulations;
  if (e1.cost < e0.cost) {
    summary->x = x;
    summary->cost = e1.cost;
    summary->itae = e1.itae;
    summary->improved = true;
  } else {
    summary->x = x0;
    summary->cost = e0.cost;
    summary->itae = e0.itae;
  }
  summary->simulations = simulations.load();
  summary->wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace fopid::tuner
