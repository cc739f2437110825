# Model files (models/*.urdf): checks against their sources, independent of the code generator.
fopid_add_gtest(test_arte_conversion SOURCES test_arte_conversion.cpp LIBS test_kdl Eigen3::Eigen)
fopid_add_gtest(test_models_load SOURCES test_models_load.cpp LIBS test_kdl Eigen3::Eigen)
