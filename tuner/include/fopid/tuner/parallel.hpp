// Deterministic parallel evaluation: a batch of independent evaluations spread over threads,
// each result stored at its index, so the output never depends on the thread count or on the
// order in which the threads finish.
//
// Usage
//   std::vector<double> f(n);
//   fopid::tuner::parallel_for(n, /*threads=*/0, [&](std::size_t i) { f[i] = cost(x[i]); });
//
//   pagmo::bfe bfe{fopid::tuner::ParallelBfe{threads}};   // a pagmo batch fitness evaluator
//   pagmo::population pop{problem, bfe, 30, seed};          // evaluated in parallel
//
// The body must be safe to call concurrently for distinct indices. The first exception thrown
// by any body is rethrown after every thread has joined. Threads are started per batch (tens of
// microseconds; one tuning evaluation is a simulation of tens of milliseconds).
#pragma once

#include <cstddef>
#include <functional>
#include <string>

#include <pagmo/problem.hpp>
#include <pagmo/types.hpp>

namespace fopid::tuner {

// 0 = std::thread::hardware_concurrency() (at least 1).
int resolve_threads(int threads);

// Calls body(i) for i in [0, n) on min(threads, n) threads (threads as in resolve_threads).
void parallel_for(std::size_t n, int threads, const std::function<void(std::size_t)>& body);

// A pagmo user-defined batch fitness evaluator (UDBFE) on parallel_for. Problems whose
// thread safety is at least pagmo::thread_safety::constant are evaluated concurrently (the
// evaluations run on a copy of the problem); others one at a time. Like pagmo's own bfes it
// leaves the problem's evaluation counter alone: callers add the batch size
// (problem::increment_fevals), as pagmo's population and algorithms do.
struct ParallelBfe {
  int threads = 0;  // 0 = all cores
  pagmo::vector_double operator()(const pagmo::problem& problem,
                                  const pagmo::vector_double& decision_vectors) const;
  std::string get_name() const { return "fopid parallel bfe"; }
};

}  // namespace fopid::tuner
