// The preprocessor lines a generated header may hold: the generator's includes and the fixed
// conditionals of its sin_cos helper, none made from the URDF. One list for the fuzz
// harnesses' header checks (header_checks.cpp) and the adversarial-name tests
// (tests/adversarial): a new fixed directive of the generator is added here once.
#pragma once

#include <string_view>

namespace fopid::fuzz {

inline bool generator_directive(std::string_view line) {
  for (const char* d :
       {"#pragma once", "#include <cmath>", "#include <cstdint>", "#include <type_traits>",
        "#if defined(__GNUC__)", "#if defined(__AVX512F__)", "#elif defined(__AVX__)", "#else",
        "#endif", "#if defined(__clang__)", "#pragma clang fp contract(off)",
        "#if !defined(__clang__)", "#if !defined(__AVX__)",
        "#if (defined(__x86_64__) || defined(__i386__)) && !defined(__AVX512F__)"}) {
    if (line == d) return true;
  }
  return false;
}

}  // namespace fopid::fuzz
