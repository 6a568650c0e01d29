#pragma once
// The run file's layout (the contract in docs/output-format.md): time series appended in chunks
// as the run goes, the case's and the drives' data as attributes, the summary at the end, and
// `status` "complete" only after a run finished: a run that fails or is interrupted keeps its
// samples and says why it is incomplete. Each chunk is written once, when full, and followed by
// a checkpoint of the crash-safe file (hdf5_file.hpp), so a kill -9 leaves a `.partial` that
// HDF5 reads with every sample up to the last full chunk.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "deltasim/output/hdf5_file.hpp"
#include "deltasim/output/output_error.hpp"
#include "deltasim/simulation/case.hpp"
#include "deltasim/simulation/simulate.hpp"

namespace deltasim {

/// Program version, case text, variant, formulation and tolerances as attributes of `location`.
void write_case_attributes(long long location, const CaseConfig& config);

/// Writes one run: at the root of its own file, or into a group of a shared file (drift studies).
class Hdf5Writer final : public RunSink {
 public:
  /// Creates `path` (through `path.partial`) and writes the case metadata. The case file and the
  /// torque table are refused as outputs. Throws OutputError.
  Hdf5Writer(const std::string& path, const CaseConfig& config, Hdf5Options options = {});
  /// The run goes into group `group` of `file`, with its own status attributes.
  Hdf5Writer(Hdf5File& file, const std::string& group, const CaseConfig& config);
  ~Hdf5Writer() override;  // closes; a file never finished stays marked incomplete
  Hdf5Writer(const Hdf5Writer&) = delete;
  Hdf5Writer& operator=(const Hdf5Writer&) = delete;

  void write(const Sample& sample) override;
  /// An additional (N x columns) time series at `path` (e.g. "state/a"), written row by row with
  /// write_series alongside the samples.
  std::size_t add_series(const std::string& path, const std::vector<std::string>& columns,
                         const std::vector<std::string>& units);
  void write_series(std::size_t series, const double* row);
  /// Flush the remaining samples, write solver statistics and the final status; a writer that
  /// made its own file closes it and puts it in place.
  void finish(const RunSummary& summary) override;
  /// Samples given to write() so far, and the time of the last one (for a run that threw).
  long samples_written() const;
  double last_time() const;
  long checkpoints() const;  ///< how many checkpoints the run made

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace deltasim
