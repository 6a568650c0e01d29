#pragma once
// `deltasim compare`: every time series of the two HDF5 runs (or a chosen list), each
// column checked with a tube around the reference (compare/tube.hpp). Different time grids are
// fine; a signal missing from either run, a shape mismatch, a value that is not finite or an
// incomplete run is a failure, never a pass.
#include <filesystem>
#include <string>
#include <vector>

#include "deltasim/compare/compare_options.hpp"
#include "deltasim/compare/run_data.hpp"
#include "deltasim/compare/tube.hpp"

namespace deltasim {

struct SignalVerdict {
  std::string name;  ///< "state/q:phi1"
  std::string unit;
  bool pass = false;
  std::string problem;  ///< why it could not be compared (missing, shape, not finite), empty otherwise
  TubeTolerance tolerance;
  std::vector<double> time, reference;  ///< the reference's samples
  TubeResult tube;
};

struct CompareResult {
  std::vector<SignalVerdict> signals;
  std::vector<std::string> problems;  ///< run-level: incomplete runs
  bool pass = false;
};

/// Throws CompareError if either run fails validate_run.
CompareResult compare_runs(const RunData& run, const RunData& reference, const CompareOptions& options);

/// Per-signal summary lines.
std::string format_compare_summary(const CompareResult& result);

/// time, reference, actual, low, high, violation per signal: CSV (one table with a signal
/// column) or HDF5 (one group per signal), chosen by the extension. Written as every output is
/// (PATH.partial renamed over PATH when whole); refuses a PATH that is one of `inputs`.
void write_compare_report(const std::string& path, const CompareResult& result,
                          const std::vector<std::filesystem::path>& inputs = {});

}  // namespace deltasim
