// See fopid/tuner/parallel.hpp.
#include "fopid/tuner/parallel.hpp"

#include "fopid/batch_simulator.hpp"
#include "fopid/tuner/executor.hpp"
#include "fopid/tuner/problem.hpp"
#include "side_by_side_problem.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

namespace fopid::tuner {

int resolve_threads(int threads) {
  if (threads > 0) return threads;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

void parallel_for(std::size_t n, int threads, const std::function<void(std::size_t)>& body) {
  const std::size_t workers = std::min<std::size_t>(resolve_threads(threads), n);
  if (workers <= 1) {
    for (std::size_t i = 0; i < n; ++i) body(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto work = [&] {
    for (std::size_t i = next++; i < n; i = next++) {
      try {
        body(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  for (std::size_t w = 1; w < workers; ++w) {
    try {
      pool.emplace_back(work);
    } catch (const std::system_error&) {
      break;  // out of threads: the ones started (and this one) take every job, as fewer would
    }
  }
  work();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

pagmo::vector_double ParallelBfe::operator()(const pagmo::problem& problem,
                                             const pagmo::vector_double& decision_vectors) const {
  const std::size_t nx = problem.get_nx();
  const std::size_t nf = problem.get_nf();
  const std::size_t n = nx == 0 ? 0 : decision_vectors.size() / nx;
  pagmo::vector_double out(n * nf);
  const bool concurrent = problem.get_thread_safety() >= pagmo::thread_safety::constant;
  // A run of SolveSideBySide: the whole batch is one request to its round.
  if (const auto* side = problem.extract<detail::SideBySideProblem>(); side != nullptr && nf == 1)
    return side->evaluate(decision_vectors);
  // A tuning problem: one Executor::run() of (candidate × variant) jobs (TuningProblem::
  // evaluate_batch), on the problem's executor or, without one, on `threads` threads. Every
  // result is stored at its index, so the output depends on neither threads nor ranks.
  if (const TuningProblem* udp = problem.extract<TuningProblem>(); udp != nullptr && nf == 1) {
    std::vector<pagmo::vector_double> xs;
    xs.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      xs.emplace_back(decision_vectors.begin() + static_cast<std::ptrdiff_t>(i * nx),
                      decision_vectors.begin() + static_cast<std::ptrdiff_t>((i + 1) * nx));
    }
    const std::vector<Evaluation> e = udp->options().executor
                                          ? udp->evaluate_batch(xs)
                                          : udp->evaluate_batch(xs, ThreadExecutor(threads));
    for (std::size_t k = 0; k < e.size(); ++k) out[k] = e[k].cost;
    return out;
  }
  // Evaluated on a copy: pagmo's callers of a bfe count the evaluations themselves.
  const pagmo::problem copy = problem;
  parallel_for(n, concurrent ? threads : 1, [&](std::size_t i) {
    const pagmo::vector_double x(
        decision_vectors.begin() + static_cast<std::ptrdiff_t>(i * nx),
        decision_vectors.begin() + static_cast<std::ptrdiff_t>((i + 1) * nx));
    const pagmo::vector_double f = copy.fitness(x);
    std::copy(f.begin(), f.end(), out.begin() + static_cast<std::ptrdiff_t>(i * nf));
  });
  return out;
}

}  // namespace fopid::tuner

namespace fopid::tuner {

ThreadExecutor::ThreadExecutor(int threads) : threads_(resolve_threads(threads)) {}

std::vector<double> ThreadExecutor::run(std::size_t jobs, std::size_t width, std::size_t chunk,
                                        const JobChunk& body) const {
  std::vector<double> out(jobs * width);
  if (chunk == 0) chunk = 1;
  const std::size_t chunks = (jobs + chunk - 1) / chunk;
  parallel_for(chunks, threads_, [&](std::size_t c) {
    const std::size_t begin = c * chunk;
    const std::size_t end = std::min(jobs, begin + chunk);
    body(begin, end, out.data() + begin * width);
  });
  return out;
}

}  // namespace fopid::tuner
