// See fopid/tuner/refine.hpp.
#include "fopid/tuner/refine.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <ceres/ceres.h>
#include <nlopt.hpp>
#include <pagmo/algorithms/compass_search.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>

#include "fopid/tuner/parallel.hpp"
#include "side_by_side_problem.hpp"

namespace fopid::tuner {

RefineObjective::RefineObjective(const TuningProblem& problem) : problem_(problem) {
  std::tie(lower_, upper_) = problem.get_bounds();
}

RefineObjective::RefineObjective(const TuningProblem& problem, Evaluator evaluator)
    : RefineObjective(problem) {
  evaluator_ = std::move(evaluator);
}

pagmo::vector_double RefineObjective::clamp(pagmo::vector_double x) const {
  for (std::size_t j = 0; j < x.size() && j < lower_.size(); ++j) {
    x[j] = std::clamp(x[j], lower_[j], upper_[j]);
  }
  return x;
}

Evaluation RefineObjective::evaluate(const pagmo::vector_double& x, SimulationResult* result) {
  if (stop_ != nullptr && stop_->load() && result == nullptr) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!best_x_.empty()) {
      stopped_ = true;
      return best_;
    }
  }
  const pagmo::vector_double xc = clamp(x);
  Evaluation e =
      evaluator_ && result == nullptr ? evaluator_(xc) : problem_.evaluate(xc, nullptr, result);
  const std::lock_guard<std::mutex> lock(mutex_);
  ++simulations_;
  // The best point: strictly lower J, or equal J at the lexicographically smaller x (so the
  // order in which parallel evaluations finish cannot change the result).
  if (best_x_.empty() || e.cost < best_.cost || (e.cost == best_.cost && xc < best_x_)) {
    best_x_ = xc;
    best_ = e;
  }
  return e;
}

bool RefineObjective::stopped() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return stopped_;
}

int RefineObjective::simulations() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return simulations_;
}

pagmo::vector_double RefineObjective::best_x() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return best_x_;
}

Evaluation RefineObjective::best() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return best_;
}

namespace {

// ---- bobyqa (NLopt) and compass (pagmo) in box-normalised coordinates ----

pagmo::vector_double from_unit(const RefineObjective& o, const std::vector<double>& u) {
  pagmo::vector_double x(u.size());
  for (std::size_t j = 0; j < u.size(); ++j) {
    x[j] = o.lower()[j] + std::clamp(u[j], 0.0, 1.0) * (o.upper()[j] - o.lower()[j]);
  }
  return x;
}

std::vector<double> to_unit(const RefineObjective& o, const pagmo::vector_double& x) {
  std::vector<double> u(x.size());
  for (std::size_t j = 0; j < x.size(); ++j) {
    u[j] = std::clamp((x[j] - o.lower()[j]) / (o.upper()[j] - o.lower()[j]), 0.0, 1.0);
  }
  return u;
}

// One BOBYQA run from x0 with at most `budget` evaluations; the NLopt result.
nlopt::result bobyqa_round(const RefineOptions& options, const pagmo::vector_double& x0,
                           RefineObjective& objective, int budget, int* evaluations) {
  const unsigned n = static_cast<unsigned>(x0.size());
  nlopt::opt opt(nlopt::LN_BOBYQA, n);
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  opt.set_maxeval(budget);
  // The first trust radius per coordinate: `initial_step` of the coordinate's own size (at least
  // 1 % of the box width), in unit coordinates. NLopt rescales BOBYQA's variables by these
  // steps, so a gain of 3 in a box of 300 is searched on its own scale (docs/tuner.md: with one
  // radius of 5 % of the box, BOBYQA made no progress from the global best of paper.yaml).
  std::vector<double> dx(n);
  for (unsigned j = 0; j < n; ++j) {
    const double width = objective.upper()[j] - objective.lower()[j];
    dx[j] = std::min(0.5, options.initial_step * std::max(std::abs(x0[j]), 0.01 * width) / width);
  }
  opt.set_initial_step(dx);
  opt.set_xtol_abs(options.step_tolerance);
  struct Data {
    RefineObjective* objective;
  } data{&objective};
  opt.set_min_objective(
      [](unsigned, const double* u, double*, void* d) {
        RefineObjective& o = *static_cast<Data*>(d)->objective;
        return o(from_unit(o, std::vector<double>(u, u + o.lower().size())));
      },
      &data);
  std::vector<double> u = to_unit(objective, x0);
  double f = 0.0;
  nlopt::result result = nlopt::FAILURE;
  try {
    result = opt.optimize(u, f);
  } catch (const nlopt::roundoff_limited&) {
    result = nlopt::ROUNDOFF_LIMITED;
  }
  *evaluations = opt.get_numevals();
  return result;
}

// BOBYQA restarted from its best point with a fresh trust radius while a round improves J by
// more than 1e-6 (relative) and the budget allows a round's interpolation set (2n + 2): on a
// kink of J the trust radius of one run collapses before the model is right (docs/tuner.md).
// A round that does not improve is tried again with the first radius doubled (at most twice,
// kEscalations): from ±20 % of the optimum of paper.yaml one radius stopped in a local minimum
// 2–15 % above it with most of the budget unused (docs/tuner.md, "Comparison").
std::string run_bobyqa(const RefineOptions& options, const pagmo::vector_double& x0,
                       RefineObjective& objective) {
  constexpr int kEscalations = 2;
  const int n = static_cast<int>(x0.size());
  std::ostringstream s;
  s << "NLopt BOBYQA:";
  pagmo::vector_double x = x0;
  double before = objective.best().cost;
  int escalation = 0;
  for (int round = 1;; ++round) {
    const int budget = options.max_evaluations - objective.simulations();
    if (budget < bobyqa_round_simulations(n)) {
      if (round == 1) {
        s << " not run: its first model needs 2n + 2 = " << bobyqa_round_simulations(n)
          << " simulations, " << budget << " left of max_evaluations " << options.max_evaluations;
      }
      break;
    }
    RefineOptions o = options;
    o.initial_step = options.initial_step * static_cast<double>(1 << escalation);
    int evaluations = 0;
    const nlopt::result r = bobyqa_round(o, x, objective, budget, &evaluations);
    const double after = objective.best().cost;
    s << (round > 1 ? ";" : "") << " round " << round << " (radius " << o.initial_step << ") "
      << nlopt_result_to_string(static_cast<nlopt_result>(r)) << " after " << evaluations
      << " evaluations, J " << after;
    if (r == nlopt::MAXEVAL_REACHED) break;
    if (after < before - 1e-6 * std::abs(before)) {
      escalation = 0;
    } else if (++escalation > kEscalations) {
      break;
    }
    before = std::min(before, after);
    x = objective.best_x();
  }
  return s.str();
}

// A pagmo problem on the unit box whose fitness is the shared objective.
struct UnitProblem {
  RefineObjective* objective = nullptr;
  pagmo::vector_double fitness(const pagmo::vector_double& u) const {
    return {(*objective)(from_unit(*objective, u))};
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    const std::size_t n = objective->lower().size();
    return {pagmo::vector_double(n, 0.0), pagmo::vector_double(n, 1.0)};
  }
};

std::string run_compass(const RefineOptions& options, const pagmo::vector_double& x0,
                        RefineObjective& objective) {
  pagmo::problem problem{UnitProblem{&objective}};
  pagmo::population pop{problem, 0u};
  pop.push_back(to_unit(objective, x0));  // evaluates the start once more (counted)
  const double stop = std::min(options.step_tolerance, 0.5 * options.compass_step);
  // pagmo checks its budget between polls, so a poll (2n evaluations at most) may overrun it:
  // the budget handed on leaves room for one.
  const int n = static_cast<int>(x0.size());
  const pagmo::compass_search cs(
      static_cast<unsigned>(std::max(1, options.max_evaluations - 2 - 2 * n)),
      std::min(1.0, options.initial_step), stop, 0.5);
  pop = cs.evolve(pop);
  std::ostringstream s;
  s << "pagmo compass_search: " << (pop.get_problem().get_fevals() - 1)
    << " evaluations after the start, best " << pop.champion_f()[0];
  return s.str();
}

// ---- ceres ----

// The residual vector of refine.hpp at x; false if the run diverged or is not finite.
class Residuals {
 public:
  Residuals(RefineObjective& objective, double smoothing)
      : objective_(objective), problem_(objective.problem()), smoothing_(smoothing) {
    const Scenario& sc = problem_.scenario();
    dof_ = sc.dof();
    samples_ = static_cast<int>(std::llround(sc.horizon / sc.control_period)) + 1;
    penalty_residuals_ = problem_.options().penalty == Penalty::kExcess ? dof_ : 1;
  }
  int count() const { return samples_ * dof_ + penalty_residuals_; }

  bool operator()(const double* x, double* r) const {
    const pagmo::vector_double v(x, x + problem_.dimension());
    SimulationResult sim;
    const Evaluation e = objective_.evaluate(v, &sim);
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
  RefineObjective& objective_;
  const TuningProblem& problem_;
  double smoothing_;
  int dof_ = 0, samples_ = 0, penalty_residuals_ = 0;
};

// Central differences of Residuals, the 1 + 2n simulations in parallel.
class SimulationCost final : public ceres::CostFunction {
 public:
  SimulationCost(const Residuals& residuals, pagmo::vector_double lower, pagmo::vector_double upper,
                 const RefineOptions& options)
      : residuals_(residuals),
        lower_(std::move(lower)),
        upper_(std::move(upper)),
        options_(options) {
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
      return residuals_(x, residuals);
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
      ok[p] = residuals_(points[p].data(), values[p].data()) ? 1 : 0;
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
      // Outside the box the clamped residuals do not depend on x_j: a zero column (the
      // one-sided slope at the clamped point would describe a coordinate that has no effect).
      const bool flat = outside[static_cast<std::size_t>(j)] != 0 || span <= 0.0;
      for (int i = 0; i < m; ++i) {
        J[i * n + j] =
            flat ? 0.0
                 : (plus[static_cast<std::size_t>(i)] - minus[static_cast<std::size_t>(i)]) / span;
      }
    }
    return true;
  }

 private:
  const Residuals& residuals_;
  pagmo::vector_double lower_, upper_;
  RefineOptions options_;
};

std::string run_ceres(const RefineOptions& options, const pagmo::vector_double& x0,
                      RefineObjective& objective) {
  pagmo::vector_double x = x0;
  const Residuals residuals(objective, options.smoothing);
  ceres::Problem ceres_problem;
  ceres_problem.AddResidualBlock(
      std::make_unique<SimulationCost>(residuals, objective.lower(), objective.upper(), options)
          .release(),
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
  objective(x);  // Ceres' solution, projected, on the exact J
  return cs.BriefReport();
}

// The registry (see refine.hpp).
constexpr RefineMethodInfo kRefineMethods[] = {
    {RefineMethod::kBobyqa, "bobyqa", "NLopt BOBYQA on the exact J, box bounds (default)",
     run_bobyqa},
    {RefineMethod::kCompass, "compass", "pagmo compass_search on the exact J, box bounds",
     run_compass},
    {RefineMethod::kCeres, "ceres", "Ceres Gauss-Newton on sqrt(w t |e|) residuals, projected",
     run_ceres},
};

constexpr bool rows_in_enum_order() {
  for (std::size_t i = 0; i < std::size(kRefineMethods); ++i) {
    if (static_cast<std::size_t>(kRefineMethods[i].method) != i) return false;
    if (kRefineMethods[i].run == nullptr) return false;
  }
  return true;
}
static_assert(rows_in_enum_order(), "kRefineMethods: one row per RefineMethod, in order");

}  // namespace

std::span<const RefineMethodInfo> registered_refine_methods() {
  return kRefineMethods;
}

const RefineMethodInfo& refine_method_info(RefineMethod method) {
  const auto i = static_cast<std::size_t>(method);
  if (i >= std::size(kRefineMethods)) throw std::invalid_argument("refine method: invalid");
  return kRefineMethods[i];
}

std::string refine_method_names(std::string_view separator) {
  std::string list;
  for (const RefineMethodInfo& m : kRefineMethods) {
    if (!list.empty()) list += separator;
    list += m.name;
  }
  return list;
}

std::string to_string(RefineMethod method) {
  const auto i = static_cast<std::size_t>(method);
  return i < std::size(kRefineMethods) ? std::string(kRefineMethods[i].name) : "?";
}

std::optional<RefineMethod> parse_refine_method(const std::string& name) {
  for (const RefineMethodInfo& m : kRefineMethods) {
    if (m.name == name) return m.method;
  }
  return std::nullopt;
}

namespace {

// What Refine() refuses, before any simulation.
void check_refine(const RefineOptions& options, const TuningProblem& problem,
                  const pagmo::vector_double& x0, const std::string& start_name) {
  if (x0.size() != problem.dimension()) {
    throw std::invalid_argument(start_name + ": wrong dimension (" + std::to_string(x0.size()) +
                                " values, the problem has " + std::to_string(problem.dimension()) +
                                ")");
  }
  for (double v : x0) {
    if (!std::isfinite(v)) throw std::invalid_argument(start_name + ": not finite");
  }
  if (options.method == RefineMethod::kCeres && problem.robust()) {
    // Its residuals are one simulation's errors; J of a robust objective is an aggregate.
    throw std::invalid_argument("--refine-method ceres: not available with a robust objective (" +
                                std::to_string(problem.variants()) +
                                " plants); use bobyqa or compass");
  }
}

// The refinement from x0 through `objective` (checked by check_refine).
void refine_on(const RefineOptions& options, const pagmo::vector_double& x0,
               RefineObjective& objective, RefineSummary* summary) {
  const RefineMethodInfo& info = refine_method_info(options.method);
  *summary = {};
  const auto start = std::chrono::steady_clock::now();
  summary->method = options.method;
  summary->x_requested = x0;
  summary->x_start = objective.clamp(x0);
  summary->start_projected = summary->x_start != x0;
  objective.set_stop(options.stop);
  const Evaluation e0 = objective.evaluate(summary->x_start);
  summary->cost_start = e0.cost;
  summary->itae_start = e0.itae;
  summary->brief_report = info.run(options, summary->x_start, objective);
  const Evaluation best = objective.best();
  summary->x = objective.best_x();
  summary->cost = best.cost;
  summary->itae = best.itae;
  summary->improved = best.cost < e0.cost;
  summary->simulations = objective.simulations();
  summary->interrupted = objective.stopped();
  summary->wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

void Refine(const RefineOptions& options, const TuningProblem& problem,
            const pagmo::vector_double& x0, RefineSummary* summary) {
  if (summary == nullptr) throw std::invalid_argument("Refine: null summary");
  check_refine(options, problem, x0, "Refine: the start");
  RefineObjective objective(problem);
  refine_on(options, x0, objective, summary);
}

void RefineSideBySide(const RefineOptions& options, const TuningProblem& problem,
                      std::span<const pagmo::vector_double> starts,
                      std::vector<RefineSummary>* summaries) {
  if (summaries == nullptr) throw std::invalid_argument("RefineSideBySide: null summaries");
  for (std::size_t k = 0; k < starts.size(); ++k) {
    check_refine(options, problem, starts[k], "starts[" + std::to_string(k) + "]");
  }
  summaries->assign(starts.size(), RefineSummary{});
  if (options.method == RefineMethod::kCeres || starts.size() < 2) {
    for (std::size_t k = 0; k < starts.size(); ++k) {
      Refine(options, problem, starts[k], &(*summaries)[k]);
    }
    return;
  }
  const ThreadExecutor threads(options.threads);
  const Executor& executor = problem.options().executor ? problem.executor() : threads;
  detail::Rendezvous rendezvous(problem, starts.size(), executor);
  detail::run_side_by_side(rendezvous, starts.size(), [&](std::size_t k) {
    RefineObjective objective(problem, [&rendezvous, k](const pagmo::vector_double& x) {
      return std::move(rendezvous.request(k, {x}).front());
    });
    refine_on(options, starts[k], objective, &(*summaries)[k]);
  });
}

}  // namespace fopid::tuner
