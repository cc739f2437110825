# The reproduction of the paper (library fopid_paper, subcommand `fopid paper`) and the `fopid`
# command itself, which sits on top of every layer: simulate and check (runtime), tune (tuner),
# paper (here). See docs/paper.md.
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)

add_library(fopid_paper
  src/study.cpp
  src/comparison.cpp
  src/claims.cpp
  src/report.cpp
  src/command.cpp)
target_include_directories(fopid_paper PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fopid_paper PUBLIC fopid_tuner
                      PRIVATE Ceres::ceres CLI11::CLI11 nlohmann_json::nlohmann_json yaml-cpp)
target_compile_definitions(fopid_paper PRIVATE FOPID_VERSION="${PROJECT_VERSION}")
fopid_project_warnings(fopid_paper)

# The plotting script goes next to bin/ (share/fopid/), where `fopid paper` looks for it.
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/plot_paper.py
               ${PROJECT_BINARY_DIR}/share/fopid/plot_paper.py COPYONLY)

install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/plot_paper.py DESTINATION ${CMAKE_INSTALL_DATADIR}/fopid)

add_executable(fopid ${CMAKE_CURRENT_SOURCE_DIR}/tools/fopid_main.cpp)
target_link_libraries(fopid PRIVATE fopid_paper CLI11::CLI11)
fopid_project_warnings(fopid)
install(TARGETS fopid)
