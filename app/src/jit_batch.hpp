// What the JIT compiles beside a model's generated code so that the batched simulation runs it
// on SIMD lanes (models.cpp, make_jit_dynamics). Defined in a source that app/CMakeLists.txt
// generates. Internal to the application layer.
#pragma once

#include <string>
#include <vector>

namespace fopid::detail {

// The text of fopid/batch_dynamics.hpp (without #pragma once): batch_mass_and_bias and the
// per-instruction-set names of xsimd's argument reduction.
extern const char* const kBatchDynamicsText;
// The compile flags of the core's AVX-512 files (FOPID_AVX512_FLAGS), warnings left out.
extern const std::vector<std::string> kAvx512Flags;
// -isystem for xsimd's headers when they are not in a default include folder.
extern const std::vector<std::string> kXsimdFlags;

}  // namespace fopid::detail
