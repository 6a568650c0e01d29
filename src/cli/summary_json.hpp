#pragma once
// `--summary-json FILE`: every figure of a command's summary line (and the drive margins) as a
// JSON object, for scripts that drive deltasim (docs/output-format.md lists the keys).
#include <string>
#include <vector>

#include "deltasim/analysis/drift_study.hpp"
#include "deltasim/analysis/inverse_run.hpp"
#include "deltasim/simulation/simulate.hpp"

namespace deltasim::cli {

std::string run_summary_json(const CaseConfig& config, const RunSummary& summary, const std::string& output);
std::string inverse_summary_json(const CaseConfig& config, const InverseSummary& summary, const std::string& output);
/// `plan`: the sizing view along the planned trajectory (InverseSummary::sizing), or nullptr.
std::string info_summary_json(const CaseConfig& config, const RunSummary* plan);
std::string drift_summary_json(const CaseConfig& config, const std::vector<DriftRow>& rows, const std::string& output);

/// Refuses (OutputError) a summary path that is the command's case file, its torque table or its
/// output file (by name, before the output exists, or by identity): checked before the command
/// runs, so that nothing it computes is lost to the summary.
void refuse_summary_path(const std::string& path, const CaseConfig& config, const std::string& output);

/// Writes `text` to `path` through `path.partial` and a rename. Throws OutputError.
void write_summary_json(const std::string& path, const std::string& text);

}  // namespace deltasim::cli
