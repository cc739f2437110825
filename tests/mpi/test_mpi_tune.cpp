// `mpirun -np N fopid tune` on localhost (tests/mpi/CMakeLists.txt has the mpirun flags): the
// result is the same for 1 and 2 ranks and 1 and 2 threads, and the same as without mpirun
// (result.json equal apart from the timing and the `parallel` record); a wrong launch (ranks
// given different options or a scenario one rank cannot read) is refused on every rank with a
// non-zero exit; a rank that dies mid-run (the test-only FOPID_TEST_MPI_ABORT_RANK hook) ends
// the job with a non-zero exit and mpirun's message, within a bounded time. Every command runs
// in its own process group under a deadline, killed if it is exceeded (a hang fails the test).
// `mpirun -np N fopid evaluate` shares the candidates out and writes the CSV of a run without
// mpirun, once.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

extern char** environ;

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using nlohmann::ordered_json;

const fs::path kFopid = fs::path(FOPID_BIN_DIR) / "fopid";
const fs::path kScenario = fs::path(FOPID_SOURCE_DIR) / "scenarios" / "tune_quick.yaml";

// mpirun and its flags (FOPID_MPIRUN: the executable, then the flags, separated by '|').
std::vector<std::string> mpirun(int np) {
  std::vector<std::string> args;
  std::stringstream s(FOPID_MPIRUN);
  for (std::string item; std::getline(s, item, '|');) args.push_back(item);
  args.insert(args.begin() + 1, {"-np", std::to_string(np)});
  return args;
}

// A small budget: 8 wolves × 4 iterations + the initial pack, and 25 refinement simulations.
std::vector<std::string> tune_args(const fs::path& out, int threads) {
  return {kFopid.string(),
          "tune",
          kScenario.string(),
          "--pop",
          "8",
          "--iters",
          "4",
          "--refine-evals",
          "25",
          "--threads",
          std::to_string(threads),
          "--out",
          out.string(),
          "--seed",
          "3"};
}

struct Outcome {
  int code = 0;  // the exit code, 128 + signal, or -1 if the deadline killed it
  double seconds = 0;
  std::string log;  // stdout and stderr
};

// Runs `args` with stdout + stderr to a file, in a new process group, at most `deadline`.
Outcome launch(const std::vector<std::string>& args, const fs::path& log,
               std::chrono::seconds deadline = std::chrono::seconds(60)) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attributes, 0);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const auto start = Clock::now();
  const int rc = posix_spawnp(&pid, argv[0], &actions, &attributes, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  Outcome r;
  if (rc != 0) {
    r.code = -2;
    return r;
  }
  int status = 0;
  while (true) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      break;
    }
    if (Clock::now() - start > deadline) {
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      r.code = -1;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  std::ifstream in(log);
  r.log.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return r;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// result.json without what may differ between runs: the wall times, the thread count and the
// `parallel` record.
ordered_json comparable(const fs::path& file) {
  std::ifstream in(file);
  ordered_json j = ordered_json::parse(in);
  std::vector<ordered_json*> stack{&j};
  while (!stack.empty()) {
    ordered_json* node = stack.back();
    stack.pop_back();
    if (node->is_object()) {
      node->erase("wall_seconds");
      for (auto& [key, value] : node->items()) stack.push_back(&value);
    } else if (node->is_array()) {
      for (auto& value : *node) stack.push_back(&value);
    }
  }
  j.erase("threads");
  j.erase("parallel");
  return j;
}

class MpiTune : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "fopid_mpi_XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    // The sanitizer build: OpenMPI's allocations left at exit are not fopid's leaks
    // (tests/mpi/CMakeLists.txt); the other ASan options stay as given.
    const char* asan = std::getenv("ASAN_OPTIONS");
    const std::string options = std::string(asan != nullptr ? asan : "") + ":detect_leaks=0";
    ::setenv("ASAN_OPTIONS", options.c_str(), 1);
    ::unsetenv("FOPID_TEST_MPI_ABORT_RANK");
    ::unsetenv("FOPID_TEST_MPI_ABORT_AFTER");
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path dir_;
};

TEST_F(MpiTune, SameResultForAnyRankAndThreadCountAndWithoutMpirun) {
  struct Launch {
    int ranks;  // 0: without mpirun
    int threads;
  };
  const std::vector<Launch> launches = {{0, 1}, {1, 2}, {2, 1}, {2, 2}};
  std::vector<ordered_json> results;
  for (const Launch& l : launches) {
    const std::string name = "np" + std::to_string(l.ranks) + "_t" + std::to_string(l.threads);
    const fs::path out = dir_ / name;
    std::vector<std::string> args = l.ranks == 0 ? std::vector<std::string>{} : mpirun(l.ranks);
    const std::vector<std::string> tune = tune_args(out, l.threads);
    args.insert(args.end(), tune.begin(), tune.end());
    const Outcome r = launch(args, dir_ / (name + ".log"));
    ASSERT_EQ(r.code, 0) << name << "\n" << r.log;
    // Only rank 0 prints its summary and writes.
    EXPECT_EQ(count(r.log, "wrote "), 1u) << name << "\n" << r.log;
    std::ifstream in(out / "result.json");
    const ordered_json j = ordered_json::parse(in);
    EXPECT_EQ(j["parallel"]["executor"], l.ranks == 0 ? "threads" : "mpi") << name;
    EXPECT_EQ(j["parallel"]["ranks"], l.ranks == 0 ? 1 : l.ranks) << name;
    EXPECT_EQ(j["parallel"]["threads"], l.threads) << name;
    results.push_back(comparable(out / "result.json"));
  }
  // Not a vacuous comparison: a search happened and its result is a number.
  ASSERT_TRUE(results[0]["best"]["evaluation"]["cost"].is_number());
  EXPECT_EQ(results[0]["global"]["fevals"], 8u * 5u);
  for (std::size_t i = 1; i < results.size(); ++i) {
    EXPECT_EQ(results[i], results[0]) << "launch " << i << " differs:\n"
                                      << ordered_json::diff(results[0], results[i]).dump(1);
  }
}

// With --restarts, the restarts' refinements run side by side (RefineSideBySide), their rounds
// of simulations over the ranks: the same result with and without mpirun.
TEST_F(MpiTune, RestartsRefinedSideBySideGiveTheSameResultOverRanks) {
  std::vector<ordered_json> results;
  for (int ranks : {0, 2}) {
    const std::string name = "restarts_np" + std::to_string(ranks);
    const fs::path out = dir_ / name;
    std::vector<std::string> args = ranks == 0 ? std::vector<std::string>{} : mpirun(ranks);
    const std::vector<std::string> tune = tune_args(out, 1);
    args.insert(args.end(), tune.begin(), tune.end());
    args.insert(args.end(), {"--restarts", "3"});
    const Outcome r = launch(args, dir_ / (name + ".log"));
    ASSERT_EQ(r.code, 0) << name << "\n" << r.log;
    results.push_back(comparable(out / "result.json"));
  }
  ASSERT_EQ(results[0]["restarts"].size(), 3u);
  for (const auto& run : results[0]["restarts"]) EXPECT_TRUE(run["refined_cost"].is_number());
  EXPECT_EQ(results[1], results[0]) << ordered_json::diff(results[0], results[1]).dump(1);
}

TEST_F(MpiTune, RanksGivenDifferentOptionsAreAWrongLaunchOnEveryRank) {
  const fs::path out = dir_ / "out";
  std::vector<std::string> args = mpirun(1);
  std::vector<std::string> first = tune_args(out, 1), second = tune_args(out, 1);
  second.back() = "4";  // --seed 4 on rank 1, 3 on rank 0
  args.insert(args.end(), first.begin(), first.end());
  args.insert(args.end(), {":", "-np", "1"});
  args.insert(args.end(), second.begin(), second.end());
  const Outcome r = launch(args, dir_ / "log");
  EXPECT_GT(r.code, 0) << r.log;
  // Whole lines, rank 1's prefixed.
  const std::string error =
      "error: wrong MPI launch: the command line, scenario file or dynamics of rank(s) 1 differ "
      "from rank 0's";
  EXPECT_EQ(count(r.log, error), 2u) << r.log;
  EXPECT_EQ(count(r.log, "[rank 1] " + error), 1u) << r.log;
  EXPECT_FALSE(fs::exists(out / "result.json"));
}

TEST_F(MpiTune, AScenarioOneRankCannotReadStopsEveryRank) {
  const fs::path out = dir_ / "out";
  std::vector<std::string> args = mpirun(1);
  std::vector<std::string> first = tune_args(out, 1), second = tune_args(out, 1);
  second[2] = (dir_ / "missing.yaml").string();
  args.insert(args.end(), first.begin(), first.end());
  args.insert(args.end(), {":", "-np", "1"});
  args.insert(args.end(), second.begin(), second.end());
  const Outcome r = launch(args, dir_ / "log");
  EXPECT_EQ(r.code, 2) << r.log;
  EXPECT_NE(r.log.find("missing.yaml"), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("error: the run cannot start: rank(s) 1 failed (see their error)\n"),
            std::string::npos)
      << r.log;
  EXPECT_FALSE(fs::exists(out / "result.json"));
}

TEST_F(MpiTune, ARankDyingMidRunEndsTheJobWithAnError) {
  const fs::path out = dir_ / "out";
  std::vector<std::string> args = mpirun(2);
  // The test hook (mpi.hpp): rank 1 kills itself at its fourth batch, inside the global stage.
  ::setenv("FOPID_TEST_MPI_ABORT_RANK", "1", 1);
  ::setenv("FOPID_TEST_MPI_ABORT_AFTER", "3", 1);
  std::vector<std::string> tune = tune_args(out, 1);
  tune[6] = "1000";  // --iters: far longer than the deadline, had the job not ended
  args.insert(args.end(), tune.begin(), tune.end());
  const Outcome r = launch(args, dir_ / "log", std::chrono::seconds(40));
  EXPECT_NE(r.code, -1) << "the job hung (killed after 40 s)\n" << r.log;
  EXPECT_NE(r.code, 0) << r.log;
  EXPECT_LT(r.seconds, 30.0) << r.log;
  EXPECT_NE(r.log.find("rank 1 kills itself at batch 4 (test hook)"), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("signal 9"), std::string::npos) << r.log;  // mpirun names the lost rank
  EXPECT_FALSE(fs::exists(out / "result.json"));
}

// `fopid evaluate` under mpirun: the candidates are shared out over the ranks (each rank
// simulates its block of batches, mpi.hpp), and only rank 0 prints and writes: the same CSV as
// without mpirun.
std::vector<std::string> evaluate_args(const fs::path& candidates, const fs::path& out) {
  return {kFopid.string(), "evaluate",  kScenario.string(), candidates.string(), "--threads", "1",
          "--out",         out.string()};
}

fs::path write_candidates(const fs::path& path, int count) {
  std::ofstream csv(path);
  csv << "kp,ki,kd,lambda,mu\n";
  for (int i = 0; i < count; ++i) {
    csv << 5 + i << "," << 0.5 + 0.1 * i << "," << 2 + 0.25 * i << "," << 0.1 + 0.05 * i << ","
        << 0.9 - 0.05 * i << "\n";
  }
  return path;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST_F(MpiTune, EvaluateSharesTheCandidatesOutAndWritesTheSameCsv) {
  const fs::path candidates = write_candidates(dir_ / "candidates.csv", 13);
  const Outcome alone = launch(evaluate_args(candidates, dir_ / "alone.csv"), dir_ / "alone.log");
  ASSERT_EQ(alone.code, 0) << alone.log;
  std::vector<std::string> args = mpirun(2);
  const std::vector<std::string> evaluate = evaluate_args(candidates, dir_ / "ranks.csv");
  args.insert(args.end(), evaluate.begin(), evaluate.end());
  const Outcome ranks = launch(args, dir_ / "ranks.log");
  ASSERT_EQ(ranks.code, 0) << ranks.log;
  EXPECT_EQ(count(ranks.log, "evaluated 13 candidates"), 1u) << ranks.log;
  EXPECT_EQ(count(ranks.log, "wrote "), 1u) << ranks.log;
  const std::string csv = read_text(dir_ / "alone.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 14);  // the header and 13 rows
  EXPECT_EQ(read_text(dir_ / "ranks.csv"), csv);
}

TEST_F(MpiTune, EvaluateOnRanksGivenDifferentCandidatesIsAWrongLaunch) {
  const fs::path first = write_candidates(dir_ / "first.csv", 4);
  const fs::path second = write_candidates(dir_ / "second.csv", 5);
  std::vector<std::string> args = mpirun(1);
  const std::vector<std::string> a = evaluate_args(first, dir_ / "out.csv"),
                                 b = evaluate_args(second, dir_ / "out.csv");
  args.insert(args.end(), a.begin(), a.end());
  args.insert(args.end(), {":", "-np", "1"});
  args.insert(args.end(), b.begin(), b.end());
  const Outcome r = launch(args, dir_ / "log");
  EXPECT_EQ(r.code, 2) << r.log;
  EXPECT_EQ(count(r.log,
                  "error: wrong MPI launch: the command line, input files or dynamics of "
                  "rank(s) 1 differ from rank 0's"),
            2u)
      << r.log;
  EXPECT_FALSE(fs::exists(dir_ / "out.csv"));
}

}  // namespace
