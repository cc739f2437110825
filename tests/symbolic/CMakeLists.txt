find_package(Ceres REQUIRED)  # ceres::Jet, to instantiate emitted code with a non-double scalar
fopid_add_gtest(test_symbolic SOURCES test_symbolic.cpp LIBS rdyn Ceres::ceres)
