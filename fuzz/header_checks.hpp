// What every header generated from a fuzzed URDF must satisfy, shared by the urdf_codegen and
// urdf_options harnesses: it ends in a newline; its only preprocessor lines are `#pragma once`
// and `#include <cmath>` / `<cstdint>` and the sin_cos helper's fixed `#if`/`#elif`/`#else`/
// `#endif` lines; it holds no `/*`, `*/`, `??`, CR or line splice; it is ASCII outside
// comments; `kJointNames` decodes back to the chain's joint names; and no URDF name holding a
// quote, backslash, `#`, `?` or control byte appears raw. A broken check aborts, naming
// `harness` (invariant_broken).
#pragma once

#include <string>

#include "rdyn/chain.hpp"

namespace fopid::fuzz {

void check_header(const char* harness, const rdyn::Chain& chain, const std::string& text);

}  // namespace fopid::fuzz
