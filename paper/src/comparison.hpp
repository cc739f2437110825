// Internal to fopid_paper: statistics over the optimiser comparison runs (Fig. 12), shared by
// the claims and the report.
#pragma once

#include <cstddef>
#include <vector>

#include "study.hpp"

namespace fopid::paper {

struct ComparisonStats {
  std::size_t runs = 0;
  double median_final = 0.0, min_final = 0.0, max_final = 0.0;  // best J at the end
  double median_wall = 0.0;       // s per run, wall clock (runs go side by side: indicative only)
  double median_cpu = 0.0;        // s per run, the run's thread CPU time (what the time claim uses)
  unsigned long long fevals = 0;  // per run (the first run's)
};

double median(std::vector<double> v);  // of a non-empty vector; NaN if empty
ComparisonStats comparison_stats(const Study& study, tuner::Algorithm algorithm);
// Seeds on which `a` ends with a strictly lower J than `b`.
int paired_wins(const Study& study, tuner::Algorithm a, tuner::Algorithm b);
// Median over seeds of the thread CPU time at which `algorithm` first reached J <= target (∞
// for a run that never did).
double median_time_to(const Study& study, tuner::Algorithm algorithm, double target);
// Median over seeds of the evaluations after which `algorithm` first reached J <= target (∞
// for a run that never did).
double median_evaluations_to(const Study& study, tuner::Algorithm algorithm, double target);

}  // namespace fopid::paper
