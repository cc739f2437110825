// Harness: chain options + URDF text -> front end -> code generation (the surface of
// `urdf2dyn --root --tip --lock NAME=VALUE --allow-nonphysical-inertia`, of
// add_robot_dynamics' options and of a scenario's `model_options:`).
//
// Input: one line of options, then the URDF text. The line holds up to kMaxOptionTokens
// tokens separated by ';': `lock NAME=VALUE` (rdyn::add_lock, as --lock parses it), `root
// NAME`, `tip NAME` or `allow` (--allow-nonphysical-inertia). An input must be refused
// (rdyn::ModelError, or std::invalid_argument from the generator) or give a chain and header
// such that:
//   - no locked joint is a joint of the chain (a lock makes the joint fixed);
//   - a given root (tip) is the chain's root (tip) link;
//   - the header passes check_header (header_checks.hpp) and is the same on a second run;
//   - `allow` only turns refusals into warnings: an input accepted without it is accepted with
//     it, with a byte-identical header.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

#include "harnesses.hpp"
#include "header_checks.hpp"
#include "rdyn/generator.hpp"
#include "rdyn/urdf_chain.hpp"

namespace fopid::fuzz {
namespace {

constexpr const char* kHarness = "urdf_options";
[[noreturn]] void fail(const std::string& what) {
  invariant_broken(kHarness, what);
}

rdyn::GeneratorOptions generator_options() {
  rdyn::GeneratorOptions options;
  options.name = "fuzz_robot";
  options.source_file_name = "fuzz.urdf";
  return options;
}

}  // namespace

int urdf_options(const std::uint8_t* data, std::size_t size) {
  std::string urdf;
  rdyn::ChainOptions options;
  rdyn::Chain chain;
  if (!parse_options_input(data, size, urdf, options, chain)) return 0;
  if (chain.dof() < 1) fail("accepted chain without a movable joint");
  if (chain.joints.size() != chain.bodies.size()) fail("joints and bodies differ in number");
  for (const rdyn::Joint& joint : chain.joints) {
    if (options.locks.count(joint.name) != 0) fail("locked joint '" + joint.name + "' moves");
  }
  if (!options.root.empty() && chain.root_link != options.root) fail("root is not --root");
  if (!options.tip.empty() && chain.tip_link != options.tip) fail("tip is not --tip");
  if (chain.dof() > kMaxUrdfDof) return 0;  // keeps one input well under a second

  rdyn::GeneratedHeader first;
  try {
    first = rdyn::generate_header(chain, generator_options());
  } catch (const std::invalid_argument&) {
    return 0;
  }
  check_header(kHarness, chain, first.text);

  // Deterministic, and `allow` never changes an accepted chain.
  rdyn::ChainOptions again_options = options;
  again_options.allow_nonphysical_inertia = true;
  rdyn::Chain again;
  try {
    again = rdyn::parse_chain(urdf, "fuzz.urdf", again_options);
  } catch (const rdyn::ModelError& e) {
    fail(std::string("refused with allow, accepted without: ") + e.what());
  }
  if (rdyn::generate_header(again, generator_options()).text != first.text) {
    fail(options.allow_nonphysical_inertia ? "the header differs between two runs"
                                           : "allow changed the header of an accepted chain");
  }
  return 0;
}

}  // namespace fopid::fuzz
