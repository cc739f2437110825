# rdyn: URDF front end, templated dynamics algorithms, symbolic expression graph, C++ emitter.
# Depends on Eigen and urdfdom only.

add_library(rdyn
  src/urdf_chain.cpp
)
target_include_directories(rdyn PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rdyn PUBLIC Eigen3::Eigen PRIVATE urdfdom::urdfdom_model)
fopid_project_warnings(rdyn)
