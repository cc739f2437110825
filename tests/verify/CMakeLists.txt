# urdf2dyn verify (rdyn/verify.hpp): passes on the Fanuc and on chains with locked and lumped
# branches, fails on a header with one mass changed by 1 %, exit 2 on bad input, exit 1 naming
# the log on a compiler failure; the library's KDL reference and its lock values; the --lock
# refusal of a joint not below the root.
fopid_add_gtest(test_verify SOURCES test_verify.cpp LIBS rdyn_verify)
add_dependencies(test_verify urdf2dyn)
