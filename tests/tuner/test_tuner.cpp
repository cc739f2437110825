// Tests of the tuner (fopid/tuner/*.hpp); tiny budgets so the suite stays fast. pagmo's sga
// (real-coded, polynomial mutation) is the least precise baseline and gets looser tolerances.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include <pagmo/problem.hpp>
#include <pagmo/problems/rastrigin.hpp>
#include <pagmo/problems/rosenbrock.hpp>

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
