// MpiExecutor (fopid/tuner/mpi.hpp) under mpirun: run() returns the same doubles as a
// ThreadExecutor for chunked jobs, whatever the rank count (ctest runs it with -np 1 and
// -np 2); an exception in a chunk on any rank is thrown on every rank with the same kind and
// message; ranks out of lockstep and different launch fingerprints are refused on every rank.
// Every rank runs every test (each test is collective); only rank 0 prints, and the exit code
// is the worst over the ranks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "fopid/tuner/executor.hpp"
#include "fopid/tuner/mpi.hpp"

namespace {

using fopid::tuner::JobChunk;
using fopid::tuner::MpiExecutor;
using fopid::tuner::ThreadExecutor;

const MpiExecutor* g_mpi = nullptr;

// A chunk writing values that depend on the job index and the column only, with a chunk-level
// term (the first job of the chunk) that would show a chunk boundary placed differently.
JobChunk indexed_body(std::size_t width, std::size_t chunk) {
  return [width, chunk](std::size_t begin, std::size_t end, double* row) {
    EXPECT_EQ(begin % chunk, 0u);
    EXPECT_LE(end - begin, chunk);
    for (std::size_t j = begin; j < end; ++j) {
      for (std::size_t c = 0; c < width; ++c) {
        row[(j - begin) * width + c] =
            std::sin(0.37 * static_cast<double>(j) + static_cast<double>(c)) +
            1e-3 * static_cast<double>(begin);
      }
    }
  };
}

TEST(MpiExecutor, MatchesThreadExecutorForChunkedJobs) {
  const MpiExecutor& mpi = *g_mpi;
  struct Case {
    std::size_t jobs, width, chunk;
  };
  // Empty, fewer chunks than ranks, one chunk, uneven last chunk, chunk 0 (taken as 1), and a
  // GWO-sized batch (30 candidates × 3 variants in chunks of 4 lanes × 3 variants).
  const std::vector<Case> cases = {{0, 3, 4},  {1, 2, 8},    {5, 1, 8},  {7, 3, 2},
                                   {17, 4, 0}, {90, 27, 12}, {31, 1, 1}, {64, 5, 8}};
  for (const Case& c : cases) {
    for (int threads : {1, 2}) {
      const std::vector<double> expected = ThreadExecutor{1}.run(
          c.jobs, c.width, c.chunk, indexed_body(c.width, c.chunk ? c.chunk : 1));
      const MpiExecutor with_threads{threads};
      const std::vector<double> got =
          with_threads.run(c.jobs, c.width, c.chunk, indexed_body(c.width, c.chunk ? c.chunk : 1));
      ASSERT_EQ(got.size(), c.jobs * c.width);
      for (std::size_t i = 0; i < got.size(); ++i) {
        ASSERT_EQ(got[i], expected[i]) << "jobs " << c.jobs << " width " << c.width << " chunk "
                                       << c.chunk << " threads " << threads << " index " << i;
      }
    }
  }
  EXPECT_EQ(mpi.name(), "mpi");
  EXPECT_GE(mpi.ranks(), 1);
}

TEST(MpiExecutor, EachRankRunsOnlyItsBlockOfChunks) {
  const MpiExecutor& mpi = *g_mpi;
  // Chunks of 3 jobs; each job records the rank that ran it.
  const std::size_t jobs = 20, chunk = 3, chunks = 7;
  const std::vector<double> who =
      mpi.run(jobs, 1, chunk, [&](std::size_t b, std::size_t e, double* row) {
        for (std::size_t j = b; j < e; ++j) row[j - b] = mpi.rank();
      });
  for (int r = 0; r < mpi.ranks(); ++r) {
    const auto [first, last] = MpiExecutor::chunk_block(chunks, r, mpi.ranks());
    for (std::size_t j = first * chunk; j < std::min(jobs, last * chunk); ++j) {
      EXPECT_EQ(who[j], r) << "job " << j;
    }
  }
  // The blocks tile the chunks: contiguous, balanced within one chunk.
  std::size_t next = 0;
  for (int r = 0; r < 5; ++r) {
    const auto [first, last] = MpiExecutor::chunk_block(12, r, 5);
    EXPECT_EQ(first, next);
    EXPECT_TRUE(last - first == 2 || last - first == 3);
    next = last;
  }
  EXPECT_EQ(next, 12u);
}

TEST(MpiExecutor, AChunkFailingOnOneRankThrowsTheSameErrorOnEveryRank) {
  const MpiExecutor& mpi = *g_mpi;
  const int last = mpi.ranks() - 1;
  // Job 15 of 16 is in the last rank's block; only that rank throws.
  try {
    mpi.run(16, 1, 2, [&](std::size_t b, std::size_t, double*) {
      if (b == 14) throw std::invalid_argument("bad gain at job 14");
    });
    ADD_FAILURE() << "no exception on rank " << mpi.rank();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bad gain at job 14"), std::string::npos) << e.what();
    if (mpi.rank() != last) {
      EXPECT_NE(std::string(e.what()).find("(rank " + std::to_string(last) + ")"),
                std::string::npos)
          << e.what();
    }
  }
  // Several ranks fail: the lowest failing rank's error, as std::runtime_error elsewhere.
  try {
    mpi.run(16, 1, 2, [&](std::size_t, std::size_t, double*) {
      throw std::runtime_error("simulation failed on rank " + std::to_string(mpi.rank()));
    });
    ADD_FAILURE() << "no exception on rank " << mpi.rank();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("simulation failed on rank 0"), std::string::npos)
        << e.what();
  }
  // And the executor is usable afterwards.
  const std::vector<double> after = mpi.run(
      4, 1, 1, [](std::size_t b, std::size_t, double* row) { row[0] = static_cast<double>(b); });
  EXPECT_EQ(after, (std::vector<double>{0, 1, 2, 3}));
}

TEST(MpiExecutor, RanksOutOfLockstepAreRefusedOnEveryRank) {
  const MpiExecutor& mpi = *g_mpi;
  if (mpi.ranks() < 2) GTEST_SKIP() << "needs 2 ranks";
  const std::size_t jobs = mpi.rank() == 0 ? 10 : 11;
  try {
    mpi.run(jobs, 1, 2, [](std::size_t, std::size_t, double*) {});
    ADD_FAILURE() << "no exception on rank " << mpi.rank();
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("out of lockstep"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("jobs differs (10 to 11)"), std::string::npos) << e.what();
  }
}

TEST(MpiExecutor, DifferentFingerprintsAreAWrongLaunchOnEveryRank) {
  const MpiExecutor& mpi = *g_mpi;
  EXPECT_NO_THROW(mpi.require_same("options", "fopid tune a.yaml --seed 1"));
  if (mpi.ranks() < 2) GTEST_SKIP() << "needs 2 ranks";
  const std::string mine = mpi.rank() == 0 ? "--seed 1" : "--seed 2";
  try {
    mpi.require_same("options", mine);
    ADD_FAILURE() << "no exception on rank " << mpi.rank();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("wrong MPI launch: the options of rank(s) 1 differ"),
              std::string::npos)
        << e.what();
  }
}

TEST(MpiExecutor, CollectiveHelpers) {
  const MpiExecutor& mpi = *g_mpi;
  EXPECT_EQ(mpi.broadcast(mpi.rank() == 0 ? 42 : -1), 42);
  EXPECT_EQ(mpi.max_over_ranks(mpi.rank()), mpi.ranks() - 1);
  EXPECT_EQ(mpi.min_over_ranks(mpi.rank()), 0);
  const std::vector<int> odd = mpi.ranks_where(mpi.rank() % 2 == 1);
  EXPECT_EQ(odd.size(), static_cast<std::size_t>(mpi.ranks() / 2));
}

TEST(MpiExecutor, ConcurrentRunIsRefused) {
  const MpiExecutor& mpi = *g_mpi;
  // A body that calls run() again from inside a run: the in-run guard fires on this rank
  // without any collective (so it cannot hang), then the outer run completes.
  std::string inner;
  bool ran = false;
  mpi.run(1, 1, 1, [&](std::size_t, std::size_t, double* row) {
    ran = true;
    try {
      mpi.run(1, 1, 1, [](std::size_t, std::size_t, double*) {});
    } catch (const std::logic_error& e) {
      inner = e.what();
    }
    row[0] = 1.0;
  });
  EXPECT_EQ(mpi.ranks_where(ran).size(), 1u);  // the one chunk ran on one rank
  if (ran) {
    EXPECT_NE(inner.find("called concurrently"), std::string::npos) << inner;
  }
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  int code = 0;
  {
    const fopid::tuner::MpiSession session;
    const MpiExecutor mpi{1};
    g_mpi = &mpi;
    if (mpi.rank() != 0) {
      auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
      delete listeners.Release(listeners.default_result_printer());
    }
    code = RUN_ALL_TESTS();
    code = static_cast<int>(mpi.max_over_ranks(code));  // a failure on any rank fails all
    g_mpi = nullptr;
  }
  return code;
}
