#pragma once
// The parts of a study that sweep.cpp (the scheduler) and study_merge.cpp share: a point's run
// (study_points.cpp) and the study file's layout, attributes, resume and CSV (study_output.cpp).
#include <algorithm>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "deltasim/config/case_config.hpp"
#include "deltasim/output/hdf5_writer.hpp"
#include "deltasim/output/study_table.hpp"
#include "deltasim/simulation/run_metrics.hpp"
#include "deltasim/simulation/run_result.hpp"
#include "deltasim/study/study_file.hpp"
#include "deltasim/study/sweep.hpp"

namespace deltasim::study_parts {

/// A point's whole run, when the study keeps them (written in study order at the end, so the
/// file does not depend on threads).
struct KeptRun {
  CaseConfig config;
  RunResult run;
};

/// One point's figures (and its whole run into *kept when given), on the calling worker's
/// workspace; a point that fails is a row that says why, never an exception.
RunMetrics run_point(const StudyDefinition& study, const StudyPoint& point, std::optional<KeptRun>* kept,
                     SolverWorkspace* workspace);

/// The failed points, named with their values and why, and the infeasible designs' count.
void summarize_rows(const StudyRows& rows, const std::vector<StudyPoint>& points, SweepSummary& s);
/// The table's layout, fixed before the first run (a varied key that is not a case key stops here).
StudyTableLayout study_layout(const StudyDefinition& study, const std::vector<StudyPoint>& points, bool wall_time);
/// The layout of an earlier study file's table (merge writes what its shards have).
StudyTableLayout layout_of(const std::vector<StudyColumn>& columns, const StudyDefinition& study,
                           const std::vector<StudyPoint>& points);
/// The files the base case reads besides itself, each with a digest of its bytes.
std::string input_files_digest(const StudyDefinition& study);
/// The finished runs of an earlier file of this study, for --resume and merge.
void resume_from(const std::string& path, const StudyDefinition& study, const std::string& inputs, StudyRows& rows);
/// Root attributes known when the study starts.
void write_study_attributes(Hdf5File& file, const StudyDefinition& study, long runs, const StudyShard& shard,
                            const std::string& inputs);
/// The table's last write, the ranking, the kept runs, the status; then the CSV.
void finish_study(Hdf5File& file, StudyTableWriter& table, const StudyRows& rows,
                  const std::vector<std::optional<KeptRun>>& kept, const SweepSummary& summary, const StudyShard& shard,
                  const std::string& csv, const StudyDefinition& study);

/// `worker` on `requested` threads (0: every core), never more than `tasks`, the calling thread
/// one of them; returns when all have returned. Each worker takes its tasks itself.
template <typename Worker>
void run_on_threads(int requested, std::size_t tasks, Worker&& worker) {
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t threads = std::clamp<std::size_t>(requested > 0 ? static_cast<std::size_t>(requested) : cores, 1,
                                                      std::max<std::size_t>(1, tasks));
  std::vector<std::thread> pool;
  for (std::size_t i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
}

}  // namespace deltasim::study_parts
