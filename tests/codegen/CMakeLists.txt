# Generated code for every model, checked against KDL, the templated double algorithms, the
# textbook 2R closed form, and the checked-in Fanuc header.
find_package(Ceres REQUIRED)
foreach(model fanuc_m710ic70 planar_2r fixed_chain prismatic_rpy arm_7dof)
  add_robot_dynamics(test_dyn_${model} URDF ${PROJECT_SOURCE_DIR}/models/${model}.urdf)
  list(APPEND generated_models test_dyn_${model})
endforeach()
# The same models cut into pieces of a few hundred operations (production splits only above
# rdyn::kMaxPieceOperations, which no model here reaches), to test the split code's numbers.
add_robot_dynamics(test_dyn_arm_7dof_split URDF ${PROJECT_SOURCE_DIR}/models/arm_7dof.urdf
                   NAME arm_7dof_split MAX_PIECE_OPS 300)
add_robot_dynamics(test_dyn_fanuc_split URDF ${PROJECT_SOURCE_DIR}/models/fanuc_m710ic70.urdf
                   NAME fanuc_m710ic70_split MAX_PIECE_OPS 100)
list(APPEND generated_models test_dyn_arm_7dof_split test_dyn_fanuc_split)
# add_robot_dynamics' LOCK and ALLOW_NONPHYSICAL_INERTIA reach urdf2dyn: the gripper with its
# fingers locked at 0.01 (compared with the fingers made fixed there), and a tensor that violates
# the triangle inequality, which the build would refuse without the flag.
set(good_urdf ${PROJECT_SOURCE_DIR}/tests/data/good_urdf)
add_robot_dynamics(test_dyn_gripper_locked URDF ${good_urdf}/gripper.urdf NAME gripper_locked
                   TIP hand LOCK finger_left_joint=0.01)
add_robot_dynamics(test_dyn_triangle URDF ${PROJECT_SOURCE_DIR}/tests/data/bad_urdf/triangle_inequality.urdf
                   NAME triangle_allowed ALLOW_NONPHYSICAL_INERTIA)
# A general chain (scripts/synthetic_chain.py 7 --seed 1, the one bench_dynamics times): joint
# frames rotated arbitrarily, so the generator emits most functions in joint-aligned frames.
add_robot_dynamics(test_dyn_general_7dof URDF ${good_urdf}/general_7dof.urdf NAME general_7dof)
list(APPEND generated_models test_dyn_gripper_locked test_dyn_triangle test_dyn_general_7dof)
# mass_matrix with its forces on vector lanes for double (docs/codegen.md, "Force carries on
# vector lanes"), which urdf2dyn emits for the general chain only: forced on models of 1, 3, 5 and
# 6 forces (lane widths 2, 4 and 8), revolute and prismatic joints, URDF and joint-aligned frames.
foreach(model planar_2r fixed_chain prismatic_rpy fanuc_m710ic70 arm_7dof)
  add_robot_dynamics(test_dyn_${model}_lanes URDF ${PROJECT_SOURCE_DIR}/models/${model}.urdf
                     NAME ${model}_lanes MASS_MATRIX_LANES always)
  list(APPEND generated_models test_dyn_${model}_lanes)
endforeach()
# One binary from one translation unit per model or group of models (generated_common.hpp):
# the generated code is most of the compile time, so the units build in parallel, and a change
# to one model's test rebuilds only that unit.
set(generated_test_sources test_generated_fanuc.cpp test_generated_fanuc_split.cpp
    test_generated_arm_7dof.cpp test_generated_arm_7dof_split.cpp test_generated_small.cpp
    test_generated_lanes.cpp)
# Under the sanitizers these units build at -O0: the optimiser's work on the long straight-line
# functions is most of their compile time (measured on test_generated_fanuc.cpp under ASan:
# 36 s at -O0, 79 s at -O1, 135 s at -O2 CPU), and the checks are the same at any level.
if(FOPID_SANITIZE)
  set_source_files_properties(${generated_test_sources} PROPERTIES COMPILE_OPTIONS -O0)
endif()
fopid_add_gtest(test_generated SOURCES ${generated_test_sources}
                LIBS rdyn test_kdl Ceres::ceres ${generated_models})
fopid_add_gtest(test_urdf2dyn SOURCES test_urdf2dyn.cpp LIBS rdyn_codegen)
add_dependencies(test_urdf2dyn urdf2dyn)
