// RefineSideBySide (fopid/tuner/refine.hpp): refinements from several starts whose one-at-a-time
// simulations are evaluated together. Each ends exactly where Refine() ends alone from its start,
// whatever the thread count, and bad starts are refused by name before anything is simulated.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "../common/short_paper.hpp"
#include "fopid/tuner/problem.hpp"
#include "fopid/tuner/refine.hpp"

using namespace fopid;
using namespace fopid::tuner;

namespace {

using fopid_test::short_paper;

// Three starts: near Table 2, elsewhere in the box, and one outside it (projected).
std::vector<pagmo::vector_double> starts() {
  return {{131.1, 155.0, 200.0, 0.106, 0.99},
          {150.0, 120.0, 60.0, 0.5, 0.8},
          {90.0, 1e6, 150.0, 0.3, 0.6}};
}

void expect_same(const RefineSummary& together, const RefineSummary& alone) {
  EXPECT_EQ(together.x, alone.x);
  EXPECT_EQ(together.cost, alone.cost);
  EXPECT_EQ(together.itae, alone.itae);
  EXPECT_EQ(together.cost_start, alone.cost_start);
  EXPECT_EQ(together.x_start, alone.x_start);
  EXPECT_EQ(together.start_projected, alone.start_projected);
  EXPECT_EQ(together.simulations, alone.simulations);
  EXPECT_EQ(together.improved, alone.improved);
  EXPECT_EQ(together.brief_report, alone.brief_report);
}

}  // namespace

TEST(RefineSideBySide, EveryRunEndsWhereItEndsAlone) {
  const auto scenario = short_paper();
  const TuningProblem problem(scenario, {});
  const std::vector<pagmo::vector_double> x0 = starts();
  for (RefineMethod method : {RefineMethod::kBobyqa, RefineMethod::kCompass}) {
    RefineOptions options;
    options.method = method;
    options.max_evaluations = 30;
    std::vector<RefineSummary> alone(x0.size());
    for (std::size_t k = 0; k < x0.size(); ++k) {
      Refine(options, TuningProblem(scenario, {}), x0[k], &alone[k]);
    }
    EXPECT_TRUE(alone[2].start_projected);
    for (int threads : {1, 2}) {
      SCOPED_TRACE(to_string(method) + ", threads " + std::to_string(threads));
      options.threads = threads;
      std::vector<RefineSummary> together;
      RefineSideBySide(options, problem, x0, &together);
      ASSERT_EQ(together.size(), x0.size());
      for (std::size_t k = 0; k < x0.size(); ++k) {
        SCOPED_TRACE("start " + std::to_string(k));
        expect_same(together[k], alone[k]);
      }
    }
  }
}

TEST(RefineSideBySide, OneStartOrNoneIsRefineItself) {
  const auto scenario = short_paper();
  const TuningProblem problem(scenario, {});
  RefineOptions options;
  options.max_evaluations = 12;
  const std::vector<pagmo::vector_double> one = {starts()[1]};
  std::vector<RefineSummary> together;
  RefineSideBySide(options, problem, one, &together);
  ASSERT_EQ(together.size(), 1u);
  RefineSummary alone;
  Refine(options, problem, one[0], &alone);
  expect_same(together[0], alone);
  RefineSideBySide(options, problem, {}, &together);
  EXPECT_TRUE(together.empty());
}

TEST(RefineSideBySide, BadStartsAreRefusedByName) {
  const auto scenario = short_paper();
  const TuningProblem problem(scenario, {});
  RefineOptions options;
  std::vector<RefineSummary> out;
  auto message_of = [&](const std::vector<pagmo::vector_double>& x0) {
    try {
      RefineSideBySide(options, problem, x0, &out);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::vector<pagmo::vector_double> x0 = starts();
  x0[1].pop_back();
  EXPECT_EQ(message_of(x0), "starts[1]: wrong dimension (4 values, the problem has 5)");
  x0 = starts();
  x0[2][3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(message_of(x0), "starts[2]: not finite");
  EXPECT_THROW(RefineSideBySide(options, problem, starts(), nullptr), std::invalid_argument);
}
