// See fopid/tuner/side_by_side.hpp.
#include "fopid/tuner/side_by_side.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>

#include "cpu_time.hpp"
#include "fopid/batch_simulator.hpp"
#include "fopid/tuner/parallel.hpp"
#include "side_by_side_problem.hpp"

namespace fopid::tuner {

namespace detail {

Rendezvous::Rendezvous(const TuningProblem& problem, std::size_t runs, const Executor& executor)
    : executor_(executor), slots_(runs), live_(runs) {
  problems_.reserve(runs);
  for (std::size_t k = 0; k < runs; ++k) problems_.push_back(problem.fresh_copy());
  if (executor.ranks() == 1) {
    // A group of `lanes` candidates is one batch per plant variant (TuningProblem::
    // evaluate_batch), so ceil(threads / variants) groups keep every thread busy.
    const int lanes = problem.options().batch_lanes;
    const std::size_t width = static_cast<std::size_t>(lanes == 0 ? default_batch_lanes() : lanes);
    const std::size_t threads = static_cast<std::size_t>(executor.threads());
    const std::size_t variants = std::max<std::size_t>(1, problem.variants());
    round_target_ = (threads + variants - 1) / variants * width;
  }
}

std::vector<Evaluation> Rendezvous::request(std::size_t run, std::vector<pagmo::vector_double> xs) {
  // Only this run's thread reads or fills its problem copy's cache outside a round, and no round
  // holds this run now.
  const std::size_t uncached = problems_[run].uncached(xs);
  if (uncached == 0 && round_target_ > 0) {  // all repeats: answered from the cache at once
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (failure_) std::rethrow_exception(failure_);
      candidates_ += xs.size();
    }
    return problems_[run].evaluate_batch(xs, executor_);
  }
  std::unique_lock<std::mutex> lock(mutex_);
  if (failure_) std::rethrow_exception(failure_);
  Slot& slot = slots_[run];
  slot.xs = std::move(xs);
  slot.pending = true;
  slot.uncached = uncached;
  slot.arrival = arrivals_++;
  ++waiting_;
  uncached_waiting_ += uncached;
  wake_server_.notify_one();
  slot.answered.wait(lock, [&] { return !slot.pending; });
  if (slot.failed) std::rethrow_exception(failure_);
  return std::move(slot.answers);
}

void Rendezvous::finish() {
  const std::lock_guard<std::mutex> lock(mutex_);
  --live_;
  wake_server_.notify_one();
}

std::vector<std::size_t> Rendezvous::next_round() {
  std::vector<std::size_t> round;
  for (std::size_t k = 0; k < slots_.size(); ++k) {
    if (slots_[k].pending) round.push_back(k);
  }
  if (waiting_ < live_) {
    std::sort(round.begin(), round.end(),
              [&](std::size_t l, std::size_t r) { return slots_[l].arrival < slots_[r].arrival; });
    std::vector<std::size_t> taken;
    std::size_t uncached = 0, k = 0;
    for (; k < round.size() && uncached < round_target_; ++k) {
      taken.push_back(round[k]);
      uncached += slots_[round[k]].uncached;
    }
    // Then the later requests that fit in the lanes the round leaves empty (up to a multiple of
    // the target), so that its last batches are full too.
    const std::size_t lanes = (uncached + round_target_ - 1) / round_target_ * round_target_;
    for (; k < round.size(); ++k) {
      if (uncached + slots_[round[k]].uncached > lanes) continue;
      taken.push_back(round[k]);
      uncached += slots_[round[k]].uncached;
    }
    round = std::move(taken);
    std::sort(round.begin(), round.end());
  }
  for (std::size_t k : round) {
    --waiting_;
    uncached_waiting_ -= slots_[k].uncached;
  }
  return round;
}

void Rendezvous::serve() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_server_.wait(lock, [&] {
      return waiting_ == live_ || (round_target_ > 0 && uncached_waiting_ >= round_target_);
    });
    if (live_ == 0) return;
    const std::vector<std::size_t> round = next_round();
    std::vector<pagmo::vector_double> xs;
    std::vector<const TuningProblem*> owners;
    for (std::size_t k : round) {
      for (pagmo::vector_double& x : slots_[k].xs) {
        xs.push_back(std::move(x));
        owners.push_back(&problems_[k]);
      }
    }
    lock.unlock();
    // The process's CPU time over the evaluation is the round's: the runs not in it wait too,
    // or take the microseconds their algorithm needs for its next request.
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
    for (std::size_t k : round) {
      Slot& slot = slots_[k];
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
      slot.answered.notify_one();
    }
    if (failure) failure_ = failure;
    ++rounds_;
    candidates_ += xs.size();
    simulation_cpu_seconds_ += cpu;
  }
}

void Rendezvous::abort(std::exception_ptr failure) {
  const std::lock_guard<std::mutex> lock(mutex_);
  failure_ = failure;
  for (Slot& slot : slots_) {
    if (!slot.pending) continue;
    slot.failed = true;
    slot.pending = false;
    slot.answered.notify_one();
  }
  waiting_ = 0;
  uncached_waiting_ = 0;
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
  std::exception_ptr failure;
  for (std::size_t k = 0; k < runs; ++k) {
    try {
      pool.emplace_back([&, k] {
        try {
          work(k);
        } catch (...) {
          failures[k] = std::current_exception();
        }
        rendezvous.finish();
      });
    } catch (const std::system_error& e) {
      // Out of threads (a limit of the process or the system): every run needs its own, so
      // the runs already started are stopped at their next request and the error is thrown.
      failure = std::make_exception_ptr(std::runtime_error(
          "runs side by side: cannot start a thread for run " + std::to_string(k + 1) + " of " +
          std::to_string(runs) + ": " + e.what()));
      rendezvous.abort(failure);
      for (std::size_t j = k; j < runs; ++j) rendezvous.finish();  // never started
      break;
    }
  }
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
