// A urdf2dyn header's mass_matrix_and_bias on SIMD batches (xsimd), for
// RobotDynamics::mass_and_bias_batch and the batched simulation (fopid/batch_simulator.hpp).
//
// What it is for
//   The generated functions are templated on the scalar and do their math through
//   argument-dependent lookup, so instantiating them on xsimd::batch<double, Arch> evaluates
//   W = batch::size states at once, the same operations in the same order per lane. One
//   translation unit per instruction set, compiled for it (-mavx2 / -mavx512f) and with
//   -ffp-contract=off (no fused multiply-add: a lane must round as the scalar code does), defines
//   the kernel; GeneratedDynamics receives the kernels as BatchMassAndBias entries.
//
// Usage (one file per Arch; the application layer generates them for its compiled-in models)
//   #include "fopid/batch_dynamics.hpp"
//   #include "my_arm/my_arm.hpp"
//   void my_arm_avx2(const double* q, const double* qd, double* M, double* b) {
//     fopid::batch_mass_and_bias<xsimd::avx2, my_arm::kDof>(
//         [](const auto* q, const auto* qd, auto* M, auto* b) {
//           my_arm::mass_matrix_and_bias(q, qd, M, b);
//         }, q, qd, M, b);
//   }
//   ... GeneratedDynamics<MyArm>(name, sha, {{fopid::SimdArch::kAvx2, &my_arm_avx2}, ...})
//
// Sin and cos: the header's detail::sin_cos treats a batch of doubles as the vector of its
// lanes, with the code it runs on doubles, so each lane gets the scalar call's bits
// (docs/codegen.md, "Trigonometry in one call").
#pragma once

// xsimd's scalar argument reduction for large |x| (__ieee754_rem_pio2, __kernel_rem_pio2) is an
// inline function of no instruction set, emitted by every file that uses sin/cos. The linker
// keeps one copy, which could be an AVX-512 file's and then run on a processor without it:
// each instruction set gets its own name.
#if defined(__AVX512F__)
#define __ieee754_rem_pio2 fopid_ieee754_rem_pio2_avx512
#define __kernel_rem_pio2 fopid_kernel_rem_pio2_avx512
#elif defined(__AVX2__)
#define __ieee754_rem_pio2 fopid_ieee754_rem_pio2_avx2
#define __kernel_rem_pio2 fopid_kernel_rem_pio2_avx2
#elif defined(__AVX__)
#define __ieee754_rem_pio2 fopid_ieee754_rem_pio2_avx
#define __kernel_rem_pio2 fopid_kernel_rem_pio2_avx
#endif
#include <xsimd/xsimd.hpp>

namespace fopid {

// Loads the lane-interleaved q, q̇ (q[i W + l]), calls f on batches (the generated
// mass_matrix_and_bias<batch>) and stores M (row-major n×n, M[(i n + j) W + l]) and b.
template <class Arch, int Dof, class F>
void batch_mass_and_bias(F&& f, const double* q, const double* qd, double* M, double* b) {
  using B = xsimd::batch<double, Arch>;
  constexpr std::size_t W = B::size;
  B qb[Dof], qdb[Dof], Mb[Dof * Dof], bb[Dof];
  for (int i = 0; i < Dof; ++i) {
    qb[i] = B::load_unaligned(q + i * W);
    qdb[i] = B::load_unaligned(qd + i * W);
  }
  f(static_cast<const B*>(qb), static_cast<const B*>(qdb), static_cast<B*>(Mb),
    static_cast<B*>(bb));
  for (int i = 0; i < Dof * Dof; ++i) Mb[i].store_unaligned(M + i * W);
  for (int i = 0; i < Dof; ++i) bb[i].store_unaligned(b + i * W);
}

}  // namespace fopid
