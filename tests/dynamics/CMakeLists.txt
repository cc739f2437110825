find_package(Ceres REQUIRED)
fopid_add_gtest(test_dynamics SOURCES test_dynamics.cpp LIBS rdyn test_kdl Ceres::ceres)
fopid_add_gtest(test_kinematics SOURCES test_kinematics.cpp LIBS rdyn)
