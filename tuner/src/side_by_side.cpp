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

Rendezvous::Rendezvous(const TuningProblem& problem, std::size_t runs, const Executor& executor)
    : executor_(executor), slots_(runs), live_(runs) {
  problems_.reserve(runs);
  for (std::size_t k = 0; k < runs; ++k) problems_.push_back(problem.fresh_copy());
}

std::vector<Evaluation> Rendezvous::request(std::size_t run, std::vector<pagmo::vector_double> xs) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (failure_) std::rethrow_exception(failure_);
  Slot& slot = slots_[run];
  slot.xs = std::move(xs);
  slot.pending = true;
  ++waiting_;
  wake_server_.notify_one();
  wake_runs_.wait(lock, [&] { return !slot.pending; });
  if (slot.failed) std::rethrow_exception(failure_);
  return std::move(slot.answers);
}

void Rendezvous::finish() {
  const std::lock_guard<std::mutex> lock(mutex_);
  --live_;
  wake_server_.notify_one();
}

void Rendezvous::serve() {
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
      slot.answers.clear();
      if (failure) {
        slot.failed = true;
      } else {
        for (std::size_t i = 0; i < n; ++i) {
          slot.cpu_share += evaluations[next + i].cpu_seconds + overhead_each;
          slot.answers.push_back(std::move(evaluations[next + i]));
        }
      }
      next += n;
      slot.pending = false;
    }
    if (failure) failure_ = failure;
    waiting_ = 0;
    ++rounds_;
    candidates_ += xs.size();
    simulation_cpu_seconds_ += cpu;
    wake_runs_.notify_all();
  }
}

void Rendezvous::abort(std::exception_ptr failure) {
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

double Rendezvous::cpu_share(std::size_t run) {
  const std::lock_guard<std::mutex> lock(mutex_);
  return slots_[run].cpu_share;
}

void run_side_by_side(Rendezvous& rendezvous, std::size_t runs,
                      const std::function<void(std::size_t run)>& work) {
  std::vector<std::exception_ptr> failures(runs);
  std::vector<std::thread> pool;
  pool.reserve(runs);
  for (std::size_t k = 0; k < runs; ++k) {
    pool.emplace_back([&, k] {
      try {
        work(k);
      } catch (...) {
        failures[k] = std::current_exception();
      }
      rendezvous.finish();
    });
  }
  std::exception_ptr failure;
  try {
    rendezvous.serve();
  } catch (...) {
    failure = std::current_exception();  // not expected: serve() catches the evaluations'
    rendezvous.abort(failure);
  }
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  for (const std::exception_ptr& f : failures)
    if (f) std::rethrow_exception(f);
}

namespace {

pagmo::vector_double costs_of(const std::vector<Evaluation>& evaluations) {
  pagmo::vector_double costs;
  costs.reserve(evaluations.size());
  for (const Evaluation& e : evaluations) costs.push_back(e.cost);
  return costs;
}

}  // namespace

pagmo::vector_double SideBySideProblem::fitness(const pagmo::vector_double& x) const {
  return costs_of(rendezvous->request(run, {x}));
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
  return costs_of(rendezvous->request(run, std::move(xs)));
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
  detail::run_side_by_side(*rendezvous, runs.size(), [&](std::size_t k) {
    SideBySideRun& out = summary->runs[k];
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
    out.global.repeats = rendezvous->repeats(k);  // its problem copy is its own
    out.own_cpu_seconds = detail::thread_cpu_seconds();
    out.cpu_total = out.own_cpu_seconds + rendezvous->cpu_share(k);
  });
  summary->rounds = rendezvous->rounds();
  summary->candidates = rendezvous->candidates();
  summary->simulated = rendezvous->simulated();
  summary->simulation_cpu_seconds = rendezvous->simulation_cpu_seconds();
  summary->wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace fopid::tuner
