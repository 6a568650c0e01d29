#pragma once
// Bounds on TOML input, checked before toml++ sees the text: only regular files are read, they
// are at most kMaxTomlFileBytes, and nothing nests deeper than kMaxTomlDepth. toml++ recurses
// once per level of dotted keys and table headers, so 50 000 levels overflow the stack.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "deltasim/error.hpp"

namespace deltasim {

/// Deepest nesting accepted: key parts (dotted keys and [table] headers), arrays and inline
/// tables counted together. Case files use at most 5.
inline constexpr int kMaxTomlDepth = 32;

/// Largest TOML file read (1 MiB): the bundled cases are about 2 KB.
inline constexpr std::size_t kMaxTomlFileBytes = std::size_t{1} << 20;

/// Where the text first nests deeper than kMaxTomlDepth.
struct NestingProblem {
  std::size_t line;         ///< 1-based
  std::string description;  ///< "nested deeper than 32 levels (...)"
};

/// Scans TOML text (strings, comments, keys and values) for nesting deeper than kMaxTomlDepth,
/// counting from `outer_depth` (the levels the text will be inserted under); does not check the
/// syntax otherwise (the parser does).
std::optional<NestingProblem> find_deep_nesting(std::string_view text, int outer_depth = 0);

/// An input file that breaks one of the bounds; the message starts with the file (and line).
class TomlInputError : public InputError {
 public:
  using InputError::InputError;
};

/// The text of a TOML file, `what` naming it in messages ("case file"). Refuses anything but a
/// regular file without blocking (a FIFO, a directory, /dev/zero), files over kMaxTomlFileBytes,
/// and text nested deeper than kMaxTomlDepth. Throws TomlInputError.
std::string read_toml_file(const std::filesystem::path& file, std::string_view what);

/// read_toml_file, throwing the caller's error type (e.g. CaseError, CompareError) instead.
template <class Error>
std::string read_toml_file_as(const std::filesystem::path& file, std::string_view what) {
  try {
    return read_toml_file(file, what);
  } catch (const TomlInputError& e) {
    throw Error(e.what());
  }
}

}  // namespace deltasim
