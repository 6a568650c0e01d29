#include "deltasim/app/commands.hpp"

#include <algorithm>
#include <limits>
#include <sstream>

#include <fmt/format.h>

#include "deltasim/compare/compare_options.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/model/bundled_systems.hpp"
#include "deltasim/output/drift_table.hpp"
#include "deltasim/output/hdf5_writer.hpp"
#include "deltasim/output/replacing_file.hpp"
#include "deltasim/output/system_run_file.hpp"
#include "deltasim/output/workspace_file.hpp"

namespace deltasim {
namespace {

/// Closes the file of a run that threw (inconsistent initial values, a full disk) with the real
/// message in its `failure` attribute; the caller rethrows.
void finish_after_error(Hdf5Writer& writer, const std::exception& error) {
  RunSummary failed;
  failed.failure = error.what();
  failed.samples = writer.samples_written();
  failed.t_end = writer.last_time();
  try {
    writer.finish(failed);
  } catch (const std::exception&) {
    // The .partial keeps its last checkpoint; the error that stopped the run is what is reported.
  }
}

}  // namespace

SystemRun system_run_to_file(const SystemCaseConfig& config, const std::string& output, const std::atomic<bool>* stop) {
  const std::unique_ptr<MechanicalSystem> system = make_bundled_system(config.system);
  SystemRun run;
  try {
    run = simulate_system(*system, config.solver, config.simulation.duration, config.output.interval, stop);
  } catch (const std::invalid_argument& e) {  // a formulation or integrator the system cannot take
    throw CaseError(fmt::format("{}: solver: {}", config.source, e.what()));
  } catch (const std::runtime_error& e) {  // inconsistent initial values: nothing to write
    throw SimulationError(fmt::format("{}: {}", config.source, e.what()));
  }
  write_system_run(output, config, *system, run);
  return run;
}

std::vector<SystemDriftRow> system_drift_to_file(const SystemCaseConfig& config, const std::string& formulations,
                                                 const std::string& output) {
  std::vector<FormulationKind> kinds;  // none given: every one the system takes
  try {
    if (!formulations.empty()) kinds = parse_formulation_list(formulations);
  } catch (const std::invalid_argument& e) {
    throw CaseError(std::string("--formulations: ") + e.what());
  }
  if (std::find(kinds.begin(), kinds.end(), FormulationKind::minimal) != kinds.end())
    throw CaseError(fmt::format(
        "--formulations: minimal is the Delta's task-space ODE; system {} has no such coordinates", config.system));
  const std::unique_ptr<MechanicalSystem> system = make_bundled_system(config.system);
  Hdf5File file(output, {config.source});
  write_system_case_attributes(file, config);
  std::vector<SystemDriftRow> rows;
  try {
    rows = run_system_drift_study(*system, config.solver, config.simulation.duration, config.output.interval, kinds);
  } catch (const std::runtime_error& e) {  // inconsistent initial values
    throw SimulationError(fmt::format("{}: {}", config.source, e.what()));
  }
  std::vector<DriftRow> table;
  for (const SystemDriftRow& row : rows) {
    write_system_run_group(file, to_string(row.formulation), *system, row.run);
    DriftRow d;
    d.formulation = row.formulation;
    d.complete = row.run.complete;
    d.failure = row.run.failure;
    d.stats = row.run.stats;
    d.projections = row.run.projections;
    d.max_constraint = row.run.max_constraint;
    d.max_constraint_velocity = row.run.max_constraint_velocity;
    d.max_energy_error = row.run.max_energy_error;
    d.final_constraint = row.final_constraint;
    d.final_constraint_velocity = row.final_constraint_velocity;
    d.max_angle_deviation = row.max_deviation;
    d.max_position_deviation = std::numeric_limits<double>::quiet_NaN();
    d.wall_seconds = row.run.wall_seconds;
    table.push_back(d);
  }
  write_drift_table(file, table);
  const bool all = std::all_of(rows.begin(), rows.end(), [](const SystemDriftRow& r) { return r.run.complete; });
  file.set_status(all, all ? "" : "some formulations did not finish; see each group's failure attribute");
  file.close();
  return rows;
}

RunSummary run_to_file(const CaseConfig& config, const std::string& output, const ProgressFn& progress,
                       const std::atomic<bool>* stop) {
  Hdf5Writer writer(output, config);
  RunSummary summary;
  try {
    summary = simulate(config, &writer, progress, stop);
  } catch (const std::exception& e) {
    finish_after_error(writer, e);
    throw;
  }
  writer.finish(summary);
  return summary;
}

void write_run_file(const CaseConfig& config, const RunResult& result, const std::string& output) {
  Hdf5Writer writer(output, config);
  for (const Sample& s : result.samples) writer.write(s);
  writer.finish(result.summary);
}

InverseSummary inverse_to_file(const CaseConfig& config, const std::string& output) {
  if (config.trajectory.kind == TrajectoryKind::none)
    throw CaseError(config.source + ": trajectory: inverse dynamics needs a [trajectory] section");
  Hdf5Writer writer(output, config);
  InverseSummary s;
  try {
    s = run_inverse(config, &writer);  // the writer is the sink
  } catch (const std::exception& e) {
    finish_after_error(writer, e);
    throw;
  }
  writer.finish(s.sizing);  // the needs' figures, margins and verdict, as a run file has them
  return s;
}

std::vector<DriftRow> drift_to_file(const CaseConfig& config, const std::string& formulations,
                                    const std::string& output) {
  std::vector<FormulationKind> kinds;
  try {
    kinds = parse_formulation_list(formulations);
  } catch (const std::invalid_argument& e) {
    throw CaseError(std::string("--formulations: ") + e.what());
  }
  Hdf5File file(output, input_paths(config));
  write_case_attributes(file.id(), config);
  std::vector<DriftRow> rows;
  try {
    rows = run_drift_study(config, kinds, [&](FormulationKind kind, const CaseConfig& c) {
      return std::make_unique<Hdf5Writer>(file, to_string(kind), c);  // one group per formulation
    });
  } catch (const Error&) {
    throw;
  } catch (const std::invalid_argument& e) {
    throw CaseError(config.source + ": " + e.what());
  }
  write_drift_table(file, rows);
  const bool all = std::all_of(rows.begin(), rows.end(), [](const DriftRow& r) { return r.complete; });
  file.set_status(all, all ? "" : "some formulations did not finish; see each group's failure attribute");
  file.close();
  return rows;
}

WorkspaceMap workspace_to_file(const CaseConfig& config, const WorkspaceGrid& grid, const std::string& output) {
  WorkspaceMap map = workspace_map(build_model(config), config.safety, grid);  // (not const: returned by move)
  Hdf5File file(output, input_paths(config));
  write_workspace(file, config, map);
  file.set_status(true, "");
  file.close();
  return map;
}

CompareResult compare_files(const CompareRequest& request) {
  CompareOptions options = default_compare_options();
  if (request.tolerance) {
    const TubeTolerance& cli = *request.tolerance;
    check_tolerance_options(cli);
    options.defaults = cli;
    for (auto& [name, tol] : options.per_signal) {
      const double floor = tol.absolute;  // per-signal floors stay (angles near zero, say)
      tol = cli;
      tol.absolute = std::max(floor, cli.absolute);
    }
  }
  if (!request.tolerance_file.empty()) options = load_tolerance_file(request.tolerance_file, options);
  for (const std::string& s : request.signals) {
    std::stringstream ss(s);
    for (std::string item; std::getline(ss, item, ',');)
      if (!item.empty()) options.signals.push_back(item);
  }
  CompareResult result = compare_runs(read_run(request.run), read_run(request.reference), options);
  if (!request.report.empty()) {
    std::vector<std::filesystem::path> inputs{request.run, request.reference};
    if (!request.tolerance_file.empty()) inputs.emplace_back(request.tolerance_file);
    write_compare_report(request.report, result, inputs);
  }
  return result;
}

}  // namespace deltasim
