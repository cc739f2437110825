// libFuzzer entry point of the urdf_verify harness (fuzz/urdf_verify.cpp).
#include "harnesses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fopid::fuzz::urdf_verify(data, size);
}
