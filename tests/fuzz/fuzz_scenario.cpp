// libFuzzer entry point (preset `fuzz`, clang with -fsanitize=fuzzer,address,undefined).
#include <cstddef>
#include <cstdint>

#include "fuzz_one.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  smc::fuzz::run_one(data, size);
  return 0;
}
