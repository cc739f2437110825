// The tuner's evaluations over MPI ranks (OpenMPI): `mpirun -np N fopid tune ...`.
//
// SPMD: every rank runs the whole, deterministic search in lockstep and calls
// MpiExecutor::run() with the same arguments in the same order. Each call hands out the chunks
// of the batch (executor.hpp: chunk boundaries depend only on `jobs` and `chunk`) to the ranks
// by a fixed rule, contiguous blocks of chunks, rank r the chunks [⌊r·C/R⌋, ⌊(r+1)·C/R⌋) of C
// chunks over R ranks; each rank runs its block on its threads (parallel_for) and one
// MPI_Allgatherv gives every rank all the doubles. A chunk's output depends only on its indices,
// so the result is that of a ThreadExecutor for any rank and thread count.
//
// Failure handling, all collective so that no rank is left waiting in a collective:
//   - an exception in a chunk: before the exchange one MPI_Allreduce tells every rank which
//     ranks failed; the lowest failing rank's exception (kind and message) is broadcast and
//     every rank throws it (std::invalid_argument for bad input, exit code 2, else
//     std::runtime_error; the failing rank rethrows its own exception object);
//   - the same MPI_Allreduce checks the ranks are in lockstep (call number, jobs, width,
//     chunk): a mismatch throws std::logic_error on every rank instead of mixing batches;
//   - a rank that dies (a crash, a kill, the test hook below) ends the whole job: OpenMPI's
//     mpirun notices the lost process, prints which rank ended and how, kills the others and
//     exits non-zero (MPI_ERRORS_ARE_FATAL, OpenMPI's default);
//   - require_same() compares a fingerprint of the launch (the command line and the scenario) so
//     that a wrong launch is refused on every rank before the search starts.
//
// Test hook (test-only; tests/mpi): FOPID_TEST_MPI_ABORT_RANK=r makes rank r kill itself with
// SIGKILL at the start of its run() call number FOPID_TEST_MPI_ABORT_AFTER + 1 (default 0: the
// first call), after a line on stderr. Unset, it costs nothing.
//
// Usage
//   if (fopid::tuner::MpiSession::launched_by_mpirun()) {
//     fopid::tuner::MpiSession session;                // MPI_Init_thread ... MPI_Finalize
//     auto mpi = std::make_shared<const fopid::tuner::MpiExecutor>(/*threads=*/2);
//     mpi->require_same("launch", command_line + scenario_text);
//     options.problem.executor = mpi;                   // every evaluation over the ranks
//     ...                                               // only mpi->rank() == 0 writes files
//   }
//
// MPI is initialised only under mpirun: a singleton MPI_Init costs about 0.9 s here (OpenMPI
// 4.1 starts its runtime), which `fopid tune` without mpirun does not pay.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "fopid/tuner/executor.hpp"

namespace fopid::tuner {

// MPI_Init_thread (MPI_THREAD_SERIALIZED: only one thread at a time calls MPI; the chunk
// threads never do) on construction and MPI_Finalize on destruction. MPI can be initialised
// once per process: a second session after the first one ended throws std::logic_error; a
// session while MPI is already initialised (by the process's own code) leaves it alone.
class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  // True when this process was started by mpirun / mpiexec: OpenMPI's OMPI_COMM_WORLD_SIZE,
  // PMIx's PMIX_RANK or PMI's PMI_RANK is set in the environment.
  static bool launched_by_mpirun();
  // MPI_Initialized and not yet MPI_Finalized.
  static bool active();

 private:
  bool owner_ = false;  // this session called MPI_Init_thread
};

// The chunks of every run() over the ranks of MPI_COMM_WORLD (a duplicate communicator, so its
// messages never meet the process's other MPI traffic), `threads` threads per rank (0 = all
// cores, resolve_threads). Needs an active MPI (MpiSession; std::logic_error otherwise) and
// must be destroyed before MPI_Finalize. Not for concurrent use: run() from two threads at once
// throws std::logic_error (the ranks would pair up different batches).
class MpiExecutor final : public Executor {
 public:
  explicit MpiExecutor(int threads = 0);
  ~MpiExecutor() override;
  MpiExecutor(const MpiExecutor&) = delete;
  MpiExecutor& operator=(const MpiExecutor&) = delete;

  std::vector<double> run(std::size_t jobs, std::size_t width, std::size_t chunk,
                          const JobChunk& body) const override;
  int rank() const override { return rank_; }
  int ranks() const override { return ranks_; }
  int threads() const override { return threads_; }
  std::string name() const override { return "mpi"; }

  // The chunks [first, last) of `chunks` that `rank` of `ranks` runs (the fixed rule above).
  static std::pair<std::size_t, std::size_t> chunk_block(std::size_t chunks, int rank, int ranks);

  // Collective: throws std::invalid_argument on every rank when the SHA-256 of `fingerprint`
  // is not the same on all ranks; the message names `what` and the ranks that differ from
  // rank 0.
  void require_same(const std::string& what, const std::string& fingerprint) const;
  // Collective: rank 0's value, on every rank.
  long long broadcast(long long value) const;
  // Collective: the largest and the smallest value over the ranks.
  long long max_over_ranks(long long value) const;
  long long min_over_ranks(long long value) const;
  // Collective: the ranks where `flag` is true, ascending (the same list on every rank).
  std::vector<int> ranks_where(bool flag) const;

 private:
  struct Comm;
  std::unique_ptr<Comm> comm_;
  int threads_ = 1;
  int rank_ = 0;
  int ranks_ = 1;
  // The test hook (see above): the rank that dies and after how many calls; -1 = none.
  int abort_rank_ = -1;
  long long abort_after_ = 0;
};

}  // namespace fopid::tuner
