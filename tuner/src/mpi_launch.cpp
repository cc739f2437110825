// See mpi_launch.hpp.
#include "mpi_launch.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "fopid/batch_simulator.hpp"
#include "fopid/cli.hpp"

namespace fopid::tuner::detail {

namespace {

// The file's bytes ("" if it cannot be read: the loaders report that).
std::string file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

RankLines::RankLines(std::ostream& to, int rank)
    : to_(to), prefix_(rank == 0 ? "" : "[rank " + std::to_string(rank) + "] ") {}

RankLines::~RankLines() {
  flush_line();
}

RankLines::int_type RankLines::overflow(int_type c) {
  if (c == traits_type::eof()) return traits_type::not_eof(c);
  line_ += traits_type::to_char_type(c);
  if (c == '\n') flush_line();
  return c;
}

std::streamsize RankLines::xsputn(const char* s, std::streamsize n) {
  for (std::streamsize i = 0; i < n; ++i) overflow(traits_type::to_int_type(s[i]));
  return n;
}

int RankLines::sync() {
  flush_line();
  return 0;
}

void RankLines::flush_line() {
  if (line_.empty()) return;
  const std::string whole = prefix_ + line_;
  to_.write(whole.data(), static_cast<std::streamsize>(whole.size()));
  to_.flush();
  line_.clear();
}

RankStreams::RankStreams(const MpiExecutor* mpi, std::ostream& out, std::ostream& err)
    : root_(mpi == nullptr || mpi->rank() == 0), out_(out), err_(err) {
  if (mpi != nullptr) {
    lines_.emplace(err, mpi->rank());
    rank_err_.rdbuf(&*lines_);
  }
}

int start_on_ranks(const MpiExecutor& mpi, int code, const std::string& command_line,
                   const std::vector<std::filesystem::path>& inputs, const Scenario* scenario,
                   ProblemOptions& problem, std::ostream& err) {
  const long long worst = mpi.max_over_ranks(code);
  if (worst != kExitOk) {
    if (code == kExitOk) {
      std::string failed;
      for (int r : mpi.ranks_where(false))
        failed += (failed.empty() ? "" : ", ") + std::to_string(r);
      err << "error: the run cannot start: rank(s) " << failed << " failed (see their error)\n";
    } else {
      (void)mpi.ranks_where(true);
    }
    return static_cast<int>(worst);
  }
  try {
    const DynamicsInfo& info = scenario->model->info();
    std::string fingerprint = command_line;
    for (const std::filesystem::path& input : inputs) fingerprint += '\0' + file_bytes(input);
    fingerprint += '\0' + info.code_source + '\0' + info.header_sha256;
    mpi.require_same(inputs.size() > 1 ? "command line, input files or dynamics"
                                       : "command line, scenario file or dynamics",
                     fingerprint);
    const int wanted = problem.batch_lanes == 0 ? default_batch_lanes() : problem.batch_lanes;
    const int width = static_cast<int>(mpi.broadcast(wanted));
    bool runs_here = width == 1;
    for (SimdArch a : supported_simd_archs()) runs_here = runs_here || simd_lanes(a) == width;
    const std::vector<int> cannot = mpi.ranks_where(!runs_here);
    if (!cannot.empty()) {
      std::string list;
      for (int r : cannot) list += (list.empty() ? "" : ", ") + std::to_string(r);
      throw std::invalid_argument("--batch: rank 0 simulates " + std::to_string(width) +
                                  " candidates per batch, which rank(s) " + list +
                                  " cannot (processor or FOPID_SIMD); pass a --batch width every "
                                  "node supports (1 always works)");
    }
    problem.batch_lanes = width;
  } catch (...) {
    return report_exception(err);  // 2, on every rank alike
  }
  return kExitOk;
}

}  // namespace fopid::tuner::detail
