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
  return paths;
}

Eigen::MatrixXd RunResult::dataset(std::string_view path) const {
  if (path == event_layout().path) {
    Eigen::MatrixXd m(static_cast<Eigen::Index>(summary.events.size()), 5);
    for (Eigen::Index k = 0; k < m.rows(); ++k) {
      const ActuatorEvent& e = summary.events[static_cast<std::size_t>(k)];
      m.row(k) << e.t, e.motor + 1.0, static_cast<double>(e.limit), static_cast<double>(e.side), e.engaged ? 1.0 : 0.0;
    }
    return m;
  }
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

RunResult run_in_memory(const CaseConfig& config, const ProgressFn& progress, const std::atomic<bool>* stop) {
  ResultRecorder recorder;
  RunResult result;
  result.summary = simulate(config, &recorder, progress, stop);
  result.samples = recorder.take();
  return result;
}

}  // namespace deltasim
