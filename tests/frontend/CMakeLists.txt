# URDF front end: refusal corpus (tests/data/bad_urdf), accepted edge cases
# (tests/data/good_urdf) and the robots in models/. console_bridge is linked to check that the
# front end restores the application's console_bridge handler.
fopid_add_gtest(test_urdf_chain SOURCES test_urdf_chain.cpp LIBS rdyn console_bridge::console_bridge)
