// libFuzzer entry point of the scenario_yaml harness (fuzz/scenario_yaml.cpp).
#include "harnesses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fopid::fuzz::scenario_yaml(data, size);
}
