// SolveSideBySide (fopid/tuner/side_by_side.hpp): independent optimiser runs whose candidates
// are simulated together. A run side by side ends exactly where it ends alone (sga, de and cmaes
// alone on the scalar path: the lanes give its bits), the result does not depend on the thread
// count, the CPU time is accounted to the runs, and a round starts as soon as its lanes are full.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <thread>
#include <vector>

#include <pagmo/problem.hpp>

#include "../common/short_paper.hpp"
#include "fopid/scenario_yaml.hpp"
#include "fopid/tuner/global.hpp"
#include "fopid/tuner/parallel.hpp"
#include "fopid/tuner/problem.hpp"
#include "fopid/tuner/side_by_side.hpp"
#include "side_by_side_problem.hpp"  // internal: the rendezvous

using namespace fopid;
using namespace fopid::tuner;

namespace {

using fopid_test::short_paper;

GlobalOptions run_of(Algorithm algorithm, unsigned seed) {
  GlobalOptions o;
  o.algorithm = algorithm;
  o.population = 12;
  o.generations = 3;
  o.seed = seed;
  o.threads = 2;
  return o;
}

// Every registered optimiser on seeds 1 and 2.
std::vector<GlobalOptions> every_algorithm() {
  std::vector<GlobalOptions> runs;
  for (unsigned seed = 1; seed <= 2; ++seed)
    for (const AlgorithmInfo& a : registered_algorithms())
      runs.push_back(run_of(a.algorithm, seed));
  return runs;
}

SideBySideSummary side_by_side(const TuningProblem& problem, const std::vector<GlobalOptions>& runs,
                               int threads) {
  SideBySideOptions options;
  options.threads = threads;
  SideBySideSummary summary;
  SolveSideBySide(options, problem, runs, &summary);
  return summary;
}

}  // namespace

TEST(SideBySide, EveryRunEndsWhereItEndsAlone) {
  const auto scenario = short_paper();
  const TuningProblem problem(scenario, {});
  const std::vector<GlobalOptions> runs = every_algorithm();
  const SideBySideSummary together = side_by_side(problem, runs, 2);
  ASSERT_EQ(together.runs.size(), runs.size());
  std::size_t candidates = 0, repeats = 0;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    SCOPED_TRACE(to_string(runs[k].algorithm) + " seed " + std::to_string(runs[k].seed));
    GlobalSummary alone;
    SolveGlobal(runs[k], pagmo::problem{TuningProblem(scenario, {})}, &alone);
    const GlobalSummary& t = together.runs[k].global;
    EXPECT_EQ(t.fevals, alone.fevals);
    // The same repeats answered from the run's own evaluation cache as alone (sga's unchanged
    // individuals).
    EXPECT_EQ(t.repeats, alone.repeats);
    if (runs[k].algorithm == Algorithm::kSga) {
      EXPECT_GT(t.repeats, 0u);
    }
    candidates += t.fevals;
    repeats += t.repeats;
    ASSERT_EQ(t.history.size(), alone.history.size());
    // Alone, GWO and pso_gen batch their candidates and pagmo's serial algorithms run the
    // scalar simulation; side by side every candidate is on lanes. A lane gives the scalar
    // simulation's bits whatever its neighbours and instruction set (tests/simulator), so every
    // run ends exactly where it ends alone.
    EXPECT_EQ(t.best_x, alone.best_x);
    EXPECT_EQ(t.best_f, alone.best_f);
    for (std::size_t h = 0; h < t.history.size(); ++h)
      EXPECT_EQ(t.history[h].best_cost, alone.history[h].best_cost) << h;
  }
  EXPECT_EQ(together.candidates, candidates);
  EXPECT_EQ(together.simulated, candidates - repeats);
  // de and cmaes ask for one candidate at a time, each in a round of its own: 12 · 3 rounds
  // after the initial population's at least. How the requests meet in rounds depends on timing
  // (a round starts once the waiting requests fill the lanes: Rendezvous test below), the
  // results do not.
  EXPECT_GE(together.rounds, 12u * 3u);
  EXPECT_LE(together.rounds, together.candidates);
}

TEST(SideBySide, ResultDoesNotDependOnTheThreadCount) {
  const TuningProblem problem(short_paper(), {});
  const std::vector<GlobalOptions> runs = every_algorithm();
  const SideBySideSummary one = side_by_side(problem, runs, 1);
  const SideBySideSummary two = side_by_side(problem, runs, 2);
  ASSERT_EQ(one.runs.size(), two.runs.size());
  for (std::size_t k = 0; k < runs.size(); ++k) {
    EXPECT_EQ(one.runs[k].global.best_x, two.runs[k].global.best_x) << k;
    EXPECT_EQ(one.runs[k].global.best_f, two.runs[k].global.best_f) << k;
    EXPECT_EQ(one.runs[k].global.fevals, two.runs[k].global.fevals) << k;
  }
  EXPECT_EQ(one.candidates, two.candidates);
  EXPECT_EQ(one.simulated, two.simulated);
}

// The rendezvous (internal) starts a round as soon as the waiting requests hold enough
// candidates to simulate to fill every thread's lanes, without waiting for the other runs, and
// answers a request its run's evaluation cache holds whole at once, without a round. Run 1 asks
// for nothing until run 0 has both answers; if a round waited for every live run, run 0 would
// wait for run 1 to end (after a minute here) and the test fails instead of hanging.
TEST(Rendezvous, StartsARoundOnceTheLanesAreFullAndAnswersRepeatsAtOnce) {
  ProblemOptions options;
  options.batch_lanes = 2;  // one thread of two lanes: a round of two candidates fills it
  const TuningProblem problem(short_paper(), options);
  const ThreadExecutor executor(1);
  tuner::detail::Rendezvous rendezvous(problem, 2, executor);
  const pagmo::vector_double a{100, 100, 100, 0.5, 0.5}, b{50, 10, 20, 0.3, 0.7};
  std::atomic<bool> answered{false};
  std::vector<Evaluation> first, repeat;
  bool run_1_saw_the_answers = false;
  tuner::detail::run_side_by_side(rendezvous, 2, [&](std::size_t run) {
    if (run == 0) {
      first = rendezvous.request(0, {a, b});
      repeat = rendezvous.request(0, {b});
      answered = true;
      return;
    }
    for (int i = 0; i < 6000 && !answered; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    run_1_saw_the_answers = answered;
  });
  EXPECT_TRUE(run_1_saw_the_answers);
  ASSERT_EQ(first.size(), 2u);
  ASSERT_EQ(repeat.size(), 1u);
  EXPECT_EQ(repeat[0].cost, first[1].cost);
  EXPECT_EQ(repeat[0].cpu_seconds, 0.0);
  EXPECT_EQ(rendezvous.rounds(), 1u);
  EXPECT_EQ(rendezvous.candidates(), 3u);
  EXPECT_EQ(rendezvous.simulated(), 2u);
  EXPECT_EQ(rendezvous.repeats(0), 1u);
}

TEST(SideBySide, CpuTimeIsAccountedToTheRuns) {
  const TuningProblem problem(short_paper(), {});
  const std::vector<GlobalOptions> runs = every_algorithm();
  const SideBySideSummary s = side_by_side(problem, runs, 2);
  double shares = 0.0;
  for (const SideBySideRun& r : s.runs) {
    ASSERT_EQ(r.cpu_seconds.size(), r.global.history.size());
    for (std::size_t h = 1; h < r.cpu_seconds.size(); ++h)
      EXPECT_LE(r.cpu_seconds[h - 1], r.cpu_seconds[h]);
    EXPECT_LE(r.cpu_seconds.back(), r.cpu_total);
    EXPECT_GT(r.own_cpu_seconds, 0.0);
    shares += r.cpu_total - r.own_cpu_seconds;
  }
  // The rounds' CPU time is split over the runs, nothing lost or counted twice.
  EXPECT_NEAR(shares, s.simulation_cpu_seconds, 1e-9 * s.simulation_cpu_seconds);
  // A share is by candidates per round: a run's candidates in a round of many cost less than
  // a lone candidate in a round of few, so shares differ between runs of equal evaluations.
  for (const SideBySideRun& r : s.runs) EXPECT_GT(r.cpu_total - r.own_cpu_seconds, 0.0);
}

TEST(SideBySide, StopEndsEveryRunWithoutHanging) {
  const TuningProblem problem(short_paper(), {});
  const std::atomic<bool> stop{true};
  SideBySideOptions options;
  options.threads = 2;
  options.stop = &stop;
  SideBySideSummary s;
  SolveSideBySide(options, problem, every_algorithm(), &s);
  for (const SideBySideRun& r : s.runs) {
    // The initial population is evaluated, then every run stops before its first iteration
    // (GWO: before its first move).
    EXPECT_EQ(r.global.fevals, 12u);
  }
}

TEST(SideBySide, BadInputIsRefusedBeforeAnyRunStarts) {
  const TuningProblem problem(short_paper(), {});
  std::vector<GlobalOptions> runs{run_of(Algorithm::kGwo, 1), run_of(Algorithm::kDe, 1)};
  runs[1].population = 4;  // de needs 5
  SideBySideSummary s;
  EXPECT_THROW(SolveSideBySide({}, problem, runs, &s), std::invalid_argument);
  EXPECT_THROW(SolveSideBySide({}, problem, runs, nullptr), std::invalid_argument);
  SolveSideBySide({}, problem, {}, &s);
  EXPECT_TRUE(s.runs.empty());
  EXPECT_EQ(s.rounds, 0u);
}

TEST(SideBySide, CandidatesOfCopiesOnlyGoInOneBatch) {
  const auto scenario = short_paper();
  const TuningProblem problem(scenario, {});
  const TuningProblem copy = problem.fresh_copy();
  const std::vector<pagmo::vector_double> xs{{100, 100, 100, 0.5, 0.5}, {50, 10, 20, 0.3, 0.7}};
  const ThreadExecutor executor(2);
  const std::vector<const TuningProblem*> owners{&problem, &copy};
  const std::vector<Evaluation> together = problem.evaluate_batch(xs, owners, executor);
  const std::vector<Evaluation> alone = problem.evaluate_batch(xs, executor);
  ASSERT_EQ(together.size(), 2u);
  for (std::size_t c = 0; c < 2; ++c) {
    EXPECT_EQ(together[c].cost, alone[c].cost);
    // Both in one batch of lanes: each carries half its CPU time.
    EXPECT_GT(together[c].cpu_seconds, 0.0);
  }
  EXPECT_EQ(together[0].cpu_seconds, together[1].cpu_seconds);
  // Another problem on the same scenario with other options is not a copy.
  ProblemOptions other;
  other.penalty_weight = 1.0;
  const TuningProblem different(scenario, other);
  const std::vector<const TuningProblem*> wrong{&problem, &different};
  EXPECT_THROW(problem.evaluate_batch(xs, wrong, executor), std::invalid_argument);
  const std::vector<const TuningProblem*> short_list{&problem};
  EXPECT_THROW(problem.evaluate_batch(xs, short_list, executor), std::invalid_argument);
}

TEST(SideBySide, ARunThatThrowsEndsAloneAndTheErrorReachesTheCaller) {
  const TuningProblem problem(short_paper(), {});
  std::vector<GlobalOptions> runs = every_algorithm();
  // sga's first iteration: its thread leaves in the middle of the rounds.
  runs[1].progress = [](const HistoryPoint& h) {
    if (h.iteration == 1) throw std::runtime_error("progress failed");
  };
  SideBySideOptions options;
  options.threads = 2;
  SideBySideSummary s;
  EXPECT_THROW(
      {
        try {
          SolveSideBySide(options, problem, runs, &s);
        } catch (const std::runtime_error& e) {
          EXPECT_STREQ(e.what(), "progress failed");
          throw;
        }
      },
      std::runtime_error);
  // The other runs went on to the end.
  EXPECT_EQ(s.runs[0].global.fevals, 12u * 4u);
  EXPECT_EQ(s.runs[2].global.fevals, 12u * 4u);
}
