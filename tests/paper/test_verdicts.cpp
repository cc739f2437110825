// The claims table's verdict rules (paper/src/verdicts.hpp) at their boundaries: each
// threshold on both sides, with the strictness the rule text in the report states, and "not
// tested" for a case the scenario lacks.
#include <gtest/gtest.h>

#include <cmath>

#include "verdicts.hpp"

namespace v = fopid::paper::verdict;

namespace {
double just_above(double x) {
  return std::nextafter(x, 1e300);
}
double just_below(double x) {
  return std::nextafter(x, -1e300);
}
}  // namespace

TEST(Verdicts, Settling) {
  EXPECT_EQ(v::settling(true, 3.0), v::kHolds);
  EXPECT_EQ(v::settling(true, just_above(3.0)), v::kPartly);
  EXPECT_EQ(v::settling(true, 5.0), v::kPartly);
  EXPECT_EQ(v::settling(true, just_above(5.0)), v::kNot);
  EXPECT_EQ(v::settling(false, 0.5), v::kNot);  // a joint never settled
}

TEST(Verdicts, SettlingRatio) {
  EXPECT_EQ(v::settling_ratio(2.0), v::kHolds);
  EXPECT_EQ(v::settling_ratio(just_below(2.0)), v::kPartly);
  EXPECT_EQ(v::settling_ratio(just_above(1.2)), v::kPartly);
  EXPECT_EQ(v::settling_ratio(1.2), v::kNot);
}

TEST(Verdicts, Wins) {
  EXPECT_EQ(v::wins(2, 2), v::kHolds);
  EXPECT_EQ(v::wins(1, 2), v::kPartly);
  EXPECT_EQ(v::wins(0, 2), v::kNot);
}

TEST(Verdicts, ErrorFree) {
  EXPECT_EQ(v::error_free(3.0, 7.0), v::kHolds);
  EXPECT_EQ(v::error_free(just_above(3.0), 7.0), v::kPartly);
  EXPECT_EQ(v::error_free(3.0, just_below(7.0)), v::kPartly);
  EXPECT_EQ(v::error_free(4.0, 4.0), v::kNot);  // not earlier
  EXPECT_EQ(v::error_free(5.0, 4.0), v::kNot);
}

TEST(Verdicts, Smoother) {
  EXPECT_EQ(v::smoother(just_below(0.9)), v::kHolds);
  EXPECT_EQ(v::smoother(0.9), v::kPartly);
  EXPECT_EQ(v::smoother(just_below(1.0)), v::kPartly);
  EXPECT_EQ(v::smoother(1.0), v::kNot);
}

TEST(Verdicts, LessEnergy) {
  EXPECT_EQ(v::less_energy(just_below(0.95)), v::kHolds);
  EXPECT_EQ(v::less_energy(0.95), v::kPartly);
  EXPECT_EQ(v::less_energy(1.05), v::kPartly);
  EXPECT_EQ(v::less_energy(just_above(1.05)), v::kNot);
}

TEST(Verdicts, WithinLimits) {
  EXPECT_EQ(v::within_limits(0.0, 10.0), v::kHolds);
  EXPECT_EQ(v::within_limits(1e-3, 10.0), v::kPartly);
  EXPECT_EQ(v::within_limits(0.5, 10.0), v::kPartly);  // 5 % of 10 s
  EXPECT_EQ(v::within_limits(just_above(0.5), 10.0), v::kNot);
}

TEST(Verdicts, ImpulseNotTestedWithoutADisturbance) {
  EXPECT_EQ(v::impulse_rejected(false, false, 0.0), v::kNotTested);
  EXPECT_EQ(v::impulse_rejected(true, true, 2.0), v::kHolds);
  EXPECT_EQ(v::impulse_rejected(true, true, just_above(2.0)), v::kPartly);
  EXPECT_EQ(v::impulse_rejected(true, false, 0.1), v::kNot);
}

TEST(Verdicts, NoiseNotTestedWithoutNoise) {
  EXPECT_EQ(v::noise_suppressed(false, 0.0), v::kNotTested);
  EXPECT_EQ(v::noise_suppressed(true, just_below(0.5)), v::kHolds);
  EXPECT_EQ(v::noise_suppressed(true, 0.5), v::kPartly);
  EXPECT_EQ(v::noise_suppressed(true, just_below(1.0)), v::kPartly);
  EXPECT_EQ(v::noise_suppressed(true, 1.0), v::kNot);
}

TEST(Verdicts, NoiseOnBothVelocityMeasurements) {
  EXPECT_EQ(v::noise_suppressed_both(false, 0.0, 0.0), v::kNotTested);
  // Both below 0.5, in either order.
  EXPECT_EQ(v::noise_suppressed_both(true, just_below(0.5), 0.1), v::kHolds);
  EXPECT_EQ(v::noise_suppressed_both(true, 0.1, just_below(0.5)), v::kHolds);
  // One at 0.5: the worse decides, partly.
  EXPECT_EQ(v::noise_suppressed_both(true, 0.1, 0.5), v::kPartly);
  EXPECT_EQ(v::noise_suppressed_both(true, 0.5, 0.1), v::kPartly);
  EXPECT_EQ(v::noise_suppressed_both(true, 0.5, just_below(1.0)), v::kPartly);
  // The worse at 1: partly only if the other is below 0.5.
  EXPECT_EQ(v::noise_suppressed_both(true, just_below(0.5), 1.0), v::kPartly);
  EXPECT_EQ(v::noise_suppressed_both(true, 1.0, just_below(0.5)), v::kPartly);
  EXPECT_EQ(v::noise_suppressed_both(true, 0.5, 1.0), v::kNot);
  EXPECT_EQ(v::noise_suppressed_both(true, 1.0, 0.5), v::kNot);
  EXPECT_EQ(v::noise_suppressed_both(true, 3.0, 2.0), v::kNot);
}

TEST(Verdicts, OptimiserComparison) {
  EXPECT_EQ(v::lower_cost(true, true), v::kHolds);
  EXPECT_EQ(v::lower_cost(true, false), v::kPartly);
  EXPECT_EQ(v::lower_cost(false, true), v::kPartly);
  EXPECT_EQ(v::lower_cost(false, false), v::kNot);
  // Time alone: no solution-quality escape hatch.
  EXPECT_EQ(v::shorter_time(0.9), v::kHolds);
  EXPECT_EQ(v::shorter_time(just_above(0.9)), v::kPartly);
  EXPECT_EQ(v::shorter_time(1.1), v::kPartly);
  EXPECT_EQ(v::shorter_time(just_above(1.1)), v::kNot);
}

TEST(Verdicts, Table2) {
  EXPECT_EQ(v::table2_optimal(1.05), v::kHolds);
  EXPECT_EQ(v::table2_optimal(just_above(1.05)), v::kPartly);
  EXPECT_EQ(v::table2_optimal(1.5), v::kPartly);
  EXPECT_EQ(v::table2_optimal(just_above(1.5)), v::kNot);
}
