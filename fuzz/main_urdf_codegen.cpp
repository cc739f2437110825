// libFuzzer entry point of the urdf_codegen harness (fuzz/urdf_codegen.cpp).
#include "harnesses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fopid::fuzz::urdf_codegen(data, size);
}
