#pragma once
// What each CLI subcommand does, as library calls: the CLI and the Python module are two clients
// of these. Each writes its HDF5 file the same way (atomically, crash-safe) and throws
// deltasim::Error (exit code and message) for what stops it; a run that fails during
// integration returns its summary with complete = false and its file marked incomplete.
#include <atomic>
#include <string>
#include <vector>

#include "deltasim/analysis/drift_study.hpp"
#include "deltasim/analysis/inverse_run.hpp"
#include "deltasim/analysis/system_drift_study.hpp"
#include "deltasim/analysis/workspace_map.hpp"
#include "deltasim/compare/compare_runs.hpp"
#include "deltasim/config/case_config.hpp"
#include "deltasim/config/system_case.hpp"
#include "deltasim/simulation/run_result.hpp"
#include "deltasim/simulation/simulate.hpp"
#include "deltasim/simulation/simulate_system.hpp"

namespace deltasim {

/// `deltasim run`: simulate into `output`. A failure before the first step (inconsistent initial
/// values) is recorded in the file's `failure` and thrown.
RunSummary run_to_file(const CaseConfig& config, const std::string& output, const ProgressFn& progress = {},
                       const std::atomic<bool>* stop = nullptr);

/// `deltasim run` on a case naming another mechanical system (`system = "andrews"`): its run
/// into `output`. Throws CaseError for what the case asks that the system cannot do (minimal,
/// ARKODE).
SystemRun system_run_to_file(const SystemCaseConfig& config, const std::string& output,
                             const std::atomic<bool>* stop = nullptr);

/// `deltasim drift` on another mechanical system's case: one group per formulation and
/// /drift_table, as for the Delta (max_position_deviation NaN: the system's coordinates are all
/// in max_angle_deviation, in their units).
std::vector<SystemDriftRow> system_drift_to_file(const SystemCaseConfig& config, const std::string& formulations,
                                                 const std::string& output);

/// Writes a run kept in memory as `deltasim run` would have (the same bytes).
void write_run_file(const CaseConfig& config, const RunResult& result, const std::string& output);

/// `deltasim inverse`: inverse dynamics along the case's trajectory into `output`.
InverseSummary inverse_to_file(const CaseConfig& config, const std::string& output);

/// `deltasim drift`: the case under `formulations` ("index1,ggl"; empty: all) into `output`.
std::vector<DriftRow> drift_to_file(const CaseConfig& config, const std::string& formulations,
                                    const std::string& output);

/// `deltasim workspace`: the reachable workspace of the case's robot on `grid` into `output`
/// (docs/workspace.md). Throws InputError for a bad resolution (before any file is made).
WorkspaceMap workspace_to_file(const CaseConfig& config, const WorkspaceGrid& grid, const std::string& output);

/// What `deltasim compare` is told: tolerance options, a tolerance file, signals, a report file.
struct CompareRequest {
  std::string run, reference;
  std::optional<TubeTolerance> tolerance;  ///< --relative/--range/--absolute/--time, when any is given
  std::string tolerance_file;
  std::vector<std::string> signals;  ///< names, or comma-separated lists of names
  std::string report;                ///< .csv or .h5; empty: none
};

/// `deltasim compare`. Throws CompareError (exit 2) for unusable files or tolerances.
CompareResult compare_files(const CompareRequest& request);

}  // namespace deltasim
