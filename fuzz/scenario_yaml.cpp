// Harness: scenario YAML text -> fopid::parse_scenario.
//
// An input must either be refused with fopid::ScenarioError or give a scenario that passes
// fopid::validate and the checks below. Any other exception, a crash or a sanitizer report is a
// finding. Relative model paths resolve against the repository's scenarios/ folder (so
// `model: planar_2r.urdf` finds models/planar_2r.urdf, as for the committed scenarios).
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>

#include "fopid/scenario_yaml.hpp"
#include "harnesses.hpp"

#ifndef FOPID_FUZZ_SOURCE_DIR
#error "FOPID_FUZZ_SOURCE_DIR (the repository root) must be defined"
#endif

namespace fopid::fuzz {
namespace {

[[noreturn]] void fail(const std::string& what) {
  invariant_broken("scenario_yaml", what);
}

}  // namespace

int scenario_yaml(const std::uint8_t* data, std::size_t size) {
  if (size > kMaxScenarioInput) return 0;
  const std::string yaml(reinterpret_cast<const char*>(data), size);
  static const std::filesystem::path base =
      std::filesystem::path(FOPID_FUZZ_SOURCE_DIR) / "scenarios";
  Scenario sc;
  LoadOptions options;
  options.dynamics.jit = JitMode::off;  // no compiler runs per input (and no cache writes)
  try {
    sc = parse_scenario(yaml, "fuzz.yaml", base, options);
  } catch (const ScenarioError& e) {
    if (std::string(e.what()).empty()) fail("ScenarioError without a message");
    return 0;  // a clear refusal
  }
  try {
    validate(sc);
  } catch (const ScenarioError& e) {
    fail(std::string("accepted scenario fails validate(): ") + e.what());
  }
  const int n = sc.dof();
  if (n < 1) fail("accepted scenario without joints");
  if (sc.gains.dof() != n) fail("gains size differs from the model's dof");
  if (!std::isfinite(sc.horizon) || !std::isfinite(sc.control_period) ||
      !std::isfinite(sc.integration_step)) {
    fail("non-finite horizon or step size");
  }
  if (sc.integration_step > sc.control_period * (1.0 + 1e-12)) {
    fail("integration step above the control period");
  }
  if (!(sc.operators.horizon >= sc.horizon)) fail("operator horizon shorter than the horizon");
  try {
    validate(sc.gains, n);
  } catch (const std::invalid_argument& e) {
    fail(std::string("accepted scenario with invalid gains: ") + e.what());
  }
  return 0;
}

}  // namespace fopid::fuzz
