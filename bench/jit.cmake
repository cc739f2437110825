# bench_jit: a URDF that is not compiled in, JIT-compiled (rdyn/jit.hpp), against the same URDF
# compiled in: first-use cost, ns per mass_and_bias, ms per 10 s paper simulation, as same-run
# ratios; see docs/simulator.md ("JIT").
add_executable(bench_jit ${CMAKE_CURRENT_LIST_DIR}/bench_jit.cpp)
target_link_libraries(bench_jit PRIVATE fopid_app)
target_compile_definitions(bench_jit PRIVATE FOPID_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
fopid_project_warnings(bench_jit)
