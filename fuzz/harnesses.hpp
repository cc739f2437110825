// Fuzz entry points: one function per harness, with the libFuzzer signature's semantics
// (returns 0; a broken invariant aborts the process). They are compiled twice: into the
// libFuzzer executables of fuzz/ (FOPID_FUZZ=ON, clang), and into a normal library that
// tests/fuzz_regression/ replays the regression and seed corpora through, so the ordinary test
// suite needs no fuzzer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <string>

namespace fopid::fuzz {

// A harness's invariant does not hold: say which and abort, so the fuzzer records the input.
[[noreturn]] inline void invariant_broken(const char* harness, const std::string& what) {
  std::cerr << harness << ": invariant broken: " << what << "\n";
  std::abort();
}

// URDF text -> rdyn::parse_chain -> rdyn::generate_header (twice); checks the header text.
int urdf_codegen(const std::uint8_t* data, std::size_t size);

// A line of chain options (lock NAME=VALUE; root NAME; tip NAME; allow), then URDF text ->
// rdyn::parse_chain with those options -> rdyn::generate_header; checks locks, root, tip, the
// header text, and that `allow` never changes an accepted chain.
int urdf_options(const std::uint8_t* data, std::size_t size);

// The same input as urdf_options -> rdyn::parse_chain and, from the same text, the KDL
// reference of `urdf2dyn verify` (rdyn::verify::KdlReference); the templated M, C q̇, G and τ
// must agree with KDL within verify's tolerance on a few states, or the input be refused.
int urdf_verify(const std::uint8_t* data, std::size_t size);

// Scenario YAML text -> fopid::parse_scenario; must succeed or throw ScenarioError.
int scenario_yaml(const std::uint8_t* data, std::size_t size);

// Bytes -> gains, operator method and a short horizon on planar_2r -> fopid::simulate; the
// metrics must be finite, or the run marked diverged with a finite cost.
int simulate_gains(const std::uint8_t* data, std::size_t size);

// CSV text -> fopid::parse_number_table with `fopid evaluate`'s five columns; must refuse with
// std::invalid_argument naming the source, or give rows of five values on increasing lines that
// read back to the same bits when written with their shortest text.
int number_table(const std::uint8_t* data, std::size_t size);

// Size limits of the harnesses (inputs above them are skipped, so one input stays fast).
inline constexpr std::size_t kMaxUrdfInput = 16 * 1024;
inline constexpr int kMaxUrdfDof = 6;
inline constexpr std::size_t kMaxScenarioInput = 16 * 1024;  // also the CSV tables

}  // namespace fopid::fuzz
