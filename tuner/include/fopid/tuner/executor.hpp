// Where a tuning run's evaluations execute: a batch of independent jobs, each writing a fixed
// number of doubles, spread over threads (ThreadExecutor) or over MPI ranks and their threads
// (an MPI executor, fopid/tuner/mpi.hpp when built with MPI).
//
// A job is one simulation: a candidate gain set on one plant (the nominal plant, or one variant
// of a robust objective). Jobs are handed out in chunks of `chunk` consecutive indices, the unit
// of a batched simulation (fopid/batch_simulator.hpp); the chunk boundaries depend only on
// `jobs` and `chunk`, never on the thread or rank count. A chunk's output must depend only on
// its indices, so run() returns the same doubles for any thread or rank count.
//
// Usage
//   const fopid::tuner::ThreadExecutor threads{2};
//   const std::vector<double> out = threads.run(n, /*width=*/1, /*chunk=*/8,
//       [&](std::size_t begin, std::size_t end, double* row) {
//         for (std::size_t j = begin; j < end; ++j) row[j - begin] = cost(j);
//       });
//
// Every rank of an MPI run calls run() with the same arguments, in the same order (the tuner is
// deterministic, so every rank follows the same search); every rank receives all the results.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace fopid::tuner {

// Writes the results of jobs [begin, end) to out[0 .. (end − begin) · width).
using JobChunk = std::function<void(std::size_t begin, std::size_t end, double* out)>;

class Executor {
 public:
  virtual ~Executor() = default;
  // The jobs · width results, job-major. The first exception thrown by a chunk is rethrown
  // (on every rank, for an MPI executor) after the others have finished.
  virtual std::vector<double> run(std::size_t jobs, std::size_t width, std::size_t chunk,
                                  const JobChunk& body) const = 0;
  // This process's rank and the number of processes: 0 and 1 without MPI. Only rank 0 writes
  // files and prints.
  virtual int rank() const { return 0; }
  virtual int ranks() const { return 1; }
  // Threads per process (resolved: at least 1).
  virtual int threads() const = 0;
  // "threads" or "mpi", for result.json and the logs.
  virtual std::string name() const = 0;
};

// The chunks on `threads` threads of this process (0 = all cores, as resolve_threads).
class ThreadExecutor final : public Executor {
 public:
  explicit ThreadExecutor(int threads = 0);
  std::vector<double> run(std::size_t jobs, std::size_t width, std::size_t chunk,
                          const JobChunk& body) const override;
  int threads() const override { return threads_; }
  std::string name() const override { return "threads"; }

 private:
  int threads_;
};

using ExecutorPtr = std::shared_ptr<const Executor>;

}  // namespace fopid::tuner
