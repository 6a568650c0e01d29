#include "deltasim/app/sweep.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <fstream>
#include <mutex>
#include <optional>
#include <thread>

#include <fmt/format.h>

#include "deltasim/app/commands.hpp"
#include "deltasim/config/case_file.hpp"
#include "deltasim/config/system_case.hpp"
#include "deltasim/config/toml_bounds.hpp"
#include "deltasim/model/bundled_systems.hpp"
#include "deltasim/output/recover.hpp"
#include "deltasim/output/replacing_file.hpp"
#include "deltasim/output/hdf5_writer.hpp"
#include "deltasim/output/study_table.hpp"
#include "deltasim/simulation/robot_report.hpp"
#include "deltasim/simulation/run_metrics.hpp"

namespace deltasim {
namespace {

/// A point's whole run, when the study keeps them (written in study order at the end, so the
/// file does not depend on threads).
struct KeptRun {
  CaseConfig config;
  RunResult run;
};

/// A point of a study of another mechanical system: its run's common figures.
RunMetrics run_system_point(const StudyDefinition& study, const StudyPoint& point) {
  const SystemCaseConfig config = parse_system_case(study.base_case_text, study.base_case.string(), point.overrides);
  const auto system = make_bundled_system(config.system);
  return metrics_of(simulate_system(*system, config.solver, config.simulation.duration, config.output.interval));
}

RunMetrics run_point(const StudyDefinition& study, const StudyPoint& point, std::optional<KeptRun>* kept) {
  RunMetrics out;
  try {
    if (study.system != "delta") {
      out = run_system_point(study, point);
      if (out.status != 0) blank_figures(out);
      return out;
    }
    const CaseConfig config = parse_case(study.base_case_text, study.base_case.string(), point.overrides);
    RunSummary summary;
    if (kept) {
      ResultRecorder recorder;
      summary = simulate(config, &recorder);
      *kept = KeptRun{config, RunResult{summary, recorder.take()}};
    } else {
      summary = simulate(config, nullptr);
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

/// The failed points, named with their values and why, and the runs whose design is not
/// feasible: what the study's summary says (in point order, whatever the threads did).
void summarize_rows(const StudyRows& rows, const std::vector<StudyPoint>& points, SweepSummary& s) {
  s.failures.clear();
  s.infeasible = 0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (!rows[k]) continue;
    const RunMetrics& m = *rows[k];
    if (m.status == 0 && m.drive && m.feasible == 0) ++s.infeasible;
    if (m.status == 0) continue;
    std::string where;
    for (const auto& [name, label] : points[k].labels) where += (where.empty() ? "" : ", ") + name + " " + label;
    for (const auto& [key, value] : points[k].values) where += (where.empty() ? "" : ", ") + key + "=" + value;
    s.failures.push_back(fmt::format("run {} ({}): {}", k, where, m.message));
  }
}

/// The varied keys and each point's value of them, then the named zip groups' labels.
void add_parameters(StudyTableLayout& layout, const std::vector<std::string>& keys, const std::vector<StudyPoint>& points) {
  layout.parameter_values.resize(keys.size());
  for (std::size_t j = 0; j < keys.size(); ++j) {
    layout.parameter_keys.push_back(points.front().values[j].first);
    for (const StudyPoint& p : points) layout.parameter_values[j].push_back(p.values[j].second);
  }
  const std::size_t groups = points.front().labels.size();
  layout.label_values.resize(groups);
  for (std::size_t j = 0; j < groups; ++j) {
    layout.label_names.push_back(points.front().labels[j].first);
    for (const StudyPoint& p : points) layout.label_values[j].push_back(p.labels[j].second);
  }
}

/// The table's layout, fixed before the first run. The first point's case is compiled here: a
/// varied key the case format does not have stops the study (it would fail every point).
StudyTableLayout study_layout(const StudyDefinition& study, const std::vector<StudyPoint>& points, bool wall_time) {
  StudyTableLayout layout;
  layout.wall_time = wall_time;
  const std::vector<std::string> keys = varied_keys(study);
  add_parameters(layout, keys, points);
  if (const std::string system = study.system; system != "delta") {
    if (study.keep_runs) throw StudyError(fmt::format("keep_runs: a study of system {} keeps its table only", system));
    try {
      (void)parse_system_case(study.base_case_text, study.base_case.string(), points.front().overrides);
    } catch (const UnknownCaseKey& e) {
      throw StudyError(fmt::format("{}: a varied key is not a case key: {}",
                                   study.source.empty() ? std::string("--vary") : study.source, e.what()));
    } catch (const CaseError&) {
      // This point's value is bad (its run records it).
    }
    layout.arm_torques = false;
    layout.constraint_unit = make_bundled_system(system)->constraint_unit(0);
    return layout;
  }
  CaseConfig config = parse_case(study.base_case_text, study.base_case.string(), study.fixed);
  try {
    config = parse_case(study.base_case_text, study.base_case.string(), points.front().overrides);
  } catch (const UnknownCaseKey& e) {
    throw StudyError(fmt::format("{}: a varied key is not a case key: {}",
                                 study.source.empty() ? std::string("--vary") : study.source, e.what()));
  } catch (const CaseError&) {
    // This point's value is bad (its run records it): the base case says what the runs have.
  }
  // A study that varies the drive mode or an input kind may have either group in some runs.
  const bool kinds_vary = std::any_of(keys.begin(), keys.end(), [](const std::string& k) {
    return k == "drive.mode" || k.find("kind") != std::string::npos;
  });
  layout.tracking = kinds_vary || case_tracks_reference(config);
  layout.drive = kinds_vary || case_has_drives(config);
  return layout;
}

/// The layout of an earlier study file's table (merge writes what its shards have).
StudyTableLayout layout_of(const std::vector<StudyColumn>& columns, const StudyDefinition& study,
                           const std::vector<StudyPoint>& points) {
  StudyTableLayout layout;
  auto has = [&](const char* name) {
    return std::any_of(columns.begin(), columns.end(), [&](const StudyColumn& c) { return c.path == std::string("runs/") + name; });
  };
  layout.wall_time = has("wall_s");
  layout.arm_torques = has("max_abs_tau");
  for (const StudyColumn& c : columns)
    if (c.path == "runs/max_constraint" && !c.units.empty()) layout.constraint_unit = c.units.front();
  layout.tracking = has("max_tracking_error");
  layout.drive = has("max_abs_current");
  const std::vector<std::string> keys = varied_keys(study);
  add_parameters(layout, keys, points);
  return layout;
}

void write_csv(const std::string& path, const std::vector<StudyColumn>& t, std::size_t rows) {
  std::ofstream out(path);
  if (!out) throw OutputError(fmt::format("cannot write the CSV file '{}'", path));
  std::string header = "run";
  for (const StudyColumn& c : t) {
    const std::string name = c.path.substr(c.path.rfind('/') + 1);
    if (c.cols == 1)
      header += "," + name;
    else
      for (std::size_t j = 0; j < c.cols; ++j) header += fmt::format(",{}_{}", name, j + 1);
  }
  out << header << "\n";
  for (std::size_t k = 0; k < rows; ++k) {
    out << k;
    for (const StudyColumn& c : t) {
      if (c.text) {
        std::string s = c.strings[k];
        std::replace(s.begin(), s.end(), '"', '\'');
        std::replace(s.begin(), s.end(), '\n', ' ');  // one row per run
        out << ",\"" << s << "\"";
      } else {
        for (std::size_t j = 0; j < c.cols; ++j) out << fmt::format(",{:.17g}", c.values[k * c.cols + j]);
      }
    }
    out << "\n";
  }
  if (!out) throw OutputError(fmt::format("writing the CSV file '{}' failed", path));
}

/// The files the base case reads besides itself (a torque table, a catalogue), each with a
/// digest of its bytes, one per line: a study resumes only on the same inputs.
std::string input_files_digest(const StudyDefinition& study) {
  std::vector<std::string> files;
  try {
    files = parse_case(study.base_case_text, study.base_case.string(), study.fixed).files;
  } catch (const Error&) {
    return "";  // the base case's own errors are reported by the runs
  }
  std::string out;
  for (const std::string& f : files) {
    std::ifstream in(f, std::ios::binary);
    std::uint64_t h = 14695981039346656037ULL;  // FNV-1a
    for (char c; in.get(c);) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
    out += fmt::format("{}\t{:016x}\n", f, h);
  }
  return out;
}

/// The finished runs of an earlier file of this study (done = 1), for --resume and merge; its
/// input files must be `inputs` (input_files_digest: today's for --resume, the first shard's
/// for a merge, which may run where the shards' paths do not exist).
void resume_from(const std::string& path, const StudyDefinition& study, const std::string& inputs, StudyRows& rows) {
  std::string text;
  const std::vector<StudyColumn> old = read_study_columns(path, text);
  if (text != study.text || read_study_attribute(path, "base_case_text") != study.base_case_text)
    throw StudyError(fmt::format("'{}' was made by another study definition (--resume: remove it or choose another output)", path));
  if (const std::string then = read_study_attribute(path, "input_files"); then != inputs)
    throw StudyError(fmt::format("'{}' was made with other input files: a file the base case reads has changed since ({}) "
                                 "(--resume: remove it or choose another output)",
                                 path, then.empty() ? "none recorded" : then.substr(0, then.find('\t'))));
  StudyRows earlier;
  try {
    earlier = study_rows_from_columns(old, rows.size(), path);
  } catch (const OutputError& e) {
    throw StudyError(e.what());
  }
  for (std::size_t k = 0; k < rows.size(); ++k)
    if (earlier[k] && !rows[k]) rows[k] = std::move(earlier[k]);
}

/// Root attributes that are known when the study starts (so the file's layout does not depend
/// on how far it got).
void write_study_attributes(Hdf5File& file, const StudyDefinition& study, long runs, const StudyShard& shard,
                            const std::string& inputs) {
  file.set_root_attribute("program", "deltasim sweep");
  file.set_root_attribute("study_source", study.source);
  file.set_root_attribute("study_text", study.text);
  file.set_root_attribute("base_case", study.base_case.string());
  file.set_root_attribute("base_case_text", study.base_case_text);
  file.set_root_attribute("input_files", inputs);
  file.set_root_attribute("runs", runs);
  file.set_root_attribute("failed", 0LL);
  if (shard.count > 1) file.set_root_attribute("shard", fmt::format("{}/{}", shard.index, shard.count));
  file.set_status(false, "the study did not finish: it is still running, or it was killed; the rows with done = 1 are "
                         "finished runs; --resume completes it");
}

void finish_study(Hdf5File& file, StudyTableWriter& table, const StudyRows& rows, const std::vector<std::optional<KeptRun>>& kept,
                  const SweepSummary& summary, const StudyShard& shard, const std::string& csv, const StudyDefinition& study) {
  table.finish(rows);
  if (study.size && shard.count == 1) write_ranking(file, *study.size, summary.ranking);  // (a shard's is the merge's)
  for (std::size_t k = 0; k < kept.size(); ++k)
    if (kept[k]) {
      Hdf5Writer writer(file, fmt::format("runs/{}", k), kept[k]->config);
      for (const Sample& s : kept[k]->run.samples) writer.write(s);
      writer.finish(kept[k]->run.summary);
    }
  file.set_root_attribute("failed", summary.failed);
  if (shard.count > 1)
    file.set_status(false, fmt::format("shard {}/{} of the study: `deltasim sweep merge` combines the shards", shard.index,
                                       shard.count));
  else
    file.set_status(summary.complete, summary.complete ? "" : fmt::format("interrupted: {} of {} runs done; --resume completes it",
                                                                            summary.done, summary.runs));
  file.close();
  if (!csv.empty()) write_csv(csv, study_columns(table.layout(), rows, true), rows.size());
}

}  // namespace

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

SweepSummary sweep_to_file(const StudyDefinition& definition, const std::string& output, const SweepOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const StudyDefinition study = with_base_case_text(definition);
  if (options.distributor && study.keep_runs)
    throw StudyError("a study that keeps every run's result runs in one process (no MPI)");
  const std::vector<StudyPoint> points = expand_study(study);
  const StudyTableLayout layout = study_layout(study, points, options.wall_time);  // a bad base case stops here
  const StudyShard shard = options.shard;
  StudyRows rows(points.size());
  std::vector<std::optional<KeptRun>> kept(study.keep_runs ? points.size() : 0);
  SweepSummary summary;
  summary.runs = static_cast<long>(points.size());
  const std::string inputs_digest = input_files_digest(study);
  if (options.resume) {
    // The finished study, and what a killed one checkpointed (its `.partial`).
    std::error_code ec;
    for (const std::string& path : {output, output + ".partial"})
      if (std::filesystem::exists(path, ec)) {
        // A study killed inside a checkpoint: back to that checkpoint first (or nothing to resume).
        if (path != output && std::filesystem::exists(journal_file(path), ec)) {
          try {
            recover_partial(path);
          } catch (const OutputError&) {
            continue;
          }
        }
        resume_from(path, study, inputs_digest, rows);
      }
    for (const auto& r : rows) summary.resumed += r ? 1 : 0;
  }
  if (study.keep_runs && summary.resumed > 0)
    throw StudyError("--resume: a study that keeps every run's result cannot resume (the runs are not stored until the end)");

  // Open the output first: a file that cannot be written fails before hours of work. Neither it
  // nor the CSV may be an input (the study, its base case, the case's torque table) or each other.
  std::vector<std::filesystem::path> inputs{study.base_case};
  if (!study.source.empty()) inputs.emplace_back(study.source);
  inputs.insert(inputs.end(), study.inputs.begin(), study.inputs.end());
  try {
    for (const std::string& f : parse_case(study.base_case_text, study.base_case.string(), study.fixed).files)
      inputs.emplace_back(f);
  } catch (const Error&) {
    // the base case's own errors are reported by the runs
  }
  if (!options.csv.empty()) {
    std::vector<std::filesystem::path> taken = inputs;
    taken.emplace_back(output);
    taken.emplace_back(output + ".partial");
    refuse_output_over_inputs(options.csv, taken);
  }
  Hdf5File file(output, inputs);
  write_study_attributes(file, study, summary.runs, shard, inputs_digest);
  StudyTableWriter table(file, layout, rows);  // resumed runs are on disk again from here

  std::mutex mutex;  // guards rows, kept, the counters' report and the file
  long done = summary.resumed, failed = 0;
  for (const auto& r : rows) failed += r && r->status != 0 ? 1 : 0;
  auto last_checkpoint = std::chrono::steady_clock::now();
  std::exception_ptr output_failure;
  std::atomic<bool> stop_writing{false};
  auto record = [&](std::size_t k, RunMetrics m, std::optional<KeptRun> run) {
    std::lock_guard<std::mutex> lock(mutex);
    if (m.status != 0) ++failed;
    rows.at(k) = std::move(m);
    if (study.keep_runs) kept[k] = std::move(run);
    ++done;
    const auto now = std::chrono::steady_clock::now();
    if (!output_failure && std::chrono::duration<double>(now - last_checkpoint).count() >= options.checkpoint_interval) {
      try {
        table.checkpoint(rows);
      } catch (const OutputError&) {
        output_failure = std::current_exception();  // a full disk: stop at this checkpoint's file
        stop_writing = true;
      }
      last_checkpoint = now;
    }
    if (options.progress) options.progress(done, summary.runs, failed);
  };
  auto mine = [&](std::size_t k) { return !rows[k] && static_cast<long>(k) % shard.count == shard.index; };
  if (options.distributor) {
    std::vector<std::size_t> todo;
    for (std::size_t k = 0; k < points.size(); ++k)
      if (mine(k)) todo.push_back(k);
    options.distributor(todo, [&](std::size_t k, RunMetrics m) { record(k, std::move(m), std::nullopt); });
  } else {
    std::vector<std::size_t> todo;
    for (std::size_t k = 0; k < points.size(); ++k)
      if (mine(k)) todo.push_back(k);
    std::atomic<std::size_t> next{0};
    auto worker = [&] {
      for (std::size_t i; (i = next++) < todo.size();) {
        if ((options.stop && options.stop->load()) || stop_writing) return;
        std::optional<KeptRun> run;
        RunMetrics m = run_point(study, points[todo[i]], study.keep_runs ? &run : nullptr);
        record(todo[i], std::move(m), std::move(run));
      }
    };
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    const std::size_t threads =
        std::clamp<std::size_t>(options.threads > 0 ? static_cast<std::size_t>(options.threads) : cores, 1, std::max<std::size_t>(1, todo.size()));
    std::vector<std::thread> pool;
    for (std::size_t i = 1; i < threads; ++i) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
  }
  if (output_failure) std::rethrow_exception(output_failure);

  summary.done = done;
  summary.failed = failed;
  summarize_rows(rows, points, summary);
  const long share = shard.count == 1 ? summary.runs
                                      : static_cast<long>((points.size() + static_cast<std::size_t>(shard.count - 1 - shard.index)) /
                                                          static_cast<std::size_t>(shard.count));
  long finished_here = 0;
  for (std::size_t k = 0; k < points.size(); ++k)
    if (static_cast<long>(k) % shard.count == shard.index && rows[k]) ++finished_here;
  summary.complete = finished_here == share;
  if (shard.count == 1) {
    summary.ranking = rank_designs(study, points, rows);
    summary.nearest = nearest_designs(study, points, rows);
  }
  finish_study(file, table, rows, kept, summary, shard, options.csv, study);
  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

RunMetrics run_study_point(const StudyDefinition& study, const StudyPoint& point) {
  return run_point(with_base_case_text(study), point, nullptr);
}

SweepSummary merge_study_files(const std::vector<std::string>& shards, const std::string& output, const std::string& csv) {
  const auto start = std::chrono::steady_clock::now();
  if (shards.empty()) throw StudyError("sweep merge: name the shard files");
  // Every shard a study file: a run file (or another HDF5 file) has no study definition.
  for (const std::string& shard : shards)
    if (read_study_attribute(shard, "study_text").empty())
      throw StudyError(fmt::format("sweep merge: '{}' is not a study file (no study_text attribute: a run file? "
                                   "merge takes the files of `deltasim sweep --shard I/N`)",
                                   shard));
  const std::string text = read_study_attribute(shards.front(), "study_text");
  StudyDefinition study = study_from_text(text, read_study_attribute(shards.front(), "study_source"),
                                          read_study_attribute(shards.front(), "base_case"));
  study.base_case_text = read_study_attribute(shards.front(), "base_case_text");  // as the runs saw it
  const std::vector<StudyPoint> points = expand_study(study);
  StudyRows rows(points.size());
  const std::string inputs_digest = read_study_attribute(shards.front(), "input_files");
  for (const std::string& shard : shards) resume_from(shard, study, inputs_digest, rows);
  std::string ignored;
  const StudyTableLayout layout = layout_of(read_study_columns(shards.front(), ignored), study, points);
  SweepSummary summary;
  summary.runs = static_cast<long>(points.size());
  for (const auto& r : rows) {
    summary.done += r ? 1 : 0;
    summary.failed += r && r->status != 0 ? 1 : 0;
  }
  summary.resumed = summary.done;
  summary.complete = summary.done == summary.runs;
  summarize_rows(rows, points, summary);
  std::vector<std::filesystem::path> inputs(shards.begin(), shards.end());
  if (!csv.empty()) {
    std::vector<std::filesystem::path> taken = inputs;
    taken.emplace_back(output);
    taken.emplace_back(output + ".partial");
    refuse_output_over_inputs(csv, taken);
  }
  Hdf5File file(output, inputs);
  write_study_attributes(file, study, summary.runs, StudyShard{}, inputs_digest);
  StudyTableWriter table(file, layout, rows);
  summary.ranking = rank_designs(study, points, rows);
  summary.nearest = nearest_designs(study, points, rows);
  finish_study(file, table, rows, {}, summary, StudyShard{}, csv, study);
  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace deltasim
