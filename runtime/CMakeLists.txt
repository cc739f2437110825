# Runtime: fractional operators and the CTC + FOPID simulator. Depends on codegen (rdyn) and
# the generated dynamics headers.
file(GLOB runtime_parts ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT runtime_parts)
foreach(part ${runtime_parts})
  include(${part})
endforeach()
