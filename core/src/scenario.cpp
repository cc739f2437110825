// Validation of a scenario value, shared by the YAML loader and simulate().
#include "fopid/scenario.hpp"

#include <cmath>

namespace fopid {

void validate(const Scenario& sc) {
  const auto fail = [&](const std::string& m) { throw ScenarioError(sc.name + ": " + m); };
  if (!sc.model || !sc.plant) fail("no model");
  const int n = sc.dof();
  if (sc.plant->dof() != n || sc.reference.dof() != n) fail("model and plant sizes differ");
  if (!(sc.control_period > 0.0) || !(sc.integration_step > 0.0) || !(sc.horizon > 0.0)) {
    fail("step sizes and horizon must be > 0");
  }
  if (sc.initial_offset.size() != n || sc.initial_velocity.size() != n || sc.armature.size() != n ||
      sc.effort_limit.size() != n) {
    fail("vector sizes differ from the model's dof");
  }
  if (!(sc.effort_limit.array() > 0.0).all()) fail("limits.effort must be > 0");
  if ((sc.armature.array() < 0.0).any()) fail("armature must be >= 0");
  if (!(sc.divergence.error_bound > 0.0) || !std::isfinite(sc.divergence.penalty)) {
    fail("divergence bound and penalty must be > 0 and finite");
  }
  if (sc.output_decimation < 1) fail("output.decimation must be >= 1");
}

}  // namespace fopid
