// libFuzzer entry point over everything before integration (see case_harness.hpp).
#include "case_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  deltasim::fuzz::exercise_case_input(data, size);
  return 0;
}
