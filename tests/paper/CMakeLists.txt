# `fopid paper --quick` end to end (files, figures, report vs JSON, limits, verdicts, bad
# input, SIGINT and SIGKILL). Runs the fopid executable, so it needs the whole build. One ctest
# entry for the whole binary (not one per TEST as gtest_discover_tests would make): the
# PaperQuick tests share one `fopid paper --quick` run of ~15–40 s.
add_executable(test_paper test_paper.cpp)
target_link_libraries(test_paper PRIVATE GTest::gtest_main yaml-cpp)
target_compile_definitions(test_paper PRIVATE
  FOPID_TEST_DATA_DIR="${FOPID_TEST_DATA_DIR}" FOPID_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FOPID_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  FOPID_TEST_SANITIZED=$<BOOL:${FOPID_SANITIZE}>)
fopid_project_warnings(test_paper)
add_dependencies(test_paper fopid)
add_test(NAME PaperCommand.QuickRunEndToEnd COMMAND test_paper)
# The longest test of the suite (about 30 s in Release, 7 min under ASan + UBSan): a high COST
# makes `ctest -j` start it first, so the other tests run beside it instead of after it (ctest
# orders by COST until it has measured times of its own, in Testing/Temporary/CTestCostData.txt).
set_tests_properties(PaperCommand.QuickRunEndToEnd PROPERTIES
                     ENVIRONMENT "FOPID_CACHE_DIR=${FOPID_TEST_JIT_CACHE}" COST 10000
                     LABELS "end_to_end;long")

# The verdict rules of the claims table at their boundaries (a unit test of paper/src/).
fopid_add_gtest(test_verdicts SOURCES test_verdicts.cpp)
target_include_directories(test_verdicts PRIVATE ${PROJECT_SOURCE_DIR}/paper/src)
