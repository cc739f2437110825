# The Python module `fopid` (pybind11): Model (dynamics of a URDF), simulate, tune, check.
# See docs/python.md.
#
# Layout in the build tree (importable with PYTHONPATH=<build>/python):
#   <build>/python/fopid/__init__.py       the package (copied from python/fopid/)
#   <build>/python/fopid/_fopid.<abi>.so   the extension
# Installed under <prefix>/${FOPID_PYTHON_INSTALL_DIR}/fopid.

# The Debian interpreter by default: its numpy, pytest and hypothesis are the ones
# scripts/install-deps.sh installs (another python3 first on PATH may lack them).
if(NOT DEFINED Python3_EXECUTABLE)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the fopid module")
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
find_package(yaml-cpp REQUIRED)

# Debian's folder for packages of any python3 (no multiarch part, whatever CMAKE_INSTALL_LIBDIR).
set(FOPID_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where `install` puts the fopid Python package (relative to the prefix)")

set(fopid_python_package_dir ${PROJECT_BINARY_DIR}/python/fopid)

pybind11_add_module(fopid_python MODULE src/module.cpp)
target_link_libraries(fopid_python PRIVATE fopid_tuner fopid_app yaml-cpp)
set_target_properties(fopid_python PROPERTIES
  OUTPUT_NAME _fopid
  LIBRARY_OUTPUT_DIRECTORY ${fopid_python_package_dir})
fopid_project_warnings(fopid_python)

# The pure-Python part of the package, copied next to the extension (rebuilt when it changes).
set(fopid_python_sources ${CMAKE_CURRENT_SOURCE_DIR}/fopid/__init__.py)
set(fopid_python_copies "")
foreach(source ${fopid_python_sources})
  get_filename_component(name ${source} NAME)
  add_custom_command(OUTPUT ${fopid_python_package_dir}/${name}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${source} ${fopid_python_package_dir}/${name}
    DEPENDS ${source}
    COMMENT "fopid python: ${name}")
  list(APPEND fopid_python_copies ${fopid_python_package_dir}/${name})
endforeach()
add_custom_target(fopid_python_package ALL DEPENDS ${fopid_python_copies})
add_dependencies(fopid_python fopid_python_package)

install(TARGETS fopid_python LIBRARY DESTINATION ${FOPID_PYTHON_INSTALL_DIR}/fopid)
install(FILES ${fopid_python_sources} DESTINATION ${FOPID_PYTHON_INSTALL_DIR}/fopid)

if(FOPID_BUILD_TESTS)
  # pytest on python/tests with the build tree's package first on the path. The tests find the
  # repository (models/, scenarios/) from their own location and the fopid executable through
  # FOPID_EXECUTABLE.
  add_test(NAME python_module
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python_module PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;FOPID_EXECUTABLE=$<TARGET_FILE:fopid>;MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1;FOPID_CACHE_DIR=${PROJECT_BINARY_DIR}/test_jit_cache"
    TIMEOUT 900)
endif()
