#pragma once
// HDF5 results (the contract in docs/output-format.md): time series appended in chunks as the run
// goes, compressed, without timestamps (identical runs give identical bytes), and a root
// attribute `status` that reads "complete" only after a run finished: a run that fails or is
// interrupted keeps its samples and says why it is incomplete.
#include <memory>
#include <stdexcept>
#include <string>

#include "deltasim/config/case_config.hpp"
#include "deltasim/simulation/simulate.hpp"

namespace deltasim {

class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Hdf5Writer final : public SampleSink {
 public:
  /// Creates (or truncates) `path` and writes the case metadata. Throws OutputError.
  Hdf5Writer(const std::string& path, const CaseConfig& config);
  ~Hdf5Writer() override;  // closes; a file never finished stays marked incomplete
  Hdf5Writer(const Hdf5Writer&) = delete;
  Hdf5Writer& operator=(const Hdf5Writer&) = delete;

  void write(const Sample& sample) override;
  /// Flush the remaining samples, write solver statistics and the final status.
  void finish(const RunSummary& summary);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace deltasim
