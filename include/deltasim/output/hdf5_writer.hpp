#pragma once
// HDF5 results (the contract in docs/output-format.md): time series appended in chunks as the run
// goes, compressed, without timestamps (identical runs give identical bytes), and a root
// attribute `status` that reads "complete" only after a run finished: a run that fails or is
// interrupted keeps its samples and says why it is incomplete.
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "deltasim/config/case_config.hpp"
#include "deltasim/simulation/simulate.hpp"

namespace deltasim {

class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An HDF5 result file: created (or truncated) with timestamps off and `status = incomplete`.
class Hdf5File {
 public:
  explicit Hdf5File(const std::string& path);  ///< throws OutputError
  ~Hdf5File();
  Hdf5File(const Hdf5File&) = delete;
  Hdf5File& operator=(const Hdf5File&) = delete;
  long long id() const;  ///< the HDF5 file identifier (hid_t)
  void set_status(bool complete, const std::string& failure);
  void flush();  ///< throws OutputError (e.g. disk full)
  const std::string& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Program version, case text, variant, formulation and tolerances as attributes of `location`.
void write_case_attributes(long long location, const CaseConfig& config);

/// Writes one run: at the root of its own file, or into a group of a shared file (drift studies).
class Hdf5Writer final : public SampleSink {
 public:
  /// Creates (or truncates) `path` and writes the case metadata. Throws OutputError.
  Hdf5Writer(const std::string& path, const CaseConfig& config);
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
  /// Flush the remaining samples, write solver statistics and the final status.
  void finish(const RunSummary& summary);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace deltasim
