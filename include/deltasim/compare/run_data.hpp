#pragma once
// A run as `compare` sees it: /time and its time series, read from an HDF5 file and checked, so
// a file that is not a well-formed run is an error instead of a comparison that passes by accident.
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "deltasim/error.hpp"

namespace deltasim {

/// A file `compare` cannot use, or a bad tolerance (exit code 2 in the CLI).
class CompareError : public InputError {
 public:
  using InputError::InputError;
};

/// A run's time series as read from its file: dataset path -> (N x cols) values.
struct RunData {
  struct Series {
    int cols = 1;
    std::vector<double> values;  ///< row-major N x cols
    std::vector<std::string> columns, units;
  };
  std::string path;
  std::string status, failure;
  std::vector<double> time;
  std::map<std::string, Series> series;  ///< e.g. "state/q"
};

/// Reads /time (1-D float) and every 1-D or 2-D numeric dataset whose first dimension matches it,
/// then validate_run. Throws CompareError naming the file and what is wrong with it.
RunData read_run(const std::string& path);

/// At least 2 finite, non-decreasing time stamps (repeated stamps mark events) and N x cols
/// values in every series. Throws CompareError naming the file and the first bad sample.
void validate_run(const RunData& run);

}  // namespace deltasim
