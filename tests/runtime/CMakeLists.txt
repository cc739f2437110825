# Runtime component tests.
fopid_add_gtest(test_fractional SOURCES test_fractional.cpp LIBS fopid_core)
# The soe kernel's SIMD exponential (an internal of the library, core/src/soe_columns.hpp).
target_include_directories(test_fractional PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
