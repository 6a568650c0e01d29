#pragma once
// `deltasim compare`: every time series two HDF5 runs have in common (or a chosen list), each
// column checked with a tube around the reference (compare/tube.hpp). Different time grids are
// fine; a missing signal, a shape mismatch or an incomplete run is reported as such.
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "deltasim/compare/tube.hpp"

namespace deltasim {

class CompareError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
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

/// Reads every dataset whose first dimension matches /time. Throws CompareError.
RunData read_run(const std::string& path);

struct CompareOptions {
  TubeTolerance defaults;
  /// Tolerances for a dataset ("state/q") or one column ("state/q:phi1"); the most specific wins.
  std::map<std::string, TubeTolerance> per_signal;
  /// Datasets or columns to compare; empty: all common ones except solver/*.
  std::vector<std::string> signals;
};

/// Built-in defaults: drift and energy signals are noise-sized, so they get absolute floors.
CompareOptions default_compare_options();

/// Reads a tolerance file (TOML: [default] and [signal."state/q"] tables with relative, range,
/// absolute, time) on top of `base`. Throws CompareError naming file, line and key.
CompareOptions load_tolerance_file(const std::string& path, CompareOptions base);

struct SignalVerdict {
  std::string name;     ///< "state/q:phi1"
  std::string unit;
  bool pass = false;
  std::string problem;  ///< why it could not be compared (missing, shape), empty otherwise
  TubeTolerance tolerance;
  std::vector<double> time, reference;  ///< the reference's samples
  TubeResult tube;
};

struct CompareResult {
  std::vector<SignalVerdict> signals;
  std::vector<std::string> problems;  ///< run-level: incomplete runs
  bool pass = false;
};

CompareResult compare_runs(const RunData& run, const RunData& reference, const CompareOptions& options);

/// Per-signal summary lines.
std::string format_compare_summary(const CompareResult& result);

/// time, reference, actual, low, high, violation per signal: CSV (one table with a signal
/// column) or HDF5 (one group per signal), chosen by the extension.
void write_compare_report(const std::string& path, const CompareResult& result);

}  // namespace deltasim
