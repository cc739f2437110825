// Validation of a scenario value, shared by the YAML loader and simulate().
#include "fopid/scenario.hpp"

#include <cmath>

namespace fopid {

void validate(const Scenario& sc) {
  const auto fail = [&](const std::string& m) { throw ScenarioError(sc.name + ": " + m); };
  if (!sc.model || !sc.plant) fail("no model");
  const int n = sc.dof();
  if (sc.plant->dof() != n || sc.reference.dof() != n) fail("model and plant sizes differ");
  if (!(sc.control_period > 0.0) || !(sc.integration_step > 0.0) || !(sc.horizon > 0.0) ||
      !std::isfinite(sc.control_period) || !std::isfinite(sc.integration_step) ||
      !std::isfinite(sc.horizon)) {
    fail("step sizes and horizon must be finite and > 0");
  }
  // The same conditions as check_step_sizes, for scenarios built in code: RK4 substeps must
  // tile the zero-order-hold interval, and the step count must fit the loop's counter.
  const double ratio = sc.control_period / sc.integration_step;
  if (sc.integration_step > sc.control_period * (1.0 + 1e-12) ||
      std::abs(ratio - std::round(ratio)) > 1e-9 * ratio) {
    fail("integration_step must divide control_period");
  }
  if (sc.horizon < sc.control_period || sc.horizon / sc.control_period > 1e8) {
    fail("horizon must be between one control period and 1e8 control steps");
  }
  if (sc.operators.control_period != sc.control_period) {
    fail(
        "operator step differs from control_period (the fractional operators of eq. (11) "
        "would run at the wrong rate)");
  }
  if (sc.initial_offset.size() != n || sc.initial_velocity.size() != n || sc.armature.size() != n ||
      sc.effort_limit.size() != n) {
    fail("vector sizes differ from the model's dof");
  }
  if (!sc.initial_offset.allFinite()) fail("initial_offset is not finite");
  if (!sc.initial_velocity.allFinite()) fail("initial_velocity is not finite");
  if (!sc.armature.allFinite()) fail("armature is not finite");
  if (!(sc.effort_limit.array() > 0.0).all()) fail("limits.effort must be > 0");
  if ((sc.armature.array() < 0.0).any()) fail("armature must be >= 0");
  if (!(sc.divergence.error_bound > 0.0) || !std::isfinite(sc.divergence.penalty)) {
    fail("divergence bound and penalty must be > 0 and finite");
  }
  if (sc.output_decimation < 1) fail("output.decimation must be >= 1");
  if (const std::string why = anti_windup_violation(sc.anti_windup); !why.empty()) fail(why);
  if (const std::string why = velocity_measurement_violation(sc.noise, n, sc.control_period);
      !why.empty()) {
    fail(why);
  }
}

}  // namespace fopid
