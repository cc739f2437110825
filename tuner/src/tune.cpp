// See fopid/tuner/tune.hpp.
#include "fopid/tuner/tune.hpp"

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

#include <CLI/CLI.hpp>

#include "fopid/batch_simulator.hpp"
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
  summary->dynamics_source = scenario->model->info().code_source;
  summary->dynamics_header_sha256 = scenario->model->info().header_sha256;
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

using json::Json;

Json gains_json(const std::array<double, 5>& g) {
  Json j;
  j["kp"] = g[0];
  j["ki"] = g[1];
  j["kd"] = g[2];
  j["lambda"] = g[3];
  j["mu"] = g[4];
  return j;
}

namespace {

Json evaluation_object(const Evaluation& e) {
  Json j;
  j["cost"] = e.cost;
  j["itae"] = e.itae;
  j["penalty"] = e.penalty;
  j["torque_excess_s"] = e.excess;
  j["diverged"] = e.diverged;
  j["saturated_time"] = json::array(e.metrics.saturated_time);
  j["peak_torque_commanded"] = json::array(e.metrics.peak_torque_commanded);
  j["peak_torque_applied"] = json::array(e.metrics.peak_torque_applied);
  return j;
}

// For the terminal.
std::string list(const JointVector& v) {
  std::ostringstream s;
  s << "[";
  for (int i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v(i);
  s << "]";
  return s.str();
}

}  // namespace

std::string result_json(const TuneOptions& options, const TuneSummary& s) {
  auto full = [&](const pagmo::vector_double& x) {
    std::array<double, 5> g{0, 0, 0, 1, 1};
    for (std::size_t k = 0; k < x.size() && k < 5; ++k) g[k] = x[k];
    return g;
  };
  Json j;
  j["scenario"] = s.scenario_name;
  j["problem"] = s.problem_name;
  Json dynamics;
  dynamics["source"] = s.dynamics_source;
  dynamics["header_sha256"] =
      s.dynamics_header_sha256.empty() ? Json(nullptr) : Json(s.dynamics_header_sha256);
  j["dynamics"] = std::move(dynamics);
  j["algorithm"] = to_string(options.global.algorithm);
  j["population"] = options.global.population;
  j["generations"] = options.global.generations;
  j["seed"] = options.global.seed;
  j["threads"] = resolve_threads(options.global.threads);
  j["iopid"] = options.problem.iopid;
  // Sub-objects are filled as locals and then moved in: a reference into an ordered_json is
  // invalidated when a key is added to its parent.
  Json penalty;
  penalty["kind"] = to_string(options.problem.penalty);
  penalty["weight"] = options.problem.penalty_weight;
  penalty["death_cost"] = options.problem.death_cost;
  j["penalty"] = std::move(penalty);
  Json global;
  global["gains"] = gains_json(full(s.global.best_x));
  global["x"] = s.global.best_x;
  global["cost"] = s.global.best_f;
  global["evaluation"] = evaluation_object(s.global_evaluation);
  global["fevals"] = s.global.fevals;
  global["wall_seconds"] = s.global.wall_seconds;
  global["interrupted"] = s.global.interrupted;
  Json history = Json::array();
  for (const HistoryPoint& h : s.global.history) {
    Json point;
    point["iteration"] = h.iteration;
    point["fevals"] = h.fevals;
    point["best_cost"] = h.best_cost;
    point["wall_seconds"] = h.wall_seconds;
    history.push_back(std::move(point));
  }
  global["history"] = std::move(history);
  j["global"] = std::move(global);
  if (s.refined) {
    const RefineSummary& r = s.refinement;
    Json refinement;
    refinement["gains"] = gains_json(full(r.x));
    refinement["x"] = r.x;
    refinement["cost_before"] = r.cost_start;
    refinement["cost_after"] = r.cost;
    refinement["itae_before"] = r.itae_start;
    refinement["itae_after"] = r.itae;
    refinement["improved"] = r.improved;
    refinement["simulations"] = r.simulations;
    refinement["wall_seconds"] = r.wall_seconds;
    refinement["ceres"] = r.brief_report;
    j["refinement"] = std::move(refinement);
  } else {
    j["refinement"] = nullptr;
  }
  Json best;
  best["gains"] = gains_json(s.best_gains);
  best["evaluation"] = evaluation_object(s.best_evaluation);
  j["best"] = std::move(best);
  j["wall_seconds"] = s.wall_seconds;
  return json::dump(j);
}

std::string history_csv(const TuneSummary& s) {
  std::ostringstream c;
  c << "iteration,fevals,best_cost,wall_seconds\n";
  for (const HistoryPoint& h : s.global.history) {
    c << h.iteration << "," << h.fevals << "," << json::shortest(h.best_cost) << ","
      << json::shortest(h.wall_seconds) << "\n";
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

namespace {

// What `fopid tune` parses into.
struct TuneCommand {
  std::filesystem::path scenario_path;
  std::filesystem::path out_dir = "out";
  std::string algorithm = "gwo";
  std::string penalty = "excess";
  TuneOptions options;
  bool no_refine = false;
  JitMode jit = JitMode::automatic;
};

int run_tune_command(TuneCommand command, std::ostream& out, std::ostream& err) {
  TuneOptions& options = command.options;
  const std::filesystem::path& out_dir = command.out_dir;
  const std::string& algorithm = command.algorithm;
  options.global.algorithm = *parse_algorithm(algorithm);  // checked by IsMember
  options.refine = !command.no_refine;
  options.problem.penalty = *parse_penalty(command.penalty);  // checked by IsMember
  std::shared_ptr<const Scenario> scenario;
  try {
    LoadOptions load;
    load.dynamics.jit = command.jit;
    load.dynamics.notes = &err;
    scenario = std::make_shared<const Scenario>(load_scenario(command.scenario_path, load));
  } catch (...) {
    return report_exception(err);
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
      << "saturated time [s] " << list(summary.best_evaluation.metrics.saturated_time) << "\n"
      << "wrote " << (out_dir / "result.json").string() << " and "
      << (out_dir / "history.csv").string() << "\n";
  return kExitOk;
}

}  // namespace

void add_tune_command(CLI::App& parent, CommandContext& context) {
  const auto c = std::make_shared<TuneCommand>();
  CLI::App* app = parent.add_subcommand(
      "tune", "GWO (or a baseline) + Ceres tuning of the FOPID gains -> result.json");
  app->add_option("scenario", c->scenario_path, "scenario YAML")->required();
  std::vector<std::string> algorithms;  // the registry's names (global.hpp)
  for (const AlgorithmInfo& a : registered_algorithms()) algorithms.emplace_back(a.name);
  app->add_option("--algorithm", c->algorithm, "optimiser: " + algorithm_names() + " (default gwo)")
      ->check(CLI::IsMember(algorithms));
  app->add_option("--pop", c->options.global.population, "population size (default 30)")
      ->check(CLI::Range(3u, 100000u));
  app->add_option("--iters", c->options.global.generations, "iterations (default 100)");
  app->add_option("--seed", c->options.global.seed, "random seed (default 1)");
  app->add_option("--threads", c->options.global.threads, "threads, 0 = all cores (default)")
      ->check(thread_count_check());
  app->add_flag("--no-refine", c->no_refine, "skip the Ceres refinement");
  app->add_flag("--iopid", c->options.problem.iopid, "integer-order PID: λ = μ = 1 fixed");
  app->add_option("--penalty", c->penalty, "torque penalty: excess (default), time, death, none")
      ->check(CLI::IsMember({"excess", "time", "death", "none"}));
  app->add_option("--batch", c->options.problem.batch_lanes,
                  "candidates per batched simulation: 1 = scalar, 2/4/8 = SSE2/AVX2/AVX-512 "
                  "lanes, 0 = the widest the CPU supports (default)")
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            if (v == "0" || v == "1") return "";
            for (SimdArch a : supported_simd_archs()) {
              if (v == std::to_string(simd_lanes(a))) return "";
            }
            std::string widths = "0, 1";
            for (SimdArch a : supported_simd_archs()) {
              widths += ", " + std::to_string(simd_lanes(a));
            }
            return "must be one of " + widths + " on this processor";
          },
          "WIDTH", "batch"));
  app->add_option("--out", c->out_dir, "output folder (default: out)");
  add_jit_options(*app, c->jit);
  app->callback([c, &context] { context.code = run_tune_command(*c, *context.out, *context.err); });
}

int run_tune(int argc, char** argv, std::ostream& out, std::ostream& err) {
  CLI::App app{"fopid tune"};
  app.name("fopid");
  app.require_subcommand(1);
  CommandContext context{.out = &out, .err = &err};
  add_tune_command(app, context);
  std::vector<const char*> args{"fopid"};
  args.insert(args.end(), argv, argv + argc);  // argv[0] is "tune"
  return run_app(app, context, static_cast<int>(args.size()), args.data());
}

}  // namespace fopid::tuner
