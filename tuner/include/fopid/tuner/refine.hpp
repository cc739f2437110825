// Local refinement of the tuned gains inside the problem's box, on the tuner's exact
// J = ITAE + P (fopid/tuner/problem.hpp). The methods are a registry (kRefineMethods in
// refine.cpp), chosen by RefineOptions::method (`fopid tune --refine-method`):
//
//   bobyqa (default)  NLopt's BOBYQA (Powell 2009): a derivative-free trust-region method on
//                     quadratic models interpolating J, with the box as hard bounds. Runs in the
//                     box-normalised coordinates u = (x − lo)/(hi − lo) ∈ [0, 1]ⁿ, rescaled
//                     by the first trust radius per coordinate, `initial_step` of the
//                     coordinate's size; it stops when the radius falls below
//                     `step_tolerance` or after `max_evaluations` simulations, and is restarted
//                     from its best point while a round improves J (a kink of J collapses one
//                     run's radius early). Serial.
//   compass           pagmo's compass_search: poll ±step along every coordinate (normalised
//                     as above), move to the first improvement, halve the step after a failed
//                     poll; start step `compass_step`, stop at `step_tolerance` or the budget.
//                     Serial.
//   ceres             Gauss–Newton / Levenberg–Marquardt (Ceres) on residuals whose squares sum
//                     to J (below); kept for comparison. Its 1 + 2n simulations per Jacobian
//                     run in parallel.
//
// Why the default is BOBYQA: measured in docs/tuner.md (±20 % perturbations of a found
// optimum, starts refined to within 1 % of the best J, simulations, time). J is not smooth
// (the torque saturation, the excess penalty's kink, ITAE's |e|) and Gauss–Newton's quadratic
// model of Σ r² fits it badly; a model built from values of J itself does not need a gradient.
//
// Ceres residuals (x = the decision vector, h the control period, t_k = k h):
//   r_{k,i} = sqrt(w_k t_k (sqrt(e_{k,i}² + δ²) − δ)),  w_k = h (h/2 at both ends),
//     so Σ r² is the trapezoidal ITAE of eq. (22) with |e| smoothed within δ = `smoothing`;
//   r_i = sqrt(w · excess_i) per joint (kExcess) or one r = sqrt(P) (the other penalties);
//   a diverged run makes the evaluation fail (Ceres then shortens the step).
// Box by projection: residuals at clamp(x); the Jacobian column of a coordinate outside the box
// is zero (the clamped residuals do not depend on it there), and on a bound the difference is
// one-sided into the box. Derivatives by central differences, steps h_j = relative_step ·
// max(|x_j|, 1 for gains, 0.1 for orders).
//
// Every method sees J through one objective that clamps into the box, counts simulations and
// keeps the best point evaluated (ties broken by the smaller x, lexicographically, so parallel
// evaluation order does not matter). Refine() returns that best point: it is inside the box, no
// worse than the (projected) start, and its cost is the exact J — for Ceres this is how its
// steps are accepted on the exact J rather than on the smoothed least-squares sum.
//
// Usage
//   fopid::tuner::RefineSummary s;
//   fopid::tuner::Refine({}, udp, global.best_x, &s);     // BOBYQA, 300 simulations at most
//   s.x, s.cost_start, s.cost, s.simulations, s.brief_report
#pragma once

#include <atomic>
#include <functional>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <pagmo/types.hpp>

#include "fopid/tuner/problem.hpp"

namespace fopid::tuner {

// One enumerator per row of the registry (refine.cpp, kRefineMethods), in the same order.
enum class RefineMethod { kBobyqa, kCompass, kCeres };

std::string to_string(RefineMethod method);
// "bobyqa", "compass", "ceres"; nullopt otherwise.
std::optional<RefineMethod> parse_refine_method(const std::string& name);

// Simulations a BOBYQA round of `dimension` gains needs left in the budget (its interpolation
// set, 2n + 2): the refinement's check before every round, and, plus the start, the least
// --refine-evals `fopid tune` accepts with bobyqa.
constexpr int bobyqa_round_simulations(int dimension) {
  return 2 * dimension + 2;
}

struct RefineOptions {
  RefineMethod method = RefineMethod::kBobyqa;
  // Derivative-free methods (bobyqa, compass).
  int max_evaluations = 300;  // simulations at most (the start's included)
  // BOBYQA's first trust radius per coordinate, relative to max(|x0_j|, 1 % of the box width).
  double initial_step = 0.2;
  double compass_step = 0.05;    // compass' first poll step, a fraction of the box width
  double step_tolerance = 1e-4;  // stop when the radius / step (fraction of the box) is below
  // Ceres.
  int max_iterations = 15;      // Ceres iterations (each: one Jacobian + trial steps)
  double relative_step = 1e-4;  // finite-difference step, relative (see above)
  double smoothing = 1e-6;      // δ of |e| ≈ sqrt(e² + δ²) − δ, rad
  double function_tolerance = 1e-8;
  int threads = 0;       // simulations of one Ceres Jacobian in parallel; 0 = all cores
  bool verbose = false;  // Ceres' per-iteration log to stdout
  // Checked before every simulation: once set, none is run any more (the method is given the
  // best J so far at every point and ends within microseconds), and RefineSummary::interrupted
  // says so. Null: never stopped (the CLI refines the best point of an interrupted global
  // stage to the end; the Python module stops on Ctrl-C).
  const std::atomic<bool>* stop = nullptr;
};

struct RefineSummary {
  RefineMethod method = RefineMethod::kBobyqa;
  pagmo::vector_double x_requested;     // the start as given
  pagmo::vector_double x_start, x;      // the start projected into the box, and the result
  bool start_projected = false;         // x_start != x_requested
  double cost_start = 0.0, cost = 0.0;  // J (exact fitness) at x_start and x
  double itae_start = 0.0, itae = 0.0;
  bool improved = false;  // cost < cost_start
  int simulations = 0;    // closed-loop runs made by the refinement (the start's included)
  double wall_seconds = 0.0;
  std::string brief_report;  // the method's stop reason (Ceres: BriefReport, NLopt: result code)
  bool interrupted = false;  // RefineOptions::stop was set before the method ended
};

// The exact J as the methods see it: x clamped into the box, simulations counted, the best
// point kept. Thread-safe.
class RefineObjective {
 public:
  // Maps one clamped decision vector to its J (an Evaluation of `problem`).
  using Evaluator = std::function<Evaluation(const pagmo::vector_double& x)>;

  explicit RefineObjective(const TuningProblem& problem);
  // J from `evaluator` (which must give problem.evaluate(x)'s Evaluation) for the calls that do
  // not record the run; RefineSideBySide hands a run's simulations to the shared rounds so.
  RefineObjective(const TuningProblem& problem, Evaluator evaluator);
  // J at clamp(x); `result` (if not null) receives the recorded simulation.
  Evaluation evaluate(const pagmo::vector_double& x, SimulationResult* result = nullptr);
  double operator()(const pagmo::vector_double& x) { return evaluate(x).cost; }

  // Once *stop is set, evaluate() simulates no more and gives the best point's Evaluation.
  void set_stop(const std::atomic<bool>* stop) { stop_ = stop; }
  bool stopped() const;  // evaluate() has answered without simulating

  const TuningProblem& problem() const { return problem_; }
  const pagmo::vector_double& lower() const { return lower_; }
  const pagmo::vector_double& upper() const { return upper_; }
  pagmo::vector_double clamp(pagmo::vector_double x) const;
  int simulations() const;
  pagmo::vector_double best_x() const;
  Evaluation best() const;

 private:
  const TuningProblem& problem_;
  Evaluator evaluator_;  // empty: problem_.evaluate
  const std::atomic<bool>* stop_ = nullptr;
  bool stopped_ = false;
  pagmo::vector_double lower_, upper_;
  mutable std::mutex mutex_;
  int simulations_ = 0;
  pagmo::vector_double best_x_;
  Evaluation best_;
};

// A registered method.
struct RefineMethodInfo {
  RefineMethod method = RefineMethod::kBobyqa;
  std::string_view name;         // --refine-method value, result.json "refinement.method"
  std::string_view description;  // one line for the help
  // Minimises J from x0 (inside the box) through `objective`; returns the stop reason.
  std::string (*run)(const RefineOptions& options, const pagmo::vector_double& x0,
                     RefineObjective& objective) = nullptr;
};

std::span<const RefineMethodInfo> registered_refine_methods();
const RefineMethodInfo& refine_method_info(RefineMethod method);
// "bobyqa, compass, ceres".
std::string refine_method_names(std::string_view separator = ", ");

// Throws std::invalid_argument for a null summary, a start of the wrong size or not finite.
// A start outside the box is projected into it (summary->start_projected).
void Refine(const RefineOptions& options, const TuningProblem& problem,
            const pagmo::vector_double& x0, RefineSummary* summary);

// One refinement per start, side by side: each runs on a thread of its own and on its own fresh
// copy of `problem` (no operator cache shared), and their simulations are evaluated together in
// rounds, one candidate of each run still going, on the SIMD lanes and `options.threads` (0 = all
// cores; the problem's executor if it has one), as SolveSideBySide does for global runs
// (fopid/tuner/side_by_side.hpp). BOBYQA and compass ask for one simulation at a time, so alone
// their runs fill one lane; five starts side by side cost about one batched simulation per
// round. (*summaries)[k] is what Refine(options, problem, starts[k]) gives alone, to the bit (a
// lane's results are the scalar simulation's; tests/tuner/test_refine_side_by_side.cpp), except
// wall_seconds, which is the run's own. Ceres, whose residuals need recorded runs, refines the
// starts one after another. Throws what Refine() refuses, naming the start (`starts[k]: ...`),
// before any simulation; then the first failure of a run.
void RefineSideBySide(const RefineOptions& options, const TuningProblem& problem,
                      std::span<const pagmo::vector_double> starts,
                      std::vector<RefineSummary>* summaries);

}  // namespace fopid::tuner
