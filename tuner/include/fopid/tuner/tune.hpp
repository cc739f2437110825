// `fopid tune`: the whole tuning pipeline of Rezali et al. (2023), section 3.3 — a global
// search (GWO of Table 1 by default, or a pagmo baseline) over (kp, ki, kd, λ, μ), then a local
// refinement (BOBYQA by default, refine.hpp) — and the files it writes.
//
//   fopid tune SCENARIO.yaml [--algorithm gwo|sga|pso|de|cmaes] [--pop N] [--iters N]
//              [--seed S] [--threads N] [--no-refine] [--iopid] [--penalty excess|time|death|none]
//              [--penalty-weight W] [--bounds kp=LO:HI,...] [--start kp,ki,kd,lambda,mu]
//              [--restarts N] [--refine-restarts all|best] [--refine-method bobyqa|compass|ceres]
//              [--refine-evals N] [--out DIR]
//   writes DIR/result.json and DIR/history.csv (atomically); progress on stdout when it is a
//   terminal. Ctrl-C stops at the next iteration boundary; the best found so far is refined
//   (unless --no-refine) and written. Exit codes as fopid/cli.hpp (0, 1, 2; 130 never).
//   add_tune_command registers it on the `fopid` app (paper/tools/fopid_main.cpp).
//   Under mpirun (`mpirun -np N fopid tune ...`, detected from the environment; MPI is not
//   initialised otherwise) every evaluation runs over the ranks, --threads per rank
//   (MpiExecutor, mpi.hpp): the ranks check they were given the same command line, scenario and
//   dynamics (else exit 2 on every rank), take rank 0's batch width, stop together on Ctrl-C;
//   only rank 0 prints and writes; result.json is the same as without mpirun apart from timings
//   and `parallel` {executor, ranks, threads}. docs/scaling.md.
//
// The search box: ProblemOptions' bounds, replaced per gain by the scenario's tuning.bounds,
// then by TuneOptions::bounds (`--bounds`). Global stage: skipped when generations == 0;
// otherwise run from `restarts` seeds (seed, seed + 1, ...), one after another, each with the
// whole thread pool for its batches (so the result does not depend on the thread count).
// Refinement start: TuneOptions::start if given (projected into the box, with a note), else the
// best global point, else (no global stage) the centre of the box. With restarts and
// RestartRefine::kAll every restart's best is refined, the refinements side by side
// (RefineSideBySide, refine.hpp: each as alone), and the best refined point wins.
//
// Usage (library)
//   fopid::tuner::TuneOptions o;           // defaults: GWO, 30 × 100, seed 1, refine
//   fopid::tuner::TuneSummary s;
//   fopid::tuner::Tune(o, scenario, &s);    // scenario: shared_ptr<const fopid::Scenario>
//   rdyn::write_file_atomically(dir / "result.json", fopid::tuner::result_json(o, s));
//
// The only global state is the SIGINT flag of `fopid tune` (a std::atomic<bool> set by the
// signal handler, which is installed for the duration of the run and then restored).
#pragma once

#include <array>
#include <atomic>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fopid/cli.hpp"
#include "fopid/json.hpp"
#include "fopid/scenario.hpp"
#include "fopid/tuner/global.hpp"
#include "fopid/tuner/problem.hpp"
#include "fopid/tuner/refine.hpp"

namespace fopid::tuner {

// Which restarts the refinement starts from (docs/tuner.md: the measurement behind the default).
enum class RestartRefine { kBest, kAll };

struct TuneOptions {
  GlobalOptions global;    // algorithm, population 30, generations 100 (0: no global stage)
  ProblemOptions problem;  // bounds (the base, see above), IOPID, penalty and its weight;
                           // problem.executor: where the evaluations run (null: the threads)
  TuningBounds bounds;     // per-gain overrides of the box (after the scenario's tuning.bounds)
  bool refine = true;      // local stage after the global one
  RefineOptions refinement;
  std::optional<pagmo::vector_double> start;  // refinement start (size = the dimension)
  unsigned restarts = 1;                      // global runs, seeds seed .. seed + restarts − 1
  RestartRefine restart_refine = RestartRefine::kAll;
  std::ostream* notes = nullptr;  // remarks (a projected start), one line each
};

// One global run of a multi-start tuning.
struct RestartRun {
  unsigned seed = 0;
  double cost = 0.0;          // its global best J
  pagmo::vector_double x;     // and where
  bool refined = false;       // RestartRefine::kAll (or the winner with kBest)
  double refined_cost = 0.0;  // J after its refinement
  pagmo::vector_double refined_x;
};

struct TuneSummary {
  std::string scenario_name;
  std::string dynamics_source;         // the model's DynamicsInfo::code_source
  std::string dynamics_header_sha256;  // and its header_sha256 (empty for templated)
  std::string problem_name;
  pagmo::vector_double lower, upper;  // the box used
  bool global_run = false;            // false: generations == 0, no global stage
  GlobalSummary global;               // the winning restart's
  Evaluation global_evaluation;       // J and metrics at global.best_x
  std::vector<RestartRun> restarts;   // one per seed (empty without a global stage)
  std::size_t winner = 0;             // the restart whose result is `global`
  bool refined = false;
  RefineSummary refinement;
  pagmo::vector_double best_x;         // the final result (refined if it helped)
  std::array<double, 5> best_gains{};  // (kp, ki, kd, λ, μ) of best_x
  Evaluation best_evaluation;
  // The scenario's robust objective (not enabled: the nominal plant); then every Evaluation's
  // `variants` follow robust.variants and result.json gets a "robust" object.
  RobustObjective robust;
  double wall_seconds = 0.0;
};

void Tune(const TuneOptions& options, std::shared_ptr<const Scenario> scenario,
          TuneSummary* summary);

// {"kp", "ki", "kd", "lambda", "mu"} of (kp, ki, kd, λ, μ): the gains object of result.json,
// also used by the paper's results.json.
json::Json gains_json(const std::array<double, 5>& gains);

// The coordinates of x on a bound of [lower, upper]: |x_j − bound| <= kActiveBoundTolerance ·
// (upper_j − lower_j). Pairs (coordinate index, true for the upper bound).
inline constexpr double kActiveBoundTolerance = 1e-3;
std::vector<std::pair<std::size_t, bool>> active_bounds(const pagmo::vector_double& x,
                                                        const pagmo::vector_double& lower,
                                                        const pagmo::vector_double& upper);

// "kp=lo:hi,mu=lo:hi" (any subset of kp, ki, kd, lambda, mu, each once) -> bounds; throws
// std::invalid_argument naming --bounds and the gain (tuning_bound_violation's words).
TuningBounds parse_bounds(const std::string& text);
// "kp,ki,kd,lambda,mu" (or "kp,ki,kd" for the IOPID) -> a start; throws std::invalid_argument
// naming --start for a wrong count or a value that is not a finite number.
pagmo::vector_double parse_start(const std::string& text, std::size_t dimension);

// The files of `fopid tune`.
std::string result_json(const TuneOptions& options, const TuneSummary& summary);
std::string history_csv(const TuneSummary& summary);

// --penalty-weight of tune and evaluate: throws std::invalid_argument ("--penalty-weight: must
// be a finite number > 0") unless w is finite and > 0 (CLI11's PositiveNumber, on both options,
// lets nan through).
void check_penalty_weight(double w);

// The check of a --batch width (`fopid tune`, `fopid evaluate`): 0, 1 or the lanes of an
// instruction set this processor runs.
const CLI::Validator& batch_width_check();

// Registers `tune` on `app` (options as above); `context` must outlive the app's parse.
void add_tune_command(CLI::App& app, CommandContext& context);

// `fopid tune ...` alone (argv[0] is "tune"): an app with just that subcommand (for tests).
int run_tune(int argc, char** argv, std::ostream& out, std::ostream& err);

}  // namespace fopid::tuner
