// See fopid/tuner/mpi.hpp.
#include "fopid/tuner/mpi.hpp"

#include <mpi.h>

#include <algorithm>
#include <atomic>
#include <climits>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <iostream>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

#include "fopid/scenario.hpp"
#include "fopid/tuner/parallel.hpp"
#include "rdyn/io.hpp"
#include "rdyn/urdf_chain.hpp"

namespace fopid::tuner {

namespace {

// MPI_Finalize was called by a session of this process: MPI cannot start again.
std::atomic<bool> g_finalized_by_session{false};

void check(int code, const char* what) {
  if (code == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  MPI_Error_string(code, text, &length);
  throw std::runtime_error(std::string("MPI: ") + what + " failed: " + std::string(text, length));
}

// The kind of exception a failing chunk threw, so that the other ranks throw the same kind (and
// `fopid tune` exits with the same code on every rank).
enum class FailureKind : long long { kBadInput = 1, kOther = 2 };

FailureKind kind_of(const std::exception_ptr& e, std::string* message) {
  try {
    std::rethrow_exception(e);
  } catch (const ScenarioError& x) {
    *message = x.what();
    return FailureKind::kBadInput;
  } catch (const rdyn::ModelError& x) {
    *message = x.what();
    return FailureKind::kBadInput;
  } catch (const std::invalid_argument& x) {
    *message = x.what();
    return FailureKind::kBadInput;
  } catch (const std::exception& x) {
    *message = x.what();
    return FailureKind::kOther;
  } catch (...) {
    *message = "unknown failure";
    return FailureKind::kOther;
  }
}

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return fallback;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  if (*end != '\0' || x < 0 || x > INT_MAX) {
    throw std::invalid_argument(std::string(name) + ": expected a count >= 0, got '" + v + "'");
  }
  return static_cast<int>(x);
}

}  // namespace

bool MpiSession::launched_by_mpirun() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}

bool MpiSession::active() {
  int initialized = 0, finalized = 0;
  MPI_Initialized(&initialized);
  MPI_Finalized(&finalized);
  return initialized != 0 && finalized == 0;
}

MpiSession::MpiSession() {
  int initialized = 0, finalized = 0;
  MPI_Initialized(&initialized);
  MPI_Finalized(&finalized);
  if (finalized != 0 || g_finalized_by_session.load()) {
    throw std::logic_error("MPI: already finalised in this process (MPI starts once per process)");
  }
  if (initialized != 0) return;  // someone else's; they finalise it
  int provided = 0;
  check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided), "MPI_Init_thread");
  owner_ = true;
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    g_finalized_by_session.store(true);
    owner_ = false;
    throw std::runtime_error("MPI: the library does not support MPI_THREAD_SERIALIZED");
  }
}

MpiSession::~MpiSession() {
  if (!owner_) return;
  MPI_Finalize();
  g_finalized_by_session.store(true);
}

struct MpiExecutor::Comm {
  MPI_Comm comm = MPI_COMM_NULL;
  // run() calls so far (the lockstep check and the test hook); the in-run guard.
  mutable long long calls = 0;
  mutable std::atomic<bool> busy{false};
};

MpiExecutor::MpiExecutor(int threads) : comm_(std::make_unique<Comm>()) {
  if (!MpiSession::active()) {
    throw std::logic_error("MpiExecutor: MPI is not initialised (create an MpiSession first)");
  }
  threads_ = resolve_threads(threads);
  check(MPI_Comm_dup(MPI_COMM_WORLD, &comm_->comm), "MPI_Comm_dup");
  MPI_Comm_rank(comm_->comm, &rank_);
  MPI_Comm_size(comm_->comm, &ranks_);
  // Test-only: see mpi.hpp. Read once; a malformed value is refused on every rank alike.
  abort_rank_ = std::getenv("FOPID_TEST_MPI_ABORT_RANK") == nullptr
                    ? -1
                    : env_int("FOPID_TEST_MPI_ABORT_RANK", -1);
  abort_after_ = env_int("FOPID_TEST_MPI_ABORT_AFTER", 0);
}

MpiExecutor::~MpiExecutor() {
  if (comm_ && comm_->comm != MPI_COMM_NULL && MpiSession::active()) MPI_Comm_free(&comm_->comm);
}

std::pair<std::size_t, std::size_t> MpiExecutor::chunk_block(std::size_t chunks, int rank,
                                                             int ranks) {
  // ⌊r·C/R⌋ without overflow for any realistic C (C < 2^40, R < 2^20).
  const auto edge = [&](int r) {
    return static_cast<std::size_t>(static_cast<unsigned __int128>(chunks) *
                                    static_cast<unsigned>(r) / static_cast<unsigned>(ranks));
  };
  return {edge(rank), edge(rank + 1)};
}

std::vector<double> MpiExecutor::run(std::size_t jobs, std::size_t width, std::size_t chunk,
                                     const JobChunk& body) const {
  if (comm_->busy.exchange(true)) {
    throw std::logic_error(
        "MpiExecutor::run: called concurrently (the ranks must run batches in "
        "the same order)");
  }
  struct Release {
    std::atomic<bool>& flag;
    ~Release() { flag.store(false); }
  } release{comm_->busy};
  const long long call = ++comm_->calls;
  if (rank_ == abort_rank_ && call > abort_after_) {
    // One write(2) of the whole line: std::cerr is unbuffered and writes each piece apart, and
    // mpirun then interleaves the pieces with another rank's progress output (seen in about 1
    // of 5 runs of MpiTune.ARankDyingMidRunEndsTheJobWithAnError).
    const std::string line = "FOPID_TEST_MPI_ABORT_RANK: rank " + std::to_string(rank_) +
                             " kills itself at batch " + std::to_string(call) + " (test hook)\n";
    [[maybe_unused]] const ssize_t written = ::write(STDERR_FILENO, line.data(), line.size());
    ::raise(SIGKILL);
  }
  if (chunk == 0) chunk = 1;
  const std::size_t chunks = (jobs + chunk - 1) / chunk;
  const auto [first, last] = chunk_block(chunks, rank_, ranks_);

  std::vector<double> out(jobs * width);
  std::exception_ptr failure;
  try {
    // The lambda captures `start`, not the structured binding (which clang 14 cannot capture).
    const std::size_t start = first;
    parallel_for(last - first, threads_, [&](std::size_t k) {
      const std::size_t begin = (start + k) * chunk;
      const std::size_t end = std::min(jobs, begin + chunk);
      body(begin, end, out.data() + begin * width);
    });
  } catch (...) {
    failure = std::current_exception();  // parallel_for's first one, after all threads joined
  }

  // One reduction: the lockstep check (max and −min of the call's arguments agree) and the
  // lowest failing rank (ranks_ if none).
  constexpr int kFields = 5;
  const long long mine[kFields] = {call, static_cast<long long>(jobs),
                                   static_cast<long long>(width), static_cast<long long>(chunk),
                                   failure ? -static_cast<long long>(rank_) : -ranks_};
  long long both[2 * kFields];
  for (int k = 0; k < kFields; ++k) {
    both[k] = mine[k];
    both[kFields + k] = -mine[k];
  }
  long long reduced[2 * kFields];
  check(MPI_Allreduce(both, reduced, 2 * kFields, MPI_LONG_LONG, MPI_MAX, comm_->comm),
        "MPI_Allreduce");
  for (int k = 0; k < kFields - 1; ++k) {
    if (reduced[k] != -reduced[kFields + k]) {
      static constexpr const char* kNames[] = {"call number", "jobs", "width", "chunk"};
      throw std::logic_error("MPI: the ranks are out of lockstep at batch " + std::to_string(call) +
                             ": " + kNames[k] + " differs (" +
                             std::to_string(-reduced[kFields + k]) + " to " +
                             std::to_string(reduced[k]) + "); every rank must run the same search");
    }
  }
  const long long failed_rank = -reduced[kFields - 1];
  if (failed_rank < ranks_) {
    // The lowest failing rank's kind and message, on every rank.
    std::string message;
    long long head[2] = {0, 0};
    if (rank_ == failed_rank) {
      head[0] = static_cast<long long>(kind_of(failure, &message));
      head[1] = static_cast<long long>(message.size());
    }
    const int root = static_cast<int>(failed_rank);
    check(MPI_Bcast(head, 2, MPI_LONG_LONG, root, comm_->comm), "MPI_Bcast");
    message.resize(static_cast<std::size_t>(head[1]));
    check(MPI_Bcast(message.data(), static_cast<int>(head[1]), MPI_CHAR, root, comm_->comm),
          "MPI_Bcast");
    if (rank_ == failed_rank) std::rethrow_exception(failure);
    const std::string what = message + " (rank " + std::to_string(root) + ")";
    if (head[0] == static_cast<long long>(FailureKind::kBadInput)) {
      throw std::invalid_argument(what);
    }
    throw std::runtime_error(what);
  }

  // Every rank's block, in place: block r is jobs [⌊r·C/R⌋·chunk, ⌊(r+1)·C/R⌋·chunk) ∩ [0, jobs).
  std::vector<int> counts(static_cast<std::size_t>(ranks_)), displs(counts.size());
  for (int r = 0; r < ranks_; ++r) {
    const auto [f, l] = chunk_block(chunks, r, ranks_);
    const std::size_t b = std::min(jobs, f * chunk) * width;
    const std::size_t e = std::min(jobs, l * chunk) * width;
    if (e > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
      throw std::length_error("MpiExecutor::run: batch too large for one MPI_Allgatherv");
    }
    counts[static_cast<std::size_t>(r)] = static_cast<int>(e - b);
    displs[static_cast<std::size_t>(r)] = static_cast<int>(b);
  }
  check(MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, out.data(), counts.data(), displs.data(),
                       MPI_DOUBLE, comm_->comm),
        "MPI_Allgatherv");
  return out;
}

void MpiExecutor::require_same(const std::string& what, const std::string& fingerprint) const {
  const std::string hex = rdyn::sha256_hex(fingerprint);
  // The first 16 hex digits (64 bits) are plenty to tell launches apart.
  const unsigned long long mine = std::stoull(hex.substr(0, 16), nullptr, 16);
  std::vector<unsigned long long> all(static_cast<std::size_t>(ranks_));
  check(MPI_Allgather(&mine, 1, MPI_UNSIGNED_LONG_LONG, all.data(), 1, MPI_UNSIGNED_LONG_LONG,
                      comm_->comm),
        "MPI_Allgather");
  std::string differ;
  for (int r = 1; r < ranks_; ++r) {
    if (all[static_cast<std::size_t>(r)] != all[0]) {
      differ += (differ.empty() ? "" : ", ") + std::to_string(r);
    }
  }
  if (!differ.empty()) {
    // The dynamics differ most often because one node could not JIT-compile (no compiler, a
    // cache it cannot write) and fell back to the templated algorithms: its warning went to
    // its own stderr, which only rank 0's reaches the user, so the message says where to look.
    throw std::invalid_argument(
        "wrong MPI launch: the " + what + " of rank(s) " + differ +
        " differ from rank 0's (every rank must run the same command on the same files; "
        "dynamics differ when a rank's JIT cannot compile and it falls back to the templated "
        "algorithms: every node needs the C++ compiler and a writable FOPID_CACHE_DIR, or run "
        "all with --no-jit)");
  }
}

long long MpiExecutor::broadcast(long long value) const {
  check(MPI_Bcast(&value, 1, MPI_LONG_LONG, 0, comm_->comm), "MPI_Bcast");
  return value;
}

long long MpiExecutor::max_over_ranks(long long value) const {
  long long out = 0;
  check(MPI_Allreduce(&value, &out, 1, MPI_LONG_LONG, MPI_MAX, comm_->comm), "MPI_Allreduce");
  return out;
}

long long MpiExecutor::min_over_ranks(long long value) const {
  long long out = 0;
  check(MPI_Allreduce(&value, &out, 1, MPI_LONG_LONG, MPI_MIN, comm_->comm), "MPI_Allreduce");
  return out;
}

std::vector<int> MpiExecutor::ranks_where(bool flag) const {
  const int mine = flag ? 1 : 0;
  std::vector<int> all(static_cast<std::size_t>(ranks_));
  check(MPI_Allgather(&mine, 1, MPI_INT, all.data(), 1, MPI_INT, comm_->comm), "MPI_Allgather");
  std::vector<int> out;
  for (int r = 0; r < ranks_; ++r) {
    if (all[static_cast<std::size_t>(r)] != 0) out.push_back(r);
  }
  return out;
}

}  // namespace fopid::tuner
