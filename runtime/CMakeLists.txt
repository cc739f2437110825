# Runtime: fractional operators and the CTC + FOPID simulator. Depends on codegen (rdyn) and
# the generated dynamics headers.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fractional.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/fractional.cmake)
endif()
