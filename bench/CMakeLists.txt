# Benchmarks (Google Benchmark). Never run as tests; see docs/benchmarks.md.
find_package(benchmark REQUIRED)
file(GLOB bench_parts ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT bench_parts)
foreach(part ${bench_parts})
  include(${part})
endforeach()
