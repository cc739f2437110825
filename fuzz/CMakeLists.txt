# libFuzzer harnesses (FOPID_FUZZ=ON, clang only; scripts/fuzz.sh builds and runs them).
# Everything in this build is compiled with -fsanitize=fuzzer-no-link,address,undefined (top-level
# CMakeLists.txt); the harness executables add the libFuzzer driver. The same harness sources are
# compiled into a normal library by tests/fuzz_regression/ to replay the corpora without a fuzzer.
add_library(fopid_fuzz_harnesses STATIC header_checks.cpp urdf_codegen.cpp urdf_options.cpp
            scenario_yaml.cpp simulate_gains.cpp)
target_include_directories(fopid_fuzz_harnesses PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fopid_fuzz_harnesses PUBLIC rdyn_codegen fopid_app)
target_compile_definitions(fopid_fuzz_harnesses PRIVATE FOPID_FUZZ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
fopid_project_warnings(fopid_fuzz_harnesses)

foreach(harness urdf_codegen urdf_options scenario_yaml simulate_gains)
  add_executable(fuzz_${harness} main_${harness}.cpp)
  target_link_libraries(fuzz_${harness} PRIVATE fopid_fuzz_harnesses)
  target_link_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer)
  fopid_project_warnings(fuzz_${harness})
endforeach()
