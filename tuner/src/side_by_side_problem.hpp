// Internal: where runs advanced side by side meet (SolveSideBySide, fopid/tuner/side_by_side.hpp;
// RefineSideBySide, fopid/tuner/refine.hpp). Each run calls Rendezvous::request from its own
// thread and waits; the calling thread evaluates a round of waiting requests together: every
// live run's, when every live run is waiting, or, on threads alone (no MPI ranks), as soon as
// the waiting requests hold enough candidates to simulate to fill every thread's lanes (the
// longest-waiting first), and then a request its run's evaluation cache answers whole is
// answered at once, without a round. SideBySideProblem is a global run's pagmo problem on it;
// ParallelBfe (parallel.cpp) hands it a whole batch at once.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <pagmo/problem.hpp>
#include <pagmo/types.hpp>

#include <cstdint>

#include "fopid/tuner/executor.hpp"
#include "fopid/tuner/problem.hpp"

namespace fopid::tuner::detail {

class Rendezvous {
 public:
  // One fresh copy of `problem` per run (TuningProblem::fresh_copy: no operator cache shared
  // between runs); the rounds run on `executor`.
  Rendezvous(const TuningProblem& problem, std::size_t runs, const Executor& executor);

  // Run `run`'s candidates, evaluated in a round (on its own problem copy).
  std::vector<Evaluation> request(std::size_t run, std::vector<pagmo::vector_double> xs);
  // The run's thread has returned (normally or by an exception).
  void finish();
  // Rounds until every run has finished (on the calling thread).
  void serve();
  // serve() itself failed: every waiting run and every later request gets `failure`.
  void abort(std::exception_ptr failure);

  // s of the rounds' CPU time charged to `run` (its candidates' share).
  double cpu_share(std::size_t run);
  unsigned long long rounds() const { return rounds_; }
  unsigned long long candidates() const { return candidates_; }
  // Of the candidates, those simulated (the others were repeats a run's own evaluation cache
  // answered: TuningProblem::repeats).
  // (Derived: only the rendezvous evaluates on the runs' copies, so their repeats are its.)
  unsigned long long simulated() const {
    unsigned long long repeats = 0;
    for (const TuningProblem& p : problems_) repeats += p.repeats();
    return candidates_ - repeats;
  }
  // Evaluations of `run` answered from its evaluation cache, not simulated.
  std::uint64_t repeats(std::size_t run) const { return problems_[run].repeats(); }
  double simulation_cpu_seconds() const { return simulation_cpu_seconds_; }

 private:
  struct Slot {
    std::vector<pagmo::vector_double> xs;  // the request; emptied when the round takes it
    std::vector<Evaluation> answers;       // its answer
    bool pending = false;                  // waiting for its answer
    bool failed = false;
    std::size_t uncached = 0;          // candidates its run's evaluation cache does not hold
    unsigned long long arrival = 0;    // order of the requests
    std::condition_variable answered;  // its run waits on it
    double cpu_share = 0.0;            // s of the rounds' CPU time, by this run's candidates
  };
  // The slots of the next round (called between rounds, when no pending slot is in one):
  // every pending one in run order when every live run waits,
  // else the longest-waiting ones until they hold round_target_ candidates to simulate, and
  // later ones that fit in the lanes left up to a multiple of it.
  std::vector<std::size_t> next_round();

  const Executor& executor_;
  std::vector<TuningProblem> problems_;
  // Candidates to simulate that fill every thread's lanes once: a round starts when the
  // waiting requests hold as many. 0 (with MPI ranks): rounds wait for every live run, so
  // that every rank forms the same rounds.
  std::size_t round_target_ = 0;
  std::mutex mutex_;
  std::condition_variable wake_server_;
  std::vector<Slot> slots_;
  std::size_t live_;
  std::size_t waiting_ = 0;           // pending slots not in the round being evaluated
  std::size_t uncached_waiting_ = 0;  // their candidates to simulate
  unsigned long long arrivals_ = 0;
  std::exception_ptr failure_;
  unsigned long long rounds_ = 0, candidates_ = 0;  // written under mutex_
  double simulation_cpu_seconds_ = 0.0;             // the process's CPU time in the rounds
};

// Runs work(k) for every k < runs on a thread of its own, each run's requests meeting on
// `rendezvous` (made for `runs` runs), which the calling thread serves until every run has
// ended. Rethrows the first failure (of a run in run order, or of serve()) after every thread
// has been joined.
void run_side_by_side(Rendezvous& rendezvous, std::size_t runs,
                      const std::function<void(std::size_t run)>& work);

struct SideBySideProblem {
  std::shared_ptr<Rendezvous> rendezvous;
  std::size_t run = 0;  // index into the rendezvous's runs
  std::pair<pagmo::vector_double, pagmo::vector_double> bounds;
  std::string name;

  // One candidate: a round of one request.
  pagmo::vector_double fitness(const pagmo::vector_double& x) const;
  // decision_vectors: n candidates of bounds.first.size() each, back to back; the n costs.
  pagmo::vector_double evaluate(const pagmo::vector_double& decision_vectors) const;
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const { return bounds; }
  std::string get_name() const { return name; }
  // One request at a time per run (the run's own thread); the rendezvous serialises the rest.
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::none; }
};

}  // namespace fopid::tuner::detail
