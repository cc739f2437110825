# Benchmarks of the fractional operators (ns per step); see docs/fractional.md.
add_executable(bench_fractional ${CMAKE_CURRENT_LIST_DIR}/bench_fractional.cpp)
target_link_libraries(bench_fractional PRIVATE fopid_core benchmark::benchmark_main)
fopid_project_warnings(bench_fractional)
