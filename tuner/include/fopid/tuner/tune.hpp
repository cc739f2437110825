// `fopid tune`: the whole tuning pipeline of Rezali et al. (2023), section 3.3 — a global
// search (GWO of Table 1 by default, or a pagmo baseline) over (kp, ki, kd, λ, μ), then a
// Ceres refinement from the global best — and the files it writes.
//
//   fopid tune SCENARIO.yaml [--algorithm gwo|sga|pso|de|cmaes] [--pop N] [--iters N]
//              [--seed S] [--threads N] [--no-refine] [--iopid] [--penalty excess|time|death|none]
//              [--out DIR]
//   writes DIR/result.json and DIR/history.csv (atomically); progress on stdout when it is a
//   terminal. Ctrl-C stops at the next iteration boundary; the best found so far is refined
//   (unless --no-refine) and written. Exit codes as fopid/cli.hpp (0, 1, 2; 130 never).
//   add_tune_command registers it on the `fopid` app (paper/tools/fopid_main.cpp).
//
// Usage (library)
//   fopid::tuner::TuneOptions o;           // defaults: GWO, 30 × 100, seed 1, refine
//   fopid::tuner::TuneSummary s;
//   fopid::tuner::Tune(o, scenario, &s);    // scenario: shared_ptr<const fopid::Scenario>
//   rdyn::write_file_atomically(dir / "result.json", fopid::tuner::result_json(o, s));
//
// The only global state is the SIGINT flag of `fopid tune` (a std::atomic<bool> set by the
// signal handler, which is installed for the duration of the run and then restored).
#pragma once

#include <array>
#include <atomic>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>

#include "fopid/cli.hpp"
#include "fopid/json.hpp"
#include "fopid/scenario.hpp"
#include "fopid/tuner/global.hpp"
#include "fopid/tuner/problem.hpp"
#include "fopid/tuner/refine.hpp"

namespace fopid::tuner {

struct TuneOptions {
  GlobalOptions global;    // algorithm, population 30, generations 100, seed 1, threads
  ProblemOptions problem;  // bounds, IOPID, penalty
  bool refine = true;      // Ceres stage after the global one
  RefineOptions refinement;
};

struct TuneSummary {
  std::string scenario_name;
  std::string dynamics_source;         // the model's DynamicsInfo::code_source
  std::string dynamics_header_sha256;  // and its header_sha256 (empty for templated)
  std::string problem_name;
  GlobalSummary global;
  Evaluation global_evaluation;  // J and metrics at global.best_x
  bool refined = false;
  RefineSummary refinement;
  pagmo::vector_double best_x;         // the final result (refined if it helped)
  std::array<double, 5> best_gains{};  // (kp, ki, kd, λ, μ) of best_x
  Evaluation best_evaluation;
  double wall_seconds = 0.0;
};

void Tune(const TuneOptions& options, std::shared_ptr<const Scenario> scenario,
          TuneSummary* summary);

// {"kp", "ki", "kd", "lambda", "mu"} of (kp, ki, kd, λ, μ): the gains object of result.json,
// also used by the paper's results.json.
json::Json gains_json(const std::array<double, 5>& gains);

// The files of `fopid tune`.
std::string result_json(const TuneOptions& options, const TuneSummary& summary);
std::string history_csv(const TuneSummary& summary);

// Registers `tune` on `app` (options as above); `context` must outlive the app's parse.
void add_tune_command(CLI::App& app, CommandContext& context);

// `fopid tune ...` alone (argv[0] is "tune"): an app with just that subcommand (for tests).
int run_tune(int argc, char** argv, std::ostream& out, std::ostream& err);

}  // namespace fopid::tuner
