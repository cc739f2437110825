# Peer libraries in bench_dynamics (bench/dynamics.cmake), each optional:
#
# - MuJoCo: Debian's libmujoco-dev, used when found (FOPID_BENCH_MUJOCO=OFF leaves it out).
# - Pinocchio: not packaged in Debian 12. Give a Pinocchio 3.7 source tree (the folder holding
#   include/pinocchio/ and src/parsers/urdf/), built header-only into bench_dynamics:
#
#       cmake -S . -B build -DFOPID_PINOCCHIO_SOURCE_DIR=/path/to/pinocchio-3.7.0
#
#   Pinocchio's CMake normally generates four config headers; they are written here into the
#   build tree (never into the source tree), with empty export macros because everything is
#   compiled into bench_dynamics itself. Needs libboost-dev, liburdfdom-dev, libeigen3-dev.
option(FOPID_BENCH_MUJOCO "Time MuJoCo (libmujoco-dev) in bench_dynamics when it is found" ON)
set(FOPID_PINOCCHIO_SOURCE_DIR "" CACHE PATH
    "A Pinocchio 3.7 source tree (include/ and src/parsers/urdf/) to time in bench_dynamics")

if(FOPID_BENCH_MUJOCO)
  find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
  find_library(MUJOCO_LIBRARY mujoco)
  if(MUJOCO_INCLUDE_DIR AND MUJOCO_LIBRARY)
    message(STATUS "bench_dynamics: with MuJoCo (${MUJOCO_LIBRARY})")
    target_include_directories(bench_dynamics SYSTEM PRIVATE ${MUJOCO_INCLUDE_DIR})
    target_link_libraries(bench_dynamics PRIVATE ${MUJOCO_LIBRARY})
    target_compile_definitions(bench_dynamics PRIVATE FOPID_BENCH_MUJOCO=1)
  else()
    message(STATUS "bench_dynamics: without MuJoCo (libmujoco-dev not found)")
  endif()
endif()

if(FOPID_PINOCCHIO_SOURCE_DIR)
  set(pin ${FOPID_PINOCCHIO_SOURCE_DIR})
  foreach(f include/pinocchio/multibody/model.hpp src/parsers/urdf/model.cpp
            src/parsers/urdf/utils.cpp)
    if(NOT EXISTS ${pin}/${f})
      message(FATAL_ERROR "FOPID_PINOCCHIO_SOURCE_DIR=${pin}: no ${f}; give the root of a "
                          "Pinocchio 3.7 source tree")
    endif()
  endforeach()
  find_package(Boost REQUIRED)
  set(cfg ${CMAKE_CURRENT_BINARY_DIR}/pinocchio_config)
  file(WRITE ${cfg}/pinocchio/config.hpp [=[
// Written by bench/peers.cmake: the config header Pinocchio's CMake would generate, for a
// header-only build in which everything is compiled into one executable (no export macros).
#ifndef PINOCCHIO_CONFIG_HH
#define PINOCCHIO_CONFIG_HH
#define PINOCCHIO_VERSION_UNKNOWN_TAG 0
#define PINOCCHIO_VERSION "3.7.0"
#define PINOCCHIO_MAJOR_VERSION 3
#define PINOCCHIO_MINOR_VERSION 7
#define PINOCCHIO_PATCH_VERSION 0
#define PINOCCHIO_VERSION_AT_LEAST(major, minor, patch)                          \
  (PINOCCHIO_MAJOR_VERSION > major ||                                            \
   (PINOCCHIO_MAJOR_VERSION >= major &&                                          \
    (PINOCCHIO_MINOR_VERSION > minor ||                                          \
     (PINOCCHIO_MINOR_VERSION >= minor && PINOCCHIO_PATCH_VERSION >= patch))))
#define PINOCCHIO_VERSION_AT_MOST(major, minor, patch)                           \
  (PINOCCHIO_MAJOR_VERSION < major ||                                            \
   (PINOCCHIO_MAJOR_VERSION <= major &&                                          \
    (PINOCCHIO_MINOR_VERSION < minor ||                                          \
     (PINOCCHIO_MINOR_VERSION <= minor && PINOCCHIO_PATCH_VERSION <= patch))))
#define PINOCCHIO_DLLIMPORT
#define PINOCCHIO_DLLEXPORT
#define PINOCCHIO_DLLLOCAL
#define PINOCCHIO_DLLAPI
#define PINOCCHIO_LOCAL
#define PINOCCHIO_EXPLICIT_INSTANTIATION_DECLARATION extern template
#define PINOCCHIO_EXPLICIT_INSTANTIATION_DECLARATION_DLLAPI
#define PINOCCHIO_EXPLICIT_INSTANTIATION_DEFINITION_DLLAPI
#endif
]=])
  file(WRITE ${cfg}/pinocchio/deprecated.hpp [=[
// Written by bench/peers.cmake (what Pinocchio's CMake generates as deprecated.hpp).
#ifndef PINOCCHIO_DEPRECATED_HH
#define PINOCCHIO_DEPRECATED_HH
#define PINOCCHIO_DEPRECATED [[deprecated]]
#define PINOCCHIO_DEPRECATED_MESSAGE(message) [[deprecated(#message)]]
#ifndef PINOCCHIO_PRAGMA
#define PINOCCHIO_PRAGMA(X) _Pragma(#X)
#endif
#define PINOCCHIO_DEPRECATED_HEADER(MSG) PINOCCHIO_PRAGMA(GCC warning MSG)
#endif
]=])
  file(WRITE ${cfg}/pinocchio/warning.hpp [=[
// Written by bench/peers.cmake (what Pinocchio's CMake generates as warning.hpp).
#ifndef PINOCCHIO_WARNING_HH
#define PINOCCHIO_WARNING_HH
#define PINOCCHIO_WARN_STRINGISE_IMPL(x) #x
#define PINOCCHIO_WARN_STRINGISE(x) PINOCCHIO_WARN_STRINGISE_IMPL(x)
#define PINOCCHIO_WARN(exp) ("WARNING: " exp)
#endif
]=])
  file(WRITE ${cfg}/pinocchio/parsers/config.hpp [=[
// Written by bench/peers.cmake (what Pinocchio's CMake generates as parsers/config.hpp); the
// URDF parser's sources are compiled into bench_dynamics.
#ifndef PINOCCHIO_PARSERS_CONFIG_HH
#define PINOCCHIO_PARSERS_CONFIG_HH
#define PINOCCHIO_PARSERS_DLLIMPORT
#define PINOCCHIO_PARSERS_DLLEXPORT
#define PINOCCHIO_PARSERS_DLLLOCAL
#define PINOCCHIO_PARSERS_DLLAPI
#define PINOCCHIO_PARSERS_LOCAL
#define PINOCCHIO_PARSERS_EXPLICIT_INSTANTIATION_DECLARATION extern template
#define PINOCCHIO_PARSERS_EXPLICIT_INSTANTIATION_DECLARATION_DLLAPI
#define PINOCCHIO_PARSERS_EXPLICIT_INSTANTIATION_DEFINITION_DLLAPI
#endif
]=])
  # Pinocchio's own sources are not held to the project's warning flags.
  add_library(bench_pinocchio_urdf STATIC ${pin}/src/parsers/urdf/model.cpp
                                          ${pin}/src/parsers/urdf/utils.cpp)
  target_include_directories(bench_pinocchio_urdf SYSTEM PUBLIC ${cfg} ${pin}/include)
  target_compile_definitions(bench_pinocchio_urdf PUBLIC PINOCCHIO_WITH_URDFDOM)
  target_link_libraries(bench_pinocchio_urdf PUBLIC Eigen3::Eigen Boost::headers
                        urdfdom::urdfdom_model)
  target_link_libraries(bench_dynamics PRIVATE bench_pinocchio_urdf)
  target_compile_definitions(bench_dynamics PRIVATE FOPID_BENCH_PINOCCHIO=1)
  message(STATUS "bench_dynamics: with Pinocchio from ${pin}")
endif()
