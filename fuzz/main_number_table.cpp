// libFuzzer entry point of the number_table harness (fuzz/number_table.cpp).
#include "harnesses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fopid::fuzz::number_table(data, size);
}
