# examples/ built and run against an installed prefix (scripts/test-examples.sh): the package
# config, the installed urdf2dyn behind add_robot_dynamics, the C++ API and the Python module.
# Not under the sanitizers: the installed static libraries would need their runtime in the
# examples' link.
if(FOPID_SANITIZE OR FOPID_TSAN OR FOPID_FUZZ OR NOT FOPID_BUILD_TUNER)
  return()
endif()
set(example_args ${PROJECT_BINARY_DIR})
if(FOPID_BUILD_PYTHON)
  list(APPEND example_args --python)
endif()
add_test(NAME examples.InstalledPrefix
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/test-examples.sh ${example_args})
set_tests_properties(examples.InstalledPrefix PROPERTIES TIMEOUT 600
                     ENVIRONMENT "FOPID_CACHE_DIR=${FOPID_TEST_JIT_CACHE}")
