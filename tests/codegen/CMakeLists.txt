# Generated code for every model, checked against KDL, the templated double algorithms, the
# textbook 2R closed form, and the checked-in Fanuc header.
find_package(Ceres REQUIRED)
foreach(model fanuc_m710ic70 planar_2r fixed_chain prismatic_rpy arm_7dof)
  add_robot_dynamics(test_dyn_${model} URDF ${PROJECT_SOURCE_DIR}/models/${model}.urdf)
  list(APPEND generated_models test_dyn_${model})
endforeach()
fopid_add_gtest(test_generated SOURCES test_generated.cpp
                LIBS rdyn test_kdl Ceres::ceres ${generated_models})
fopid_add_gtest(test_urdf2dyn SOURCES test_urdf2dyn.cpp LIBS rdyn)
add_dependencies(test_urdf2dyn urdf2dyn)
