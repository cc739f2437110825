// See fopid/tuner/tune.hpp.
#include "fopid/tuner/tune.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

#include <CLI/CLI.hpp>

#include "fopid/batch_simulator.hpp"
#include "fopid/cli.hpp"
#include "fopid/json.hpp"
#include "fopid/progress.hpp"
#include "fopid/tuner/executor.hpp"
#include "fopid/tuner/mpi.hpp"
#include "fopid/tuner/parallel.hpp"
#include "mpi_launch.hpp"
#include "rdyn/io.hpp"

namespace fopid::tuner {

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The index of the lowest cost, the first on ties.
template <class F>
std::size_t argmin(std::size_t n, F cost) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < n; ++i) {
    if (cost(i) < cost(best)) best = i;
  }
  return best;
}

std::string format_vector(const pagmo::vector_double& x) {
  std::ostringstream s;
  for (std::size_t k = 0; k < x.size(); ++k) s << (k ? "," : "") << x[k];
  return s.str();
}

}  // namespace

std::vector<std::pair<std::size_t, bool>> active_bounds(const pagmo::vector_double& x,
                                                        const pagmo::vector_double& lower,
                                                        const pagmo::vector_double& upper) {
  std::vector<std::pair<std::size_t, bool>> active;
  for (std::size_t j = 0; j < x.size() && j < lower.size() && j < upper.size(); ++j) {
    const double tolerance = kActiveBoundTolerance * (upper[j] - lower[j]);
    if (x[j] - lower[j] <= tolerance) {
      active.emplace_back(j, false);
    } else if (upper[j] - x[j] <= tolerance) {
      active.emplace_back(j, true);
    }
  }
  return active;
}

void Tune(const TuneOptions& options, std::shared_ptr<const Scenario> scenario,
          TuneSummary* summary) {
  if (summary == nullptr) throw std::invalid_argument("Tune: null summary");
  if (!scenario) throw std::invalid_argument("Tune: no scenario");
  if (options.restarts == 0) throw std::invalid_argument("Tune: restarts must be >= 1");
  *summary = {};
  const auto start = std::chrono::steady_clock::now();
  // The box: the problem's, then the scenario's tuning.bounds, then the command line's.
  ProblemOptions po = options.problem;
  for (const TuningBounds* b : {&scenario->tuning_bounds, &options.bounds}) {
    for (std::size_t k = 0; k < 5; ++k) {
      if (b->range[k]) std::tie(po.lower[k], po.upper[k]) = *b->range[k];
    }
  }
  // Every evaluation of the run (the global stage's batches, the refinement's points, the best
  // points re-evaluated below) runs on one executor: the caller's, or the run's threads.
  if (!po.executor) po.executor = std::make_shared<const ThreadExecutor>(options.global.threads);
  const TuningProblem udp(scenario, po);
  summary->scenario_name = scenario->name;
  summary->dynamics_source = scenario->model->info().code_source;
  summary->dynamics_header_sha256 = scenario->model->info().header_sha256;
  summary->problem_name = udp.get_name();
  summary->robust = scenario->robust;
  std::tie(summary->lower, summary->upper) = udp.get_bounds();
  const std::size_t n = udp.dimension();
  if (options.start && options.start->size() != n) {
    throw std::invalid_argument("Tune: start: expected " + std::to_string(n) + " values, got " +
                                std::to_string(options.start->size()));
  }

  // Global stage: one run per seed, one after another (each parallel over its batches).
  std::vector<GlobalSummary> runs;
  if (options.global.generations > 0) {
    summary->global_run = true;
    const pagmo::problem problem{udp};
    for (unsigned r = 0; r < options.restarts; ++r) {
      GlobalOptions g = options.global;
      g.seed = options.global.seed + r;
      GlobalSummary gs;
      SolveGlobal(g, problem, &gs);
      RestartRun run;
      run.seed = g.seed;
      run.cost = gs.best_f;
      run.x = gs.best_x;
      summary->restarts.push_back(run);
      runs.push_back(std::move(gs));
      if (runs.back().interrupted) break;
    }
  }
  std::size_t winner =
      argmin(runs.size(), [&](std::size_t i) { return runs[i].best_f; });  // 0 if none

  RefineOptions ro = options.refinement;
  if (ro.threads == 0) ro.threads = options.global.threads;
  const bool interrupted = !runs.empty() && runs.back().interrupted;
  if (options.refine) {
    summary->refined = true;
    pagmo::vector_double x0(n);
    if (options.start) {
      x0 = *options.start;
    } else if (!runs.empty()) {
      x0 = runs[winner].best_x;
    } else {
      for (std::size_t j = 0; j < n; ++j) x0[j] = 0.5 * (summary->lower[j] + summary->upper[j]);
    }
    if (!options.start && runs.size() > 1 && options.restart_refine == RestartRefine::kAll &&
        !interrupted) {
      // Side by side: the runs' one-at-a-time simulations share batches, each result as alone.
      std::vector<pagmo::vector_double> starts;
      for (const GlobalSummary& run : runs) starts.push_back(run.best_x);
      std::vector<RefineSummary> refined;
      RefineSideBySide(ro, udp, starts, &refined);
      for (std::size_t i = 0; i < runs.size(); ++i) {
        summary->restarts[i].refined = true;
        summary->restarts[i].refined_cost = refined[i].cost;
        summary->restarts[i].refined_x = refined[i].x;
      }
      winner = argmin(refined.size(), [&](std::size_t i) { return refined[i].cost; });
      summary->refinement = refined[winner];
    } else {
      Refine(ro, udp, x0, &summary->refinement);
      if (!options.start && !runs.empty()) {
        summary->restarts[winner].refined = true;
        summary->restarts[winner].refined_cost = summary->refinement.cost;
        summary->restarts[winner].refined_x = summary->refinement.x;
      }
    }
    if (summary->refinement.start_projected && options.notes != nullptr) {
      *options.notes << "note: --start " << format_vector(summary->refinement.x_requested)
                     << " is outside the box; projected to "
                     << format_vector(summary->refinement.x_start) << "\n";
    }
  }
  summary->winner = winner;
  if (!runs.empty()) {
    summary->global = runs[winner];
    summary->global_evaluation = udp.evaluate(summary->global.best_x);
    summary->best_x = summary->global.best_x;
    summary->best_evaluation = summary->global_evaluation;
  }
  if (summary->refined &&
      (runs.empty() || summary->refinement.cost < summary->best_evaluation.cost)) {
    summary->best_x = summary->refinement.x;
    summary->best_evaluation = udp.evaluate(summary->best_x);
  }
  if (!summary->refined && runs.empty()) {  // neither stage: the start (or the box centre)
    pagmo::vector_double x(n);
    for (std::size_t j = 0; j < n; ++j) {
      x[j] = options.start ? std::clamp((*options.start)[j], summary->lower[j], summary->upper[j])
                           : 0.5 * (summary->lower[j] + summary->upper[j]);
    }
    summary->best_x = x;
    summary->best_evaluation = udp.evaluate(x);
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

// result.json's "robust": the aggregate and each variant's parts at the best point (null for
// the nominal objective). value == best.evaluation.cost.
Json robust_json(const TuneSummary& s) {
  if (!s.robust.enabled()) return Json(nullptr);
  Json r;
  r["aggregate"] = to_string(s.robust.aggregate);
  r["alpha"] = s.robust.aggregate == RobustAggregate::kCvar ? Json(s.robust.alpha) : Json(nullptr);
  if (s.robust.samples) {
    Json samples;
    samples["count"] = s.robust.samples->count;
    samples["seed"] = s.robust.samples->seed;
    r["samples"] = std::move(samples);
  } else {
    r["samples"] = nullptr;
  }
  Json variants = Json::array();
  const std::vector<Evaluation>& e = s.best_evaluation.variants;
  for (std::size_t k = 0; k < s.robust.variants.size(); ++k) {
    const PlantVariant& pv = s.robust.variants[k];
    Json v;
    v["name"] = pv.name;
    if (k < e.size()) {
      v["cost"] = e[k].cost;
      v["itae"] = e[k].itae;
      v["penalty"] = e[k].penalty;
      v["torque_excess_s"] = e[k].excess;
      v["diverged"] = e[k].diverged;
      v["saturated_time"] = json::array(e[k].metrics.saturated_time);
    }
    Json m;
    m["payload_mass"] = pv.mismatch.payload_mass;
    m["payload_com"] = Json::array(
        {pv.mismatch.payload_com.x(), pv.mismatch.payload_com.y(), pv.mismatch.payload_com.z()});
    m["link_mass_scale"] = pv.mismatch.link_mass_scale;
    m["friction_scale"] = pv.mismatch.friction_scale;
    v["mismatch"] = std::move(m);
    variants.push_back(std::move(v));
  }
  r["variants"] = std::move(variants);
  r["value"] = s.best_evaluation.cost;
  return r;
}

// `fopid tune`'s per-variant table at the best point (nothing for the nominal objective); the
// first kRobustRows rows, the rest in result.json.
constexpr std::size_t kRobustRows = 20;
void print_robust(std::ostream& out, const TuneSummary& s) {
  if (!s.robust.enabled()) return;
  const std::vector<Evaluation>& e = s.best_evaluation.variants;
  std::ostringstream head;
  head << "robust objective: " << to_string(s.robust.aggregate);
  if (s.robust.aggregate == RobustAggregate::kCvar) head << " (alpha " << s.robust.alpha << ")";
  head << " over " << s.robust.variants.size() << " plants = " << s.best_evaluation.cost;
  out << head.str() << "\n"
      << "  " << std::left << std::setw(16) << "variant" << std::right << std::setw(14) << "J"
      << std::setw(14) << "ITAE" << std::setw(14) << "penalty"
      << "  diverged\n";
  for (std::size_t k = 0; k < e.size() && k < s.robust.variants.size() && k < kRobustRows; ++k) {
    out << "  " << std::left << std::setw(16) << s.robust.variants[k].name << std::right
        << std::setprecision(6) << std::setw(14) << e[k].cost << std::setw(14) << e[k].itae
        << std::setw(14) << e[k].penalty << "  " << (e[k].diverged ? "yes" : "no") << "\n";
  }
  if (e.size() > kRobustRows) {
    out << "  ... " << e.size() - kRobustRows << " more in result.json\n";
  }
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
  // Where the evaluations ran (the result does not depend on it): `fopid tune` under mpirun
  // records "mpi" and the rank count.
  Json parallel;
  const Executor* executor = options.problem.executor.get();
  parallel["executor"] = executor != nullptr ? executor->name() : std::string("threads");
  parallel["ranks"] = executor != nullptr ? executor->ranks() : 1;
  parallel["threads"] =
      executor != nullptr ? executor->threads() : resolve_threads(options.global.threads);
  j["parallel"] = std::move(parallel);
  j["iopid"] = options.problem.iopid;
  // Sub-objects are filled as locals and then moved in: a reference into an ordered_json is
  // invalidated when a key is added to its parent.
  Json penalty;
  penalty["kind"] = to_string(options.problem.penalty);
  penalty["weight"] = options.problem.penalty_weight;
  penalty["death_cost"] = options.problem.death_cost;
  j["penalty"] = std::move(penalty);
  Json bounds;
  for (std::size_t k = 0; k < s.lower.size(); ++k) {
    bounds[std::string(TuningBounds::kNames[k])] = Json::array({s.lower[k], s.upper[k]});
  }
  j["bounds"] = std::move(bounds);
  j["restart_count"] = options.restarts;
  j["restart_refine"] = options.restart_refine == RestartRefine::kAll ? "all" : "best";
  if (s.global_run) {
    Json global;
    global["seed"] = s.winner < s.restarts.size() ? s.restarts[s.winner].seed : options.global.seed;
    global["gains"] = gains_json(full(s.global.best_x));
    global["x"] = s.global.best_x;
    global["cost"] = s.global.best_f;
    global["evaluation"] = evaluation_object(s.global_evaluation);
    global["fevals"] = s.global.fevals;
    global["repeats"] = s.global.repeats;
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
  } else {
    j["global"] = nullptr;  // --iters 0
  }
  // Multi-start: every seed's global best (and its refinement where one was run) and the spread.
  Json restarts = Json::array();
  std::vector<double> global_costs, refined_costs;
  for (const RestartRun& r : s.restarts) {
    Json run;
    run["seed"] = r.seed;
    run["cost"] = r.cost;
    run["gains"] = gains_json(full(r.x));
    if (r.refined) {
      run["refined_cost"] = r.refined_cost;
      run["refined_gains"] = gains_json(full(r.refined_x));
      refined_costs.push_back(r.refined_cost);
    } else {
      run["refined_cost"] = nullptr;
      run["refined_gains"] = nullptr;  // as documented: both null for a run not refined
    }
    global_costs.push_back(r.cost);
    restarts.push_back(std::move(run));
  }
  j["restarts"] = std::move(restarts);
  auto spread = [](const std::vector<double>& v) {
    if (v.empty()) return Json(nullptr);
    Json o;
    o["best"] = *std::min_element(v.begin(), v.end());
    o["median"] = median(v);
    o["worst"] = *std::max_element(v.begin(), v.end());
    return o;
  };
  Json restart_spread;
  restart_spread["global"] = spread(global_costs);
  restart_spread["refined"] =
      refined_costs.size() == global_costs.size() ? spread(refined_costs) : Json(nullptr);
  j["restart_spread"] = std::move(restart_spread);
  if (s.refined) {
    const RefineSummary& r = s.refinement;
    Json refinement;
    refinement["method"] = to_string(r.method);
    refinement["start"] = r.x_start;
    refinement["start_requested"] = r.x_requested;
    refinement["start_projected"] = r.start_projected;
    refinement["gains"] = gains_json(full(r.x));
    refinement["x"] = r.x;
    refinement["cost_before"] = r.cost_start;
    refinement["cost_after"] = r.cost;
    refinement["itae_before"] = r.itae_start;
    refinement["itae_after"] = r.itae;
    refinement["improved"] = r.improved;
    refinement["simulations"] = r.simulations;
    refinement["wall_seconds"] = r.wall_seconds;
    refinement["report"] = r.brief_report;
    j["refinement"] = std::move(refinement);
  } else {
    j["refinement"] = nullptr;
  }
  Json best;
  best["gains"] = gains_json(s.best_gains);
  best["evaluation"] = evaluation_object(s.best_evaluation);
  j["best"] = std::move(best);
  Json active = Json::array();
  for (const auto& [k, upper] : active_bounds(s.best_x, s.lower, s.upper)) {
    Json a;
    a["name"] = std::string(TuningBounds::kNames[k]);
    a["bound"] = upper ? "upper" : "lower";
    a["value"] = upper ? s.upper[k] : s.lower[k];
    active.push_back(std::move(a));
  }
  j["active_bounds"] = std::move(active);
  j["active_bound_tolerance"] = kActiveBoundTolerance;
  j["robust"] = robust_json(s);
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

// A finite number from the whole of `item`; nullopt otherwise.
std::optional<double> number(const std::string& item) {
  char* end = nullptr;
  const double v = std::strtod(item.c_str(), &end);
  if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(v)) {
    return std::nullopt;
  }
  return v;
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> items;
  std::string item;
  std::stringstream s(text);
  while (std::getline(s, item, separator)) items.push_back(item);
  if (!text.empty() && text.back() == separator) items.emplace_back();
  return items;
}

}  // namespace

TuningBounds parse_bounds(const std::string& text) {
  TuningBounds b;
  if (text.empty()) throw std::invalid_argument("--bounds: expected gain=lo:hi,...");
  for (const std::string& item : split(text, ',')) {
    const std::size_t eq = item.find('=');
    const std::string name = item.substr(0, eq);
    std::size_t k = 0;
    while (k < TuningBounds::kNames.size() && TuningBounds::kNames[k] != name) ++k;
    if (k == TuningBounds::kNames.size()) {
      throw std::invalid_argument("--bounds: unknown gain '" + name +
                                  "' (kp, ki, kd, lambda, mu; form gain=lo:hi,...)");
    }
    if (b.range[k]) throw std::invalid_argument("--bounds: " + name + ": given twice");
    const std::vector<std::string> parts =
        eq == std::string::npos ? std::vector<std::string>{} : split(item.substr(eq + 1), ':');
    const std::optional<double> lo = parts.size() == 2 ? number(parts[0]) : std::nullopt;
    const std::optional<double> hi = parts.size() == 2 ? number(parts[1]) : std::nullopt;
    if (!lo || !hi) {
      throw std::invalid_argument("--bounds: " + name + ": expected " + name +
                                  "=lo:hi with two finite numbers, got '" + item + "'");
    }
    const std::string why = tuning_bound_violation(name, *lo, *hi);
    if (!why.empty()) {
      throw std::invalid_argument("--bounds: " + name + ": " + why + ", got " +
                                  item.substr(eq + 1));
    }
    b.range[k] = std::make_pair(*lo, *hi);
  }
  return b;
}

pagmo::vector_double parse_start(const std::string& text, std::size_t dimension) {
  const std::string form = dimension == 3 ? "kp,ki,kd" : "kp,ki,kd,lambda,mu";
  pagmo::vector_double x;
  for (const std::string& item : split(text, ',')) {
    const std::optional<double> v = number(item);
    if (!v) {
      throw std::invalid_argument("--start: not a finite number: '" + item + "' (expected " + form +
                                  ")");
    }
    x.push_back(*v);
  }
  if (x.size() != dimension) {
    throw std::invalid_argument("--start: expected " + form + " (" + std::to_string(dimension) +
                                " numbers), got " + std::to_string(x.size()));
  }
  return x;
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
  std::string refine_method = "bobyqa";
  std::string restart_refine = "all";
  std::optional<std::string> bounds, start;
  TuneOptions options;
  bool no_refine = false;
  JitMode jit = JitMode::automatic;
};

int run_tune_command(TuneCommand command, const std::string& command_line, std::ostream& out_all,
                     std::ostream& err_all) {
  TuneOptions& options = command.options;
  // Under mpirun (and only then: a singleton MPI_Init costs ~0.9 s, mpi.hpp) every evaluation
  // runs over the ranks; only rank 0 prints (errors: every rank) and writes files.
  std::optional<MpiSession> session;
  std::shared_ptr<const MpiExecutor> mpi;
  if (MpiSession::launched_by_mpirun()) {
    try {
      session.emplace();
      mpi = std::make_shared<const MpiExecutor>(options.global.threads);
    } catch (...) {
      return report_exception(err_all);
    }
    options.problem.executor = mpi;
  }
  // The executor ends before MPI_Finalize (the session's end), whichever way this returns.
  struct DropExecutor {
    TuneOptions& options;
    ~DropExecutor() { options.problem.executor.reset(); }
  } drop_executor{options};
  detail::RankStreams streams(mpi.get(), out_all, err_all);
  const bool root = streams.root();
  std::ostream& out = streams.out();
  std::ostream& err = streams.err();
  const std::filesystem::path& out_dir = command.out_dir;
  const std::string& algorithm = command.algorithm;
  options.global.algorithm = *parse_algorithm(algorithm);  // checked by IsMember
  options.refine = !command.no_refine;
  options.problem.penalty = *parse_penalty(command.penalty);                // checked by IsMember
  options.refinement.method = *parse_refine_method(command.refine_method);  // IsMember
  options.restart_refine =
      command.restart_refine == "all" ? RestartRefine::kAll : RestartRefine::kBest;
  options.notes = root ? &err : nullptr;
  std::shared_ptr<const Scenario> scenario;
  int start_code = kExitOk;
  try {
    check_penalty_weight(options.problem.penalty_weight);
    // Only the rank that writes looks (under MPI the others may not see that file system).
    if (root) rdyn::check_output_folder(out_dir, "--out");
    if (options.refine && options.refinement.method == RefineMethod::kBobyqa) {
      // BOBYQA's first model needs 2n + 2 points besides the start: a smaller budget would
      // end the refinement without a step.
      const int n = options.problem.iopid ? 3 : 5;
      const int least = bobyqa_round_simulations(n) + 1;  // and the start
      if (options.refinement.max_evaluations < least) {
        throw std::invalid_argument("--refine-evals: BOBYQA needs at least " +
                                    std::to_string(least) + " simulations for " +
                                    std::to_string(n) + " gains (the start and 2n + 2), got " +
                                    std::to_string(options.refinement.max_evaluations));
      }
    }
    if (command.bounds) options.bounds = parse_bounds(*command.bounds);
    if (options.problem.iopid) {  // λ = μ = 1: a box for them would be silently ignored
      for (std::size_t k : {std::size_t{3}, std::size_t{4}}) {
        if (options.bounds.range[k]) {
          throw std::invalid_argument("--bounds: " + std::string(TuningBounds::kNames[k]) +
                                      " is fixed at 1 with --iopid");
        }
      }
    }
    if (command.start && !options.refine && options.global.generations > 0) {
      // With --iters 0 the start itself is evaluated; else nothing would use it.
      throw std::invalid_argument(
          "--start: is where the refinement starts; with --no-refine it needs --iters 0");
    }
    if (command.start) {
      options.start = parse_start(*command.start, options.problem.iopid ? 3 : 5);
      if (options.restarts > 1) {
        throw std::invalid_argument(
            "--start: cannot be combined with --restarts > 1 (the refinement starts at --start)");
      }
    }
    if (options.global.generations == 0 && options.restarts > 1) {
      throw std::invalid_argument("--restarts: needs a global stage (--iters > 0)");
    }
    LoadOptions load;
    load.dynamics.jit = command.jit;
    load.dynamics.notes = root ? &err : nullptr;
    scenario = std::make_shared<const Scenario>(load_scenario(command.scenario_path, load));
    // Known from the scenario: refused before the global stage, not after it (Refine's own
    // check says the same, later).
    if (options.refine && options.refinement.method == RefineMethod::kCeres &&
        scenario->robust.enabled()) {
      throw std::invalid_argument("--refine-method ceres: not available with a robust objective (" +
                                  std::to_string(scenario->robust.variants.size()) +
                                  " plants); use bobyqa or compass");
    }
  } catch (...) {
    start_code = report_exception(err);
  }
  if (mpi) {
    start_code = detail::start_on_ranks(*mpi, start_code, command_line, {command.scenario_path},
                                        scenario.get(), options.problem, err);
  }
  if (start_code != kExitOk) return start_code;
  const bool tty = root && ::isatty(STDOUT_FILENO) == 1 && &out_all == &std::cout;
  const unsigned generations = options.global.generations;
  // Not a terminal (a log, CI): a line per tenth of each global run on stderr, with the time
  // left; a new run (a restart's seed) starts its own tenths.
  std::optional<DecileProgress> deciles;
  // Under MPI a Ctrl-C (or a SIGINT to one rank) stops every rank at the same iteration: the
  // progress report, which every rank reaches at the same points, reduces the flag.
  std::atomic<bool> stop_all{false};
  options.global.progress = [&](const HistoryPoint& h) {
    if (mpi && mpi->max_over_ranks(g_interrupted.load() ? 1 : 0) != 0) stop_all.store(true);
    if (!root) return;
    if (!tty) {
      if (h.iteration == 0) deciles.emplace(err, "global stage");
      std::ostringstream best;
      best << "best J " << std::setprecision(6) << h.best_cost;
      if (deciles) deciles->update(h.iteration, generations, h.wall_seconds, best.str());
      return;
    }
    const double rate = h.wall_seconds > 0 ? static_cast<double>(h.fevals) / h.wall_seconds : 0;
    const double left =
        h.iteration > 0 ? h.wall_seconds / h.iteration * (generations - h.iteration) : 0.0;
    // A line of its own precision: the summary after it prints with the stream's default.
    std::ostringstream line;
    line << "\riteration " << h.iteration << "/" << generations << "  best " << std::setprecision(6)
         << h.best_cost << "  " << std::setprecision(3) << rate << " eval/s  ~"
         << std::setprecision(3) << left << " s left   ";
    out << line.str() << std::flush;
  };
  g_interrupted.store(false);
  options.global.stop = mpi ? &stop_all : &g_interrupted;
  const auto previous = std::signal(SIGINT, on_sigint);
  TuneSummary summary;
  int code = kExitOk;
  try {
    Tune(options, scenario, &summary);
  } catch (...) {
    code = report_exception(err);  // 2 for bad input (std::invalid_argument: the box), else 1
  }
  std::signal(SIGINT, previous == SIG_ERR ? SIG_DFL : previous);
  if (code != kExitOk) return code;
  if (!root) return kExitOk;
  if (tty) out << "\n";
  try {
    std::filesystem::create_directories(out_dir);
    rdyn::write_files_atomically({{out_dir / "result.json", result_json(options, summary)},
                                  {out_dir / "history.csv", history_csv(summary)}});
  } catch (...) {
    return report_exception(err);  // 1 (a file cannot be written, out of memory)
  }
  const std::array<double, 5>& g = summary.best_gains;
  if (summary.global_run) {
    out << (summary.global.interrupted ? "interrupted; best so far\n" : "") << "global ("
        << algorithm << "): cost " << summary.global.best_f << " after " << summary.global.fevals
        << " evaluations";
    if (summary.global.repeats > 0) {
      out << " (" << summary.global.repeats << " of them repeats, not simulated again)";
    }
    out << ", " << summary.global.wall_seconds << " s\n";
    if (summary.restarts.size() > 1) {
      out << "restarts:";
      for (const RestartRun& r : summary.restarts) out << "  seed " << r.seed << " " << r.cost;
      out << "  (kept: seed " << summary.restarts[summary.winner].seed << ")\n";
    }
  } else {
    out << "global: skipped (--iters 0)\n";
  }
  if (summary.refined) {
    out << "refinement (" << to_string(summary.refinement.method) << "): cost "
        << summary.refinement.cost_start << " -> " << summary.refinement.cost << " (ITAE "
        << summary.refinement.itae_start << " -> " << summary.refinement.itae << "), "
        << summary.refinement.simulations << " simulations, " << summary.refinement.wall_seconds
        << " s\n"
        << "  " << summary.refinement.brief_report << "\n";
  }
  const auto active = active_bounds(summary.best_x, summary.lower, summary.upper);
  if (!active.empty()) {
    out << "on a bound:";
    for (const auto& [k, upper] : active) {
      out << " " << TuningBounds::kNames[k] << " (" << (upper ? "upper " : "lower ")
          << (upper ? summary.upper[k] : summary.lower[k]) << ")";
    }
    out << "\n";
  }
  out << "best: kp " << g[0] << "  ki " << g[1] << "  kd " << g[2] << "  lambda " << g[3] << "  mu "
      << g[4] << "  ITAE " << summary.best_evaluation.itae << "\n"
      << "saturated time [s] " << list(summary.best_evaluation.metrics.saturated_time) << "\n";
  print_robust(out, summary);
  out << "wrote " << (out_dir / "result.json").string() << " and "
      << (out_dir / "history.csv").string() << "\n";
  return kExitOk;
}

}  // namespace

void check_penalty_weight(double w) {
  if (!(w > 0.0) || !std::isfinite(w)) {
    throw std::invalid_argument("--penalty-weight: must be a finite number > 0");
  }
}

const CLI::Validator& batch_width_check() {
  static const CLI::Validator check(
      [](std::string& v) -> std::string {
        if (v == "0" || v == "1") return "";
        for (SimdArch a : supported_simd_archs()) {
          if (v == std::to_string(simd_lanes(a))) return "";
        }
        std::string widths = "0, 1";
        for (SimdArch a : supported_simd_archs()) widths += ", " + std::to_string(simd_lanes(a));
        return "must be one of " + widths + " on this processor";
      },
      "WIDTH", "batch");
  return check;
}

void add_tune_command(CLI::App& parent, CommandContext& context) {
  const auto c = std::make_shared<TuneCommand>();
  CLI::App* app = parent.add_subcommand(
      "tune", "GWO (or a baseline) + local refinement of the FOPID gains -> result.json");
  app->add_option("scenario", c->scenario_path, "scenario YAML")->required();
  std::vector<std::string> algorithms;  // the registry's names (global.hpp)
  for (const AlgorithmInfo& a : registered_algorithms()) algorithms.emplace_back(a.name);
  app->add_option("--algorithm", c->algorithm, "optimiser: " + algorithm_names() + " (default gwo)")
      ->check(CLI::IsMember(algorithms));
  app->add_option("--pop", c->options.global.population, "population size (default 30)")
      ->check(CLI::Range(3u, 100000u));
  app->add_option("--iters", c->options.global.generations,
                  "iterations (default 100); 0 skips the global stage");
  app->add_option("--seed", c->options.global.seed, "random seed (default 1)");
  app->add_option("--threads", c->options.global.threads, "threads, 0 = all cores (default)")
      ->check(thread_count_check());
  app->add_flag("--no-refine", c->no_refine, "skip the local refinement");
  std::vector<std::string> methods;  // the registry's names (refine.hpp)
  for (const RefineMethodInfo& m : registered_refine_methods()) methods.emplace_back(m.name);
  app->add_option("--refine-method", c->refine_method,
                  "refinement: " + refine_method_names() + " (default bobyqa)")
      ->check(CLI::IsMember(methods));
  app->add_option("--refine-evals", c->options.refinement.max_evaluations,
                  "simulations at most for bobyqa / compass (default 300)")
      ->check(CLI::Range(2, 10000000));
  app->add_option("--start", c->start,
                  "refinement start kp,ki,kd,lambda,mu (kp,ki,kd with --iopid); projected into "
                  "the box");
  app->add_option("--bounds", c->bounds,
                  "search box per gain, e.g. kp=0:500,mu=0.01:1.5 (overrides tuning.bounds)");
  app->add_option("--penalty-weight", c->options.problem.penalty_weight,
                  "weight w of the torque penalty (default 10)");  // check_penalty_weight
  app->add_option("--restarts", c->options.restarts,
                  "global runs from seeds seed, seed+1, ... (default 1); the best is kept")
      ->check(CLI::Range(1u, 10000u));
  app->add_option(
         "--refine-restarts", c->restart_refine,
         "with --restarts: refine every run's best (all, default) or only the best run's (best)")
      ->check(CLI::IsMember({"best", "all"}));
  app->add_flag("--iopid", c->options.problem.iopid, "integer-order PID: λ = μ = 1 fixed");
  app->add_option("--penalty", c->penalty, "torque penalty: excess (default), time, death, none")
      ->check(CLI::IsMember({"excess", "time", "death", "none"}));
  app->add_option("--batch", c->options.problem.batch_lanes,
                  "candidates per batched simulation: 1 = scalar, 2/4/8 = SSE2/AVX2/AVX-512 "
                  "lanes, 0 = the widest the CPU supports (default)")
      ->check(batch_width_check());
  app->add_option("--out", c->out_dir, "output folder (default: out)");
  add_jit_options(*app, c->jit);
  app->callback([c, &context] {
    context.code = run_tune_command(*c, context.command_line, *context.out, *context.err);
  });
}

int run_tune(int argc, char** argv, std::ostream& out, std::ostream& err) {
  return run_subcommand(&add_tune_command, argc, argv, out, err);
}

}  // namespace fopid::tuner
