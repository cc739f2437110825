# Runtime component tests.
fopid_add_gtest(test_fractional SOURCES test_fractional.cpp LIBS fopid_core)
