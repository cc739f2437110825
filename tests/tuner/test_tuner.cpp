// Tests of the tuner (fopid/tuner/*.hpp); tiny budgets so the suite stays fast. pagmo's sga
// (real-coded, polynomial mutation) is the least precise baseline and gets looser tolerances.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <mutex>
#include <numbers>
#include <random>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include <pagmo/problem.hpp>
#include <pagmo/problems/rastrigin.hpp>
#include <pagmo/problems/rosenbrock.hpp>

#include "../common/cli_run.hpp"
#include "../common/scratch_dir.hpp"
#include "fopid/batch_simulator.hpp"
#include "fopid/scenario_yaml.hpp"
#include "fopid/tuner/global.hpp"
#include "fopid/tuner/gwo.hpp"
#include "fopid/tuner/parallel.hpp"
#include "fopid/tuner/problem.hpp"
#include "fopid/tuner/refine.hpp"
#include "fopid/tuner/tune.hpp"
#include "rdyn/io.hpp"

namespace fs = std::filesystem;
using namespace fopid;
using namespace fopid::tuner;

namespace {

struct Sphere {
  unsigned dim = 3;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    double s = 0.0;
    for (double v : x) s += (v - 0.5) * (v - 0.5);  // optimum at 0.5, not at a bound midpoint
    return {s};
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {pagmo::vector_double(dim, -5.0), pagmo::vector_double(dim, 5.0)};
  }
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::constant; }
};

GlobalSummary solve(Algorithm a, const pagmo::problem& p, unsigned pop, unsigned gens,
                    unsigned seed = 3, int threads = 1) {
  GlobalOptions o;
  o.algorithm = a;
  o.population = pop;
  o.generations = gens;
  o.seed = seed;
  o.threads = threads;
  GlobalSummary s;
  SolveGlobal(o, p, &s);
  return s;
}

const Algorithm kAll[] = {Algorithm::kGwo, Algorithm::kSga, Algorithm::kPso, Algorithm::kDe,
                          Algorithm::kCmaes};

std::shared_ptr<const Scenario> quick() {
  static const std::shared_ptr<const Scenario> s = std::make_shared<const Scenario>(
      load_scenario(fs::path(FOPID_SOURCE_DIR) / "scenarios" / "tune_quick.yaml"));
  return s;
}

}  // namespace

TEST(TestFunctions, SphereEveryAlgorithm) {
  const pagmo::problem p{Sphere{}};
  for (Algorithm a : kAll) {
    const GlobalSummary s = solve(a, p, 20, 150);
    EXPECT_LT(s.best_f, a == Algorithm::kSga ? 0.05 : 1e-3) << to_string(a);
    EXPECT_EQ(s.history.size(), 151u) << to_string(a);
    for (std::size_t i = 1; i < s.history.size(); ++i) {
      EXPECT_LE(s.history[i].best_cost, s.history[i - 1].best_cost) << to_string(a);
      EXPECT_GT(s.history[i].fevals, s.history[i - 1].fevals) << to_string(a);
    }
  }
}

TEST(TestFunctions, RosenbrockEveryAlgorithm) {
  const pagmo::problem p{pagmo::rosenbrock(2)};
  for (Algorithm a : kAll) {
    const GlobalSummary s = solve(a, p, 30, 300);
    EXPECT_LT(s.best_f, a == Algorithm::kSga ? 0.5 : 0.05) << to_string(a);
  }
}

TEST(TestFunctions, RastriginEveryAlgorithm) {
  const pagmo::problem p{pagmo::rastrigin(2)};
  for (Algorithm a : kAll) {
    const GlobalSummary s = solve(a, p, 30, 200);
    EXPECT_LT(s.best_f, a == Algorithm::kSga ? 0.2 : 0.05) << to_string(a);
  }
}

TEST(Gwo, FollowsTable1) {
  const pagmo::problem p{Sphere{4}};
  const unsigned G = 20;
  std::vector<GwoIteration> seen;
  std::vector<std::vector<pagmo::vector_double>> packs;
  std::vector<std::vector<double>> fits;
  GwoOptions o;
  o.generations = G;
  o.seed = 11;
  o.threads = 2;
  o.observer = [&](const GwoIteration& it) {
    seen.push_back(it);
    packs.push_back(*it.positions);
    fits.push_back(*it.fitness);
  };
  pagmo::population pop{p, pagmo::bfe{ParallelBfe{2}}, 8, 5};
  pop = Gwo(o).evolve(pop);
  ASSERT_EQ(seen.size(), G + 1);
  // a: 2 at t = 0, linear, slope −2/G (reaches 0 at t = G).
  for (unsigned t = 1; t <= G; ++t) {
    EXPECT_NEAR(seen[t].a, 2.0 - 2.0 * (t - 1) / G, 1e-14);
  }
  // Positions within the bounds; one pack evaluation per iteration.
  for (unsigned t = 0; t <= G; ++t) {
    for (const auto& x : packs[t]) {
      for (double v : x) {
        EXPECT_GE(v, -5.0);
        EXPECT_LE(v, 5.0);
      }
    }
    EXPECT_EQ(seen[t].fevals, 8u * (t + 1));
  }
  // Leaders = the three best of everything evaluated so far, in order.
  std::vector<double> all;
  for (unsigned t = 0; t <= G; ++t) {
    all.insert(all.end(), fits[t].begin(), fits[t].end());
    std::vector<double> sorted = all;
    std::sort(sorted.begin(), sorted.end());
    for (int k = 0; k < 3; ++k) {
      EXPECT_DOUBLE_EQ(seen[t].leader_f[k], sorted[static_cast<std::size_t>(k)]) << t;
      EXPECT_DOUBLE_EQ(p.fitness(seen[t].leader_x[k])[0], seen[t].leader_f[k]);
    }
  }
  EXPECT_DOUBLE_EQ(pop.champion_f()[0], seen.back().leader_f[0]);
}

TEST(Gwo, StopFlagEndsAtIterationBoundary) {
  const pagmo::problem p{Sphere{}};
  std::atomic<bool> stop{false};
  GwoOptions o;
  o.generations = 50;
  o.stop = &stop;
  unsigned last = 0;
  o.observer = [&](const GwoIteration& it) {
    last = it.iteration;
    if (it.iteration == 3) stop = true;
  };
  pagmo::population pop{p, 6u, 1u};
  Gwo(o).evolve(pop);
  EXPECT_EQ(last, 3u);
}

TEST(Determinism, SameSeedSameResultForOneAndTwoThreads) {
  const pagmo::problem p{Sphere{5}};
  for (Algorithm a : {Algorithm::kGwo, Algorithm::kPso}) {
    const GlobalSummary s1 = solve(a, p, 12, 30, 9, 1);
    const GlobalSummary s2 = solve(a, p, 12, 30, 9, 2);
    EXPECT_EQ(s1.best_x, s2.best_x) << to_string(a);
    ASSERT_EQ(s1.history.size(), s2.history.size());
    for (std::size_t i = 0; i < s1.history.size(); ++i) {
      EXPECT_EQ(s1.history[i].best_cost, s2.history[i].best_cost);
    }
  }
  // And on the closed loop.
  const pagmo::problem q{TuningProblem(quick(), {})};
  const GlobalSummary t1 = solve(Algorithm::kGwo, q, 4, 2, 4, 1);
  const GlobalSummary t2 = solve(Algorithm::kGwo, q, 4, 2, 4, 2);
  EXPECT_EQ(t1.best_x, t2.best_x);
  EXPECT_EQ(t1.best_f, t2.best_f);
}

TEST(Tuning, QuickScenarioRespectsLimitsAndImproves) {
  TuneOptions o;
  o.global.population = 6;
  o.global.generations = 4;
  o.global.seed = 2;
  o.global.threads = 2;
  o.refine = false;
  TuneSummary s;
  Tune(o, quick(), &s);
  ASSERT_EQ(s.global.history.size(), 5u);
  EXPECT_LT(s.global.best_f, s.global.history.front().best_cost);
  EXPECT_EQ(s.global.fevals, 30u);
  const Metrics& m = s.best_evaluation.metrics;
  for (Eigen::Index i = 0; i < m.peak_torque_applied.size(); ++i) {
    EXPECT_LE(m.peak_torque_applied[i], quick()->effort_limit[i] * (1 + 1e-12));
  }
  EXPECT_FALSE(s.best_evaluation.diverged);
  EXPECT_DOUBLE_EQ(s.best_evaluation.cost, s.best_evaluation.itae + s.best_evaluation.penalty);
}

TEST(Tuning, IopidIsThreeDimensional) {
  ProblemOptions po;
  po.iopid = true;
  const TuningProblem udp(quick(), po);
  EXPECT_EQ(udp.dimension(), 3u);
  const Gains g = udp.gains({100, 50, 20});
  EXPECT_EQ(g.lambda[0], 1.0);
  EXPECT_EQ(g.mu[1], 1.0);
}

namespace {
std::shared_ptr<const Scenario> smooth() {
  // tune_quick without reachable limits: no saturation, a smooth objective.
  std::string text = rdyn::read_file(fs::path(FOPID_SOURCE_DIR) / "scenarios" / "tune_quick.yaml");
  const std::string from = "effort: [60, 30]";
  text.replace(text.find(from), from.size(), "effort: [1.0e5, 1.0e5]");
  return std::make_shared<const Scenario>(
      parse_scenario(text, "smooth", fs::path(FOPID_SOURCE_DIR) / "scenarios"));
}
}  // namespace

TEST(Refine, StrictlyImprovesAPerturbedPoint) {
  ProblemOptions po;
  po.penalty = Penalty::kNone;
  const TuningProblem udp(smooth(), po);
  RefineOptions ro;
  ro.max_iterations = 4;
  ro.threads = 2;
  RefineSummary s;
  Refine(ro, udp, {150.0, 120.0, 60.0, 0.5, 0.8}, &s);
  EXPECT_TRUE(s.improved) << s.brief_report;
  EXPECT_LT(s.cost, s.cost_start * 0.99) << s.brief_report;
  EXPECT_DOUBLE_EQ(udp.evaluate(s.x).cost, s.cost);
}

TEST(Refine, NeverWorseThanItsStart) {
  const TuningProblem udp(quick(), {});
  RefineOptions ro;
  ro.max_iterations = 2;
  ro.threads = 2;
  for (const pagmo::vector_double& x0 :
       {pagmo::vector_double{300, 0, 300, 1.0, 0.01}, pagmo::vector_double{20, 200, 5, 0.3, 0.6}}) {
    RefineSummary s;
    Refine(ro, udp, x0, &s);
    EXPECT_LE(s.cost, s.cost_start);
    EXPECT_DOUBLE_EQ(udp.evaluate(s.x).cost, s.cost);
  }
}

TEST(Cli, RunTuneWritesResultAndHistory) {
  const fs::path dir = fs::temp_directory_path() / "fopid_tuner_cli_test";
  fs::remove_all(dir);
  const std::string scenario =
      (fs::path(FOPID_SOURCE_DIR) / "scenarios" / "tune_quick.yaml").string();
  const std::string out = dir.string();
  std::vector<std::string> args = {"tune",      scenario, "--pop",       "5",     "--iters", "2",
                                   "--threads", "2",      "--no-refine", "--out", out};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  std::ostringstream o, e;
  EXPECT_EQ(run_tune(static_cast<int>(argv.size()), argv.data(), o, e), 0) << e.str();
  const std::string json = rdyn::read_file(dir / "result.json");
  EXPECT_NE(json.find("\"saturated_time\""), std::string::npos);
  EXPECT_NE(json.find("\"history\""), std::string::npos);
  const std::string csv = rdyn::read_file(dir / "history.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);
  fs::remove_all(dir);
}

// Cost of one evaluation on scenarios/paper.yaml, by part (for docs/tuner.md):
//   test_tuner --gtest_also_run_disabled_tests --gtest_filter='*Timing*'
TEST(Timing, DISABLED_PaperEvaluation) {
  const auto paper = std::make_shared<const Scenario>(
      load_scenario(fs::path(FOPID_SOURCE_DIR) / "scenarios" / "paper.yaml"));
  const Gains g = Gains::uniform(6, 131.1, 155, 200, 0.106, 0.99);
  using clock = std::chrono::steady_clock;
  auto seconds = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
  const int n = 5;
  auto t0 = clock::now();
  for (int i = 0; i < n; ++i) OperatorBank::build(g, paper->operators);
  auto t1 = clock::now();
  const OperatorBank bank = OperatorBank::build(g, paper->operators);
  auto t2 = clock::now();
  for (int i = 0; i < n; ++i) simulate(*paper, g, {.operators = &bank});
  auto t3 = clock::now();
  for (int i = 0; i < n; ++i)
    simulate(*paper, g, {.operators = &bank, .record = true, .decimation = 1});
  auto t4 = clock::now();
  for (int i = 0; i < n; ++i) {
    simulate(*paper, g, {.operators = &bank, .record = true, .decimation = 10});
  }
  auto t4b = clock::now();
  ProblemOptions po;
  po.bank_cache_size = 0;
  po.evaluation_cache_size = 0;
  const TuningProblem udp(paper, po);
  for (int i = 0; i < n; ++i) udp.evaluate({131.1, 155, 200, 0.106, 0.99});
  auto t5 = clock::now();
  std::printf(
      "bank build %.1f ms, simulation %.1f ms, recorded every step %.1f ms, every 10th %.1f ms, "
      "evaluation (no cache) %.1f ms\n",
      1e3 * seconds(t0, t1) / n, 1e3 * seconds(t2, t3) / n, 1e3 * seconds(t3, t4) / n,
      1e3 * seconds(t4, t4b) / n, 1e3 * seconds(t4b, t5) / n);
  // One refinement Jacobian: 1 + 2·5 simulations (Ceres with max_iterations = 1 also evaluates
  // the start, the trial step and the final point: 3 more).
  for (const int threads : {1, 2}) {
    const TuningProblem cached(paper, {});
    RefineOptions ro;
    ro.max_iterations = 1;
    ro.threads = threads;
    RefineSummary rs;
    const auto a = clock::now();
    Refine(ro, cached, {131.1, 155, 200, 0.106, 0.99}, &rs);
    std::printf("refinement, 1 iteration, %d thread(s): %d simulations, %.2f s\n", threads,
                rs.simulations, seconds(a, clock::now()));
  }
}

TEST(Problem, EvaluationIsTheSameWithAndWithoutARecordedResult) {
  const TuningProblem udp(quick(), {});
  const pagmo::vector_double x{250, 100, 150, 0.4, 0.7};
  SimulationResult r;
  const Evaluation a = udp.evaluate(x);
  const Evaluation b = udp.evaluate(x, nullptr, &r);
  EXPECT_GT(a.excess, 0.0);
  EXPECT_DOUBLE_EQ(a.excess, b.excess);
  EXPECT_DOUBLE_EQ(a.cost, b.cost);
  EXPECT_DOUBLE_EQ(a.cost, udp.fitness(x)[0]);
}

TEST(Problem, BankCacheDoesNotChangeTheCost) {
  ProblemOptions off;
  off.bank_cache_size = 0;
  const TuningProblem cached(quick(), {}), uncached(quick(), off);
  for (const pagmo::vector_double& x :
       {pagmo::vector_double{120, 80, 40, 0.3, 0.9}, pagmo::vector_double{10, 80, 40, 0.3, 0.9}}) {
    EXPECT_EQ(cached.evaluate(x).cost, uncached.evaluate(x).cost);
  }
}

// The names `fopid tune` accepts and results.json records map back to the same enumerators.
TEST(Names, PenaltyAndAlgorithmRoundTrip) {
  for (Penalty p : {Penalty::kExcess, Penalty::kSaturatedTime, Penalty::kDeath, Penalty::kNone}) {
    EXPECT_EQ(parse_penalty(to_string(p)), p) << to_string(p);
  }
  EXPECT_EQ(to_string(Penalty::kSaturatedTime), "time");
  EXPECT_FALSE(parse_penalty("Excess").has_value());
  for (Algorithm a :
       {Algorithm::kGwo, Algorithm::kSga, Algorithm::kPso, Algorithm::kDe, Algorithm::kCmaes}) {
    EXPECT_EQ(parse_algorithm(to_string(a)), a) << to_string(a);
  }
  EXPECT_FALSE(parse_algorithm("ga").has_value());
}

// The optimiser registry is the one list: names, order, enumerators and the population minimum
// SolveGlobal enforces come from it.
TEST(Names, AlgorithmRegistryIsTheListOfOptimisers) {
  const std::span<const AlgorithmInfo> all = registered_algorithms();
  ASSERT_EQ(all.size(), 5u);
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(static_cast<std::size_t>(all[i].algorithm), i) << all[i].name;
    EXPECT_EQ(parse_algorithm(std::string(all[i].name)), all[i].algorithm);
    EXPECT_EQ(&algorithm_info(all[i].algorithm), &all[i]);
    EXPECT_NE(all[i].make, nullptr);
  }
  EXPECT_EQ(algorithm_names(), "gwo, sga, pso, de, cmaes");
  EXPECT_TRUE(algorithm_info(Algorithm::kGwo).batch && algorithm_info(Algorithm::kGwo).whole_run);
  EXPECT_TRUE(algorithm_info(Algorithm::kPso).batch);
  EXPECT_FALSE(algorithm_info(Algorithm::kSga).batch);
  EXPECT_EQ(to_string(static_cast<Algorithm>(all.size())), "?");
  EXPECT_THROW((void)algorithm_info(static_cast<Algorithm>(all.size())), std::invalid_argument);

  GlobalOptions o;
  o.algorithm = Algorithm::kDe;
  o.population = 4;
  GlobalSummary s;
  try {
    SolveGlobal(o, pagmo::problem{pagmo::rosenbrock{2}}, &s);
    ADD_FAILURE() << "de ran with 4 individuals";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "SolveGlobal: de needs a population of at least 5");
  }
}

// ---- refinement methods, bounds, --start, --restarts ----

namespace {

using fopid_test::CliRun;

// Runs `fopid tune ARGS` in-process; returns the exit code, stdout and stderr.
CliRun tune_cli(std::vector<std::string> args) {
  return fopid_test::run_cli(run_tune, "tune", std::move(args));
}

std::string quick_path() {
  return (fs::path(FOPID_SOURCE_DIR) / "scenarios" / "tune_quick.yaml").string();
}

// A path that does not exist yet, in a fresh scratch folder.
fs::path fresh_dir(const std::string& name) {
  return fopid_test::scratch_dir(name) / "out";
}

json::Json read_json(const fs::path& file) {
  return json::Json::parse(rdyn::read_file(file));
}

std::shared_ptr<const Scenario> quick_with(const std::string& extra) {
  std::string text = rdyn::read_file(fs::path(FOPID_SOURCE_DIR) / "scenarios" / "tune_quick.yaml");
  text += extra;
  return std::make_shared<const Scenario>(
      parse_scenario(text, "quick_bounds.yaml", fs::path(FOPID_SOURCE_DIR) / "scenarios"));
}

// The best J found on tune_quick (J* = 3.0684247; docs/tuner.md, the refinement comparison:
// GWO 30 × 40 seed 1, then every method from the global best; BOBYQA found this one). kp and
// ki are on their lower bound 0 (so λ has no effect there).
const pagmo::vector_double kQuickOptimum = {0.0, 0.0, 5.069367644, 0.2825349833, 0.3399167468};

// The ±20 % starts of the comparison: every coordinate × (1 ± 0.2), signs from mt19937(seed).
std::vector<pagmo::vector_double> perturbed_starts(const pagmo::vector_double& x, int count,
                                                   unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<pagmo::vector_double> starts;
  for (int i = 0; i < count; ++i) {
    pagmo::vector_double p = x;
    for (double& v : p) v *= (rng() & 1u) ? 1.2 : 0.8;
    starts.push_back(p);
  }
  return starts;
}

}  // namespace

TEST(Refine, RegistryIsTheListOfMethods) {
  const auto all = registered_refine_methods();
  ASSERT_EQ(all.size(), 3u);
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(static_cast<std::size_t>(all[i].method), i);
    EXPECT_EQ(parse_refine_method(std::string(all[i].name)), all[i].method);
    EXPECT_EQ(&refine_method_info(all[i].method), &all[i]);
  }
  EXPECT_EQ(refine_method_names(), "bobyqa, compass, ceres");
  EXPECT_EQ(RefineOptions{}.method, RefineMethod::kBobyqa);
  EXPECT_FALSE(parse_refine_method("nelder-mead").has_value());
}

// A start outside the box is projected into it, and every method returns a point inside.
TEST(Refine, StartOutsideTheBoxComesBackInside) {
  const TuningProblem udp(quick(), {});
  const auto [lo, hi] = udp.get_bounds();
  for (const RefineMethodInfo& m : registered_refine_methods()) {
    RefineOptions ro;
    ro.method = m.method;
    ro.max_evaluations = 40;
    ro.max_iterations = 2;
    ro.threads = 2;
    RefineSummary s;
    const pagmo::vector_double x0{450.0, -20.0, 120.0, 1.5, 0.0};
    Refine(ro, udp, x0, &s);
    EXPECT_TRUE(s.start_projected) << m.name;
    EXPECT_EQ(s.x_requested, x0);
    EXPECT_EQ(s.x_start, (pagmo::vector_double{300.0, 0.0, 120.0, 1.0, 0.01})) << m.name;
    for (std::size_t j = 0; j < 5; ++j) {
      EXPECT_GE(s.x[j], lo[j]) << m.name << " " << j;
      EXPECT_LE(s.x[j], hi[j]) << m.name << " " << j;
    }
    EXPECT_LE(s.cost, s.cost_start) << m.name;
    EXPECT_DOUBLE_EQ(udp.evaluate(s.x).cost, s.cost) << m.name;
    EXPECT_LE(s.simulations, m.method == RefineMethod::kCeres ? 200 : 40) << m.name;
  }
  RefineSummary s;
  EXPECT_THROW(Refine({}, udp, {1, 2, 3, 0.5, std::nan("")}, &s), std::invalid_argument);
  EXPECT_THROW(Refine({}, udp, {1, 2, 3}, &s), std::invalid_argument);
}

// The refinement comparison of docs/tuner.md:
//   test_tuner --gtest_also_run_disabled_tests --gtest_filter='*RefineComparison*'
// An optimum of tune_quick (GWO 30 × 40, seed 1, then every method from the global best; the
// lowest J is J*), then N = 10 starts at ±20 % of it; per method the number of starts refined to
// within 1 % of J*, the simulations and the wall time.
// FOPID_REFINE_SCENARIO=path and FOPID_REFINE_STARTS=N select another scenario and count.
TEST(Timing, DISABLED_RefineComparison) {
  const char* path = std::getenv("FOPID_REFINE_SCENARIO");
  const char* count = std::getenv("FOPID_REFINE_STARTS");
  const std::shared_ptr<const Scenario> sc =
      path == nullptr ? quick() : std::make_shared<const Scenario>(load_scenario(path));
  const TuningProblem udp(sc, {});
  using clock = std::chrono::steady_clock;
  TuneOptions o;
  o.global.population = 30;
  o.global.generations = 40;
  o.global.seed = 1;
  o.global.threads = 1;
  o.refine = false;
  TuneSummary t;
  Tune(o, sc, &t);
  std::printf("%s: global best J %.8g at", sc->name.c_str(), t.global.best_f);
  for (double v : t.global.best_x) std::printf(" %.10g", v);
  std::printf("\n");
  double best = t.global.best_f;
  pagmo::vector_double best_x = t.global.best_x;
  for (const RefineMethodInfo& m : registered_refine_methods()) {
    RefineOptions ro;
    ro.method = m.method;
    ro.max_evaluations = 1000;
    ro.max_iterations = 50;
    ro.threads = 1;
    RefineSummary s;
    Refine(ro, udp, t.global.best_x, &s);
    std::printf("from the global best, %s: J %.8g, %d simulations, %.2f s, %s\n",
                std::string(m.name).c_str(), s.cost, s.simulations, s.wall_seconds,
                s.brief_report.c_str());
    if (s.cost < best) {
      best = s.cost;
      best_x = s.x;
    }
  }
  std::printf("J* %.8g at", best);
  for (double v : best_x) std::printf(" %.10g", v);
  std::printf("\n");
  const int n = count == nullptr ? 10 : std::atoi(count);
  const std::vector<pagmo::vector_double> starts = perturbed_starts(best_x, n, 20);
  for (const RefineMethodInfo& m : registered_refine_methods()) {
    for (const int budget : {150, 300}) {
      if (m.method == RefineMethod::kCeres && budget == 300) continue;
      int within = 0;
      double sims = 0, seconds = 0, worst = 0;
      std::string costs;
      for (const pagmo::vector_double& x0 : starts) {
        RefineOptions ro;
        ro.method = m.method;
        ro.max_evaluations = budget;
        ro.threads = 1;
        RefineSummary s;
        const auto a = clock::now();
        Refine(ro, udp, x0, &s);
        seconds += std::chrono::duration<double>(clock::now() - a).count();
        sims += s.simulations;
        const double rel = s.cost / best - 1.0;
        worst = std::max(worst, rel);
        if (rel <= 0.01) ++within;
        char buf[64];
        std::snprintf(buf, sizeof buf, " %.3g%%", 100 * rel);
        costs += buf;
      }
      std::printf(
          "%s (budget %d): %d of %d within 1 %% of J*, mean %.0f simulations, mean %.2f s, worst "
          "+%.3g %%; per start:%s\n",
          std::string(m.name).c_str(), m.method == RefineMethod::kCeres ? 15 : budget, within, n,
          sims / n, seconds / n, 100 * worst, costs.c_str());
    }
  }
}

// Multi-start: refine the best global result or every one (docs/tuner.md, --refine-restarts):
//   test_tuner --gtest_also_run_disabled_tests --gtest_filter='*RestartRefineComparison*'
TEST(Timing, DISABLED_RestartRefineComparison) {
  for (const RestartRefine rr : {RestartRefine::kBest, RestartRefine::kAll}) {
    for (const unsigned seed : {1u, 11u}) {
      TuneOptions o;
      o.global.population = 10;
      o.global.generations = 10;
      o.global.seed = seed;
      o.global.threads = 1;
      o.restarts = 5;
      o.restart_refine = rr;
      o.refinement.threads = 1;
      TuneSummary t;
      Tune(o, quick(), &t);
      std::printf("%s, seeds %u..%u: global", rr == RestartRefine::kAll ? "all" : "best", seed,
                  seed + 4);
      for (const RestartRun& r : t.restarts) std::printf(" %.6g", r.cost);
      std::printf("; refined");
      for (const RestartRun& r : t.restarts) std::printf(" %.6g", r.refined ? r.refined_cost : 0);
      std::printf("; final J %.8g, %.1f s\n", t.best_evaluation.cost, t.wall_seconds);
    }
  }
}

// From ±20 % perturbations of the optimum the default method comes back: measured (BOBYQA, 300
// simulations, with the radius escalation) on these five starts J/J* − 1 = 2.1e-6, 1.8e-6,
// 1.4e-7, 1.8e-6, 1.4e-7 (before it: 2.1e-6, 2.0e-6, 1.4e-7, 1.1e-6, 1.4e-7); the test wants
// 4 of 5 within 3 × 2.1e-6 (the aim is 4 of 5 within 1 %).
TEST(Refine, DefaultMethodConvergesFromPerturbedOptimum) {
  const TuningProblem udp(quick(), {});
  const double best = udp.evaluate(kQuickOptimum).cost;
  EXPECT_NEAR(best, 3.0684247, 1e-6);
  int within = 0;
  std::ostringstream seen;
  for (const pagmo::vector_double& x0 : perturbed_starts(kQuickOptimum, 5, 20)) {
    RefineSummary s;
    Refine({}, udp, x0, &s);
    EXPECT_LE(s.simulations, RefineOptions{}.max_evaluations);
    const double rel = s.cost / best - 1.0;
    seen << " " << 100 * rel << " %";
    if (rel <= 3 * 2.1e-6) ++within;
    EXPECT_GT(rel, -1e-3);  // J* is (near) the best there is
  }
  std::printf("J/J* - 1 per start (%%):%s\n", seen.str().c_str());  // the figures in the comment
  EXPECT_GE(within, 4) << seen.str();
}

TEST(Bounds, FromTheScenario) {
  const auto sc = quick_with("tuning:\n  bounds: {kp: [10, 50], mu: [0.2, 1.5]}\n");
  ASSERT_TRUE(sc->tuning_bounds.range[0].has_value());
  EXPECT_EQ(*sc->tuning_bounds.range[0], std::make_pair(10.0, 50.0));
  EXPECT_FALSE(sc->tuning_bounds.range[1].has_value());
  EXPECT_EQ(*sc->tuning_bounds.range[4], std::make_pair(0.2, 1.5));
  // Errors name file:line:column and the key (tune_quick.yaml has 23 lines).
  const std::pair<std::string, std::string> bad[] = {
      {"tuning: {bounds: {kp: [50, 10]}}",
       "quick_bounds.yaml:23:23: tuning.bounds.kp: lower bound "
       "must be < upper bound, got [50, 10]"},
      {"tuning: {bounds: {kp: [5, 5]}}", "tuning.bounds.kp: lower bound must be < upper bound"},
      {"tuning: {bounds: {ki: [-1, 10]}}", "tuning.bounds.ki: must be >= 0"},
      {"tuning: {bounds: {lambda: [0.1, 1.2]}}", "tuning.bounds.lambda: must lie in (0, 1]"},
      {"tuning: {bounds: {lambda: [0, 0.5]}}", "tuning.bounds.lambda: must lie in (0, 1]"},
      {"tuning: {bounds: {mu: [0.1, 2]}}", "tuning.bounds.mu: must lie in (0, 2)"},
      {"tuning: {bounds: {mu: 1}}", "tuning.bounds.mu: expected [lo, hi]"},
      {"tuning: {bounds: {kd: [1, x]}}", "tuning.bounds.kd[1]: not a number"},
      {"tuning: {bounds: {kq: [1, 2]}}", "tuning.bounds.kq: unknown key"},
      {"tuning: {box: 1}", "tuning.box: unknown key"},
  };
  for (const auto& [yaml, message] : bad) {
    try {
      quick_with(yaml + "\n");
      ADD_FAILURE() << yaml;
    } catch (const ScenarioError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

TEST(Bounds, CommandLineOverridesTheScenario) {
  const TuningBounds b = parse_bounds("kp=20:40,lambda=0.05:0.9");
  EXPECT_EQ(*b.range[0], std::make_pair(20.0, 40.0));
  EXPECT_EQ(*b.range[3], std::make_pair(0.05, 0.9));
  EXPECT_FALSE(b.range[4].has_value());
  TuneOptions o;
  o.global.generations = 0;
  o.refine = false;
  o.bounds = b;
  TuneSummary s;
  Tune(o, quick_with("tuning: {bounds: {kp: [10, 50], mu: [0.2, 1.5]}}\n"), &s);
  EXPECT_EQ(s.lower, (pagmo::vector_double{20, 0, 0, 0.05, 0.2}));
  EXPECT_EQ(s.upper, (pagmo::vector_double{40, 300, 300, 0.9, 1.5}));
  // --iters 0 without --start: the box centre.
  EXPECT_FALSE(s.global_run);
  const pagmo::vector_double centre{30, 150, 150, 0.475, 0.85};
  for (std::size_t j = 0; j < 5; ++j) EXPECT_NEAR(s.best_x[j], centre[j], 1e-14) << j;
  const std::pair<const char*, const char*> bad[] = {
      {"kp=5:1", "--bounds: kp: lower bound must be < upper bound, got 5:1"},
      {"mu=0.1:2", "--bounds: mu: must lie in (0, 2)"},
      {"lambda=0:1", "--bounds: lambda: must lie in (0, 1]"},
      {"kd=-1:3", "--bounds: kd: must be >= 0"},
      {"kp=1", "--bounds: kp: expected kp=lo:hi"},
      {"kp=1:nan", "--bounds: kp: expected kp=lo:hi"},
      {"kp=1:2,kp=3:4", "--bounds: kp: given twice"},
      {"gain=1:2", "--bounds: unknown gain 'gain'"},
      {"", "--bounds: expected gain=lo:hi"},
  };
  for (const auto& [text, message] : bad) {
    try {
      parse_bounds(text);
      ADD_FAILURE() << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

TEST(Bounds, BadInputExitsWithTwoAndWritesNothing) {
  const fs::path dir = fresh_dir("tuner_bounds_test");
  const std::vector<std::vector<std::string>> bad = {
      {"--bounds", "kp=5:1"},
      {"--bounds", "mu=0.5:2.5"},
      {"--bounds", "x=1:2"},
      {"--penalty-weight", "0"},
      {"--penalty-weight", "nan"},
      {"--penalty-weight", "inf"},
      {"--penalty-weight", "-1"},
      {"--start", "1,2,nan,0.5,0.5"},
      {"--start", "1,2,3"},
      {"--start", "1,2,3,0.5,0.5,1"},
      {"--start", "1,2,3,0.5,0.5", "--restarts", "2"},
      {"--iters", "0", "--restarts", "2"},
      {"--refine-method", "newton"},
      {"--restarts", "0"}};
  for (const auto& extra : bad) {
    std::vector<std::string> args = {quick_path(), "--pop", "4", "--out", dir.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    const CliRun r = tune_cli(args);
    EXPECT_EQ(r.code, 2) << extra[0] << " " << extra[1] << "\n" << r.err;
    EXPECT_NE(r.err.find(extra[0] == "--iters" ? "--restarts" : extra[0]), std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(dir / "result.json")) << extra[0];
  }
}

// A bad tuning.bounds in the scenario file: exit 2, the message names file:line:column and the
// key, nothing written.
TEST(Bounds, BadScenarioBoundsExitWithTwo) {
  const fs::path dir = fresh_dir("tuner_yaml_bounds_test");
  fs::create_directories(dir);
  std::string text = rdyn::read_file(fs::path(FOPID_SOURCE_DIR) / "scenarios" / "tune_quick.yaml");
  const std::string from = "model: planar_2r.urdf";
  text.replace(text.find(from), from.size(),
               "model: " + (fs::path(FOPID_SOURCE_DIR) / "models" / "planar_2r.urdf").string());
  rdyn::write_file_atomically(dir / "bad.yaml", text + "tuning: {bounds: {mu: [0.5, 2.5]}}\n");
  const CliRun r =
      tune_cli({(dir / "bad.yaml").string(), "--pop", "4", "--out", (dir / "out").string()});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("bad.yaml:23:23: tuning.bounds.mu: must lie in (0, 2)"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

TEST(Start, Parsing) {
  EXPECT_EQ(parse_start("1,2.5,3e1,0.5,0.75", 5), (pagmo::vector_double{1, 2.5, 30, 0.5, 0.75}));
  EXPECT_EQ(parse_start("1,2,3", 3), (pagmo::vector_double{1, 2, 3}));
  for (const auto& [text, dim] :
       std::vector<std::pair<std::string, std::size_t>>{{"1,2,3,0.5", 5},
                                                        {"1,2,3,0.5,0.5", 3},
                                                        {"1,2,nan,0.5,0.5", 5},
                                                        {"1,2,inf", 3},
                                                        {"1,,3", 3},
                                                        {"1,2,3,", 3},
                                                        {"", 3},
                                                        {"a,b,c", 3}}) {
    try {
      parse_start(text, dim);
      ADD_FAILURE() << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--start: ", 0), 0u) << e.what();
    }
  }
}

// A --start outside the box is projected with a note; the coordinates on a bound are reported.
TEST(Start, OutsideTheBoxIsProjectedAndActiveBoundsReported) {
  const fs::path dir = fresh_dir("tuner_start_test");
  const CliRun r = tune_cli({quick_path(), "--iters", "0", "--start", "400,20,30,0.5,0.005",
                             "--refine-evals", "30", "--threads", "2", "--out", dir.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("note: --start 400,20,30,0.5,0.005 is outside the box; projected to "
                       "300,20,30,0.5,0.01"),
            std::string::npos)
      << r.err;
  const json::Json j = read_json(dir / "result.json");
  EXPECT_TRUE(j["global"].is_null());
  EXPECT_EQ(j["refinement"]["method"], "bobyqa");
  EXPECT_TRUE(j["refinement"]["start_projected"].get<bool>());
  EXPECT_EQ(j["refinement"]["start"][0].get<double>(), 300.0);
  EXPECT_LE(j["refinement"]["simulations"].get<int>(), 30);
  EXPECT_EQ(j["bounds"]["kp"][1].get<double>(), 300.0);
  EXPECT_EQ(j["bounds"]["mu"][0].get<double>(), 0.01);
  const json::Json& best = j["best"]["gains"];
  EXPECT_LE(best["kp"].get<double>(), 300.0);
  EXPECT_GE(best["mu"].get<double>(), 0.01);
  EXPECT_LE(j["refinement"]["cost_after"].get<double>(),
            j["refinement"]["cost_before"].get<double>());
  // The active bounds of result.json are those of the function, at its tolerance.
  pagmo::vector_double x;
  for (const char* k : {"kp", "ki", "kd", "lambda", "mu"}) x.push_back(best[k].get<double>());
  const auto active = active_bounds(x, {0, 0, 0, 0.01, 0.01}, {300, 300, 300, 1, 1});
  ASSERT_EQ(j["active_bounds"].size(), active.size());
  for (std::size_t i = 0; i < active.size(); ++i) {
    EXPECT_EQ(j["active_bounds"][i]["name"], std::string(TuningBounds::kNames[active[i].first]));
    EXPECT_EQ(j["active_bounds"][i]["bound"], active[i].second ? "upper" : "lower");
  }
  EXPECT_EQ(j["active_bound_tolerance"].get<double>(), kActiveBoundTolerance);
  fs::remove_all(dir);

  // --no-refine with --iters 0: the projected start itself, with kp on its upper bound.
  const CliRun n = tune_cli({quick_path(), "--iters", "0", "--no-refine", "--start",
                             "400,20,30,0.5,0.5", "--out", dir.string()});
  ASSERT_EQ(n.code, 0) << n.err;
  const json::Json k = read_json(dir / "result.json");
  EXPECT_EQ(k["best"]["gains"]["kp"].get<double>(), 300.0);
  ASSERT_EQ(k["active_bounds"].size(), 1u);
  EXPECT_EQ(k["active_bounds"][0]["name"], "kp");
  EXPECT_EQ(k["active_bounds"][0]["bound"], "upper");
  fs::remove_all(dir);
}

TEST(Bounds, ActiveBoundsUseARelativeTolerance) {
  const pagmo::vector_double lo{0, 0, 0, 0.01, 0.01}, hi{300, 300, 300, 1, 1};
  // kp 0.29 is within 1e-3 · 300 of 0, ki 0.31 is not; λ 0.9992 within 1e-3 · 0.99 of 1.
  const auto a = active_bounds({0.29, 0.31, 150, 0.9992, 0.5}, lo, hi);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0], std::make_pair(std::size_t{0}, false));
  EXPECT_EQ(a[1], std::make_pair(std::size_t{3}, true));
  EXPECT_TRUE(active_bounds({150, 150, 150, 0.5, 0.5}, lo, hi).empty());
}

TEST(PenaltyWeight, IsUsedAndReported) {
  const fs::path dir = fresh_dir("tuner_weight_test");
  const CliRun r =
      tune_cli({quick_path(), "--iters", "0", "--no-refine", "--start", "250,100,150,0.4,0.7",
                "--penalty-weight", "100", "--out", dir.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const json::Json j = read_json(dir / "result.json");
  EXPECT_EQ(j["penalty"]["weight"].get<double>(), 100.0);
  const json::Json& e = j["best"]["evaluation"];
  EXPECT_GT(e["torque_excess_s"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(e["penalty"].get<double>(), 100.0 * e["torque_excess_s"].get<double>());
  fs::remove_all(dir);
}

// The restarts (seeds seed .. seed + N − 1) and the final result do not depend on the thread
// count, and result.json reports every run and the spread.
TEST(Restarts, DeterministicForAnyThreadCountAndReported) {
  std::vector<std::string> outs;
  for (const char* threads : {"1", "2"}) {
    const fs::path dir = fresh_dir(std::string("fopid_tuner_restarts_") + threads);
    const CliRun r = tune_cli({quick_path(), "--pop", "4", "--iters", "2", "--seed", "5",
                               "--restarts", "3", "--refine-restarts", "all", "--refine-evals",
                               "15", "--threads", threads, "--out", dir.string()});
    ASSERT_EQ(r.code, 0) << r.err;
    json::Json j = read_json(dir / "result.json");
    ASSERT_EQ(j["restarts"].size(), 3u);
    std::vector<double> costs;
    for (unsigned i = 0; i < 3; ++i) {
      EXPECT_EQ(j["restarts"][i]["seed"].get<unsigned>(), 5 + i);
      EXPECT_FALSE(j["restarts"][i]["refined_cost"].is_null());
      EXPECT_LE(j["restarts"][i]["refined_cost"].get<double>(),
                j["restarts"][i]["cost"].get<double>());
      costs.push_back(j["restarts"][i]["cost"].get<double>());
    }
    std::sort(costs.begin(), costs.end());
    EXPECT_EQ(j["restart_spread"]["global"]["best"].get<double>(), costs[0]);
    EXPECT_EQ(j["restart_spread"]["global"]["median"].get<double>(), costs[1]);
    EXPECT_EQ(j["restart_spread"]["global"]["worst"].get<double>(), costs[2]);
    EXPECT_LE(j["best"]["evaluation"]["cost"].get<double>(),
              j["restart_spread"]["refined"]["best"].get<double>());
    // Everything but the timings and the thread count (also in `parallel`).
    j["global"].erase("history");
    j["global"].erase("wall_seconds");
    j["refinement"].erase("wall_seconds");
    j.erase("wall_seconds");
    j.erase("threads");
    j.erase("parallel");  // {executor, ranks, threads}
    outs.push_back(json::dump(j));
    fs::remove_all(dir);
  }
  EXPECT_EQ(outs[0], outs[1]);
}

namespace {

// Runs every batch on a ThreadExecutor and counts the jobs it was given.
class CountingExecutor final : public Executor {
 public:
  explicit CountingExecutor(int threads) : inner_(threads) {}
  std::vector<double> run(std::size_t jobs, std::size_t width, std::size_t chunk,
                          const JobChunk& body) const override {
    const std::lock_guard<std::mutex> lock(mutex_);
    jobs_ += jobs;
    ++calls_;
    return inner_.run(jobs, width, chunk, body);
  }
  int threads() const override { return inner_.threads(); }
  std::string name() const override { return "counting"; }
  std::size_t jobs() const { return jobs_; }
  std::size_t calls() const { return calls_; }

 private:
  ThreadExecutor inner_;
  mutable std::mutex mutex_;
  mutable std::size_t jobs_ = 0, calls_ = 0;
};

}  // namespace

// Everything an Evaluation says, compared exactly (cpu_seconds aside: a measurement).
void expect_same_evaluation(const Evaluation& a, const Evaluation& b, const std::string& what) {
  EXPECT_EQ(a.cost, b.cost) << what;
  EXPECT_EQ(a.itae, b.itae) << what;
  EXPECT_EQ(a.penalty, b.penalty) << what;
  EXPECT_EQ(a.excess, b.excess) << what;
  EXPECT_EQ(a.diverged, b.diverged) << what;
  EXPECT_EQ(a.metrics.iae, b.metrics.iae) << what;
  EXPECT_EQ(a.metrics.energy, b.metrics.energy) << what;
  EXPECT_EQ(a.metrics.saturated_time, b.metrics.saturated_time) << what;
  EXPECT_EQ(a.metrics.settling_time, b.metrics.settling_time) << what;
  EXPECT_EQ(a.metrics.peak_torque_commanded, b.metrics.peak_torque_commanded) << what;
  EXPECT_EQ(a.metrics.settled, b.metrics.settled) << what;
}

// A repeated candidate (the same gains, also after the box's clamp) is answered from the cache
// with the bits a simulation gives, and is not simulated: the executor sees only the first.
// Candidates one ulp apart are two candidates.
TEST(Problem, EvaluationCacheAnswersRepeatsWithTheSimulatedBits) {
  const pagmo::vector_double x{120, 80, 40, 0.3, 0.9}, y{0, 80, 40, 0.3, 0.9},
      y_clamped{-5, 80, 40, 0.3, 0.9}, x_next{std::nextafter(120.0, 200.0), 80, 40, 0.3, 0.9};
  ProblemOptions off;
  off.evaluation_cache_size = 0;
  const TuningProblem uncached(quick(), off);
  const auto counting = std::make_shared<CountingExecutor>(1);
  ProblemOptions on;
  on.executor = counting;
  const TuningProblem cached(quick(), on);
  const std::vector<Evaluation> got = cached.evaluate_batch({x, y, x, y_clamped, x_next});
  EXPECT_EQ(cached.repeats(), 2u);  // the second x and y_clamped
  const std::vector<Evaluation> want = uncached.evaluate_batch({x, y, x, y, x_next});
  ASSERT_EQ(got.size(), 5u);
  for (std::size_t i = 0; i < got.size(); ++i) {
    expect_same_evaluation(got[i], want[i], "candidate " + std::to_string(i));
  }
  // One ulp of kp away: simulated, not the cached x (its cost may still round to x's).
  EXPECT_GT(got[4].cpu_seconds, 0.0);
  EXPECT_GT(got[0].cpu_seconds, 0.0);
  EXPECT_EQ(got[2].cpu_seconds, 0.0);
  EXPECT_EQ(got[3].cpu_seconds, 0.0);
  const std::size_t jobs = counting->jobs();
  expect_same_evaluation(cached.evaluate(y), want[1], "y again");
  const TuningProblem copy = cached;  // a plain copy shares the cache
  expect_same_evaluation(copy.evaluate_batch({x_next, x})[1], want[0], "x through a copy");
  EXPECT_EQ(counting->jobs(), jobs);
  EXPECT_EQ(cached.repeats(), 5u);
  const TuningProblem fresh = cached.fresh_copy();  // a cache of its own
  expect_same_evaluation(fresh.evaluate(x), want[0], "x through a fresh copy");
  EXPECT_EQ(counting->jobs(), jobs + 1);
  EXPECT_EQ(fresh.repeats(), 0u);
}

// The cache is first in, first out: with room for one candidate, x is simulated again after y.
TEST(Problem, EvaluationCacheForgetsTheOldestBeyondItsSize) {
  const auto counting = std::make_shared<CountingExecutor>(1);
  ProblemOptions one;
  one.executor = counting;
  one.evaluation_cache_size = 1;
  const TuningProblem p(quick(), one);
  const pagmo::vector_double x{120, 80, 40, 0.3, 0.9}, y{60, 80, 40, 0.3, 0.9};
  const double cost = p.evaluate(x).cost;
  p.evaluate(y);
  EXPECT_EQ(p.evaluate(x).cost, cost);
  EXPECT_EQ(counting->jobs(), 3u);
  EXPECT_EQ(p.repeats(), 0u);
  EXPECT_EQ(p.evaluate(x).cost, cost);
  EXPECT_EQ(counting->jobs(), 3u);
  EXPECT_EQ(p.repeats(), 1u);
}

// pagmo's sga evaluates every individual of a generation again: with the cache those are not
// simulated, and the run is the same to the bit, history included.
TEST(Problem, EvaluationCacheLeavesAGeneticRunAsItIs) {
  TuneOptions o;
  o.global.algorithm = Algorithm::kSga;
  o.global.population = 6;
  o.global.generations = 4;
  o.global.seed = 3;
  o.global.threads = 2;
  o.refine = false;
  TuneSummary with, without;
  Tune(o, quick(), &with);
  o.problem.evaluation_cache_size = 0;
  Tune(o, quick(), &without);
  EXPECT_EQ(with.global.best_x, without.global.best_x);
  EXPECT_EQ(with.global.best_f, without.global.best_f);
  EXPECT_EQ(with.global.fevals, without.global.fevals);
  ASSERT_EQ(with.global.history.size(), without.global.history.size());
  for (std::size_t k = 0; k < with.global.history.size(); ++k) {
    EXPECT_EQ(with.global.history[k].best_cost, without.global.history[k].best_cost) << k;
  }
  EXPECT_GT(with.global.repeats, 0u);
  EXPECT_LT(with.global.repeats, with.global.fevals);
  EXPECT_EQ(without.global.repeats, 0u);
}

// Every simulation of a tuning run (the global stage, the refinement, the best points) goes
// through ProblemOptions::executor, and the result is that of the default executor.
TEST(Executor, EveryEvaluationOfATuningRunGoesThroughIt) {
  TuneOptions o;
  o.global.population = 6;
  o.global.generations = 3;
  o.global.seed = 4;
  o.global.threads = 2;
  o.refinement.max_evaluations = 20;
  // Every evaluation a simulation, so that each is one job (repeats answered from the
  // evaluation cache are not: Problem.EvaluationCache* below).
  o.problem.evaluation_cache_size = 0;
  TuneSummary plain;
  Tune(o, quick(), &plain);
  const auto counting = std::make_shared<CountingExecutor>(2);
  o.problem.executor = counting;
  TuneSummary counted;
  Tune(o, quick(), &counted);
  EXPECT_EQ(counted.best_x, plain.best_x);
  EXPECT_EQ(counted.best_evaluation.cost, plain.best_evaluation.cost);
  // 1 + 3 global batches of 6 candidates, each padded to whole groups of the batch width (the
  // job slots a batch hands the executor: TuningProblem::run_jobs), the refinement's
  // simulations (one job each), and the best points re-evaluated by Tune (global best and, if
  // it improved, the refined one).
  const std::size_t lanes = static_cast<std::size_t>(fopid::default_batch_lanes());
  const std::size_t padded = (6 + lanes - 1) / lanes * lanes;
  const std::size_t reevaluated = counted.refinement.cost < counted.global.best_f ? 2 : 1;
  EXPECT_EQ(counting->jobs(),
            4 * padded + static_cast<std::size_t>(counted.refinement.simulations) + reevaluated);
}

TEST(Executor, EvaluateBatchIsIndependentOfTheThreadCount) {
  std::vector<pagmo::vector_double> xs;
  for (int i = 0; i < 7; ++i) xs.push_back({10.0 + 30.0 * i, 5.0 * i, 40.0 + 10.0 * i, 0.5, 0.6});
  ProblemOptions one, two;
  one.executor = std::make_shared<const ThreadExecutor>(1);
  two.executor = std::make_shared<const ThreadExecutor>(2);
  const std::vector<Evaluation> a = TuningProblem(quick(), one).evaluate_batch(xs);
  const std::vector<Evaluation> b = TuningProblem(quick(), two).evaluate_batch(xs);
  ASSERT_EQ(a.size(), xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) {
    EXPECT_EQ(a[i].cost, b[i].cost) << i;
    EXPECT_EQ(a[i].metrics.saturated_time, b[i].metrics.saturated_time) << i;
  }
  // The packed evaluation carries the metrics: the same as a direct simulation's.
  SimulationResult r;
  const TuningProblem p(quick(), one);
  const Evaluation direct = p.evaluate(xs[3], nullptr, &r);
  const Evaluation packed = p.evaluate(xs[3]);
  EXPECT_EQ(packed.cost, direct.cost);
  EXPECT_EQ(packed.metrics.settling_time, direct.metrics.settling_time);
  EXPECT_EQ(packed.metrics.settled, direct.metrics.settled);
  EXPECT_EQ(packed.metrics.iae, direct.metrics.iae);
  EXPECT_EQ(packed.metrics.divergence_reason, direct.metrics.divergence_reason);
}
