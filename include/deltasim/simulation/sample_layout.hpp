#pragma once
// The datasets a run's samples make, in one table: their paths, column names and units. The HDF5
// writer, the in-memory result and the Python module all name the data from here.
#include <string>
#include <string_view>
#include <vector>

#include "deltasim/simulation/simulate.hpp"

namespace deltasim {

struct DatasetLayout {
  std::string path;  ///< e.g. "state/q"
  std::vector<std::string> columns, units;
  enum class When { always, drive, tracking, inverse, thermal } when = When::always;
};

/// Every per-sample dataset, in the order a sample fills them.
const std::vector<DatasetLayout>& sample_layout();
/// The entry for `path`; throws std::out_of_range for a path that is not a sample dataset.
const DatasetLayout& sample_dataset(std::string_view path);
/// Whether sample `s` carries dataset `d` (drive and reference data only where present).
bool sample_has(const Sample& s, const DatasetLayout& d);
/// The row of dataset `d` for sample `s` (d.columns.size() values).
void sample_row(const Sample& s, const DatasetLayout& d, double* row);

/// The switching events of a run with drives: one row each (t, motor 1-3, limit 1 current /
/// 2 voltage, side +-1, engaged 1 / released 0).
const DatasetLayout& event_layout();
/// The payload's changes (trajectory.carry_payload): one row each (t, picked 1 / placed 0, the
/// platform mass from t on, the T + V the payload brought in).
const DatasetLayout& payload_event_layout();
/// One row per event, not one per sample (a reader must not cut them to `samples` rows).
bool is_event_table(std::string_view path);
/// The rows of the event tables, in the layouts above.
std::vector<double> event_row(const ActuatorEvent& e);
std::vector<double> event_row(const PayloadChange& c);

}  // namespace deltasim
