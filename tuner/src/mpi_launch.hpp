// Internal: what the commands that run under mpirun (`fopid tune`, `fopid evaluate`) share:
// stderr in whole lines prefixed by rank, and the collective start that checks every rank got
// the same launch. See fopid/tuner/mpi.hpp for the executor and docs/scaling.md for the rules.
#pragma once

#include <filesystem>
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
