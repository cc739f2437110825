// Exit codes and output folders of the command-line tools, run as child processes.
//
//   0 success, 1 runtime failure (e.g. the output folder cannot be written), 2 bad usage or bad
//   input, 3 `fopid check` on a reference that is infeasible under the torque limits (README.md).
//   On failure nothing half-written may be left in the output folder: no temporary files of
//   rdyn::write_file_atomically and no truncated results. Usage errors say what is allowed in a
//   short line; `--gains` is refused for the same reasons, in the same words, as the YAML.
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
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../common/temp_dir.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const fs::path kBin = FOPID_BIN_DIR;
const fs::path kSource = FOPID_SOURCE_DIR;

// A fresh temporary folder per test, removed afterwards.
class ExitCodes : public ::testing::Test {
 protected:
  fopid_test::TempDir temp_{"exit"};
  const fs::path dir_ = temp_.path();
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

// tune_quick.yaml needs 86 N·m on joint 1 against a 60 N·m limit (it is meant to saturate), and
// no shipped scenario is feasible: this copy in `dir` raises that limit to 100 N·m.
std::string feasible_quick(const fs::path& dir) {
  std::ifstream in(kQuick);
  std::string yaml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string limits = "effort: [60, 30]";
  const std::size_t at = yaml.find(limits);
  if (at == std::string::npos) return "tune_quick.yaml has changed: update feasible_quick";
  yaml.replace(at, limits.size(), "effort: [100, 30]");
  const fs::path path = dir / "feasible_quick.yaml";
  std::ofstream(path) << yaml;
  return path.string();
}

// `args` run through /bin/sh with `ulimit <limit>` applied to that child only. The shell's
// SIGXFSZ disposition is left at its default: the tools must ignore it themselves.
std::vector<std::string> limited(const std::string& limit, const std::vector<std::string>& args) {
  std::vector<std::string> command = {"/bin/sh", "-c", "ulimit " + limit + " && exec \"$@\"", "sh"};
  command.insert(command.end(), args.begin(), args.end());
  return command;
}

// File-size limit for the full-disk tests: 2 blocks (1 KiB for dash, 2 KiB for bash), below
// every output written here (planar_2r.hpp ~10 kB, trajectory.csv ~40 kB, result.json ~2.3 kB)
// and above the few lines of log the child writes to its stderr (the limit applies to it too).
const std::string kFileLimit = "-f 2";

// The contents of every file in `dir`, by name.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const std::string& name : entries(dir)) files[name] = read_text(dir / name);
  return files;
}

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

TEST_F(ExitCodes, Urdf2dynFullDiskIsOneNamesTheFileAndKeepsThePreviousHeader) {
  const fs::path out = dir_ / "out";
  ASSERT_EQ(run({kUrdf2dyn, kModel, "--out", out.string()}, dir_ / "log"), 0)
      << read_text(dir_ / "log");
  const auto previous = snapshot(out);
  // The same header again: a writer that truncated in place would leave a shorter file.
  EXPECT_EQ(run(limited(kFileLimit, {kUrdf2dyn, kModel, "--out", out.string()}), dir_ / "log"), 1)
      << read_text(dir_ / "log");
  const std::string log = read_text(dir_ / "log");
  EXPECT_NE(log.find((out / "planar_2r.hpp").string()), std::string::npos) << log;
  EXPECT_NE(log.find("File too large"), std::string::npos) << log;
  EXPECT_EQ(snapshot(out), previous);  // no .planar_2r.hpp.tmp.*, the old header intact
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
  EXPECT_EQ(run({kFopid, "check", feasible_quick(dir_)}, dir_ / "log"), 0)
      << read_text(dir_ / "log");
  EXPECT_EQ(run({kFopid, "simulate", kQuick, "--out", out.string()}, dir_ / "log"), 0)
      << read_text(dir_ / "log");
  EXPECT_EQ(entries(out), (std::set<std::string>{"summary.json", "trajectory.csv"}));
  EXPECT_TRUE(complete_json(out / "summary.json"));
  fs::remove(dir_ / "feasible_quick.yaml");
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

TEST_F(ExitCodes, FopidSimulateFullDiskIsOneNamesTheFileAndKeepsThePreviousOutput) {
  const fs::path out = dir_ / "out";
  ASSERT_EQ(run({kFopid, "simulate", kQuick, "--out", out.string()}, dir_ / "log"), 0)
      << read_text(dir_ / "log");
  const auto previous = snapshot(out);
  ASSERT_EQ(previous.size(), 2u);
  // Other gains, so that the new files differ from the previous ones.
  EXPECT_EQ(run(limited(kFileLimit, {kFopid, "simulate", kQuick, "--gains", "100,50,150,0.2,0.9",
                                     "--out", out.string()}),
                dir_ / "log"),
            1)
      << read_text(dir_ / "log");
  const std::string log = read_text(dir_ / "log");
  EXPECT_NE(log.find("error: " + (out / "trajectory.csv").string()), std::string::npos) << log;
  EXPECT_NE(log.find("File too large"), std::string::npos) << log;
  EXPECT_EQ(snapshot(out), previous);  // both files as they were, no temporaries
  EXPECT_EQ(entries(dir_), (std::set<std::string>{"log", "out"}));
}

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitized = true;  // the sanitizers reserve terabytes of address space
#else
constexpr bool kSanitized = false;
#endif

TEST_F(ExitCodes, FopidSimulateOutOfMemoryIsOneWithAClearErrorAndKeepsThePreviousOutput) {
  if (kSanitized) GTEST_SKIP() << "ulimit -v does not work under ASan/TSan";
  const fs::path out = dir_ / "out";
  ASSERT_EQ(run({kFopid, "simulate", kQuick, "--out", out.string()}, dir_ / "log"), 0)
      << read_text(dir_ / "log");
  const auto previous = snapshot(out);
  // tune_quick.yaml runs in less than 100 MB of address space. Over 400 s, every control step
  // recorded, the trajectory needs ~500 MB: under a 200 MB limit the allocation fails.
  std::string yaml = read_text(kQuick);
  const std::size_t at = yaml.find("horizon: 2.0");
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, 12, "horizon: 400.0");
  std::ofstream(dir_ / "long.yaml") << yaml;
  const auto started = Clock::now();
  EXPECT_EQ(run(limited("-v 200000", {kFopid, "simulate", (dir_ / "long.yaml").string(),
                                      "--every-step", "--out", out.string()}),
                dir_ / "log"),
            1)
      << read_text(dir_ / "log");
  EXPECT_LT(Clock::now() - started, std::chrono::seconds(30));
  const std::string log = read_text(dir_ / "log");
  EXPECT_NE(log.find("error: out of memory"), std::string::npos) << log;
  EXPECT_EQ(snapshot(out), previous);
  // The same run under the limit with a short horizon succeeds: the limit is not too small
  // for the program itself.
  EXPECT_EQ(
      run(limited("-v 200000", {kFopid, "simulate", kQuick, "--out", out.string()}), dir_ / "log"),
      0)
      << read_text(dir_ / "log");
}

TEST_F(ExitCodes, FopidHelpListsEverySubcommand) {
  ASSERT_EQ(run({kFopid, "--help"}, dir_ / "log"), 0);
  const std::string help = read_text(dir_ / "log");
  for (const char* sub : {"check", "simulate", "tune", "paper"}) {
    // A row of the "Subcommands:" list: the name indented, then its description.
    EXPECT_TRUE(std::regex_search(help, std::regex(std::string("\n +") + sub + " +\\S")))
        << sub << "\n"
        << help;
  }
  // Each subcommand's own help still works and names its options.
  const std::pair<const char*, const char*> own[] = {{"check", "--templated"},
                                                     {"simulate", "--gains"},
                                                     {"tune", "--algorithm"},
                                                     {"paper", "--quick"}};
  for (const auto& [sub, option] : own) {
    EXPECT_EQ(run({kFopid, sub, "--help"}, dir_ / "log"), 0) << sub;
    EXPECT_NE(read_text(dir_ / "log").find(option), std::string::npos) << sub;
  }
}

TEST_F(ExitCodes, FopidCheckIsThreeWhenInfeasibleAndZeroWhenFeasible) {
  // scenarios/paper.yaml as published needs more torque on joint 2 than its limit.
  const std::string paper = (kSource / "scenarios" / "paper.yaml").string();
  EXPECT_EQ(run({kFopid, "check", paper}, dir_ / "log"), 3) << read_text(dir_ / "log");
  EXPECT_NE(read_text(dir_ / "log").find("feasible: NO"), std::string::npos);
  EXPECT_EQ(run({kFopid, "check", kQuick}, dir_ / "log"), 3) << read_text(dir_ / "log");
  EXPECT_EQ(run({kFopid, "check", feasible_quick(dir_)}, dir_ / "log"), 0)
      << read_text(dir_ / "log");
  EXPECT_NE(read_text(dir_ / "log").find("feasible: yes"), std::string::npos);
  // simulate runs an infeasible reference all the same (a warning, exit 0).
  EXPECT_EQ(run({kFopid, "simulate", paper, "--out", (dir_ / "o").string()}, dir_ / "log"), 0)
      << read_text(dir_ / "log");
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  for (std::string line; std::getline(s, line);) out.push_back(line);
  return out;
}

TEST_F(ExitCodes, NegativeThreadsIsTwoWithOneShortLine) {
  // Every subcommand whose --help offers --threads is tried; today tune and paper.
  const std::vector<std::vector<std::string>> with_threads = {
      {kFopid, "check", kQuick},
      {kFopid, "simulate", kQuick, "--out", (dir_ / "o").string()},
      {kFopid, "tune", kQuick, "--out", (dir_ / "o").string()},
      {kFopid, "paper", "--quick", "--out", (dir_ / "o").string()}};
  std::set<std::string> tried;
  for (std::vector<std::string> command : with_threads) {
    ASSERT_EQ(run({kFopid, command[1], "--help"}, dir_ / "log"), 0) << command[1];
    if (read_text(dir_ / "log").find("--threads") == std::string::npos) continue;
    tried.insert(command[1]);
    for (const char* bad : {"-1", "-3"}) {
      command.insert(command.end(), {"--threads", bad});
      EXPECT_EQ(run(command, dir_ / "log"), 2) << command[1];
      const std::vector<std::string> out = lines(read_text(dir_ / "log"));
      ASSERT_FALSE(out.empty()) << command[1];
      EXPECT_EQ(out[0], "--threads: must be 0 (all cores) or a positive count") << command[1];
      for (const std::string& line : out) EXPECT_LT(line.size(), 80u) << line;
      EXPECT_LE(out.size(), 2u) << read_text(dir_ / "log");  // and CLI11's "Run with --help"
      command.resize(command.size() - 2);
    }
  }
  EXPECT_TRUE(tried.count("tune") && tried.count("paper"));
  EXPECT_FALSE(fs::exists(dir_ / "o"));
  // 0 is all cores and still accepted.
  EXPECT_EQ(run({kFopid, "tune", kQuick, "--pop", "4", "--iters", "1", "--threads", "0",
                 "--no-refine", "--out", (dir_ / "o").string()},
                dir_ / "log"),
            0)
      << read_text(dir_ / "log");
}

// `--gains kp,ki,kd,lambda,mu` and the scenario's `gains:` refuse the same values, with the
// same reason: the reason after "gains.<name>: " in the YAML error must appear after
// "<name>: " in the --gains error.
TEST_F(ExitCodes, GainsOptionRefusesWhatTheYamlRefusesWithTheSameReason) {
  const std::string quick = read_text(kQuick);
  const std::string table2 = "gains: {kp: 131.1, ki: 155, kd: 200, lambda: 0.106, mu: 0.99}";
  ASSERT_NE(quick.find(table2), std::string::npos);
  struct Case {
    const char* name;
    const char* yaml_gains;
    const char* option;
  };
  for (const Case& c : {Case{"kp", "gains: {kp: -1}", "-1,155,200,0.106,0.99"},
                        Case{"kd", "gains: {kd: -0.5}", "131.1,155,-0.5,0.106,0.99"},
                        Case{"lambda", "gains: {lambda: 1.5}", "131.1,155,200,1.5,0.99"},
                        Case{"mu", "gains: {mu: 0}", "131.1,155,200,0.106,0"}}) {
    std::string yaml = quick;
    yaml.replace(yaml.find(table2), table2.size(), c.yaml_gains);
    const fs::path scenario = dir_ / (std::string("bad_") + c.name + ".yaml");
    std::ofstream(scenario) << yaml;
    EXPECT_EQ(run({kFopid, "check", scenario.string()}, dir_ / "log"), 2) << c.name;
    const std::string yaml_error = read_text(dir_ / "log");
    const std::string key = std::string("gains.") + c.name + ": ";
    const std::size_t at = yaml_error.find(key);
    ASSERT_NE(at, std::string::npos) << yaml_error;
    const std::size_t from = at + key.size();
    const std::string reason = yaml_error.substr(from, yaml_error.find('\n', from) - from);
    ASSERT_FALSE(reason.empty());

    EXPECT_EQ(run({kFopid, "simulate", kQuick, "--gains", c.option, "--out", (dir_ / "o").string()},
                  dir_ / "log"),
              2)
        << c.name;
    const std::string option_error = read_text(dir_ / "log");
    EXPECT_NE(option_error.find("--gains: " + std::string(c.name) + ": " + reason),
              std::string::npos)
        << "YAML: " << yaml_error << "--gains: " << option_error;
    EXPECT_FALSE(fs::exists(dir_ / "o"));
  }
}

// --jit force --no-jit said two things and the last one won, silently.
TEST_F(ExitCodes, JitAndNoJitTogetherAreRefused) {
  EXPECT_EQ(run({kFopid, "check", kQuick, "--jit", "force", "--no-jit"}, dir_ / "log"), 2);
  EXPECT_NE(read_text(dir_ / "log").find("--jit excludes --no-jit"), std::string::npos)
      << read_text(dir_ / "log");
}

TEST_F(ExitCodes, GainsOptionTakesDecimalNumbersOnly) {
  for (const char* bad :
       {"131.1,155,200,0.106,0.99,", "0x10,155,200,0.106,0.99", "+1,155,200,0.106,0.99"}) {
    EXPECT_EQ(run({kFopid, "simulate", kQuick, "--gains", bad, "--out", (dir_ / "o").string()},
                  dir_ / "log"),
              2)
        << bad;
    EXPECT_NE(read_text(dir_ / "log").find("--gains: "), std::string::npos) << bad;
    EXPECT_FALSE(fs::exists(dir_ / "o"));
  }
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

// The output folder is checked before the tuning: 10^6 iterations would run for hours.
TEST_F(ExitCodes, FopidTuneAndPaperRefuseAnOutputFolderBeforeTheWork) {
  std::ofstream(dir_ / "file") << "x";
  const auto start = Clock::now();
  EXPECT_EQ(run(quick_tune(dir_ / "file" / "out", "1000000"), dir_ / "log"), 1);
  EXPECT_NE(read_text(dir_ / "log").find("is not a folder"), std::string::npos)
      << read_text(dir_ / "log");
  EXPECT_EQ(run({kFopid, "paper", "--scenario", (kSource / "scenarios" / "paper.yaml").string(),
                 "--out", (dir_ / "file").string()},
                dir_ / "log"),
            1);
  EXPECT_NE(
      read_text(dir_ / "log").find("--out '" + (dir_ / "file").string() + "': it is not a folder"),
      std::string::npos)
      << read_text(dir_ / "log");
  EXPECT_EQ(run({kFopid, "paper", "--scenario", (kSource / "scenarios" / "paper.yaml").string(),
                 "--out", (dir_ / "p").string(), "--python", (dir_ / "no_python").string()},
                dir_ / "log"),
            2);
  EXPECT_NE(read_text(dir_ / "log").find("no such executable"), std::string::npos)
      << read_text(dir_ / "log");
  EXPECT_LT(Clock::now() - start, std::chrono::seconds(30));  // none of them ran the work
  EXPECT_EQ(entries(dir_), (std::set<std::string>{"file", "log"}));
}

// The robust objective is known once the scenario is loaded: ceres was refused after the whole
// global stage (10^6 iterations asked here).
TEST_F(ExitCodes, FopidTuneRefusesCeresOnARobustObjectiveBeforeTheGlobalStage) {
  const auto start = Clock::now();
  EXPECT_EQ(run({kFopid, "tune", (kSource / "scenarios" / "robust_quick.yaml").string(), "--iters",
                 "1000000", "--refine-method", "ceres", "--out", (dir_ / "o").string()},
                dir_ / "log"),
            2);
  EXPECT_NE(read_text(dir_ / "log").find("--refine-method ceres: not available with a robust"),
            std::string::npos)
      << read_text(dir_ / "log");
  EXPECT_LT(Clock::now() - start, std::chrono::seconds(30));
  EXPECT_FALSE(fs::exists(dir_ / "o"));
}

// BOBYQA's first model needs 2n + 2 points: --refine-evals below 2n + 3 refined nothing, silently.
TEST_F(ExitCodes, FopidTuneRefusesARefinementBudgetBelowBobyqasFirstModel) {
  EXPECT_EQ(run({kFopid, "tune", kQuick, "--pop", "4", "--iters", "1", "--refine-evals", "12",
                 "--out", (dir_ / "o").string()},
                dir_ / "log"),
            2);
  EXPECT_NE(read_text(dir_ / "log").find("--refine-evals: BOBYQA needs at least 13 simulations"),
            std::string::npos)
      << read_text(dir_ / "log");
  EXPECT_EQ(run({kFopid, "tune", kQuick, "--pop", "4", "--iters", "1", "--refine-evals", "12",
                 "--refine-method", "compass", "--out", (dir_ / "o").string()},
                dir_ / "log"),
            0)
      << read_text(dir_ / "log");
}

TEST_F(ExitCodes, FopidTuneFullDiskIsOneNamesTheFileAndKeepsThePreviousResult) {
  const fs::path out = dir_ / "out";
  ASSERT_EQ(run(quick_tune(out, "1"), dir_ / "log"), 0) << read_text(dir_ / "log");
  const auto previous = snapshot(out);
  EXPECT_EQ(run(limited(kFileLimit, quick_tune(out, "2")), dir_ / "log"), 1)
      << read_text(dir_ / "log");
  const std::string log = read_text(dir_ / "log");
  EXPECT_NE(log.find((out / "result.json").string()), std::string::npos) << log;
  EXPECT_NE(log.find("File too large"), std::string::npos) << log;
  EXPECT_EQ(snapshot(out), previous);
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
