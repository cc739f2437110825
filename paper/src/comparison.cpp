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
  std::vector<double> finals, walls, cpus, own, simulated;
  for (const ComparisonRun& r : s.comparison) {
    if (r.algorithm != algorithm) continue;
    if (st.runs++ == 0) st.fevals = r.summary.fevals;
    finals.push_back(r.summary.best_f);
    walls.push_back(r.summary.wall_seconds);
    cpus.push_back(r.cpu_total);
    own.push_back(r.own_cpu);
    simulated.push_back(static_cast<double>(r.summary.fevals - r.summary.repeats));
  }
  if (st.runs == 0) return st;
  st.median_final = median(finals);
  st.min_final = *std::min_element(finals.begin(), finals.end());
  st.max_final = *std::max_element(finals.begin(), finals.end());
  st.median_wall = median(walls);
  st.median_cpu = median(cpus);
  st.median_own_cpu = median(own);
  st.median_simulated = median(simulated);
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

namespace {

// Median over the runs of `algorithm` of what `at(run, k)` gives at the first history point k
// with best J <= target (∞ for a run that never got there).
template <class At>
double median_at_target(const Study& s, tuner::Algorithm algorithm, double target, At at) {
  std::vector<double> values;
  for (const ComparisonRun& r : s.comparison) {
    if (r.algorithm != algorithm) continue;
    double v = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < r.summary.history.size(); ++k) {
      if (r.summary.history[k].best_cost <= target) {
        v = at(r, k);
        break;
      }
    }
    values.push_back(v);
  }
  return median(values);
}

}  // namespace

double median_time_to(const Study& s, tuner::Algorithm algorithm, double target) {
  return median_at_target(s, algorithm, target, [](const ComparisonRun& r, std::size_t k) {
    return k < r.cpu_seconds.size() ? r.cpu_seconds[k] : r.cpu_total;
  });
}

double median_evaluations_to(const Study& s, tuner::Algorithm algorithm, double target) {
  return median_at_target(s, algorithm, target, [](const ComparisonRun& r, std::size_t k) {
    return static_cast<double>(r.summary.history[k].fevals);
  });
}

}  // namespace fopid::paper
