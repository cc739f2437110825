// libFuzzer entry point of the simulate_gains harness (fuzz/simulate_gains.cpp).
#include "harnesses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fopid::fuzz::simulate_gains(data, size);
}
