// Independent optimiser runs on one tuning problem advanced side by side, so that what each run
// asks to have evaluated is simulated together with what the others ask, in one batch.
//
// Why: pagmo's sga, de and cmaes (2.18) evaluate one candidate at a time inside evolve(), so a
// run alone gets nothing from the batched simulation (SIMD lanes, threads: fopid/batch_simulator
// .hpp); GWO and pso_gen evaluate a generation at a time, 30 candidates, which fills few lanes
// and threads. Ten seeds of five optimisers side by side hand the simulator batches of 30 (the
// serial runs' one candidate each) to 630 (with a generation of each GWO and PSO run)
// candidates instead.
//
// How: every run executes SolveGlobal on a thread of its own, on a problem whose fitness and
// batch evaluation hand the decision vectors to a shared rendezvous and wait. The calling thread
// evaluates a round of waiting requests as one TuningProblem::evaluate_batch on the options'
// threads and wakes their runs. A round starts as soon as the waiting requests hold enough
// candidates to simulate to fill every thread's lanes once (the longest-waiting first), or when
// every run that has not ended is waiting (all their requests); a request whose candidates its
// run's evaluation cache all holds is answered at once. Which requests meet in a round depends on
// timing, the results do not (below). On an MPI executor the rounds wait for every live run, so
// that every rank forms the same ones. Each run evaluates on a fresh copy of the problem
// (TuningProblem::fresh_copy): no cache is shared between runs, as if each ran alone.
//
// Every candidate is simulated on the batched path, including those that pagmo's serial
// algorithms would have simulated one at a time (the scalar simulate()). A lane gives the scalar
// simulation's bits, whatever its neighbours and instruction set (docs/simulator.md, "Batched
// simulation"), so every run gives the result it gives alone
// (tests/tuner/test_side_by_side.cpp).
//
// CPU time per run: the run's own thread (the algorithm: pagmo's or GWO's bookkeeping, sorting,
// random numbers) plus its share of every round's CPU time: for each of its candidates, the
// CPU time of the batched simulation it was in divided by that batch's candidates
// (Evaluation::cpu_seconds), plus an equal part of what the round spent besides (starting
// threads, gathering). The rounds' CPU time is the process's over the evaluation (the runs not
// in the round wait too, or spend microseconds forming their next request), and the shares add
// up to it.
//
// Usage
//   fopid::tuner::TuningProblem problem(scenario, {});
//   std::vector<fopid::tuner::GlobalOptions> runs(10);
//   for (unsigned k = 0; k < 10; ++k) { runs[k].algorithm = Algorithm::kSga; runs[k].seed = k + 1;
//   } fopid::tuner::SideBySideOptions options;  options.threads = 2;
//   fopid::tuner::SideBySideSummary summary;
//   fopid::tuner::SolveSideBySide(options, problem, runs, &summary);
//   summary.runs[k].global.best_f, summary.runs[k].cpu_total
#pragma once

#include <atomic>
#include <span>
#include <vector>

#include "fopid/tuner/global.hpp"
#include "fopid/tuner/problem.hpp"

namespace fopid::tuner {

struct SideBySideOptions {
  // Threads of the batched simulations (0 = all cores). The runs' own threads only run the
  // algorithms between rounds; GlobalOptions::threads of the runs is not used.
  int threads = 0;
  // Checked by every run between its iterations (GlobalOptions::stop of each run is replaced
  // by it); a run stopped early is marked interrupted.
  const std::atomic<bool>* stop = nullptr;
};

// One run's outcome.
struct SideBySideRun {
  GlobalSummary global;             // as SolveGlobal reports it (wall time: the run's thread)
  std::vector<double> cpu_seconds;  // per global.history point: the run's CPU time so far, s
  double cpu_total = 0.0;           // s: own_cpu_seconds + the share of the rounds
  double own_cpu_seconds = 0.0;     // s: the run's own thread (the algorithm, not simulations)
};

struct SideBySideSummary {
  std::vector<SideBySideRun> runs;  // in the order of the options given
  unsigned long long rounds = 0;    // batches evaluated
  // Candidates evaluated: those of the rounds and those answered at once.
  unsigned long long candidates = 0;
  // Of them, those simulated; the others were repeats answered from their run's evaluation
  // cache (ProblemOptions::evaluation_cache_size; GlobalSummary::repeats per run).
  unsigned long long simulated = 0;
  double simulation_cpu_seconds = 0.0;  // the process's CPU time in the rounds, s
  double wall_seconds = 0.0;
};

// Runs every GlobalOptions of `runs` on its own fresh copy of `problem`, side by side (see
// above). The progress callbacks are called one at a time (never two at once), each on its
// run's thread. Throws what a run or an evaluation throws (the first, after every run has
// ended), std::invalid_argument for a null summary or what SolveGlobal refuses.
void SolveSideBySide(const SideBySideOptions& options, const TuningProblem& problem,
                     std::span<const GlobalOptions> runs, SideBySideSummary* summary);

}  // namespace fopid::tuner
