# Checked-in output of urdf2dyn for the default model. The interface target
# `fanuc_m710ic70_dynamics` gives `#include "fanuc_m710ic70/fanuc_m710ic70.hpp"`.
# The build fails if the header is stale against models/fanuc_m710ic70.urdf; regenerate with
#   build/bin/urdf2dyn models/fanuc_m710ic70.urdf --out generated/fanuc_m710ic70
add_library(fanuc_m710ic70_dynamics INTERFACE)
target_include_directories(fanuc_m710ic70_dynamics INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

set(fanuc_urdf ${PROJECT_SOURCE_DIR}/models/fanuc_m710ic70.urdf)
set(fanuc_header ${CMAKE_CURRENT_SOURCE_DIR}/fanuc_m710ic70/fanuc_m710ic70.hpp)
set(stamp ${CMAKE_CURRENT_BINARY_DIR}/fanuc_m710ic70.checked)
add_custom_command(
  OUTPUT ${stamp}
  COMMAND $<TARGET_FILE:urdf2dyn> ${fanuc_urdf} --out ${CMAKE_CURRENT_SOURCE_DIR}/fanuc_m710ic70
          --name fanuc_m710ic70 --check
  COMMAND ${CMAKE_COMMAND} -E touch ${stamp}
  DEPENDS urdf2dyn ${fanuc_urdf} ${fanuc_header}
  COMMENT "Checking that generated/fanuc_m710ic70 is up to date"
  VERBATIM)
add_custom_target(check_generated_fanuc ALL DEPENDS ${stamp})
add_dependencies(fanuc_m710ic70_dynamics check_generated_fanuc)
