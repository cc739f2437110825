// Internal: what the commands that run under mpirun (`fopid tune`, `fopid evaluate`) share:
// stderr in whole lines prefixed by rank, and the collective start that checks every rank got
// the same launch. See fopid/tuner/mpi.hpp for the executor and docs/scaling.md for the rules.
#pragma once

#include <filesystem>
#include <optional>
#include <ostream>
#include <streambuf>
#include <string>
#include <vector>

#include "fopid/scenario.hpp"
#include "fopid/tuner/mpi.hpp"
#include "fopid/tuner/problem.hpp"

namespace fopid::tuner::detail {

// Under mpirun, stderr in whole lines, those of ranks other than 0 prefixed "[rank r] ", so
// that the ranks' messages do not interleave mid-line and say where they come from.
class RankLines : public std::streambuf {
 public:
  RankLines(std::ostream& to, int rank);
  ~RankLines() override;

 protected:
  int_type overflow(int_type c) override;
  std::streamsize xsputn(const char* s, std::streamsize n) override;
  int sync() override;

 private:
  void flush_line();
  std::ostream& to_;
  std::string prefix_, line_;
};

// The streams of a command on this rank: `out` is the given stdout on rank 0 (and without MPI)
// and discards elsewhere (the other ranks' progress and summary); `err` is the given stderr,
// under MPI in whole lines prefixed by rank (RankLines).
class RankStreams {
 public:
  RankStreams(const MpiExecutor* mpi, std::ostream& out, std::ostream& err);
  RankStreams(const RankStreams&) = delete;
  RankStreams& operator=(const RankStreams&) = delete;

  bool root() const { return root_; }
  std::ostream& out() { return root_ ? out_ : silent_; }
  std::ostream& err() { return lines_ ? rank_err_ : err_; }

 private:
  bool root_;
  std::ostream& out_;
  std::ostream& err_;
  std::ostream silent_{nullptr};
  std::optional<RankLines> lines_;
  std::ostream rank_err_{nullptr};
};

// Under mpirun, the collective start of a run, on every rank, given this rank's exit code so
// far (kExitOk if its scenario and inputs loaded):
//   - every rank loaded its inputs (else those that did say which did not);
//   - the launch is the same everywhere: the command line, the bytes of every file in `inputs`
//     and the dynamics code (a fingerprint);
//   - the batch width is rank 0's (FOPID_SIMD or the processor may differ per node; refused if
//     a rank cannot run it), written to problem.batch_lanes.
// Returns the exit code, the same on every rank.
int start_on_ranks(const MpiExecutor& mpi, int code, const std::string& command_line,
                   const std::vector<std::filesystem::path>& inputs, const Scenario* scenario,
                   ProblemOptions& problem, std::ostream& err);

}  // namespace fopid::tuner::detail
