// Harness: URDF text -> front end -> symbolic code generation -> header text.
//
// An input must either be refused (rdyn::ModelError from the front end, std::invalid_argument
// from the generator) or give a header that passes the checks below. Anything else — a crash,
// a sanitizer report, another exception, a broken check — is a finding.
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "harnesses.hpp"
#include "header_checks.hpp"
#include "rdyn/generator.hpp"
#include "rdyn/urdf_chain.hpp"

namespace fopid::fuzz {
namespace {

[[noreturn]] void fail(const std::string& what) {
  invariant_broken("urdf_codegen", what);
}

}  // namespace

int urdf_codegen(const std::uint8_t* data, std::size_t size) {
  if (size > kMaxUrdfInput) return 0;
  const std::string urdf(reinterpret_cast<const char*>(data), size);
  rdyn::Chain chain;
  try {
    chain = rdyn::parse_chain(urdf, "fuzz.urdf");
  } catch (const rdyn::ModelError&) {
    return 0;  // a clear refusal
  }
  if (chain.dof() < 1) fail("accepted chain without a movable joint");
  if (chain.joints.size() != chain.bodies.size()) fail("joints and bodies differ in number");
  if (chain.dof() > kMaxUrdfDof) return 0;  // keeps one input well under a second

  rdyn::GeneratorOptions options;
  options.name = "fuzz_robot";
  options.source_file_name = "fuzz.urdf";
  rdyn::GeneratedHeader first;
  try {
    first = rdyn::generate_header(chain, options);
  } catch (const std::invalid_argument&) {
    return 0;
  }
  check_header("urdf_codegen", chain, first.text);

  // Deterministic: parsing and generating again gives the same bytes.
  const rdyn::Chain again = rdyn::parse_chain(urdf, "fuzz.urdf");
  const rdyn::GeneratedHeader second = rdyn::generate_header(again, options);
  if (second.text != first.text) fail("the header differs between two runs on the same input");
  return 0;
}

}  // namespace fopid::fuzz
