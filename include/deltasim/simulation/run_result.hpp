#pragma once
// A run kept in memory: every sample and the summary, with its datasets as Eigen matrices named
// like the HDF5 file's ("state/q", N x 6). What a script or a study takes from a run without
// touching HDF5; output/ can still write it (replay the samples into an Hdf5Writer).
#include <atomic>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

#include "deltasim/simulation/simulate.hpp"

namespace deltasim {

struct RunResult {
  RunSummary summary;
  std::vector<Sample> samples;

  /// The datasets this run has ("time", "state/q", ..., "drive/events" with drives).
  std::vector<std::string> dataset_paths() const;
  /// One dataset: N x columns (N x 1 for the one-column ones). Throws std::out_of_range.
  Eigen::MatrixXd dataset(std::string_view path) const;
};

/// Keeps every sample it is given.
class ResultRecorder final : public SampleSink {
 public:
  void write(const Sample& sample) override { samples_.push_back(sample); }
  std::vector<Sample> take() { return std::move(samples_); }

 private:
  std::vector<Sample> samples_;
};

/// simulate() into memory. Throws what simulate() throws (failures before integration).
RunResult run_in_memory(const CaseConfig& config, const ProgressFn& progress = {},
                        const std::atomic<bool>* stop = nullptr, SolverWorkspace* workspace = nullptr);

}  // namespace deltasim
