// The soe kernel's exponential columns compiled for avx2 (core/CMakeLists.txt sets this file's
// flags; soe_columns.hpp).
#define FOPID_SOE_COLUMNS_IMPL
#include "soe_columns.hpp"

namespace fopid::detail {

void soe_columns_avx2(double s, double w, const double* tau, const double* inv_k, std::size_t rows,
                      double* out) {
  soe_columns_run<xsimd::avx2>(s, w, tau, inv_k, rows, out);
}

}  // namespace fopid::detail
