# bench_simulator: the paper scenario end to end (10 s at 1 ms) with the generated dynamics, the
# templated algorithms and KDL (ChainDynParam) for plant and controller, in one binary; see
# docs/simulator.md.
find_package(orocos_kdl REQUIRED)
find_library(KDL_PARSER_LIBRARY_SIM_BENCH kdl_parser REQUIRED)
find_package(tinyxml2 REQUIRED)
add_executable(bench_simulator ${CMAKE_CURRENT_LIST_DIR}/bench_simulator.cpp)
target_link_libraries(bench_simulator PRIVATE fopid_app benchmark::benchmark
                      ${KDL_PARSER_LIBRARY_SIM_BENCH} ${orocos_kdl_LIBRARIES}
                      urdfdom::urdfdom_model tinyxml2::tinyxml2)
target_include_directories(bench_simulator PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_compile_definitions(bench_simulator PRIVATE FOPID_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
fopid_project_warnings(bench_simulator)
