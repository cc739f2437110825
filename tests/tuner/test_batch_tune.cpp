// The tuner's batched evaluation (ProblemOptions::batch_lanes, `fopid tune --batch`): the same
// search with one simulate() per candidate and with SIMD lanes ends at the same gains and cost.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include <pagmo/problem.hpp>

#include "../common/short_paper.hpp"
#include "fopid/batch_simulator.hpp"
#include "fopid/scenario_yaml.hpp"
#include "fopid/tuner/global.hpp"
#include "fopid/tuner/problem.hpp"

using namespace fopid;
using namespace fopid::tuner;

namespace {

using fopid_test::short_paper;

GlobalSummary gwo(std::shared_ptr<const Scenario> sc, int lanes, int threads) {
  ProblemOptions po;
  po.batch_lanes = lanes;
  GlobalOptions o;
  o.population = 12;
  o.generations = 3;
  o.seed = 5;
  o.threads = threads;
  GlobalSummary s;
  SolveGlobal(o, pagmo::problem{TuningProblem(sc, po)}, &s);
  return s;
}

}  // namespace

TEST(BatchTuning, ResultDoesNotDependOnTheBatchWidth) {
  const auto sc = short_paper();
  const GlobalSummary scalar = gwo(sc, 1, 2);
  ASSERT_EQ(scalar.history.size(), 4u);
  for (SimdArch arch : supported_simd_archs()) {
    const GlobalSummary batched = gwo(sc, simd_lanes(arch), 2);
    EXPECT_EQ(batched.best_x, scalar.best_x) << to_string(arch);
    // The costs agree to the batched simulation's tolerance (tests/simulator/test_batch.cpp).
    EXPECT_LE(std::abs(batched.best_f - scalar.best_f), 3e-13 * std::abs(scalar.best_f));
    EXPECT_EQ(batched.fevals, scalar.fevals);
  }
  const GlobalSummary widest = gwo(sc, 0, 1);  // the default width, one thread
  EXPECT_EQ(widest.best_x, scalar.best_x);
}

// The same for an arm of another number of joints (the planar 2R of tune_quick.yaml), whose
// lanes run the loop sized at run time.
TEST(BatchTuning, ResultDoesNotDependOnTheBatchWidthOnTwoJoints) {
  LoadOptions options;
  options.models_dir = FOPID_MODELS_DIR;
  const auto sc = std::make_shared<const Scenario>(
      load_scenario(std::string(FOPID_SOURCE_DIR) + "/scenarios/tune_quick.yaml", options));
  ASSERT_EQ(sc->dof(), 2);
  const GlobalSummary scalar = gwo(sc, 1, 2);
  for (SimdArch arch : supported_simd_archs()) {
    const GlobalSummary batched = gwo(sc, simd_lanes(arch), 2);
    EXPECT_EQ(batched.best_x, scalar.best_x) << to_string(arch);
    // Within the 2R arm's lane tolerance (tests/simulator/test_batch.cpp, 1e-12).
    EXPECT_LE(std::abs(batched.best_f - scalar.best_f), 1e-12 * std::abs(scalar.best_f));
    EXPECT_EQ(batched.fevals, scalar.fevals);
  }
}

TEST(BatchTuning, EvaluateBatchEqualsEvaluate) {
  const auto sc = short_paper();
  const TuningProblem udp(sc, {});
  std::vector<pagmo::vector_double> xs;
  for (int i = 0; i < 11; ++i) {
    xs.push_back({20.0 + 25.0 * i, 10.0 * i, 250.0 - 20.0 * i, 0.05 + 0.09 * i, 0.95 - 0.08 * i});
  }
  xs.push_back({131.1, 155, 200, 1.0, 0.99});  // λ = 1: the scalar path inside the batch
  const std::vector<Evaluation> batch = udp.evaluate_batch(xs);
  ASSERT_EQ(batch.size(), xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const Evaluation e = udp.evaluate(xs[i]);
    EXPECT_EQ(batch[i].diverged, e.diverged) << i;
    EXPECT_LE(std::abs(batch[i].cost - e.cost), 3e-13 * std::abs(e.cost)) << i;
  }
}
