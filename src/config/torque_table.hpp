#pragma once
// The CSV torque table of input kind "table": rows of time, tau1, tau2, tau3, times strictly
// increasing. Knows nothing of the case's TOML: the schema reader ([input], case_schema_input.cpp)
// names the key that gave the path. Internal to src/config.
#include <array>
#include <filesystem>
#include <stdexcept>
#include <vector>

namespace deltasim::case_reader {

struct TorqueTable {
  std::vector<double> time;                   ///< [s], strictly increasing, at least two
  std::array<std::vector<double>, 3> torque;  ///< per motor, one per time [N m]
};

/// A problem with the file as a whole (not a regular file, too large, unreadable, fewer than two
/// rows): the message names the file but no place in the case, which the caller adds.
class TorqueTableFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads `file`: an optional header line, "#" comments and blank lines, then rows of 4 numbers.
/// Throws TorqueTableFileError, or CaseError "FILE:LINE: ..." for a bad row.
TorqueTable read_torque_table(const std::filesystem::path& file);

}  // namespace deltasim::case_reader
