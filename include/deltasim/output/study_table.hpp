#pragma once
// A design study's table in its file: one dataset per metric and per varied parameter under
// /runs, one row per run in study order (docs/studies.md). Read back for --resume.
#include <string>
#include <vector>

#include "deltasim/output/hdf5_writer.hpp"

namespace deltasim {

struct StudyColumn {
  std::string path;                           ///< e.g. "runs/max_abs_tau", "runs/parameters/robot.forearm_length"
  std::size_t cols = 1;                       ///< 3 for per-motor figures
  bool integer = false, text = false;
  std::vector<double> values;                 ///< rows x cols, row-major (numbers)
  std::vector<std::string> strings;           ///< rows (text)
  std::vector<std::string> columns, units;
};

void write_study_columns(Hdf5File& file, const std::vector<StudyColumn>& columns);

/// The columns of an earlier study file (numbers and text under /runs) and its `study_text`
/// attribute. Throws OutputError.
std::vector<StudyColumn> read_study_columns(const std::string& path, std::string& study_text);
/// A root string attribute of a study file ("" when absent). Throws OutputError.
std::string read_study_attribute(const std::string& path, const char* name);

}  // namespace deltasim
