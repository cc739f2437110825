find_package(Ceres REQUIRED)
fopid_add_gtest(test_dynamics SOURCES test_dynamics.cpp LIBS rdyn test_kdl Ceres::ceres)
