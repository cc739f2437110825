# Replays the fuzzing corpora without a fuzzer: the harness functions of fuzz/ compiled into a
# normal library, called on every file of tests/data/fuzz_regression/<harness>/ (inputs that
# once crashed, hung or broke an invariant) and of each harness's seed folders. See
# docs/robustness.md and scripts/fuzz.sh.
add_library(fopid_fuzz_replay STATIC
  ${PROJECT_SOURCE_DIR}/fuzz/header_checks.cpp
  ${PROJECT_SOURCE_DIR}/fuzz/urdf_codegen.cpp
  ${PROJECT_SOURCE_DIR}/fuzz/urdf_options.cpp
  ${PROJECT_SOURCE_DIR}/fuzz/urdf_verify.cpp
  ${PROJECT_SOURCE_DIR}/fuzz/scenario_yaml.cpp
  ${PROJECT_SOURCE_DIR}/fuzz/simulate_gains.cpp
  ${PROJECT_SOURCE_DIR}/fuzz/number_table.cpp)
target_include_directories(fopid_fuzz_replay PUBLIC ${PROJECT_SOURCE_DIR}/fuzz)
target_link_libraries(fopid_fuzz_replay PUBLIC rdyn_codegen rdyn_verify fopid_app)
target_compile_definitions(fopid_fuzz_replay PRIVATE FOPID_FUZZ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
fopid_project_warnings(fopid_fuzz_replay)

find_package(yaml-cpp REQUIRED)
fopid_add_gtest(test_fuzz_regression SOURCES test_fuzz_regression.cpp test_fuzz_findings.cpp
                test_review_findings.cpp
                LIBS fopid_fuzz_replay rdyn fopid_app)
