# The documented exit codes of urdf2dyn and fopid (0 ok, 1 runtime failure, 2 bad usage or bad
# input), what is left in the output folder when a run fails, and `fopid tune` interrupted by
# SIGINT or killed by SIGKILL. Runs the built executables from FOPID_BIN_DIR.
fopid_add_gtest(test_exit_codes SOURCES test_exit_codes.cpp)
add_dependencies(test_exit_codes urdf2dyn fopid)
