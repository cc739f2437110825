// Shared helpers of the simulator tests: scenarios from YAML text on the repository's models.
#pragma once

#include <string>

#include "fopid/scenario_yaml.hpp"

namespace fopid::test {

// The paper's reference (URDF convention), Table 2 gains, 1 ms, no friction, no disturbance.
inline std::string base_yaml(double horizon = 10.0,
                             const std::string& friction = "{plant: false, compensate: false}") {
  return "model: fanuc_m710ic70.urdf\n"
         "trajectory:\n"
         "  q_init: [0.0, 0.0, -1.5707963267948966, 1.5707963267948966, 1.5707963267948966, "
         "1.5707963267948966]\n"
         "  q_fin: [1.5707963267948966, -0.7853981633974483, 0.0, -1.5707963267948966, "
         "-1.5707963267948966, -1.5707963267948966]\n"
         "  duration: 10.0\n"
         "horizon: " +
         std::to_string(horizon) +
         "\n"
         "gains: {kp: 131.1, ki: 155, kd: 200, lambda: 0.106, mu: 0.99}\n"
         "friction: " +
         friction + "\n";
}

inline Scenario scenario_from(const std::string& yaml, bool allow_generated = true) {
  LoadOptions options;
  options.dynamics.allow_generated = allow_generated;
  options.models_dir = FOPID_MODELS_DIR;
  return parse_scenario(yaml, "test.yaml", FOPID_MODELS_DIR, options);
}

}  // namespace fopid::test
