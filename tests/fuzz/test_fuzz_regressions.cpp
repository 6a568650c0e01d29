// Replays every input in tests/fuzz-regressions/ (inputs that once crashed or were hard cases)
// and the bundled cases through the fuzz harness: nothing may crash, hang or leak.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "case_harness.hpp"
#include "test_support.hpp"

namespace {

TEST(FuzzRegressions, EveryStoredInputIsHandled) {
  int replayed = 0;
  for (const char* dir : {"tests/fuzz-regressions", "cases"}) {
    for (const auto& entry : std::filesystem::recursive_directory_iterator(deltasim::test::source_path(dir))) {
      if (!entry.is_regular_file()) continue;  // cases/studies/ is a folder of cases too
      std::ifstream in(entry.path(), std::ios::binary);
      const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      deltasim::fuzz::exercise_case_input(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
      ++replayed;
    }
  }
  EXPECT_GE(replayed, 7);
}

}  // namespace
