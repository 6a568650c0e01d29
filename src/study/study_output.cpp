// The study file's side of a study: the table's layout, the root attributes, resuming from an
// earlier file, the last write and the CSV copy.
#include <algorithm>
#include <cstdint>
#include <fstream>

#include <fmt/format.h>

#include "deltasim/config/case_file.hpp"
#include "deltasim/config/system_case.hpp"
#include "deltasim/model/bundled_systems.hpp"
#include "deltasim/output/replacing_file.hpp"
#include "deltasim/study/design.hpp"
#include "deltasim/study/ranking.hpp"
#include "study_parts.hpp"

namespace deltasim::study_parts {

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
static void add_parameters(StudyTableLayout& layout, const std::vector<std::string>& keys,
                           const std::vector<StudyPoint>& points) {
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
    return std::any_of(columns.begin(), columns.end(),
                       [&](const StudyColumn& c) { return c.path == std::string("runs/") + name; });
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

static void write_csv(const std::string& path, const std::vector<StudyColumn>& t, std::size_t rows) {
  // As every output: PATH.partial, renamed over PATH once whole (the caller refused the inputs).
  ReplacingFile file(path, {});
  std::ofstream out(file.temporary());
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
  out.flush();
  if (!out) throw OutputError(fmt::format("writing the CSV file '{}' failed", path));
  out.close();
  file.commit();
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
    throw StudyError(
        fmt::format("'{}' was made by another study definition (--resume: remove it or choose another output)", path));
  if (const std::string then = read_study_attribute(path, "input_files"); then != inputs)
    throw StudyError(
        fmt::format("'{}' was made with other input files: a file the base case reads has changed since ({}) "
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
  file.set_status(false,
                  "the study did not finish: it is still running, or it was killed; the rows with done = 1 are "
                  "finished runs; --resume completes it");
}

void finish_study(Hdf5File& file, StudyTableWriter& table, const StudyRows& rows,
                  const std::vector<std::optional<KeptRun>>& kept, const SweepSummary& summary, const StudyShard& shard,
                  const std::string& csv, const StudyDefinition& study) {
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
    file.set_status(false, fmt::format("shard {}/{} of the study: `deltasim sweep merge` combines the shards",
                                       shard.index, shard.count));
  else
    file.set_status(summary.complete, summary.complete
                                          ? ""
                                          : fmt::format("interrupted: {} of {} runs done; --resume completes it",
                                                        summary.done, summary.runs));
  file.close();
  if (!csv.empty()) write_csv(csv, study_columns(table.layout(), rows, true), rows.size());
}

}  // namespace deltasim::study_parts
