// DecileProgress: one line per tenth of the work, with the time left.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "fopid/progress.hpp"

namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

}  // namespace

TEST(DecileProgress, OneLinePerTenthWithTheTimeLeft) {
  std::ostringstream out;
  fopid::DecileProgress progress(out, "tuning");
  for (unsigned i = 0; i <= 100; ++i) progress.update(i, 100, 0.5 * i, "best J 1.5");
  const std::vector<std::string> lines = lines_of(out.str());
  ASSERT_EQ(lines.size(), 10u) << out.str();
  // 30 of 100 steps in 15 s: 70 steps left at the same rate is 35 s.
  EXPECT_EQ(lines[2], "tuning: 30 % (30/100), best J 1.5, 15.0 s, ~35.0 s left");
  EXPECT_EQ(lines[9], "tuning: 100 % (100/100), best J 1.5, 50.0 s");
}

TEST(DecileProgress, CoarseStepsPrintOnceAndEdgeCases) {
  std::ostringstream out;
  fopid::DecileProgress progress(out, "x");
  progress.update(0, 3, 0.0);  // nothing done: no line
  progress.update(1, 3, 1.0);  // 33 %: the 30 % line
  progress.update(1, 3, 2.0);  // same tenth again: no line
  progress.update(5, 3, 3.0);  // beyond the total: 100 %
  progress.update(6, 3, 4.0);  // already at 100 %
  const std::vector<std::string> lines = lines_of(out.str());
  ASSERT_EQ(lines.size(), 2u) << out.str();
  EXPECT_EQ(lines[0], "x: 30 % (1/3), 1.0 s, ~2.0 s left");
  EXPECT_EQ(lines[1], "x: 100 % (5/3), 3.0 s");
  std::ostringstream empty_out;
  fopid::DecileProgress empty(empty_out, "y");
  empty.update(0, 0, 0.0);  // no work at all is done work
  EXPECT_EQ(empty_out.str(), "y: 100 % (0/0), 0.0 s\n");
}
