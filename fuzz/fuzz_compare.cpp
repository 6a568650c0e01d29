// libFuzzer entry point over `compare` on edited run files (see compare_harness.hpp).
#include "compare_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  deltasim::fuzz::exercise_compare_input(data, size);
  return 0;
}
