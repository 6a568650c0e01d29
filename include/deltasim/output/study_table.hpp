#pragma once
// A design study's table in its file: one dataset per metric and per varied parameter under
// /runs, one row per run in study order (docs/studies.md).
//
// Crash consistency: the table's datasets are made once, at the start, with their final size;
// each checkpoint rewrites their numbers in place (no metadata changes) and flushes, figures
// first and `done` after them. A kill -9 leaves a `.partial` whose rows with done = 1 are
// finished runs; --resume picks them up. The messages are text and are written at the end only,
// so a failed point counts as done once the study ends (until then --resume runs it again). The
// bytes of the finished file depend only on its contents, not on when the checkpoints fell.
#include <optional>
#include <string>
#include <vector>

#include "deltasim/output/hdf5_file.hpp"
#include "deltasim/simulation/run_metrics.hpp"

namespace deltasim {

struct StudyColumn {
  std::string path;      ///< e.g. "runs/max_abs_tau", "runs/parameters/robot.forearm_length"
  std::size_t cols = 1;  ///< 3 for per-motor figures
  bool integer = false, text = false;
  std::vector<double> values;        ///< rows x cols, row-major (numbers)
  std::vector<std::string> strings;  ///< rows (text)
  std::vector<std::string> columns, units;
};

/// Each run's figures in study order; empty where the run has not finished.
using StudyRows = std::vector<std::optional<RunMetrics>>;

/// What a study's table holds besides the figures, fixed when the study starts.
struct StudyTableLayout {
  std::vector<std::string> parameter_keys;
  std::vector<std::vector<std::string>> parameter_values;  ///< [key][run]: the TOML text of each value
  /// Named zip groups (`[[zip]] name`): each run's row label, a text column beside the parameters.
  std::vector<std::string> label_names;
  std::vector<std::vector<std::string>> label_values;  ///< [group][run]
  bool tracking = false, drive = false;                ///< which figure groups it has
  bool arm_torques = true;                             ///< the Delta's; another system has none
  std::string constraint_unit = "m^2";                 ///< max_constraint's: the system's g
  bool wall_time = true;                               ///< `wall_s` (the only figure that is the machine's)
};

/// The table as columns: done, the figures, the message (`final` only), the parameters. Figures
/// not run are NaN (integers 0); a group a run does not have (no reference, no drives) is NaN.
std::vector<StudyColumn> study_columns(const StudyTableLayout& layout, const StudyRows& rows, bool final);

/// Writes one study's table into `file` and keeps it current.
class StudyTableWriter {
 public:
  /// Makes the table's datasets with `rows` as they are (resumed runs, say) and checkpoints.
  StudyTableWriter(Hdf5File& file, StudyTableLayout layout, const StudyRows& rows);
  /// Rewrites the numbers in place and flushes (figures, then `done`). Throws OutputError.
  void checkpoint(const StudyRows& rows);
  /// The final numbers (failed runs count as done) and the messages.
  void finish(const StudyRows& rows);
  const StudyTableLayout& layout() const { return layout_; }

 private:
  Hdf5File& file_;
  StudyTableLayout layout_;
};

/// The columns of an earlier study file (numbers and text under /runs) and its `study_text`
/// attribute. Throws OutputError.
std::vector<StudyColumn> read_study_columns(const std::string& path, std::string& study_text);
/// The runs an earlier table finished (done = 1), as RunMetrics; `runs` is the study's size.
/// Throws OutputError when the table is not one of `runs` rows.
StudyRows study_rows_from_columns(const std::vector<StudyColumn>& columns, std::size_t runs, const std::string& path);
/// A root string attribute of a study file ("" when absent). Throws OutputError.
std::string read_study_attribute(const std::string& path, const char* name);

}  // namespace deltasim
