// Internal: the pagmo problem of one run of SolveSideBySide (fopid/tuner/side_by_side.hpp),
// whose evaluations wait for the round that evaluates every run's request together.
// ParallelBfe (parallel.cpp) hands it a whole batch at once.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <utility>

#include <pagmo/problem.hpp>
#include <pagmo/types.hpp>

namespace fopid::tuner::detail {

class Rendezvous;  // side_by_side.cpp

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
