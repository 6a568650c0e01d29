// A study's point: its case compiled with the point's values, run, and reduced to its row.
#include <exception>
#include <optional>

#include <fmt/format.h>

#include "deltasim/analysis/robot_report.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/config/system_case.hpp"
#include "deltasim/config/toml_bounds.hpp"
#include "deltasim/model/bundled_systems.hpp"
#include "deltasim/simulation/simulate_system.hpp"
#include "study_parts.hpp"

namespace deltasim {
namespace study_parts {
namespace {

/// A point of a study of another mechanical system: its run's common figures.
RunMetrics run_system_point(const StudyDefinition& study, const StudyPoint& point, SolverWorkspace* workspace) {
  const SystemCaseConfig config = parse_system_case(study.base_case_text, study.base_case.string(), point.overrides);
  const auto system = make_bundled_system(config.system);
  return metrics_of(
      simulate_system(*system, config.solver, config.simulation.duration, config.output.interval, nullptr, workspace));
}

}  // namespace

RunMetrics run_point(const StudyDefinition& study, const StudyPoint& point, std::optional<KeptRun>* kept,
                     SolverWorkspace* workspace) {
  RunMetrics out;
  try {
    if (study.system != "delta") {
      out = run_system_point(study, point, workspace);
      if (out.status != 0) blank_figures(out);
      return out;
    }
    const CaseConfig config = parse_case(study.base_case_text, study.base_case.string(), point.overrides);
    RunSummary summary;
    if (kept) {
      ResultRecorder recorder;
      summary = simulate(config, &recorder, {}, nullptr, workspace);
      *kept = KeptRun{config, RunResult{summary, recorder.take()}};
    } else {
      summary = simulate(config, nullptr, {}, nullptr, workspace);
    }
    out = metrics_of(summary);
    if (case_has_drives(config)) {
      const DriveMargins dm = drive_margins(config);
      out.torque_margin = dm.torque_margin;
      out.speed_margin = dm.speed_margin;
      out.current_margin = dm.current_margin;
      out.rms_current_margin = dm.rms_current_margin;
      out.voltage_margin = dm.voltage_margin;
    }
  } catch (const InputError& e) {
    out = RunMetrics{};
    out.status = 2;
    out.message = e.what();
  } catch (const std::exception& e) {
    out = RunMetrics{};
    out.status = 1;  // a run that cannot start (inconsistent initial values, say)
    out.message = e.what();
  }
  if (out.status != 0) blank_figures(out);
  return out;
}

}  // namespace study_parts

StudyDefinition with_base_case_text(StudyDefinition study) {
  if (!study.base_case_text.empty()) return study;  // prepared: text and system read already
  study.base_case_text = read_toml_file_as<CaseError>(study.base_case, "case file");
  // Once per study, not per point: which system's runs these are. A base case that does not parse
  // is the Delta's, whose reader reports it at each point.
  try {
    study.system = case_system(study.base_case_text, study.base_case.string(), study.fixed);
  } catch (const CaseError&) {
    study.system = "delta";
  }
  return study;
}

RunMetrics run_study_point(const StudyDefinition& study, const StudyPoint& point, SolverWorkspace* workspace) {
  return study_parts::run_point(with_base_case_text(study), point, nullptr, workspace);
}

}  // namespace deltasim
