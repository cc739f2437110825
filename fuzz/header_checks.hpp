// What every header generated from a fuzzed URDF must satisfy, shared by the urdf_codegen and
// urdf_options harnesses: it ends in a newline; its only preprocessor lines are `#pragma once`
// and `#include <cmath>` / `<cstdint>` and the sin_cos helper's fixed `#if`/`#elif`/`#else`/
// `#endif` lines; it holds no `/*`, `*/`, `??`, CR or line splice; it is ASCII outside
// comments; `kJointNames` decodes back to the chain's joint names; and no URDF name holding a
// quote, backslash, `#`, `?` or control byte appears raw. A broken check aborts, naming
// `harness` (invariant_broken).
#pragma once

#include <string>
#include <string_view>

#include "rdyn/chain.hpp"
#include "rdyn/urdf_chain.hpp"

namespace fopid::fuzz {

void check_header(const char* harness, const rdyn::Chain& chain, const std::string& text);

// The option line of the urdf_options and urdf_verify inputs: up to kMaxOptionTokens tokens
// separated by ';', each `lock NAME=VALUE` (rdyn::add_lock, as --lock parses it; may throw
// rdyn::ModelError), `root NAME`, `tip NAME` or `allow` (--allow-nonphysical-inertia). False if
// the line is not well formed (the input is skipped: the CLI's own parser would refuse it).
inline constexpr int kMaxOptionTokens = 8;
bool parse_chain_options(std::string_view line, rdyn::ChainOptions& options);

}  // namespace fopid::fuzz
