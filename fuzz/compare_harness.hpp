#pragma once
// `compare` driven by arbitrary bytes: a small valid run file (a bundled reference) is copied
// twice, as run and reference, the bytes are applied as edits through the HDF5 API (values
// overwritten with any double, NaN and infinities included; datasets removed, turned into
// strings or resized; /time too), and the library's read_run and compare_runs check the pair.
// Input: records of 12 bytes, at most 16: op, dataset, index (2 bytes, little end first), value
// (8 bytes, a raw double). op bit 0 picks the file (0 run, 1 reference); op >> 1 modulo 8 picks
// the edit: 0-3 set one value, 4 fill, 5 remove, 6 make strings, 7 resize to index modulo N + 3.
#include <cstddef>
#include <cstdint>

namespace deltasim::fuzz {

/// Never throws. Aborts if a pass compared a value that is not finite; a crash, hang, leak or
/// sanitizer report is the other finding.
void exercise_compare_input(const std::uint8_t* data, std::size_t size);

}  // namespace deltasim::fuzz
