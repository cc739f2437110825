# Fractional-order operators (I^λ, D^μ) for the FOPID controller; see docs/fractional.md.
add_library(fopid_fractional
  ${CMAKE_CURRENT_LIST_DIR}/src/fractional.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/fractional_memory.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/fractional_oustaloup.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/fractional_soe.cpp)
target_include_directories(fopid_fractional PUBLIC ${CMAKE_CURRENT_LIST_DIR}/include)
target_link_libraries(fopid_fractional PUBLIC Eigen3::Eigen)
fopid_project_warnings(fopid_fractional)
