#pragma once
// The drift study's table in its file: /drift_table, one compound row per formulation
// (docs/drift.md), beside the runs' groups the study's sinks wrote.
#include <vector>

#include "deltasim/analysis/drift_study.hpp"
#include "deltasim/output/hdf5_file.hpp"

namespace deltasim {

/// Throws OutputError.
void write_drift_table(Hdf5File& file, const std::vector<DriftRow>& rows);

}  // namespace deltasim
