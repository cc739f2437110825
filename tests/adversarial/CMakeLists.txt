# Adversarial inputs through the real urdf2dyn and the real compiler (see docs/robustness.md).
# Hostile names and extreme numbers: tests/data/adversarial_urdf plus names made at run time.
fopid_add_gtest(test_adversarial_names
                SOURCES test_adversarial_names.cpp adversarial_support.cpp
                LIBS rdyn tinyxml2::tinyxml2)
add_dependencies(test_adversarial_names urdf2dyn)
# The allowed preprocessor lines, one list with the fuzz harnesses' checks.
target_include_directories(test_adversarial_names PRIVATE ${PROJECT_SOURCE_DIR}/fuzz)
# Large inputs, generated at run time into a temporary folder: time and memory limits.
fopid_add_gtest(test_adversarial_limits
                SOURCES test_adversarial_limits.cpp adversarial_support.cpp LIBS rdyn)
add_dependencies(test_adversarial_limits urdf2dyn)
