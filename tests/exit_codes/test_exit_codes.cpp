// Exit codes and output folders of the command-line tools, run as child processes.
//
//   0 success, 1 runtime failure (e.g. the output folder cannot be written), 2 bad usage or bad
//   input (README.md). On failure nothing half-written may be left in the output folder: no
//   temporary files of rdyn::write_file_atomically and no truncated results.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const fs::path kBin = FOPID_BIN_DIR;
const fs::path kSource = FOPID_SOURCE_DIR;

// A fresh temporary folder per test, removed afterwards.
class ExitCodes : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "fopid_exit_XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path dir_;
};

// Starts `args` (args[0] is the executable) with stdout and stderr sent to `log`.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

// Waits for `pid` at most `timeout`; kills it and returns -1 on timeout. Returns the exit code,
// or 128 + signal when it was killed by a signal.
int wait_for(pid_t pid, std::chrono::seconds timeout = std::chrono::seconds(60)) {
  const auto deadline = Clock::now() + timeout;
  int status = 0;
  while (true) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0) return -2;
    if (Clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -3;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Runs a tool to completion; `log` receives its output (kept in the test folder).
int run(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = spawn(args, log);
  if (pid < 0) return -4;
  return wait_for(pid);
}

// Names of the entries of `dir` (empty if it does not exist).
std::set<std::string> entries(const fs::path& dir) {
  std::set<std::string> names;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

// True if `path` is a complete JSON document (python3's json module; a truncated file fails).
// When `key` is given (dotted path, e.g. "global.interrupted"), also requires its value to equal
// `value` (a JSON literal, e.g. "true").
bool complete_json(const fs::path& path, const std::string& key = "",
                   const std::string& value = "") {
  std::string check = "import json,sys; d=json.load(open(sys.argv[1]))";
  if (!key.empty()) {
    check +=
        "\nfor k in sys.argv[2].split('.'): d = d[k]\nsys.exit(0 if d == json.loads(sys.argv[3]) "
        "else 1)";
  }
  const pid_t pid = spawn({"/usr/bin/python3", "-c", check, path.string(), key, value},
                          path.string() + ".check.log");
  const bool ok = pid > 0 && wait_for(pid) == 0;
  std::error_code ec;
  fs::remove(path.string() + ".check.log", ec);
  return ok;
}

const std::string kUrdf2dyn = (kBin / "urdf2dyn").string();
const std::string kFopid = (kBin / "fopid").string();
const std::string kModel = (kSource / "models" / "planar_2r.urdf").string();
const std::string kQuick = (kSource / "scenarios" / "tune_quick.yaml").string();

// ---- urdf2dyn ----

TEST_F(ExitCodes, Urdf2dynSuccessIsZero) {
  const fs::path out = dir_ / "out";
  EXPECT_EQ(run({kUrdf2dyn, kModel, "--out", out.string()}, dir_ / "log"), 0)
      << read_text(dir_ / "log");
  EXPECT_EQ(entries(out), std::set<std::string>{"planar_2r.hpp"});
}

TEST_F(ExitCodes, Urdf2dynBadUsageIsTwo) {
  const fs::path out = dir_ / "out";
  EXPECT_EQ(run({kUrdf2dyn}, dir_ / "log"), 2);  // no URDF
  EXPECT_EQ(run({kUrdf2dyn, kModel, "--out", out.string(), "--no-such-option"}, dir_ / "log"), 2);
  EXPECT_EQ(run({kUrdf2dyn, kModel, "--out", out.string(), "--gravity", "1,2"}, dir_ / "log"), 2);
  EXPECT_EQ(run({kUrdf2dyn, kModel, "--out", out.string(), "--name", "class"}, dir_ / "log"), 2);
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(ExitCodes, Urdf2dynBadUrdfIsTwoAndWritesNothing) {
  const fs::path out = dir_ / "out";
  fs::create_directories(out);
  for (const char* bad : {"not_xml.urdf", "truncated.urdf", "zero_axis.urdf", "cycle.urdf"}) {
    const fs::path urdf = kSource / "tests" / "data" / "bad_urdf" / bad;
    EXPECT_EQ(run({kUrdf2dyn, urdf.string(), "--out", out.string(), "--name", "r"}, dir_ / "log"),
              2)
        << bad;
    EXPECT_TRUE(entries(out).empty()) << bad;
  }
  EXPECT_EQ(run({kUrdf2dyn, (dir_ / "missing.urdf").string(), "--out", out.string()}, dir_ / "log"),
            2);
  EXPECT_TRUE(entries(out).empty());
}

TEST_F(ExitCodes, Urdf2dynUnwritableOutputIsOneAndLeavesNoTemporary) {
  // A regular file where a folder is needed: the folder cannot be created (works as root too).
  std::ofstream(dir_ / "file") << "x";
  EXPECT_EQ(run({kUrdf2dyn, kModel, "--out", (dir_ / "file" / "out").string()}, dir_ / "log"), 1);
  // The header's own name taken by a folder: the temporary is written, the rename fails.
  const fs::path out = dir_ / "out";
  fs::create_directories(out / "planar_2r.hpp" / "inside");
  EXPECT_EQ(run({kUrdf2dyn, kModel, "--out", out.string()}, dir_ / "log"), 1);
  EXPECT_EQ(entries(out), std::set<std::string>{"planar_2r.hpp"});  // no .planar_2r.hpp.tmp.*
  EXPECT_EQ(entries(dir_), (std::set<std::string>{"file", "log", "out"}));
}

// ---- fopid simulate / check ----

TEST_F(ExitCodes, FopidBadUsageIsTwo) {
  EXPECT_EQ(run({kFopid}, dir_ / "log"), 2);
  EXPECT_EQ(run({kFopid, "no-such-command"}, dir_ / "log"), 2);
  EXPECT_EQ(run({kFopid, "simulate"}, dir_ / "log"), 2);
  EXPECT_EQ(run({kFopid, "check", kQuick, "--no-such-option"}, dir_ / "log"), 2);
  EXPECT_EQ(run({kFopid, "simulate", kQuick, "--gains", "1,2,3", "--out", (dir_ / "o").string()},
                dir_ / "log"),
            2);
  EXPECT_EQ(run({kFopid, "tune", kQuick, "--algorithm", "nope", "--out", (dir_ / "o").string()},
                dir_ / "log"),
            2);
  EXPECT_FALSE(fs::exists(dir_ / "o"));
}

TEST_F(ExitCodes, FopidBadScenarioIsTwoAndWritesNothing) {
  const fs::path out = dir_ / "out";
  for (const char* bad :
       {"yaml_syntax.yaml", "unknown_key.yaml", "nan_gain.yaml", "missing_model_file.yaml"}) {
    const std::string scenario = (kSource / "tests" / "data" / "bad_scenarios" / bad).string();
    EXPECT_EQ(run({kFopid, "check", scenario}, dir_ / "log"), 2) << bad;
    EXPECT_EQ(run({kFopid, "simulate", scenario, "--out", out.string()}, dir_ / "log"), 2) << bad;
    EXPECT_EQ(run({kFopid, "tune", scenario, "--out", out.string()}, dir_ / "log"), 2) << bad;
    EXPECT_FALSE(fs::exists(out)) << bad;
  }
  EXPECT_EQ(run({kFopid, "check", (dir_ / "missing.yaml").string()}, dir_ / "log"), 2);
}

TEST_F(ExitCodes, FopidSimulateAndCheckSucceedWithZero) {
  const fs::path out = dir_ / "out";
  EXPECT_EQ(run({kFopid, "check", kQuick}, dir_ / "log"), 0) << read_text(dir_ / "log");
  EXPECT_EQ(run({kFopid, "simulate", kQuick, "--out", out.string()}, dir_ / "log"), 0)
      << read_text(dir_ / "log");
  EXPECT_EQ(entries(out), (std::set<std::string>{"summary.json", "trajectory.csv"}));
  EXPECT_TRUE(complete_json(out / "summary.json"));
}

TEST_F(ExitCodes, FopidSimulateUnwritableOutputIsOneAndLeavesNoTemporary) {
  std::ofstream(dir_ / "file") << "x";
  EXPECT_EQ(
      run({kFopid, "simulate", kQuick, "--out", (dir_ / "file" / "out").string()}, dir_ / "log"),
      1);
  const fs::path out = dir_ / "out";
  fs::create_directories(out / "trajectory.csv" / "inside");
  EXPECT_EQ(run({kFopid, "simulate", kQuick, "--out", out.string()}, dir_ / "log"), 1);
  EXPECT_EQ(entries(out), std::set<std::string>{"trajectory.csv"});  // no temporaries
  EXPECT_EQ(entries(dir_), (std::set<std::string>{"file", "log", "out"}));
}

// ---- fopid tune ----

// A short complete run: a few seconds at most.
std::vector<std::string> quick_tune(const fs::path& out, const std::string& iters) {
  return {kFopid, "tune",      kQuick, "--pop",       "6",     "--iters",
          iters,  "--threads", "2",    "--no-refine", "--out", out.string()};
}

TEST_F(ExitCodes, FopidTuneSuccessIsZeroAndUnwritableOutputIsOne) {
  const fs::path out = dir_ / "out";
  EXPECT_EQ(run(quick_tune(out, "2"), dir_ / "log"), 0) << read_text(dir_ / "log");
  EXPECT_EQ(entries(out), (std::set<std::string>{"history.csv", "result.json"}));
  EXPECT_TRUE(complete_json(out / "result.json", "global.interrupted", "false"));

  std::ofstream(dir_ / "file") << "x";
  EXPECT_EQ(run(quick_tune(dir_ / "file" / "out", "2"), dir_ / "log"), 1);
  const fs::path blocked = dir_ / "blocked";
  fs::create_directories(blocked / "result.json" / "inside");
  EXPECT_EQ(run(quick_tune(blocked, "2"), dir_ / "log"), 1);
  EXPECT_EQ(entries(blocked), std::set<std::string>{"result.json"});  // no temporaries
}

// Waits until the tuner has run for `delay` (so SIGINT lands inside the optimisation, after the
// scenario has loaded) and checks it is still running.
bool still_running_after(pid_t pid, std::chrono::milliseconds delay) {
  std::this_thread::sleep_for(delay);
  int status = 0;
  return ::waitpid(pid, &status, WNOHANG) == 0;
}

TEST_F(ExitCodes, FopidTuneInterruptedBySigintWritesTheBestSoFar) {
  const fs::path out = dir_ / "out";
  // 100000 iterations would take hours: the run can only end through the signal.
  const pid_t pid = spawn(quick_tune(out, "100000"), dir_ / "log");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(still_running_after(pid, std::chrono::milliseconds(1500))) << read_text(dir_ / "log");
  const auto sent = Clock::now();
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  EXPECT_EQ(wait_for(pid, std::chrono::seconds(30)), 0) << read_text(dir_ / "log");
  EXPECT_LT(Clock::now() - sent, std::chrono::seconds(10));  // the next iteration boundary
  EXPECT_EQ(entries(out), (std::set<std::string>{"history.csv", "result.json"}));
  EXPECT_TRUE(complete_json(out / "result.json", "global.interrupted", "true"))
      << read_text(out / "result.json");
  EXPECT_NE(read_text(dir_ / "log").find("interrupted; best so far"), std::string::npos)
      << read_text(dir_ / "log");
}

TEST_F(ExitCodes, FopidTuneKilledBySigkillKeepsThePreviousCompleteResult) {
  const fs::path out = dir_ / "out";
  ASSERT_EQ(run(quick_tune(out, "1"), dir_ / "log"), 0) << read_text(dir_ / "log");
  const std::string previous = read_text(out / "result.json");
  const std::string previous_history = read_text(out / "history.csv");
  ASSERT_TRUE(complete_json(out / "result.json"));

  const pid_t pid = spawn(quick_tune(out, "100000"), dir_ / "log");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(still_running_after(pid, std::chrono::milliseconds(1500)));
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  EXPECT_EQ(wait_for(pid, std::chrono::seconds(30)), 128 + SIGKILL);
  // Either untouched or replaced by a complete file, never truncated; no temporaries left.
  EXPECT_EQ(entries(out), (std::set<std::string>{"history.csv", "result.json"}));
  EXPECT_TRUE(complete_json(out / "result.json"));
  EXPECT_EQ(read_text(out / "result.json"), previous);
  EXPECT_EQ(read_text(out / "history.csv"), previous_history);
}

}  // namespace
