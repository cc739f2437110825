// Internal: CPU time of the calling thread or of the whole process, s (what the tuner charges
// an evaluation, Evaluation::cpu_seconds, and a side-by-side run, SolveSideBySide).
#pragma once

#include <time.h>

namespace fopid::tuner::detail {

inline double cpu_seconds(clockid_t clock) {
  timespec t{};
  ::clock_gettime(clock, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

inline double thread_cpu_seconds() {
  return cpu_seconds(CLOCK_THREAD_CPUTIME_ID);
}

inline double process_cpu_seconds() {
  return cpu_seconds(CLOCK_PROCESS_CPUTIME_ID);
}

}  // namespace fopid::tuner::detail
