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
  double median_wall = 0.0;  // s per run, wall clock (side by side: the whole stage's, about)
  // s per run, CPU time (what the time claim uses): one at a time the process's over the run;
  // side by side the run's own thread plus its share of the batches (ComparisonRun).
  double median_cpu = 0.0;
  double median_own_cpu = 0.0;    // s per run, the algorithm's own thread (side by side; else 0)
  unsigned long long fevals = 0;  // per run (the first run's)
  // Per run, median over seeds: the evaluations simulated, the others repeats of an earlier
  // candidate answered from the run's evaluation cache (GlobalSummary::repeats).
  double median_simulated = 0.0;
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
