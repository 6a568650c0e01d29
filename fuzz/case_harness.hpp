#pragma once
// Everything deltasim does before integrating, driven by arbitrary bytes: case-file parsing,
// validation, --set overrides, model building and the consistent-initial-value solve.
// Input format: case text, optionally followed by a line "#%SET" and one override per line.
#include <cstddef>
#include <cstdint>

namespace deltasim::fuzz {

/// Never throws; a crash, hang, leak or sanitizer report is the finding.
void exercise_case_input(const std::uint8_t* data, std::size_t size);

}  // namespace deltasim::fuzz
