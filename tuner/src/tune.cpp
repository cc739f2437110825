// See fopid/tuner/tune.hpp.
#include "fopid/tuner/tune.hpp"

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

#include <CLI/CLI.hpp>

#include "fopid/cli.hpp"
#include "fopid/json.hpp"
#include "fopid/tuner/parallel.hpp"
#include "rdyn/io.hpp"

namespace fopid::tuner {

void Tune(const TuneOptions& options, std::shared_ptr<const Scenario> scenario,
          TuneSummary* summary) {
  if (summary == nullptr) throw std::invalid_argument("Tune: null summary");
  *summary = {};
  const auto start = std::chrono::steady_clock::now();
  const TuningProblem udp(scenario, options.problem);
  summary->scenario_name = scenario->name;
  summary->problem_name = udp.get_name();
  const pagmo::problem problem{udp};
  SolveGlobal(options.global, problem, &summary->global);
  summary->global_evaluation = udp.evaluate(summary->global.best_x);
  summary->best_x = summary->global.best_x;
  summary->best_evaluation = summary->global_evaluation;
  if (options.refine) {
    RefineOptions r = options.refinement;
    if (r.threads == 0) r.threads = options.global.threads;
    Refine(r, udp, summary->global.best_x, &summary->refinement);
    summary->refined = true;
    if (summary->refinement.improved) {
      summary->best_x = summary->refinement.x;
      summary->best_evaluation = udp.evaluate(summary->best_x);
    }
  }
  summary->best_gains = udp.full(summary->best_x);
  summary->wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

namespace {

using json::number;
using json::quoted;

std::string array(const pagmo::vector_double& v) {
  return json::array(v);
}
std::string array(const JointVector& v) {
  return json::array(v);
}

std::string gains_object(const std::array<double, 5>& g) {
  return "{\"kp\": " + number(g[0]) + ", \"ki\": " + number(g[1]) + ", \"kd\": " + number(g[2]) +
         ", \"lambda\": " + number(g[3]) + ", \"mu\": " + number(g[4]) + "}";
}

std::string evaluation_object(const Evaluation& e, const std::string& indent) {
  std::ostringstream s;
  s << "{\n"
    << indent << "  \"cost\": " << number(e.cost) << ",\n"
    << indent << "  \"itae\": " << number(e.itae) << ",\n"
    << indent << "  \"penalty\": " << number(e.penalty) << ",\n"
    << indent << "  \"torque_excess_s\": " << number(e.excess) << ",\n"
    << indent << "  \"diverged\": " << (e.diverged ? "true" : "false") << ",\n"
    << indent << "  \"saturated_time\": " << array(e.metrics.saturated_time) << ",\n"
    << indent << "  \"peak_torque_commanded\": " << array(e.metrics.peak_torque_commanded) << ",\n"
    << indent << "  \"peak_torque_applied\": " << array(e.metrics.peak_torque_applied) << "\n"
    << indent << "}";
  return s.str();
}

}  // namespace

std::string result_json(const TuneOptions& options, const TuneSummary& s) {
  auto full = [&](const pagmo::vector_double& x) {
    std::array<double, 5> g{0, 0, 0, 1, 1};
    for (std::size_t k = 0; k < x.size() && k < 5; ++k) g[k] = x[k];
    return g;
  };
  std::ostringstream j;
  j << "{\n"
    << "  \"scenario\": " << quoted(s.scenario_name) << ",\n"
    << "  \"problem\": " << quoted(s.problem_name) << ",\n"
    << "  \"algorithm\": " << quoted(to_string(options.global.algorithm)) << ",\n"
    << "  \"population\": " << options.global.population << ",\n"
    << "  \"generations\": " << options.global.generations << ",\n"
    << "  \"seed\": " << options.global.seed << ",\n"
    << "  \"threads\": " << resolve_threads(options.global.threads) << ",\n"
    << "  \"iopid\": " << (options.problem.iopid ? "true" : "false") << ",\n"
    << "  \"penalty\": {\"kind\": " << quoted(to_string(options.problem.penalty))
    << ", \"weight\": " << number(options.problem.penalty_weight)
    << ", \"death_cost\": " << number(options.problem.death_cost) << "},\n"
    << "  \"global\": {\n"
    << "    \"gains\": " << gains_object(full(s.global.best_x)) << ",\n"
    << "    \"x\": " << array(s.global.best_x) << ",\n"
    << "    \"cost\": " << number(s.global.best_f) << ",\n"
    << "    \"evaluation\": " << evaluation_object(s.global_evaluation, "    ") << ",\n"
    << "    \"fevals\": " << s.global.fevals << ",\n"
    << "    \"wall_seconds\": " << number(s.global.wall_seconds) << ",\n"
    << "    \"interrupted\": " << (s.global.interrupted ? "true" : "false") << ",\n"
    << "    \"history\": [";
  for (std::size_t i = 0; i < s.global.history.size(); ++i) {
    const HistoryPoint& h = s.global.history[i];
    j << (i ? ",\n      " : "\n      ") << "{\"iteration\": " << h.iteration
      << ", \"fevals\": " << h.fevals << ", \"best_cost\": " << number(h.best_cost)
      << ", \"wall_seconds\": " << number(h.wall_seconds) << "}";
  }
  j << "\n    ]\n  },\n";
  if (s.refined) {
    const RefineSummary& r = s.refinement;
    j << "  \"refinement\": {\n"
      << "    \"gains\": " << gains_object(full(r.x)) << ",\n"
      << "    \"x\": " << array(r.x) << ",\n"
      << "    \"cost_before\": " << number(r.cost_start) << ",\n"
      << "    \"cost_after\": " << number(r.cost) << ",\n"
      << "    \"itae_before\": " << number(r.itae_start) << ",\n"
      << "    \"itae_after\": " << number(r.itae) << ",\n"
      << "    \"improved\": " << (r.improved ? "true" : "false") << ",\n"
      << "    \"simulations\": " << r.simulations << ",\n"
      << "    \"wall_seconds\": " << number(r.wall_seconds) << ",\n"
      << "    \"ceres\": " << quoted(r.brief_report) << "\n"
      << "  },\n";
  } else {
    j << "  \"refinement\": null,\n";
  }
  j << "  \"best\": {\n"
    << "    \"gains\": " << gains_object(s.best_gains) << ",\n"
    << "    \"evaluation\": " << evaluation_object(s.best_evaluation, "    ") << "\n"
    << "  },\n"
    << "  \"wall_seconds\": " << number(s.wall_seconds) << "\n"
    << "}\n";
  return j.str();
}

std::string history_csv(const TuneSummary& s) {
  std::ostringstream c;
  c << "iteration,fevals,best_cost,wall_seconds\n";
  for (const HistoryPoint& h : s.global.history) {
    c << h.iteration << "," << h.fevals << "," << number(h.best_cost) << ","
      << number(h.wall_seconds) << "\n";
  }
  return c.str();
}

namespace {

// The one global: set by SIGINT, read at iteration boundaries (see tune.hpp).
std::atomic<bool> g_interrupted{false};

extern "C" void on_sigint(int) {
  g_interrupted.store(true);
}

}  // namespace

int run_tune(int argc, char** argv) {
  return run_tune(argc, argv, std::cout, std::cerr);
}

int run_tune(int argc, char** argv, std::ostream& out, std::ostream& err) {
  CLI::App app{"fopid tune: GWO (or a baseline) + Ceres tuning of the FOPID gains"};
  app.name("fopid tune");
  std::filesystem::path scenario_path;
  std::filesystem::path out_dir = "out";
  std::string algorithm = "gwo";
  std::string penalty = "excess";
  TuneOptions options;
  bool no_refine = false;
  app.add_option("scenario", scenario_path, "scenario YAML")->required();
  std::vector<std::string> algorithms;  // the registry's names (global.hpp)
  for (const AlgorithmInfo& a : registered_algorithms()) algorithms.emplace_back(a.name);
  app.add_option("--algorithm", algorithm, "optimiser: " + algorithm_names() + " (default gwo)")
      ->check(CLI::IsMember(algorithms));
  app.add_option("--pop", options.global.population, "population size (default 30)")
      ->check(CLI::Range(3u, 100000u));
  app.add_option("--iters", options.global.generations, "iterations (default 100)");
  app.add_option("--seed", options.global.seed, "random seed (default 1)");
  app.add_option("--threads", options.global.threads, "threads, 0 = all cores (default)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--no-refine", no_refine, "skip the Ceres refinement");
  app.add_flag("--iopid", options.problem.iopid, "integer-order PID: λ = μ = 1 fixed");
  app.add_option("--penalty", penalty, "torque penalty: excess (default), time, death, none")
      ->check(CLI::IsMember({"excess", "time", "death", "none"}));
  app.add_option("--out", out_dir, "output folder (default: out)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e, out, err);
    return code == 0 ? kExitOk : kExitUsage;
  }
  options.global.algorithm = *parse_algorithm(algorithm);
  options.refine = !no_refine;
  options.problem.penalty = *parse_penalty(penalty);  // checked by IsMember above
  std::shared_ptr<const Scenario> scenario;
  try {
    scenario = std::make_shared<const Scenario>(load_scenario(scenario_path));
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return kExitUsage;
  }
  const bool tty = ::isatty(STDOUT_FILENO) == 1 && &out == &std::cout;
  const unsigned generations = options.global.generations;
  options.global.progress = [&](const HistoryPoint& h) {
    if (!tty) return;
    const double rate = h.wall_seconds > 0 ? static_cast<double>(h.fevals) / h.wall_seconds : 0;
    const double left =
        h.iteration > 0 ? h.wall_seconds / h.iteration * (generations - h.iteration) : 0.0;
    out << "\riteration " << h.iteration << "/" << generations << "  best " << std::setprecision(6)
        << h.best_cost << "  " << std::setprecision(3) << rate << " eval/s  ~"
        << std::setprecision(3) << left << " s left   " << std::flush;
  };
  g_interrupted.store(false);
  options.global.stop = &g_interrupted;
  const auto previous = std::signal(SIGINT, on_sigint);
  TuneSummary summary;
  int code = kExitOk;
  try {
    Tune(options, scenario, &summary);
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    code = kExitFailure;
  }
  std::signal(SIGINT, previous == SIG_ERR ? SIG_DFL : previous);
  if (code != kExitOk) return code;
  if (tty) out << "\n";
  try {
    std::filesystem::create_directories(out_dir);
    rdyn::write_files_atomically({{out_dir / "result.json", result_json(options, summary)},
                                  {out_dir / "history.csv", history_csv(summary)}});
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return kExitFailure;
  }
  const std::array<double, 5>& g = summary.best_gains;
  out << (summary.global.interrupted ? "interrupted; best so far\n" : "") << "global (" << algorithm
      << "): cost " << summary.global.best_f << " after " << summary.global.fevals
      << " evaluations, " << summary.global.wall_seconds << " s\n";
  if (summary.refined) {
    out << "refinement: cost " << summary.refinement.cost_start << " -> " << summary.refinement.cost
        << " (ITAE " << summary.refinement.itae_start << " -> " << summary.refinement.itae << "), "
        << summary.refinement.simulations << " simulations, " << summary.refinement.wall_seconds
        << " s\n"
        << "  " << summary.refinement.brief_report << "\n";
  }
  out << "best: kp " << g[0] << "  ki " << g[1] << "  kd " << g[2] << "  lambda " << g[3] << "  mu "
      << g[4] << "  ITAE " << summary.best_evaluation.itae << "\n"
      << "saturated time [s] " << array(summary.best_evaluation.metrics.saturated_time) << "\n"
      << "wrote " << (out_dir / "result.json").string() << " and "
      << (out_dir / "history.csv").string() << "\n";
  return kExitOk;
}

}  // namespace fopid::tuner
