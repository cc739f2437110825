// The `fopid` command's subcommands, as library functions so that later subcommands (tune,
// paper) and tests can call them in-process.
//
//   fopid simulate SCENARIO.yaml [--gains kp,ki,kd,lambda,mu] [--out DIR] [--every-step]
//                  [--decimate N] [--templated]
//       writes DIR/trajectory.csv and DIR/summary.json (atomically), prints a short summary and
//       a warning when the reference is infeasible under the torque limits.
//   fopid check SCENARIO.yaml [--templated]
//       prints per joint the peak torque the reference needs, when, the limit and the margin.
//
// Exit codes: 0 ok (a diverged run is a result, reported in summary.json, still 0);
// 1 runtime failure (e.g. cannot write the output); 2 bad usage or bad input (scenario errors
// name file:line:column and the key).
#pragma once

#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>

#include "fopid/scenario_yaml.hpp"
#include "fopid/simulator.hpp"

namespace fopid {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

struct SimulateCommand {
  std::filesystem::path scenario{};
  std::optional<std::string> gains = std::nullopt;  // "kp,ki,kd,lambda,mu" for every joint
  std::filesystem::path out_dir = "out";
  int decimation = 0;      // 0 = scenario's (output.decimation)
  bool templated = false;  // force the templated dynamics
};

struct CheckCommand {
  std::filesystem::path scenario{};
  bool templated = false;
};

int run_simulate(const SimulateCommand& command, std::ostream& out, std::ostream& err);
int run_check(const CheckCommand& command, std::ostream& out, std::ostream& err);

// Parses argv (CLI11) and dispatches; what main() calls.
int run_cli(int argc, char** argv, std::ostream& out, std::ostream& err);

// "kp,ki,kd,lambda,mu" -> uniform gains; throws std::invalid_argument.
Gains parse_gains(const std::string& text, int dof);

// The files `simulate` writes (exposed for tests and other front ends).
std::string trajectory_csv(const SimulationResult& result, int dof);
std::string summary_json(const Scenario& scenario, const Gains& gains,
                         const SimulationResult& result, const FeasibilityReport& feasibility);
std::string feasibility_table(const Scenario& scenario, const FeasibilityReport& feasibility);

}  // namespace fopid
