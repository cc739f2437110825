# libFuzzer harnesses (FOPID_FUZZ=ON, clang only; scripts/fuzz.sh builds and runs them).
# Everything in this build is compiled with -fsanitize=fuzzer-no-link,address,undefined (top-level
# CMakeLists.txt); the harness executables add the libFuzzer driver. The same harness sources are
# compiled into a normal library by tests/fuzz_regression/ to replay the corpora without a fuzzer.
# Two libraries, so that the URDF harnesses build without the app (YAML loader, simulator).
add_library(fopid_fuzz_urdf_harnesses STATIC header_checks.cpp urdf_codegen.cpp urdf_options.cpp
            urdf_verify.cpp)
target_include_directories(fopid_fuzz_urdf_harnesses PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fopid_fuzz_urdf_harnesses PUBLIC rdyn_codegen rdyn_verify)
fopid_project_warnings(fopid_fuzz_urdf_harnesses)

add_library(fopid_fuzz_app_harnesses STATIC scenario_yaml.cpp simulate_gains.cpp number_table.cpp)
target_include_directories(fopid_fuzz_app_harnesses PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fopid_fuzz_app_harnesses PUBLIC fopid_app)
target_compile_definitions(fopid_fuzz_app_harnesses PRIVATE
                           FOPID_FUZZ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
fopid_project_warnings(fopid_fuzz_app_harnesses)

foreach(harness urdf_codegen urdf_options urdf_verify scenario_yaml simulate_gains number_table)
  add_executable(fuzz_${harness} main_${harness}.cpp)
  if(harness MATCHES "^urdf_")
    target_link_libraries(fuzz_${harness} PRIVATE fopid_fuzz_urdf_harnesses)
  else()
    target_link_libraries(fuzz_${harness} PRIVATE fopid_fuzz_app_harnesses)
  endif()
  target_link_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer)
  fopid_project_warnings(fuzz_${harness})
endforeach()
