// The exponential columns of the soe kernel construction (fractional_soe.cpp), on SIMD lanes:
//   out[i] = exp(−s τ_i) · (w · inv_k_i),  i < rows,
// the entries E(i, l) of the relative-error matrix for one mode (s, w) on a grid τ with
// inv_k = 1/k_α(τ). They were ~half of a kernel build with Eigen's exp on 2 lanes.
//
// One exp for every instruction set: Cody–Waite reduction x = k ln 2 + r (|r| <= ln 2 / 2, ln 2
// in two parts so k·ln2_hi is exact), Horner's degree-13 Taylor polynomial of e^r (truncation
// r^14/14! < 5e-18 relative), 2^k from the exponent bits; only multiplications and additions
// (no FMA, and the files are compiled with -ffp-contract=off), so SSE2, AVX2 and AVX-512 lanes
// give the same bits and the kernel does not depend on the processor. Within 2 ulp of std::exp
// (tests/runtime/test_fractional.cpp, SoeColumnsExp); x < −708 gives 0 (e^x < 2.3e-308, a
// relative contribution < 1e-300 to entries of order 1).
#pragma once

#include <cstddef>
#include <cstdint>

#include "fopid/dynamics.hpp"

namespace fopid::detail {

void soe_columns_sse2(double s, double w, const double* tau, const double* inv_k, std::size_t rows,
                      double* out);
void soe_columns_avx2(double s, double w, const double* tau, const double* inv_k, std::size_t rows,
                      double* out);
void soe_columns_avx512(double s, double w, const double* tau, const double* inv_k,
                        std::size_t rows, double* out);

// The widest of the above the processor runs (FOPID_SIMD caps it, as for the batched
// simulation); every choice gives the same bits.
void soe_columns(double s, double w, const double* tau, const double* inv_k, std::size_t rows,
                 double* out);

// exp(x) on `rows` entries of x (a test hook for the exp above).
void soe_exp(const double* x, std::size_t rows, double* out);

}  // namespace fopid::detail

#ifdef FOPID_SOE_COLUMNS_IMPL
#include <xsimd/xsimd.hpp>

namespace fopid::detail {
namespace {

template <class Arch>
xsimd::batch<double, Arch> soe_exp_lanes(xsimd::batch<double, Arch> x) {
  using B = xsimd::batch<double, Arch>;
  using I = xsimd::batch<std::int64_t, Arch>;
  const B magic(6755399441055744.0);  // 1.5 · 2^52: adding it rounds to an integer
  const B log2e(1.4426950408889634);
  const B ln2_hi(6.93145751953125e-1);  // 12 significant bits: k · ln2_hi exact for |k| < 2^41
  const B ln2_lo(1.42860682030941723212e-6);
  const B lo(-708.0);
  const B xc = xsimd::max(x, lo);
  const B t = xc * log2e + magic;
  const B k = t - magic;
  const B r = (xc - k * ln2_hi) - k * ln2_lo;
  // e^r = Σ r^j / j!, j <= 13, by Horner.
  constexpr double c[] = {1.0 / 6227020800.0,
                          1.0 / 479001600.0,
                          1.0 / 39916800.0,
                          1.0 / 3628800.0,
                          1.0 / 362880.0,
                          1.0 / 40320.0,
                          1.0 / 5040.0,
                          1.0 / 720.0,
                          1.0 / 120.0,
                          1.0 / 24.0,
                          1.0 / 6.0,
                          0.5,
                          1.0,
                          1.0};
  B p(c[0]);
  for (std::size_t j = 1; j < sizeof(c) / sizeof(c[0]); ++j) p = p * r + B(c[j]);
  const I ki = xsimd::bitwise_cast<I>(t) - xsimd::bitwise_cast<I>(magic);
  const B scale = xsimd::bitwise_cast<B>((ki + I(1023)) << 52);
  return xsimd::select(x < lo, B(0.0), p * scale);
}

template <class Arch>
void soe_exp_run(const double* x, std::size_t rows, double* out) {
  using B = xsimd::batch<double, Arch>;
  constexpr std::size_t W = B::size;
  std::size_t i = 0;
  for (; i + W <= rows; i += W) soe_exp_lanes(B::load_unaligned(x + i)).store_unaligned(out + i);
  if (i < rows) {  // the last partial group through a padded batch: the same lane arithmetic
    alignas(64) double buf[W] = {};
    for (std::size_t j = i; j < rows; ++j) buf[j - i] = x[j];
    soe_exp_lanes(B::load_unaligned(buf)).store_unaligned(buf);
    for (std::size_t j = i; j < rows; ++j) out[j] = buf[j - i];
  }
}

template <class Arch>
void soe_columns_run(double s, double w, const double* tau, const double* inv_k, std::size_t rows,
                     double* out) {
  using B = xsimd::batch<double, Arch>;
  constexpr std::size_t W = B::size;
  const B ms(-s), bw(w);
  std::size_t i = 0;
  for (; i + W <= rows; i += W) {
    const B e = soe_exp_lanes(ms * B::load_unaligned(tau + i));
    (e * (bw * B::load_unaligned(inv_k + i))).store_unaligned(out + i);
  }
  if (i < rows) {
    alignas(64) double bt[W] = {}, bk[W] = {};
    for (std::size_t j = i; j < rows; ++j) {
      bt[j - i] = tau[j];
      bk[j - i] = inv_k[j];
    }
    const B e = soe_exp_lanes(ms * B::load_unaligned(bt));
    (e * (bw * B::load_unaligned(bk))).store_unaligned(bt);
    for (std::size_t j = i; j < rows; ++j) out[j] = bt[j - i];
  }
}

}  // namespace
}  // namespace fopid::detail
#endif
