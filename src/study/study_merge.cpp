// `deltasim sweep merge`: the shards of one study into one file, as if it had run in one process.
#include <chrono>

#include <fmt/format.h>

#include "deltasim/output/replacing_file.hpp"
#include "deltasim/study/design.hpp"
#include "deltasim/study/ranking.hpp"
#include "deltasim/study/sweep.hpp"
#include "study_parts.hpp"

namespace deltasim {

using namespace study_parts;

SweepSummary merge_study_files(const std::vector<std::string>& shards, const std::string& output,
                               const std::string& csv) {
  const auto start = std::chrono::steady_clock::now();
  if (shards.empty()) throw StudyError("sweep merge: name the shard files");
  // Every shard a study file: a run file (or another HDF5 file) has no study definition.
  for (const std::string& shard : shards)
    if (read_study_attribute(shard, "study_text").empty())
      throw StudyError(
          fmt::format("sweep merge: '{}' is not a study file (no study_text attribute: a run file? "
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
