// libFuzzer entry point of the urdf_options harness (fuzz/urdf_options.cpp).
#include "harnesses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fopid::fuzz::urdf_options(data, size);
}
