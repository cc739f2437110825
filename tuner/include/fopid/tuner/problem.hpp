// The FOPID tuning problem of Rezali et al. (2023), section 3.3, as a pagmo user-defined
// problem (UDP).
//
// Decision vector x = (kp, ki, kd, λ, μ), the same gains on every joint (Gains::uniform, as in
// Table 2), or x = (kp, ki, kd) with λ = μ = 1 for the integer-order IOPID baseline
// (ProblemOptions::iopid). Fitness (one objective, minimised):
//
//   J(x) = ITAE(x) + P(x),   ITAE = ∫ t Σ_i |e_i| dt   (eq. (22), from the simulator),
//
// with the torque penalty P chosen by ProblemOptions::penalty:
//   kExcess (default)  P = w Σ_i ∫ max(0, |τ_cmd,i| − L_i) / L_i dt — the integral of the
//                      commanded torque beyond the limit L_i of eq. (23), relative to the limit,
//                      weighted by w = penalty_weight (1/s · s: J stays in ITAE units);
//   kSaturatedTime     P = w Σ_i saturated_time_i (time spent with |τ_cmd,i| > L_i);
//   kDeath             P = death_cost whenever any joint saturates (note: on an infeasible
//                      reference such as scenarios/paper.yaml every candidate saturates, so the
//                      death penalty only shifts J by a constant there);
//   kNone              P = 0 (the applied torque is clamped by eq. (23) anyway).
// A diverged run has the simulator's finite cost (penalty · (2 − t_stop / T), ~1e6) instead.
//
// Usage
//   auto scenario = std::make_shared<const fopid::Scenario>(fopid::load_scenario(path));
//   fopid::tuner::TuningProblem udp(scenario, {});
//   pagmo::problem problem{udp};                      // thread_safety::constant
//   const fopid::tuner::Evaluation e = udp.evaluate(x);   // J and its parts
//
// evaluate() is const and thread-safe (simulate() is; the caches lock). Gains outside the
// scenario's valid range (λ ∉ (0, 1], μ ∉ (0, 2)) are clamped into it before simulating.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <pagmo/problem.hpp>
#include <pagmo/types.hpp>

#include "fopid/scenario.hpp"
#include "fopid/simulator.hpp"
#include "fopid/tuner/executor.hpp"

namespace fopid::tuner {

enum class Penalty { kExcess, kSaturatedTime, kDeath, kNone };

// "excess", "time", "death", "none" (the `fopid tune --penalty` names and results.json's).
std::string to_string(Penalty penalty);
// The penalty of that name; nullopt otherwise.
std::optional<Penalty> parse_penalty(const std::string& name);

struct ProblemOptions {
  // Bounds of (kp, ki, kd, λ, μ); the defaults contain Table 2 (131.1, 155, 200, 0.106, 0.99).
  // lo < hi, kp, ki, kd >= 0, λ in (0, 1], μ in (0, 2), or the constructor throws.
  std::array<double, 5> lower{0.0, 0.0, 0.0, 0.01, 0.01};
  std::array<double, 5> upper{300.0, 300.0, 300.0, 1.0, 1.0};
  bool iopid = false;  // λ = μ = 1 fixed: a 3-dimensional problem (kp, ki, kd)
  Penalty penalty = Penalty::kExcess;
  double penalty_weight = 10.0;  // w above
  double death_cost = 1.0e4;     // kDeath
  // Operator banks (~2 ms to build, a sixth of a simulation) kept for this many distinct (λ, μ);
  // shared by copies of the problem, thread-safe; 0 = build every time. Repeats come from
  // wolves clamped to a bound, the IOPID (λ = μ = 1 always) and the refinement's kp/ki/kd steps.
  std::size_t bank_cache_size = 64;
  // Evaluations kept for this many distinct candidates, keyed by the exact bits of the gains a
  // decision vector stands for (full(x)); shared by copies of the problem, thread-safe; 0 =
  // simulate every candidate. The simulation is a function of those gains alone, so a repeat is
  // answered with the stored Evaluation, bit for bit what simulating it again gives, with
  // cpu_seconds 0 (nothing was simulated). Repeats come mostly from pagmo's sga, which evaluates
  // every individual of each generation again, also the ones crossover and mutation left alone
  // (on scenarios/paper.yaml, 30 × 100, 2662 of its 3030 evaluations; docs/tuner.md), and from
  // candidates clamped to the same corner of the box. A few generations of a population fit.
  std::size_t evaluation_cache_size = 256;
  // Candidates per batched simulation in evaluate_batch (and so in ParallelBfe): 0 = the widest
  // the processor supports (fopid::default_batch_lanes()), 1 = one simulate() per candidate,
  // 2, 4, 8 = SSE2, AVX2, AVX-512 lanes (fopid/batch_simulator.hpp). The costs do not depend on
  // it beyond the batched simulation's tolerance (docs/simulator.md, "Batched simulation").
  int batch_lanes = 0;
  // Where the simulations run (fopid/tuner/executor.hpp): every evaluation — evaluate(),
  // evaluate_batch(), fitness(), ParallelBfe's batches — is one Executor::run() of
  // (candidate × plant variant) jobs. Null: a ThreadExecutor with the run's thread count
  // (Tune: GlobalOptions::threads; ParallelBfe: its `threads`; a TuningProblem used alone:
  // one thread).
  ExecutorPtr executor;
  // (The excess integral is exact: the simulator accumulates it every control step,
  // Metrics::torque_excess.)
};

class BankCache;        // problem.cpp
class EvaluationCache;  // problem.cpp

// J and its parts at one decision vector.
struct Evaluation {
  double cost = 0.0;     // J = itae + penalty (or the divergence cost)
  double itae = 0.0;     // eq. (22)
  double penalty = 0.0;  // P
  double excess = 0.0;   // Σ_i ∫ max(0, |τ_cmd,i| − L_i) / L_i dt, s
  bool diverged = false;
  Metrics metrics;  // the simulator's metrics (saturated time, peaks, ...)
  // s: the CPU time of the simulation behind it, on the thread that ran it: its batched
  // simulation's (operator banks included) divided by the candidates in that batch, summed over
  // the plant variants. What an evaluation cost, for accounting (SolveSideBySide); not part of
  // the result.
  double cpu_seconds = 0.0;
  // A robust objective (Scenario::robust): one evaluation per plant variant, in the scenario's
  // order; empty for the nominal objective. Then `cost` is the aggregate (robust_aggregate,
  // fopid/scenario.hpp), itae, penalty and excess are the means over the variants, `diverged`
  // is true if any variant diverged and `metrics` are those of the costliest variant (the
  // first of equal ones).
  std::vector<Evaluation> variants;
};

// Refuses a decision vector the objective would not evaluate as given: x is (kp, ki, kd, λ, μ),
// or (kp, ki, kd) with `iopid` (λ = μ = 1), the same for each of `dof` joints. A gain below 0
// (which the tuner's box would clamp) or what validate() refuses (a non-finite value, an order out
// of range) throws std::invalid_argument naming the gain ("kp: must be >= 0, got -1"). Used by
// `fopid evaluate` and Python's fopid.evaluate before anything is simulated.
void check_candidate(const pagmo::vector_double& x, bool iopid, int dof);

// Doubles per job an evaluation's Executor::run() writes for a robot of `dof` joints: J, its
// parts and the simulator's metrics (everything an Evaluation holds; the divergence reason as
// an index into the simulator's reasons).
std::size_t evaluation_job_width(int dof);

class TuningProblem {
 public:
  TuningProblem() = default;  // pagmo needs it; unusable until assigned
  TuningProblem(std::shared_ptr<const Scenario> scenario, ProblemOptions options);

  // pagmo UDP interface.
  pagmo::vector_double fitness(const pagmo::vector_double& x) const;
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const;
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::constant; }
  std::string get_name() const;

  // J at x (size dimension()): one Executor::run() of variants() jobs, one job (a scalar
  // simulate()) per chunk, so the variants run in parallel. With `result` (not null), the
  // nominal objective only: simulated here instead, recorded every control step, with `bank`
  // reused when it matches the orders (std::invalid_argument for a robust objective).
  Evaluation evaluate(const pagmo::vector_double& x, const OperatorBank* bank = nullptr,
                      SimulationResult* result = nullptr) const;
  // evaluate(x) for each of `xs` (each of size dimension()): one Executor::run() of
  // xs.size() · variants() jobs, job c · variants() + v = candidate c on plant v; a chunk is
  // batch_lanes candidates on every variant (batch_lanes · variants() jobs), each variant's
  // candidates one fopid::simulate_batch. Const and thread-safe like evaluate.
  std::vector<Evaluation> evaluate_batch(const std::vector<pagmo::vector_double>& xs) const;
  // The same on `executor` instead of executor() (ParallelBfe without ProblemOptions::executor).
  std::vector<Evaluation> evaluate_batch(const std::vector<pagmo::vector_double>& xs,
                                         const Executor& executor) const;
  // The same problem (scenario, options, executor) with an operator-bank cache and an
  // evaluation cache of its own, as if built anew: what a run that must not share a cache with
  // other runs starts from.
  TuningProblem fresh_copy() const;
  // evaluate_batch(xs, executor) for candidates of several copies of this problem (fresh_copy()
  // or plain copies): candidate c is xs[c] taking its operator banks from owners[c]'s cache, so
  // independent runs are simulated in one batch and still share no cache. Every owner must be
  // a copy of this problem (the same scenario object and options; std::invalid_argument
  // otherwise); owners.size() == xs.size().
  std::vector<Evaluation> evaluate_batch(const std::vector<pagmo::vector_double>& xs,
                                         std::span<const TuningProblem* const> owners,
                                         const Executor& executor) const;
  // The gains x stands for (uniform over the joints, clamped into the valid range).
  Gains gains(const pagmo::vector_double& x) const;
  // Five-vector (kp, ki, kd, λ, μ) of x.
  std::array<double, 5> full(const pagmo::vector_double& x) const;

  std::size_t dimension() const { return options_.iopid ? 3 : 5; }
  const Scenario& scenario() const { return *scenario_; }
  const ProblemOptions& options() const { return options_; }
  // Plants every candidate is simulated on: 1 (the scenario's plant) for the nominal objective,
  // the robust objective's variant count otherwise.
  std::size_t variants() const { return plants_.size(); }
  // Evaluations answered from the evaluation cache so far, not simulated (by this problem and
  // every copy that shares its cache; 0 without one).
  std::uint64_t repeats() const;
  // Of xs, how many this problem's evaluation cache does not hold (every one without a
  // cache): at most what evaluate_batch(xs) would simulate. Counts no repeat.
  std::size_t uncached(const std::vector<pagmo::vector_double>& xs) const;
  // True if the scenario has a robust objective (Scenario::robust.enabled()).
  bool robust() const;
  // The executor the evaluations run on (options().executor, or the one-thread default).
  const Executor& executor() const { return *executor_; }

 private:
  Evaluation evaluation_of(const SimulationResult& r, const Scenario& plant) const;
  // The Evaluation of candidate rows[0 .. variants() · width) (one row per variant).
  Evaluation combine(const double* rows) const;
  // owners: empty = this problem's caches for every candidate, else one problem per candidate.
  // Answers repeats from the owners' evaluation caches (and a candidate repeated within xs from
  // its first occurrence), simulates the rest with simulate_jobs.
  std::vector<Evaluation> run_jobs(const std::vector<pagmo::vector_double>& xs, bool scalar,
                                   const Executor& executor,
                                   std::span<const TuningProblem* const> owners = {}) const;
  // Simulates every candidate of xs (one Executor::run() of xs.size() · variants() jobs), banks
  // from the owners' bank caches.
  std::vector<Evaluation> simulate_jobs(const std::vector<pagmo::vector_double>& xs, bool scalar,
                                        const Executor& executor,
                                        std::span<const TuningProblem* const> owners = {}) const;

  std::shared_ptr<const Scenario> scenario_;
  ProblemOptions options_;
  std::shared_ptr<BankCache> cache_;
  std::shared_ptr<EvaluationCache> evaluations_;
  // One scenario per plant variant (the nominal scenario itself without a robust objective).
  std::vector<std::shared_ptr<const Scenario>> plants_;
  ExecutorPtr executor_;
};

// Σ_i ∫ max(0, |τ_cmd,i| − L_i) / L_i dt per joint from a recorded run whose rows are
// `row_period` apart: every `stride`-th row, the torque held over stride · row_period
// (rectangle rule).
std::vector<double> torque_excess(const SimulationResult& result, const JointVector& limit,
                                  double row_period, int stride = 1);

}  // namespace fopid::tuner
