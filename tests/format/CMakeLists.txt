# The committed sources obey the committed .clang-format.
find_program(CLANG_FORMAT clang-format REQUIRED)
find_program(GIT git REQUIRED)
add_test(NAME clang_format COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-format.sh)
