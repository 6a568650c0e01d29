#include "deltasim/study/sweep.hpp"

// The scheduler: a study's points expanded, resumed, handed to threads or to MPI ranks, recorded
// and checkpointed, then finished.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>

#include "deltasim/config/case_file.hpp"
#include "deltasim/output/recover.hpp"
#include "deltasim/output/replacing_file.hpp"
#include "deltasim/study/design.hpp"
#include "deltasim/study/ranking.hpp"
#include "study_parts.hpp"

namespace deltasim {

using namespace study_parts;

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
    throw StudyError(
        "--resume: a study that keeps every run's result cannot resume (the runs are not stored until the end)");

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
    if (!output_failure &&
        std::chrono::duration<double>(now - last_checkpoint).count() >= options.checkpoint_interval) {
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
      SolverWorkspace workspace;  // this thread's solver memory, from one point to the next
      for (std::size_t i; (i = next++) < todo.size();) {
        if ((options.stop && options.stop->load()) || stop_writing) return;
        std::optional<KeptRun> run;
        RunMetrics m = run_point(study, points[todo[i]], study.keep_runs ? &run : nullptr, &workspace);
        record(todo[i], std::move(m), std::move(run));
      }
    };
    run_on_threads(options.threads, todo.size(), worker);
  }
  if (output_failure) std::rethrow_exception(output_failure);

  summary.done = done;
  summary.failed = failed;
  summarize_rows(rows, points, summary);
  const long share = shard.count == 1
                         ? summary.runs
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

}  // namespace deltasim
