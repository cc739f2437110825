// What every header generated from a fuzzed URDF must satisfy, shared by the urdf_codegen and
// urdf_options harnesses: it ends in a newline; its only preprocessor lines are the generator's
// fixed ones (generator_directives.hpp); it holds no `/*`, `*/`, `??`, CR or line splice; it is
// ASCII outside comments; `kJointNames` decodes back to the chain's joint names; and no URDF name
// holding a quote, backslash, `#`, `?` or control byte appears raw. A broken check aborts, naming
// `harness` (invariant_broken). Also the option-line parsing of the urdf_options and
// urdf_verify inputs.
#pragma once

#include <cstddef>
#include <cstdint>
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

// An urdf_options / urdf_verify input (the option line, a newline, the URDF text) parsed as the
// CLI would: true with `urdf`, `options` and the accepted `chain` set; false when the input is
// skipped (too long, no newline, a malformed option line) or clearly refused
// (rdyn::ModelError).
bool parse_options_input(const std::uint8_t* data, std::size_t size, std::string& urdf,
                         rdyn::ChainOptions& options, rdyn::Chain& chain);

}  // namespace fopid::fuzz
