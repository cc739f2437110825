// The paper scenario cut to 1 s, for tuner tests that simulate many candidates: 6 joints (the
// batched path covers it), the paper's limits, gains and operators. Needs the test's
// FOPID_MODELS_DIR and FOPID_SOURCE_DIR definitions.
#pragma once

#include <memory>
#include <string>
#include <utility>

#include "fopid/scenario_yaml.hpp"

namespace fopid_test {

inline std::shared_ptr<const fopid::Scenario> short_paper() {
  fopid::LoadOptions load;
  load.models_dir = FOPID_MODELS_DIR;
  fopid::Scenario sc =
      fopid::load_scenario(std::string(FOPID_SOURCE_DIR) + "/scenarios/paper.yaml", load);
  sc.horizon = 1.0;
  sc.operators.horizon = 1.0;
  return std::make_shared<const fopid::Scenario>(std::move(sc));
}

}  // namespace fopid_test
