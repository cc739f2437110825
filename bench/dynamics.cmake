# bench_dynamics: generated Fanuc dynamics vs the templated double algorithms vs KDL, same run.
# KDL is Debian's baseline-x86-64 build, so this target is compiled without -march=native.
find_package(orocos_kdl REQUIRED)
find_library(KDL_PARSER_LIBRARY_BENCH kdl_parser REQUIRED)
find_package(tinyxml2 REQUIRED)
add_executable(bench_dynamics ${CMAKE_CURRENT_SOURCE_DIR}/bench_dynamics.cpp)
target_link_libraries(bench_dynamics PRIVATE rdyn fanuc_m710ic70_dynamics benchmark::benchmark
                      ${KDL_PARSER_LIBRARY_BENCH} ${orocos_kdl_LIBRARIES} urdfdom::urdfdom_model
                      tinyxml2::tinyxml2)
target_include_directories(bench_dynamics PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_compile_definitions(bench_dynamics PRIVATE
                           FOPID_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
fopid_project_warnings(bench_dynamics)
