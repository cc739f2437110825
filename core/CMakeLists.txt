# The core (library fopid_core, exported as fopid::core): robot-dynamics providers, the
# fractional operators, the control law of eq. (12), the plant, the simulation and the metrics.
# No file or terminal I/O: it is configured by validated structs and throws at its boundary.
# Depends on codegen (rdyn: the chain model and the templated algorithms). See core/README.md.
set(FOPID_MAX_DOF 10 CACHE STRING
    "Most joints the simulator handles (fixed-max-size vectors of fopid/dynamics.hpp)")

add_library(fopid_core
  src/fractional.cpp
  src/fractional_memory.cpp
  src/fractional_oustaloup.cpp
  src/fractional_soe.cpp
  src/dynamics.cpp
  src/trajectory.cpp
  src/disturbance.cpp
  src/controller.cpp
  src/metrics.cpp
  src/scenario.cpp
  src/simulator.cpp
  src/batch_simulator.cpp
  src/batch_simulator_sse2.cpp
  src/batch_simulator_avx2.cpp
  src/batch_simulator_avx512.cpp
  src/soe_columns_sse2.cpp
  src/soe_columns_avx2.cpp
  src/soe_columns_avx512.cpp)
fopid_public_library(fopid_core core)
# Every user of the headers must see the same bound (the vector types depend on it).
target_compile_definitions(fopid_core PUBLIC FOPID_MAX_DOF=${FOPID_MAX_DOF})
target_link_libraries(fopid_core PUBLIC rdyn Eigen3::Eigen)
# xsimd is header-only; its Debian target also links xtl (only for xtl's complex numbers, not
# used here, and not a dependency of the package), so take the include directory alone.
target_include_directories(fopid_core SYSTEM PUBLIC
  $<TARGET_PROPERTY:xsimd,INTERFACE_INCLUDE_DIRECTORIES>)

# The batched loop once per x86-64 instruction set, chosen at run time (batch_simulator.cpp):
# the rest of the library stays on the baseline so the binaries run on any x86-64. No FMA
# contraction in these files: a lane must round as the scalar loop (compiled without FMA) does.
set(FOPID_NO_CONTRACT -ffp-contract=off)
# Eigen refuses AVX-512 without FMA (its own kernels); contraction stays off. GCC 12 warns
# falsely inside its own avx512fintrin.h (_mm512_undefined_pd).
set(FOPID_AVX512_FLAGS -mavx512f -mfma)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  list(APPEND FOPID_AVX512_FLAGS -Wno-maybe-uninitialized)
endif()
set(FOPID_AVX512_FLAGS ${FOPID_AVX512_FLAGS} PARENT_SCOPE)
set_source_files_properties(src/batch_simulator_sse2.cpp src/soe_columns_sse2.cpp PROPERTIES
  COMPILE_OPTIONS "${FOPID_NO_CONTRACT}")
set_source_files_properties(src/batch_simulator_avx2.cpp src/soe_columns_avx2.cpp PROPERTIES
  COMPILE_OPTIONS "-mavx2;${FOPID_NO_CONTRACT}")
set_source_files_properties(src/batch_simulator_avx512.cpp src/soe_columns_avx512.cpp PROPERTIES
  COMPILE_OPTIONS "${FOPID_AVX512_FLAGS};${FOPID_NO_CONTRACT}")
# The same false warning, as -Wuninitialized, from _mm512_max_pd and _mm512_slli_epi64 in the
# soe kernel's exp (soe_columns.hpp).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_property(SOURCE src/soe_columns_avx512.cpp APPEND PROPERTY COMPILE_OPTIONS
    -Wno-uninitialized)
endif()
