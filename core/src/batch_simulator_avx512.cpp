// The batched loop compiled for avx512 (core/CMakeLists.txt sets this file's flags).
#include "batch_simulator_impl.hpp"

namespace fopid::detail {

bool run_batch_avx512(const Scenario& sc, const LaneGroup& group,
                      const SimulationOptions& options) {
  return run_batch<xsimd::avx512f>(sc, group, options);
}

}  // namespace fopid::detail
