// Progress of long work (tuning, the study) when the output is not a terminal: one line per
// tenth of the work, so that a log or a CI job shows the run is alive and how long is left,
// without the carriage-return status line a terminal gets.
//
// Usage
//   fopid::DecileProgress progress(std::cerr, "tuning");
//   for (...) progress.update(done, total, seconds_since_start, "best J 12.9");
// prints e.g. "tuning: 30 % (30/100), best J 12.9, 4.1 s, ~9.6 s left" when `done` first
// reaches 10 %, 20 %, ... of `total`. The time left is the elapsed time scaled by the work left
// (done > 0), the estimate of a run whose steps cost the same.
#pragma once

#include <iosfwd>
#include <string>

namespace fopid {

class DecileProgress {
 public:
  DecileProgress(std::ostream& out, std::string label) : out_(&out), label_(std::move(label)) {}

  // Prints one line if done / total reached a tenth not yet reported; `detail` (may be empty)
  // goes after the counts. done > total and total == 0 are reported as 100 %.
  void update(unsigned long long done, unsigned long long total, double elapsed_seconds,
              const std::string& detail = {});

 private:
  std::ostream* out_;
  std::string label_;
  int reported_tenths_ = 0;  // the last tenth printed (0: none yet)
};

}  // namespace fopid
