// The verdict rules of the claims table (claims.cpp), one pure function per rule, so that each
// threshold is stated once, written into the report beside the verdict (Claim::rule), and
// unit-tested at its boundaries (tests/paper/test_verdicts.cpp). A claim whose case the
// scenario lacks (no disturbance, no noise, no optimiser comparison) is "not tested", never
// "does not hold".
#pragma once

#include <string>

namespace fopid::paper::verdict {

inline constexpr const char* kHolds = "holds";
inline constexpr const char* kPartly = "partly";
inline constexpr const char* kNot = "does not hold";
inline constexpr const char* kNotTested = "not tested";

// C1 (Fig. 5): every joint settled and the slowest within 3 s holds, within 5 s partly.
inline std::string settling(bool all_settled, double slowest_seconds) {
  if (all_settled && slowest_seconds <= 3.0) return kHolds;
  if (all_settled && slowest_seconds <= 5.0) return kPartly;
  return kNot;
}

// C2 (Fig. 5): IOPID / FOPID slowest settling time ≥ 2 holds, > 1.2 partly.
inline std::string settling_ratio(double ratio) {
  return ratio >= 2.0 ? kHolds : ratio > 1.2 ? kPartly : kNot;
}

// C3, C6: FOPID better on all `of` measures holds, on at least one partly.
inline std::string wins(int won, int of) {
  return won == of ? kHolds : won >= 1 ? kPartly : kNot;
}

// C4 (Fig. 6): the FOPID's error gone by 3 s and the IOPID's lasting to 7 s holds; the FOPID's
// gone earlier than the IOPID's partly.
inline std::string error_free(double fopid_seconds, double iopid_seconds) {
  if (fopid_seconds <= 3.0 && iopid_seconds >= 7.0) return kHolds;
  return fopid_seconds < iopid_seconds ? kPartly : kNot;
}

// C5 (Fig. 7): FOPID / IOPID torque variation < 0.9 holds, < 1 partly.
inline std::string smoother(double ratio) {
  return ratio < 0.9 ? kHolds : ratio < 1.0 ? kPartly : kNot;
}

// C7: FOPID / IOPID energy < 0.95 holds, ≤ 1.05 partly.
inline std::string less_energy(double ratio) {
  return ratio < 0.95 ? kHolds : ratio <= 1.05 ? kPartly : kNot;
}

// C8 (eq. (23)): the command never beyond a limit holds; beyond it for at most 5 % of the run
// (joints summed) partly.
inline std::string within_limits(double saturated_seconds, double horizon_seconds) {
  if (saturated_seconds == 0.0) return kHolds;
  return saturated_seconds <= 0.05 * horizon_seconds ? kPartly : kNot;
}

// C9 (Fig. 9): not tested without a disturbance; every disturbed joint back within 10 % of its
// peak deviation within 2 s holds, before the end partly.
inline std::string impulse_rejected(bool disturbed, bool all_recovered, double worst_seconds) {
  if (!disturbed) return kNotTested;
  if (all_recovered && worst_seconds <= 2.0) return kHolds;
  return all_recovered ? kPartly : kNot;
}

// C10 (Fig. 11): not tested without noise; RMS true-position deviation / noise σ < 0.5 holds,
// < 1 partly.
inline std::string noise_suppressed(bool noisy, double ratio) {
  if (!noisy) return kNotTested;
  return ratio < 0.5 ? kHolds : ratio < 1.0 ? kPartly : kNot;
}

// C10 on both velocity measurements (clean and differentiated from the noisy position): not
// tested without noise; both ratios < 0.5 holds; the worse < 1, or one of them < 0.5, partly.
inline std::string noise_suppressed_both(bool noisy, double clean_ratio,
                                         double differentiated_ratio) {
  if (!noisy) return kNotTested;
  const double worse = clean_ratio > differentiated_ratio ? clean_ratio : differentiated_ratio;
  const double better = clean_ratio > differentiated_ratio ? differentiated_ratio : clean_ratio;
  if (worse < 0.5) return kHolds;
  return worse < 1.0 || better < 0.5 ? kPartly : kNot;
}

// 4.3 (Fig. 12), solution quality: GWO's median final J lower and GWO better on most seeds
// holds, one of the two partly.
inline std::string lower_cost(bool median_lower, bool most_seeds) {
  if (median_lower && most_seeds) return kHolds;
  return median_lower || most_seeds ? kPartly : kNot;
}

// 4.3 (Fig. 12), execution time, judged on time alone: GWO / GA median CPU time per run for the
// same evaluations ≤ 0.9 holds, ≤ 1.1 partly.
inline std::string shorter_time(double cpu_ratio) {
  return cpu_ratio <= 0.9 ? kHolds : cpu_ratio <= 1.1 ? kPartly : kNot;
}

// Table 2: its J / the tuned FOPID's J ≤ 1.05 holds, ≤ 1.5 partly.
inline std::string table2_optimal(double ratio) {
  return ratio <= 1.05 ? kHolds : ratio <= 1.5 ? kPartly : kNot;
}

}  // namespace fopid::paper::verdict
