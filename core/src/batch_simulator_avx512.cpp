// The batched loop compiled for avx512 (core/CMakeLists.txt sets this file's flags).
#include "batch_simulator_impl.hpp"

namespace fopid::detail {

void run_batch_avx512(const Scenario& sc, const LaneJob* jobs, const SimulationOptions& options,
                      SimulationResult* out) {
  run_batch<xsimd::avx512f>(sc, jobs, options, out);
}

}  // namespace fopid::detail
