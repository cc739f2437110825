// Scenario YAML loading (application layer): the file format of scenarios/README.md turned
// into the core's fopid::Scenario value (fopid/scenario.hpp).
//
// Usage
//   const fopid::Scenario scenario = fopid::load_scenario("scenarios/paper.yaml");
//   const fopid::SimulationResult r = fopid::simulate(scenario, scenario.gains);
//
// Errors: every refusal throws ScenarioError whose message is "file:line:column: key: reason"
// (line and column 1-based, from yaml-cpp's Mark) — unknown keys, wrong types, NaN/inf, step
// sizes that are not positive or where the RK4 step does not divide the control period, T_f <= 0,
// λ ∉ (0, 1], μ ∉ (0, 2), limits <= 0, noise windows outside [0, horizon], unknown operator
// methods or definitions, vectors of the wrong length, unreadable or invalid models.
#pragma once

#include <filesystem>
#include <string>

#include "fopid/models.hpp"
#include "fopid/scenario.hpp"

namespace fopid {

struct LoadOptions {
  DynamicsOptions dynamics;          // generated vs templated, where notes go
  std::filesystem::path models_dir;  // fallback folder for `model:` after the scenario's own
                                     // folder; empty = ../models next to the scenario, then
                                     // the shipped models (data_dir() / "models")
};

// `text`, if given, receives the file's text as read: the exact YAML the scenario was parsed
// from (for callers that derive variants from it).
Scenario load_scenario(const std::filesystem::path& path, const LoadOptions& options = {},
                       std::string* text = nullptr);
// From YAML text; relative model paths are resolved against `base_dir`.
Scenario parse_scenario(const std::string& yaml, const std::string& source_name,
                        const std::filesystem::path& base_dir, const LoadOptions& options = {});

}  // namespace fopid
