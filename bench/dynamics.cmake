# bench_dynamics: generated dynamics vs the templated double algorithms vs KDL (and MuJoCo and
# Pinocchio when bench/peers.cmake finds them), same run, on two models: the Fanuc M-710iC/70
# and a general 7-DoF chain. KDL is Debian's baseline-x86-64 build, so this target is compiled
# without -march=native.
find_package(orocos_kdl REQUIRED)
find_library(KDL_PARSER_LIBRARY_BENCH kdl_parser REQUIRED)
find_package(tinyxml2 REQUIRED)

# The general chain: scripts/synthetic_chain.py 7 --seed 1 (revolute joints about ±x/±y/±z,
# non-trivial origins, full inertia tensors), written into the build tree.
find_program(FOPID_BENCH_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
set(bench_synthetic_urdf ${CMAKE_CURRENT_BINARY_DIR}/synthetic_7dof.urdf)
add_custom_command(
  OUTPUT ${bench_synthetic_urdf}
  COMMAND ${FOPID_BENCH_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/synthetic_chain.py 7 --seed 1
          --out ${bench_synthetic_urdf}
  DEPENDS ${PROJECT_SOURCE_DIR}/scripts/synthetic_chain.py
  COMMENT "synthetic_chain.py: synthetic_7dof.urdf"
  VERBATIM)
add_robot_dynamics(bench_synthetic_7dof_dynamics URDF ${bench_synthetic_urdf} NAME synthetic_7dof)

add_executable(bench_dynamics ${CMAKE_CURRENT_SOURCE_DIR}/bench_dynamics.cpp)
target_link_libraries(bench_dynamics PRIVATE rdyn fanuc_m710ic70_dynamics
                      bench_synthetic_7dof_dynamics benchmark::benchmark
                      ${KDL_PARSER_LIBRARY_BENCH} ${orocos_kdl_LIBRARIES} urdfdom::urdfdom_model
                      tinyxml2::tinyxml2)
# core/src: the simulator's own LDLᵀ (plant.hpp), timed beside the generated forward dynamics.
target_link_libraries(bench_dynamics PRIVATE fopid_core)
target_include_directories(bench_dynamics PRIVATE ${orocos_kdl_INCLUDE_DIRS}
                           ${PROJECT_SOURCE_DIR}/core/src)
target_compile_definitions(bench_dynamics PRIVATE
                           FOPID_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
                           FOPID_SYNTHETIC_URDF="${bench_synthetic_urdf}")
fopid_project_warnings(bench_dynamics)

# Instruction counts per call under callgrind (bench/callgrind_dynamics.cpp).
add_executable(callgrind_dynamics ${CMAKE_CURRENT_SOURCE_DIR}/callgrind_dynamics.cpp)
target_link_libraries(callgrind_dynamics PRIVATE Eigen3::Eigen fanuc_m710ic70_dynamics
                      bench_synthetic_7dof_dynamics)
fopid_project_warnings(callgrind_dynamics)
