// The `fopid` command's subcommands, as library functions so that tests can call them
// in-process, and the one CLI11 app they share: each layer registers its subcommands on it
// (add_simulate_commands here, tuner::add_tune_command, paper::add_paper_command), so
// `fopid --help` lists them all; paper/tools/fopid_main.cpp puts them together.
//
//   fopid simulate SCENARIO.yaml [--gains kp,ki,kd,lambda,mu] [--out DIR] [--every-step]
//                  [--decimate N] [--templated] [--jit auto|off|force | --no-jit]
//       writes DIR/trajectory.csv and DIR/summary.json (atomically), prints a short summary and
//       a warning when the reference is infeasible under the torque limits.
//   fopid check SCENARIO.yaml [--templated] [--jit auto|off|force | --no-jit]
//       prints per joint the peak torque the reference needs, when, the limit and the margin.
//
// Exit codes: 0 ok (a diverged run is a result, reported in summary.json, still 0);
// 1 runtime failure (e.g. cannot write the output); 2 bad usage or bad input (scenario errors
// name file:line:column and the key; model errors, bad --gains); 3 `fopid check` only: the
// reference is infeasible under the torque limits (0 when it is feasible).
//
// Usage (a front end)
//   CLI::App app{"..."};
//   fopid::CommandContext context{.out = &std::cout, .err = &std::cerr};
//   fopid::add_simulate_commands(app, context);   // and the other layers' add_*_command
//   return fopid::run_app(app, context, argc, argv);
#pragma once

#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>

#include "fopid/scenario_yaml.hpp"
#include "fopid/simulator.hpp"

namespace CLI {
class App;
class Validator;
}  // namespace CLI

namespace fopid {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitInfeasible = 3;  // `fopid check`: the limits cannot be met

struct SimulateCommand {
  std::filesystem::path scenario{};
  std::optional<std::string> gains = std::nullopt;  // "kp,ki,kd,lambda,mu" for every joint
  std::filesystem::path out_dir = "out";
  int decimation = 0;      // 0 = scenario's (output.decimation)
  bool templated = false;  // force the templated dynamics
  JitMode jit = JitMode::automatic;
};

struct CheckCommand {
  std::filesystem::path scenario{};
  bool templated = false;
  JitMode jit = JitMode::automatic;
};

// Which code computed the dynamics (json::dynamics_record) as one line for reports: "Dynamics: jit
// (generated header SHA-256 ...)".
std::string dynamics_record_line(const RobotDynamics& dynamics);

// --jit auto|off|force and --no-jit on `command`, stored in `mode`.
void add_jit_options(CLI::App& command, JitMode& mode);

int run_simulate(const SimulateCommand& command, std::ostream& out, std::ostream& err);
int run_check(const CheckCommand& command, std::ostream& out, std::ostream& err);

// What the subcommands registered on one CLI::App share. The subcommand that runs (from its
// CLI11 callback, once the whole command line is parsed) leaves its exit code in `code`.
struct CommandContext {
  std::ostream* out = nullptr;
  std::ostream* err = nullptr;
  std::string command_line{};  // as typed, "fopid paper --quick" (set by run_app; for records)
  int code = kExitOk;
};

// Registers `simulate` and `check` on `app`; `context` must outlive the app's parse.
void add_simulate_commands(CLI::App& app, CommandContext& context);

// Parses argv (argv[0] is the program) with `app` and returns the exit code: that of the
// subcommand that ran, 0 for --help, 2 for a usage error (CLI11's message on err).
int run_app(CLI::App& app, CommandContext& context, int argc, const char* const* argv);

// --threads of tune and paper: 0 (all cores) or a positive count; a negative count is refused
// with one short line ("--threads: must be 0 (all cores) or a positive count").
const CLI::Validator& thread_count_check();

// In a catch block: prints "error: <what>" on err and returns the exit code of the exception in
// flight: 2 for bad input (ScenarioError, rdyn::ModelError, std::invalid_argument), 1 for
// anything else.
int report_exception(std::ostream& err);

// `fopid simulate|check ...` alone (argv[0] is the program): an app with just those two.
int run_cli(int argc, char** argv, std::ostream& out, std::ostream& err);

// One subcommand alone, for tests: an app named `fopid` with just what `add` registers, parsed
// from argv whose argv[0] is the subcommand's name (run_tune, run_evaluate).
int run_subcommand(void (*add)(CLI::App& app, CommandContext& context), int argc, char** argv,
                   std::ostream& out, std::ostream& err);

// "kp,ki,kd,lambda,mu" -> uniform gains; throws std::invalid_argument naming the gain and the
// reason, in the words of the scenario reader (gain_rule_violation), e.g.
// "--gains: kp: must be >= 0, got -1".
Gains parse_gains(const std::string& text, int dof);

// The files `simulate` writes (exposed for tests and other front ends).
std::string trajectory_csv(const SimulationResult& result, int dof);
std::string summary_json(const Scenario& scenario, const Gains& gains,
                         const SimulationResult& result, const FeasibilityReport& feasibility);
std::string feasibility_table(const Scenario& scenario, const FeasibilityReport& feasibility);

}  // namespace fopid
