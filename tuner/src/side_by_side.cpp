// See fopid/tuner/side_by_side.hpp.
#include "fopid/tuner/side_by_side.hpp"

#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include "cpu_time.hpp"
#include "fopid/tuner/parallel.hpp"
#include "side_by_side_problem.hpp"

namespace fopid::tuner {

namespace detail {

// Where the runs' requests meet. A run's thread calls request() and waits; serve(), on the
// caller's thread, evaluates a round when every live run is waiting.
class Rendezvous {
 public:
  Rendezvous(const TuningProblem& problem, std::size_t runs, const Executor& executor)
      : executor_(executor), slots_(runs), live_(runs) {
    problems_.reserve(runs);
    for (std::size_t k = 0; k < runs; ++k) problems_.push_back(problem.fresh_copy());
  }

  std::vector<double> request(std::size_t run, std::vector<pagmo::vector_double> xs) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (failure_) std::rethrow_exception(failure_);
    Slot& slot = slots_[run];
    slot.xs = std::move(xs);
    slot.pending = true;
    ++waiting_;
    wake_server_.notify_one();
    wake_runs_.wait(lock, [&] { return !slot.pending; });
    if (slot.failed) std::rethrow_exception(failure_);
    return std::move(slot.costs);
  }

  // The run's thread has returned (normally or by an exception).
  void finish() {
    const std::lock_guard<std::mutex> lock(mutex_);
    --live_;
    wake_server_.notify_one();
  }

  // Rounds until every run has finished.
  void serve(SideBySideSummary& summary) {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_server_.wait(lock, [&] { return waiting_ == live_; });
      if (live_ == 0) return;
      std::vector<pagmo::vector_double> xs;
      std::vector<const TuningProblem*> owners;
      for (std::size_t k = 0; k < slots_.size(); ++k) {
        if (!slots_[k].pending) continue;
        for (pagmo::vector_double& x : slots_[k].xs) {
          xs.push_back(std::move(x));
          owners.push_back(&problems_[k]);
        }
      }
      lock.unlock();
      // Every run's thread waits: the process's CPU time over the evaluation is the round's.
      const double cpu_start = process_cpu_seconds();
      std::vector<Evaluation> evaluations;
      std::exception_ptr failure;
      try {
        evaluations = problems_.front().evaluate_batch(xs, owners, executor_);
      } catch (...) {
        failure = std::current_exception();
      }
      const double cpu = process_cpu_seconds() - cpu_start;
      // Each candidate carries its batch's CPU time per lane (Evaluation::cpu_seconds); what
      // the round spent besides (threads, gathering, the caller) is shared by candidate count.
      double simulated = 0.0;
      for (const Evaluation& e : evaluations) simulated += e.cpu_seconds;
      const double overhead_each =
          xs.empty() ? 0.0 : (cpu - simulated) / static_cast<double>(xs.size());
      lock.lock();
      std::size_t next = 0;
      for (Slot& slot : slots_) {
        if (!slot.pending) continue;
        const std::size_t n = slot.xs.size();
        slot.costs.clear();
        if (failure) {
          slot.failed = true;
        } else {
          for (std::size_t i = 0; i < n; ++i) {
            slot.costs.push_back(evaluations[next + i].cost);
            slot.cpu_share += evaluations[next + i].cpu_seconds + overhead_each;
          }
        }
        next += n;
        slot.pending = false;
      }
      if (failure) failure_ = failure;
      waiting_ = 0;
      ++summary.rounds;
      summary.candidates += xs.size();
      summary.simulation_cpu_seconds += cpu;
      wake_runs_.notify_all();
    }
  }

  // serve() itself failed: every waiting run and every later request gets `failure`.
  void abort(std::exception_ptr failure) {
    const std::lock_guard<std::mutex> lock(mutex_);
    failure_ = failure;
    for (Slot& slot : slots_) {
      if (!slot.pending) continue;
      slot.failed = true;
      slot.pending = false;
    }
    waiting_ = 0;
    wake_runs_.notify_all();
  }

  double cpu_share(std::size_t run) {
    const std::lock_guard<std::mutex> lock(mutex_);
    return slots_[run].cpu_share;
  }

 private:
  struct Slot {
    std::vector<pagmo::vector_double> xs;  // the request; emptied when the round takes it
    std::vector<double> costs;             // its answer
    bool pending = false;
    bool failed = false;
    double cpu_share = 0.0;  // s of the rounds' CPU time, by this run's candidates
  };
  const Executor& executor_;
  std::vector<TuningProblem> problems_;  // one fresh copy per run: no cache shared
  std::mutex mutex_;
  std::condition_variable wake_runs_, wake_server_;
  std::vector<Slot> slots_;
  std::size_t live_;
  std::size_t waiting_ = 0;
  std::exception_ptr failure_;
};

pagmo::vector_double SideBySideProblem::fitness(const pagmo::vector_double& x) const {
  return rendezvous->request(run, {x});
}

pagmo::vector_double SideBySideProblem::evaluate(
    const pagmo::vector_double& decision_vectors) const {
  const std::size_t nx = bounds.first.size();
  std::vector<pagmo::vector_double> xs;
  for (std::size_t begin = 0; nx > 0 && begin + nx <= decision_vectors.size(); begin += nx) {
    xs.emplace_back(decision_vectors.begin() + static_cast<std::ptrdiff_t>(begin),
                    decision_vectors.begin() + static_cast<std::ptrdiff_t>(begin + nx));
  }
  if (xs.empty()) return {};
  return rendezvous->request(run, std::move(xs));
}

}  // namespace detail

void SolveSideBySide(const SideBySideOptions& options, const TuningProblem& problem,
                     std::span<const GlobalOptions> runs, SideBySideSummary* summary) {
  if (summary == nullptr) throw std::invalid_argument("SolveSideBySide: null summary");
  *summary = {};
  for (const GlobalOptions& o : runs) check_population(o, "SolveSideBySide");
  summary->runs.resize(runs.size());
  if (runs.empty()) return;
  const auto start = std::chrono::steady_clock::now();
  const ThreadExecutor threads(options.threads);
  const Executor& executor = problem.options().executor ? problem.executor() : threads;
  const auto rendezvous = std::make_shared<detail::Rendezvous>(problem, runs.size(), executor);
  std::mutex progress_mutex;  // the callbacks one at a time
  std::vector<std::exception_ptr> failures(runs.size());
  std::vector<std::thread> pool;
  pool.reserve(runs.size());
  for (std::size_t k = 0; k < runs.size(); ++k) {
    pool.emplace_back([&, k] {
      SideBySideRun& out = summary->runs[k];
      try {
        GlobalOptions o = runs[k];
        o.stop = options.stop;
        o.threads = 1;
        o.progress = [&, k, user = runs[k].progress](const HistoryPoint& h) {
          const std::lock_guard<std::mutex> lock(progress_mutex);
          out.cpu_seconds.push_back(detail::thread_cpu_seconds() + rendezvous->cpu_share(k));
          if (user) user(h);
        };
        const auto [lower, upper] = problem.get_bounds();
        const pagmo::problem udp{
            detail::SideBySideProblem{rendezvous, k, {lower, upper}, problem.get_name()}};
        SolveGlobal(o, udp, &out.global);
        out.own_cpu_seconds = detail::thread_cpu_seconds();
        out.cpu_total = out.own_cpu_seconds + rendezvous->cpu_share(k);
      } catch (...) {
        failures[k] = std::current_exception();
      }
      rendezvous->finish();
    });
  }
  std::exception_ptr failure;
  try {
    rendezvous->serve(*summary);
  } catch (...) {
    failure = std::current_exception();  // not expected: serve() catches the evaluations'
    rendezvous->abort(failure);
  }
  for (std::thread& t : pool) t.join();
  summary->wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (failure) std::rethrow_exception(failure);
  for (const std::exception_ptr& f : failures)
    if (f) std::rethrow_exception(f);
}

}  // namespace fopid::tuner
