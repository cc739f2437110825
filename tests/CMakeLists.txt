# Test suite: GoogleTest binaries registered with CTest. Run with `ctest --test-dir build`.
find_package(GTest REQUIRED)
include(GoogleTest)

# KDL: the tests' reference is urdf2dyn verify's (rdyn_verify, tests/common/kdl_reference.hpp);
# test_models also uses KDL directly.
find_package(orocos_kdl REQUIRED)
# Debian's kdl_parser ships a pkg-config file whose ROS requirements are not packaged, so the
# library and header are located directly.
find_library(KDL_PARSER_LIBRARY kdl_parser REQUIRED)
find_path(KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp REQUIRED)
find_package(tinyxml2 REQUIRED)
add_library(test_kdl INTERFACE)
target_link_libraries(test_kdl INTERFACE rdyn_verify ${KDL_PARSER_LIBRARY} ${orocos_kdl_LIBRARIES}
                      urdfdom::urdfdom_model tinyxml2::tinyxml2)
target_include_directories(test_kdl INTERFACE ${KDL_PARSER_INCLUDE_DIR} ${orocos_kdl_INCLUDE_DIRS})

set(FOPID_MODELS_DIR ${PROJECT_SOURCE_DIR}/models)
set(FOPID_TEST_JIT_CACHE ${PROJECT_BINARY_DIR}/test_jit_cache)
set(FOPID_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)

# fopid_add_gtest(NAME SOURCES src... [LIBS lib...])
function(fopid_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest_main ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE
    FOPID_MODELS_DIR="${FOPID_MODELS_DIR}" FOPID_TEST_DATA_DIR="${FOPID_TEST_DATA_DIR}"
    FOPID_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FOPID_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  fopid_project_warnings(${name})
  # The JIT cache of every test is in the build tree, never the user's home.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "FOPID_CACHE_DIR=${FOPID_TEST_JIT_CACHE}")
endfunction()

# Each component's tests live in a subfolder with its own CMakeLists.txt.
file(GLOB test_subdirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT test_subdirs)
# Without the tuner (FOPID_BUILD_TUNER=OFF) there is no `fopid` command: the suites of the
# tuner, the study and the commands' exit codes are left out.
set(tests_needing_tuner tuner paper exit_codes examples mpi)
foreach(sub ${test_subdirs})
  get_filename_component(sub_name ${sub} NAME)
  if(NOT FOPID_BUILD_TUNER AND sub_name IN_LIST tests_needing_tuner)
    continue()
  endif()
  if(EXISTS ${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
