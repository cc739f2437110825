# The gain tuner (library fopid_tuner, subcommand `fopid tune`): the tuning problem as a pagmo
# problem, the GWO of Rezali et al. (2023) Table 1 as a pagmo algorithm, pagmo baselines,
# deterministic parallel batch evaluation, and a local refinement (NLopt BOBYQA, pagmo
# compass_search or Ceres), and the evaluations over MPI ranks (OpenMPI's C API, mpi.hpp).
# See docs/tuner.md and docs/scaling.md.
find_package(Pagmo REQUIRED)
find_package(Ceres REQUIRED)
find_package(NLopt REQUIRED)
# The C API from C++ (the project enables no C compiler); MPI_CXX_SKIP_MPICXX: its header
# without the deprecated C++ bindings.
set(MPI_CXX_SKIP_MPICXX TRUE)
find_package(MPI REQUIRED COMPONENTS CXX)

add_library(fopid_tuner
  src/parallel.cpp
  src/problem.cpp
  src/gwo.cpp
  src/global.cpp
  src/side_by_side.cpp
  src/refine.cpp
  src/evaluate_command.cpp
  src/tune.cpp
  src/mpi.cpp
  src/mpi_launch.cpp)
fopid_public_library(fopid_tuner tuner)
target_link_libraries(fopid_tuner PUBLIC fopid_app Pagmo::pagmo
                      PRIVATE Ceres::ceres NLopt::nlopt MPI::MPI_CXX CLI11::CLI11 nlohmann_json::nlohmann_json)
