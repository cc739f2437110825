// Σ_i x_i over the n joints in one fixed order, on a scalar type T (double for the scalar loop's
// metrics, metrics.cpp; a SIMD batch of lanes for the batched loop's, batch_simulator_impl.hpp),
// so that both loops sum alike for every number of joints. Internal to the core.
#pragma once

namespace fopid::detail {

// The order is that of Eigen's vectorised sum of a JointVector on the x86-64 baseline, which the
// metrics used before this was written out (their results are unchanged): 2-wide packets, two
// packet accumulators over blocks of 4, their sum, one more packet if 2 entries are left, the
// packet's two lanes, then the last entry if n is odd. For 6 joints:
// ((x0 + x2) + x4) + ((x1 + x3) + x5).
template <class T>
T joint_sum(const T* x, int n) {
  if (n < 2) return x[0];
  T lo = x[0], hi = x[1];  // packet accumulator 0: lanes 0 and 1
  const int end4 = n / 4 * 4, end2 = n / 2 * 2;
  if (end2 > 2) {
    T lo1 = x[2], hi1 = x[3];  // packet accumulator 1
    for (int i = 4; i < end4; i += 4) {
      lo = lo + x[i];
      hi = hi + x[i + 1];
      lo1 = lo1 + x[i + 2];
      hi1 = hi1 + x[i + 3];
    }
    lo = lo + lo1;
    hi = hi + hi1;
    if (end2 > end4) {
      lo = lo + x[end4];
      hi = hi + x[end4 + 1];
    }
  }
  T sum = lo + hi;
  for (int i = end2; i < n; ++i) sum = sum + x[i];
  return sum;
}

}  // namespace fopid::detail
