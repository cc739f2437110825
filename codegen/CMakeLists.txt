# rdyn: URDF front end, templated dynamics algorithms, symbolic expression graph, C++ emitter,
# and the urdf2dyn tool. Depends on Eigen, urdfdom, OpenSSL (SHA-256) and CLI11 (tool only).
find_package(OpenSSL REQUIRED)

add_library(rdyn
  src/urdf_chain.cpp
  src/model.cpp
  src/mass_check.cpp
  src/io.cpp
)
fopid_public_library(rdyn rdyn)
target_link_libraries(rdyn PUBLIC Eigen3::Eigen PRIVATE urdfdom::urdfdom_model OpenSSL::Crypto)

include(${CMAKE_CURRENT_SOURCE_DIR}/symbolic.cmake OPTIONAL)

# The generator (symbolic algorithms + emitter) is its own library so that the runtime does not
# pay for compiling it.
add_library(rdyn_codegen src/generator.cpp)
fopid_public_library(rdyn_codegen codegen)
target_link_libraries(rdyn_codegen PUBLIC rdyn)

add_executable(urdf2dyn tools/urdf2dyn.cpp)
target_link_libraries(urdf2dyn PRIVATE rdyn_codegen CLI11::CLI11)
fopid_project_warnings(urdf2dyn)
install(TARGETS urdf2dyn EXPORT fopidTargets)
