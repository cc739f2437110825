# add_robot_dynamics(<target> URDF <file> [NAME <name>] [ROOT <link>] [TIP <link>]
#                    [LOCK <joint>=<value>...] [ALLOW_NONPHYSICAL_INERTIA]
#                    [GRAVITY <x,y,z>] [MAX_PIECE_OPS <n>] [MASS_MATRIX_LANES <auto|always|never>]
#                    [URDF2DYN <executable>])
#
# Generates <name>.hpp (closed-form M, C, G, friction; see codegen/README.md) from <file> at
# build time, regenerating it whenever the URDF or the generator changes, and creates an
# INTERFACE library <target> whose include path makes `#include "<name>/<name>.hpp"` work:
#
#   add_robot_dynamics(my_arm_dynamics URDF ${CMAKE_SOURCE_DIR}/my_arm.urdf)
#   target_link_libraries(my_controller PRIVATE my_arm_dynamics)
#
# NAME defaults to the URDF's file stem made into an identifier. LOCK and
# ALLOW_NONPHYSICAL_INERTIA are urdf2dyn's --lock (one per value; the joint is fixed at that
# value, rad or m) and --allow-nonphysical-inertia (codegen/README.md). MAX_PIECE_OPS is urdf2dyn's
# --max-piece-ops (functions above it are cut into pieces; tests use a low value to exercise
# that on small models). MASS_MATRIX_LANES is urdf2dyn's --mass-matrix-lanes (auto by default).
# URDF2DYN defaults to this project's urdf2dyn target in its own build,
# and to the installed one (fopid::urdf2dyn) after find_package(fopid).
function(add_robot_dynamics target)
  cmake_parse_arguments(ARG "ALLOW_NONPHYSICAL_INERTIA"
                        "URDF;NAME;ROOT;TIP;GRAVITY;MAX_PIECE_OPS;MASS_MATRIX_LANES;URDF2DYN" "LOCK" ${ARGN})
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "add_robot_dynamics(${target}): unknown arguments ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT ARG_URDF)
    message(FATAL_ERROR "add_robot_dynamics(${target}): URDF is required")
  endif()
  get_filename_component(urdf "${ARG_URDF}" ABSOLUTE)
  if(NOT ARG_NAME)
    get_filename_component(ARG_NAME "${urdf}" NAME_WE)
    string(MAKE_C_IDENTIFIER "${ARG_NAME}" ARG_NAME)
  endif()
  if(NOT ARG_URDF2DYN)
    if(TARGET urdf2dyn)
      set(ARG_URDF2DYN urdf2dyn)
    elseif(TARGET fopid::urdf2dyn)
      set(ARG_URDF2DYN fopid::urdf2dyn)
    else()
      message(FATAL_ERROR "add_robot_dynamics(${target}): no urdf2dyn (build it in this project, "
                          "find_package(fopid), or give URDF2DYN)")
    endif()
  endif()
  set(options --name ${ARG_NAME})
  if(ARG_ROOT)
    list(APPEND options --root ${ARG_ROOT})
  endif()
  if(ARG_TIP)
    list(APPEND options --tip ${ARG_TIP})
  endif()
  foreach(lock IN LISTS ARG_LOCK)
    list(APPEND options --lock ${lock})
  endforeach()
  if(ARG_ALLOW_NONPHYSICAL_INERTIA)
    list(APPEND options --allow-nonphysical-inertia)
  endif()
  if(ARG_GRAVITY)
    list(APPEND options --gravity ${ARG_GRAVITY})
  endif()
  if(DEFINED ARG_MAX_PIECE_OPS)
    list(APPEND options --max-piece-ops ${ARG_MAX_PIECE_OPS})
  endif()
  if(ARG_MASS_MATRIX_LANES)
    list(APPEND options --mass-matrix-lanes ${ARG_MASS_MATRIX_LANES})
  endif()

  set(include_dir ${CMAKE_CURRENT_BINARY_DIR}/robot_dynamics/${target})
  set(out_dir ${include_dir}/${ARG_NAME})
  set(header ${out_dir}/${ARG_NAME}.hpp)
  if(TARGET ${ARG_URDF2DYN})
    set(generator $<TARGET_FILE:${ARG_URDF2DYN}>)
    set(generator_dep ${ARG_URDF2DYN})
  else()
    set(generator ${ARG_URDF2DYN})
    set(generator_dep "")
  endif()
  add_custom_command(
    OUTPUT ${header}
    COMMAND ${generator} ${urdf} --out ${out_dir} ${options}
    DEPENDS ${urdf} ${generator_dep}
    COMMENT "urdf2dyn: generating ${ARG_NAME}.hpp"
    VERBATIM)
  add_custom_target(${target}_header DEPENDS ${header})
  add_library(${target} INTERFACE)
  target_include_directories(${target} INTERFACE ${include_dir})
  add_dependencies(${target} ${target}_header)
endfunction()
