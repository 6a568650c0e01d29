// The compare fuzz harness (fuzz/compare_harness.hpp) on edits that once crashed or passed by
// accident, on every input in tests/fuzz-regressions-compare/, and on random edits with a fixed
// seed: nothing may crash, and no pass may rest on a value that is not finite.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <vector>

#include "compare_harness.hpp"
#include "test_support.hpp"

namespace {

enum Edit : std::uint8_t { kSet = 0, kFill = 4, kRemove = 5, kStrings = 6, kResize = 7 };
enum File : std::uint8_t { kRun = 0, kReference = 1 };
// Datasets of the seed run, sorted: 0 diagnostics/constraint ... 8 state/q, 9 state/v, 10 time.
constexpr std::uint8_t kStateQ = 8, kTime = 10;

void add(std::vector<std::uint8_t>& input, File file, Edit edit, std::uint8_t dataset, unsigned index, double value) {
  input.push_back(static_cast<std::uint8_t>(edit << 1 | file));
  input.push_back(dataset);
  input.push_back(static_cast<std::uint8_t>(index & 0xff));
  input.push_back(static_cast<std::uint8_t>(index >> 8));
  std::uint8_t bytes[8];
  std::memcpy(bytes, &value, sizeof value);
  input.insert(input.end(), bytes, bytes + 8);
}

void exercise(const std::vector<std::uint8_t>& input) {
  deltasim::fuzz::exercise_compare_input(input.data(), input.size());
}

TEST(FuzzCompare, EditsThatCrashedOrPassedByAccident) {
  std::vector<std::uint8_t> input;
  add(input, kReference, kSet, kTime, 3, NAN);  // segfaulted in the tube's sliding window
  exercise(input);
  input.clear();
  add(input, kReference, kFill, kStateQ, 0, NAN);  // passed: NaN compares false with the band
  exercise(input);
  input.clear();
  add(input, kReference, kRemove, kStateQ, 0, 0);  // passed: only the reference's datasets counted
  exercise(input);
  input.clear();
  add(input, kRun, kStrings, kTime, 0, 0);
  add(input, kReference, kResize, kStateQ, 202, 0);
  add(input, kRun, kSet, kTime, 0, -1e308);
  exercise(input);
  input.clear();
  add(input, kRun, kSet, kTime, 200, 1e308);  // the time span overflows to infinity
  add(input, kReference, kSet, kTime, 200, 1e308);
  exercise(input);
}

TEST(FuzzCompare, StoredInputsAndRandomEdits) {
  const auto dir = deltasim::test::source_path("tests/fuzz-regressions-compare");
  if (std::filesystem::is_directory(dir))
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      std::ifstream in(entry.path(), std::ios::binary);
      const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      deltasim::fuzz::exercise_compare_input(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    }
  std::mt19937 rng(10);
  std::uniform_int_distribution<int> byte(0, 255);
  const double values[] = {NAN, INFINITY, -INFINITY, 0.0, 1e308, -1e-300, 0.5};
  for (int n = 0; n < 200; ++n) {
    std::vector<std::uint8_t> input;
    for (int e = 0; e < 1 + n % 4; ++e)
      add(input, File(byte(rng) & 1), Edit(byte(rng) % 8), static_cast<std::uint8_t>(byte(rng) % 11),
          static_cast<unsigned>(byte(rng) * 256 + byte(rng)), values[byte(rng) % 7]);
    exercise(input);
  }
}

}  // namespace
