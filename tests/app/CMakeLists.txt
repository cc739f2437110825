# The application layer's helpers that need no scenario: the progress lines of long work.
fopid_add_gtest(test_progress SOURCES test_progress.cpp LIBS fopid_app)
