// The batched loop compiled for avx2 (core/CMakeLists.txt sets this file's flags).
#include "batch_simulator_impl.hpp"

namespace fopid::detail {

bool run_batch_avx2(const Scenario& sc, const LaneGroup& group, const SimulationOptions& options) {
  return run_batch<xsimd::avx2>(sc, group, options);
}

}  // namespace fopid::detail
