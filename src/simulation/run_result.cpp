#include "deltasim/simulation/run_result.hpp"

#include <stdexcept>

#include "deltasim/simulation/sample_layout.hpp"

namespace deltasim {

std::vector<std::string> RunResult::dataset_paths() const {
  std::vector<std::string> paths;
  const Sample first = samples.empty() ? Sample{} : samples.front();
  for (const DatasetLayout& d : sample_layout())
    if (!samples.empty() && sample_has(first, d)) paths.push_back(d.path);
  if (!samples.empty() && first.drive) paths.push_back(event_layout().path);
  if (!summary.payload_changes.empty()) paths.push_back(payload_event_layout().path);
  return paths;
}

namespace {

template <typename Event>
Eigen::MatrixXd event_table(const std::vector<Event>& events, const DatasetLayout& layout) {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(events.size()), static_cast<Eigen::Index>(layout.columns.size()));
  for (Eigen::Index k = 0; k < m.rows(); ++k) {
    const std::vector<double> row = event_row(events[static_cast<std::size_t>(k)]);
    for (Eigen::Index c = 0; c < m.cols(); ++c) m(k, c) = row[static_cast<std::size_t>(c)];
  }
  return m;
}

}  // namespace

Eigen::MatrixXd RunResult::dataset(std::string_view path) const {
  if (path == event_layout().path) return event_table(summary.events, event_layout());
  if (path == payload_event_layout().path) return event_table(summary.payload_changes, payload_event_layout());
  const DatasetLayout& d = sample_dataset(path);
  if (!samples.empty() && !sample_has(samples.front(), d))
    throw std::out_of_range("this run has no dataset '" + std::string(path) + "'");
  // Row-major rows into a column-major matrix: fill through a row buffer.
  const auto cols = static_cast<Eigen::Index>(d.columns.size());
  Eigen::MatrixXd m(static_cast<Eigen::Index>(samples.size()), cols);
  std::vector<double> row(d.columns.size());
  for (Eigen::Index k = 0; k < m.rows(); ++k) {
    sample_row(samples[static_cast<std::size_t>(k)], d, row.data());
    for (Eigen::Index c = 0; c < cols; ++c) m(k, c) = row[static_cast<std::size_t>(c)];
  }
  return m;
}

RunResult run_in_memory(const CaseConfig& config, const ProgressFn& progress, const std::atomic<bool>* stop,
                        SolverWorkspace* workspace) {
  ResultRecorder recorder;
  RunResult result;
  result.summary = simulate(config, &recorder, progress, stop, workspace);
  result.samples = recorder.take();
  return result;
}

}  // namespace deltasim
