// See comparison.hpp.
#include "comparison.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace fopid::paper {

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

ComparisonStats comparison_stats(const Study& s, tuner::Algorithm algorithm) {
  ComparisonStats st;
  std::vector<double> finals, walls;
  for (const ComparisonRun& r : s.comparison) {
    if (r.algorithm != algorithm) continue;
    if (st.runs++ == 0) st.fevals = r.summary.fevals;
    finals.push_back(r.summary.best_f);
    walls.push_back(r.summary.wall_seconds);
  }
  if (st.runs == 0) return st;
  st.median_final = median(finals);
  st.min_final = *std::min_element(finals.begin(), finals.end());
  st.max_final = *std::max_element(finals.begin(), finals.end());
  st.median_wall = median(walls);
  return st;
}

int paired_wins(const Study& s, tuner::Algorithm a, tuner::Algorithm b) {
  std::map<unsigned, double> fa, fb;
  for (const ComparisonRun& r : s.comparison) {
    if (r.algorithm == a) fa[r.seed] = r.summary.best_f;
    if (r.algorithm == b) fb[r.seed] = r.summary.best_f;
  }
  int wins = 0;
  for (const auto& [seed, f] : fa)
    if (fb.count(seed) && f < fb[seed]) ++wins;
  return wins;
}

double median_time_to(const Study& s, tuner::Algorithm algorithm, double target) {
  std::vector<double> times;
  for (const ComparisonRun& r : s.comparison) {
    if (r.algorithm != algorithm) continue;
    double t = std::numeric_limits<double>::infinity();
    for (const tuner::HistoryPoint& h : r.summary.history) {
      if (h.best_cost <= target) {
        t = h.wall_seconds;
        break;
      }
    }
    times.push_back(t);
  }
  return median(times);
}

}  // namespace fopid::paper
