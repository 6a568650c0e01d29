#pragma once
// `deltasim sweep`: a design study run in threads of this process, each run with its own
// workspace, into one study file (docs/studies.md). The file does not depend on the number of
// threads, ranks or shards: without `wall_s` (the machine's time) it is the same to the byte.
// The table is checkpointed as runs finish, so a kill -9 keeps the finished runs.
#include <atomic>
#include <functional>
#include <string>

#include "deltasim/simulation/run_metrics.hpp"
#include "deltasim/study/ranking.hpp"
#include "deltasim/study/study_file.hpp"

namespace deltasim {

/// Where a study's points run when not in this process's threads (MPI ranks, say): given the
/// indices still to run, it has each run somewhere (run_study_point) and reports every result
/// through `done`, in any order, from the calling thread.
using PointDistributor =
    std::function<void(const std::vector<std::size_t>& todo, const std::function<void(std::size_t, RunMetrics)>& done)>;

struct SweepOptions {
  int threads = 0;                   ///< 0: every core
  bool resume = false;               ///< keep the finished runs of an earlier, interrupted study file
  std::string csv;                   ///< also write the table as CSV
  bool wall_time = true;             ///< keep `wall_s` per run (off: the file is the same to the byte on any machine)
  double checkpoint_interval = 1.0;  ///< [s] between checkpoints of the table (0: after every run)
  StudyShard shard;                  ///< run only this share of the points (batch job arrays)
  PointDistributor distributor;      ///< empty: threads of this process
  const std::atomic<bool>* stop = nullptr;  ///< set (by a signal): no new runs start
  /// Called after each run with (done, total, failed), from the thread that finished it.
  std::function<void(long, long, long)> progress;
};

struct SweepSummary {
  long runs = 0, done = 0, failed = 0, resumed = 0;
  bool complete = false;  ///< every run finished (ok or failed)
  double wall_seconds = 0;
  long infeasible = 0;                ///< runs with drives that completed but whose design is not feasible
  std::vector<std::string> failures;  ///< each failed run: its index, its values and why, in point order
  std::vector<RankedDesign> ranking;  ///< a sizing search's feasible designs, best first (ranking.hpp)
  std::vector<RankedDesign> nearest;  ///< and those that ran but are not feasible, nearest first
};

/// Throws StudyError (bad study), OutputError (the study file).
SweepSummary sweep_to_file(const StudyDefinition& study, const std::string& output, const SweepOptions& options = {});

/// The study with its base case's text read (once: every point of a study runs the same case,
/// even if the file changes while the study runs). Throws CaseError.
StudyDefinition with_base_case_text(StudyDefinition study);

/// One point's figures (what a worker elsewhere runs), on the study's base case text (read here
/// if the study has none): never throws; a bad point has status 2.
RunMetrics run_study_point(const StudyDefinition& study, const StudyPoint& point, SolverWorkspace* workspace = nullptr);

/// `deltasim sweep merge`: the shard files of one study into the study file one process would
/// have written (to the byte, but for the machines' `wall_s`).
SweepSummary merge_study_files(const std::vector<std::string>& shards, const std::string& output,
                               const std::string& csv = {});

}  // namespace deltasim
