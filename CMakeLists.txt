cmake_minimum_required(VERSION 3.22)
project(fopid_ctc VERSION 0.1.0 LANGUAGES CXX)

# Closed-form robot dynamics (urdf2dyn) and fractional-order computed-torque control (fopid).
# Layout and dependency direction: codegen -> core -> app -> tuner -> paper. See README.md.
# `cmake --install` gives the headers, the libraries (fopid::rdyn, fopid::codegen, fopid::core,
# fopid::app, fopid::tuner), urdf2dyn, fopid, RobotDynamics.cmake and the package config
# (find_package(fopid)); docs/api.md.

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# The static libraries also go into the Python module (a shared object).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
include(GNUInstallDirs)

option(FOPID_BUILD_TESTS "Build the test suite" ON)
option(FOPID_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(FOPID_BUILD_TUNER "Build the tuner and the study (pagmo, Ceres); OFF leaves codegen, the core and the application layer" ON)
option(FOPID_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer (scripts/test.sh --sanitize)" OFF)
option(FOPID_TSAN "Build everything with ThreadSanitizer (scripts/test.sh --tsan)" OFF)
option(FOPID_BUILD_PYTHON "Build the Python module fopid (pybind11; docs/python.md)" ON)
option(FOPID_FUZZ "Build the libFuzzer harnesses of fuzz/ under ASan + UBSan; clang only (scripts/fuzz.sh)" OFF)

if((FOPID_SANITIZE AND FOPID_TSAN) OR (FOPID_SANITIZE AND FOPID_FUZZ) OR (FOPID_TSAN AND FOPID_FUZZ))
  message(FATAL_ERROR "FOPID_SANITIZE, FOPID_TSAN and FOPID_FUZZ exclude each other")
endif()
if(FOPID_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FOPID_FUZZ needs clang (libFuzzer), e.g. -DCMAKE_CXX_COMPILER=clang++")
endif()

# Warnings are errors for project code only (targets call fopid_project_warnings).
# Under -fsanitize, GCC 12 reports -Wmaybe-uninitialized false positives inside libstdc++
# (std::function in <regex>), so that one warning is left out of the sanitizer build only.
function(fopid_project_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
  if(FOPID_SANITIZE)
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
  endif()
endfunction()

if(FOPID_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # Eigen switches to its own aligned allocator when it sees ASan, while the prebuilt libraries
  # it shares Eigen objects with (pagmo, Ceres) use malloc directly: memory allocated on one
  # side and freed on the other would be misread. glibc's and ASan's malloc both align to 16.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

# ThreadSanitizer: the prebuilt libraries (pagmo, Ceres, TBB, yaml-cpp) are not instrumented;
# reports from inside them that are not ours are suppressed in tests/tsan.supp (documented there).
if(FOPID_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# Fuzzing: coverage instrumentation + ASan + UBSan everywhere (the fuzz_* executables add the
# libFuzzer driver); Eigen's allocator as under FOPID_SANITIZE.
if(FOPID_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

# The Python module is a shared object loaded by an uninstrumented interpreter: it cannot carry
# the sanitizer runtimes, so those builds leave it out.
if(FOPID_BUILD_PYTHON AND (FOPID_SANITIZE OR FOPID_TSAN OR FOPID_FUZZ))
  message(STATUS "FOPID_BUILD_PYTHON: off in sanitizer and fuzzing builds")
  set(FOPID_BUILD_PYTHON OFF)
endif()

# A library of the installed package: namespaced alias fopid::<export_name>, its include/ folder
# as the public include path (build and install), C++20 for users, the project's warnings, and
# its headers installed.
function(fopid_public_library target export_name)
  add_library(fopid::${export_name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_20)
  fopid_project_warnings(${target})
  install(TARGETS ${target} EXPORT fopidTargets)
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(xsimd 8 REQUIRED)  # SIMD batches of the batched simulation (libxsimd-dev)
find_package(urdfdom REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(RobotDynamics)

add_subdirectory(codegen)
add_subdirectory(generated)
add_subdirectory(core)
add_subdirectory(app)
if(FOPID_BUILD_TUNER)
  add_subdirectory(tuner)
  add_subdirectory(paper)
endif()
add_subdirectory(cmake)

if(FOPID_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FOPID_BUILD_PYTHON AND FOPID_BUILD_TUNER)
  add_subdirectory(python)
endif()
if(FOPID_BUILD_BENCHMARKS AND NOT FOPID_SANITIZE AND NOT FOPID_TSAN AND NOT FOPID_FUZZ)
  add_subdirectory(bench)
endif()
if(FOPID_FUZZ)
  add_subdirectory(fuzz)
endif()
