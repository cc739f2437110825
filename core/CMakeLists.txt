# The core (library fopid_core, exported as fopid::core): robot-dynamics providers, the
# fractional operators, the control law of eq. (12), the plant, the simulation and the metrics.
# No file or terminal I/O: it is configured by validated structs and throws at its boundary.
# Depends on codegen (rdyn: the chain model and the templated algorithms). See core/README.md.
set(FOPID_MAX_DOF 10 CACHE STRING
    "Most joints the simulator handles (fixed-max-size vectors of fopid/dynamics.hpp)")

add_library(fopid_core
  src/fractional.cpp
  src/fractional_memory.cpp
  src/fractional_oustaloup.cpp
  src/fractional_soe.cpp
  src/dynamics.cpp
  src/trajectory.cpp
  src/disturbance.cpp
  src/controller.cpp
  src/metrics.cpp
  src/scenario.cpp
  src/simulator.cpp)
fopid_public_library(fopid_core core)
# Every user of the headers must see the same bound (the vector types depend on it).
target_compile_definitions(fopid_core PUBLIC FOPID_MAX_DOF=${FOPID_MAX_DOF})
target_link_libraries(fopid_core PUBLIC rdyn Eigen3::Eigen)
