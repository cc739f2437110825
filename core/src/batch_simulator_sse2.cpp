// The batched loop compiled for sse2 (core/CMakeLists.txt sets this file's flags).
#include "batch_simulator_impl.hpp"

namespace fopid::detail {

void run_batch_sse2(const Scenario& sc, const LaneJob* jobs, const SimulationOptions& options,
                    SimulationResult* out) {
  run_batch<xsimd::sse2>(sc, jobs, options, out);
}

}  // namespace fopid::detail
