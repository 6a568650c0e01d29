#pragma once
// The run summary described once. Its figures are gathered from the samples by one accumulator
// (simulate() and the inverse run feed it; a study reads the summary it fills), and every field
// is listed in one table with its name, unit, shape, place and where it is printed: the HDF5
// writer, --summary-json, the Python module and the CLI's printout (summary_printout) read the
// table, so a new figure is added in RunSummary, the accumulator and the table alone.
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "deltasim/model/drive.hpp"
#include "deltasim/simulation/simulate.hpp"

namespace deltasim {

/// What the summary's figures are gathered against: the drives (motor side, envelope) and the
/// case's requirements (the verdict).
struct RecordContext {
  const DriveConfig* drive = nullptr;  ///< nullptr or mode none: no drives in the loop
  RequirementsConfig requirements;
  /// The last cycle (the steady-state temperature's copper loss): from here to the run's end [s].
  double cycle_start = 0;
};
RecordContext record_context(const CaseConfig& config);

/// Gathers the summary's figures from the samples as they come, in time order.
class SummaryAccumulator {
 public:
  explicit SummaryAccumulator(RecordContext context);
  void add(const Sample& s);
  /// Writes the gathered figures into `summary` (its solver fields, completion and events are
  /// the driver's), then the margins against the motors' envelopes and the verdict.
  void finish(RunSummary& summary) const;

 private:
  RecordContext context_;
  RunSummary sums_;  ///< maxima and integrals so far
  long n_ = 0, settled_ = 0;
  double energy0_ = 0, last_time_ = 0;
  DrivePower last_power_;
  Vec3 tau2_ = Vec3::Zero(), i2_ = Vec3::Zero(), shaft2_ = Vec3::Zero();
  Vec3 cycle_i2_ = Vec3::Zero(),
       last_i2_ = Vec3::Zero();             ///< integral of i^2 over the last cycle, i^2 of the last sample
  double cycle_from_ = -1, cycle_to_ = -1;  ///< the samples of the last cycle seen so far [s]
  double settled2_ = 0;
};

/// The winding temperature at which the mean copper loss of the cycle, mean(i^2) R(T), balances
/// the network (the cycle repeated for ever): T = T_amb + mean(i^2) R(T) (R_wh + R_ha) with
/// R(T) = R (1 + 0.00393 (T - T_ref)), solved in closed form; infinite where the loss outgrows the
/// network (thermal runaway) [degC].
double steady_state_winding_temperature(const MotorConfig& motor, double ambient, double mean_square_current);

/// The verdict on a finished run: every margin against the required one, the tracking
/// requirements, the drives' limits. Sets summary.feasible and summary.limiting.
void judge(const RecordContext& context, RunSummary& summary);

/// The shape of a summary field's value.
enum class FieldKind { real, per_motor, count, flag, text };
/// Where a field lives: the HDF5 group of its attribute (run: the run's own group or the root),
/// and the object of --summary-json it sits in (solver fields under "solver").
enum class FieldPlace { run, solver, diagnostics };
/// Which runs have the field (a run without drives has no currents; only a run with drives that
/// was judged has a verdict, not an inverse run of a case without them).
enum class FieldWhen { always, tracking, drive, verdict };

using FieldValue = std::variant<double, Vec3, long, bool, std::string>;

/// The line of the CLI's printout after a run that a field is on (none: not printed), in the
/// order the lines are printed.
enum class PrintLine { none, solver, constraints, tracking, arms, drive, energy, shafts, margins, winding, verdict };

/// How a field is printed: its line, its label there, and the unit and scale it is shown in
/// (mrad for rad: "mrad", 1e3); an empty unit shows the field's own.
struct FieldPrint {
  PrintLine line = PrintLine::none;
  std::string_view label;
  std::string_view unit;
  double scale = 1;
  bool hide_zero = false;  ///< left out where it is zero (a figure only some runs make)
};

struct SummaryField {
  std::string_view name;  ///< the one name: HDF5 attribute, JSON key, Python key
  std::string_view unit;
  FieldKind kind;
  FieldPlace place;
  FieldWhen when;
  bool in_file;      ///< written to the run file (the wall time is not: files stay reproducible)
  FieldPrint print;  ///< where the CLI prints it after a run
  std::string_view description;
  FieldValue (*get)(const RunSummary&);
};

std::span<const SummaryField> summary_fields();
const SummaryField& summary_field(std::string_view name);  ///< throws std::out_of_range
/// Whether a run with (tracking, drive) has the field; `judged`: the summary has a verdict
/// (its drives were in the accumulator's record).
bool field_applies(const SummaryField& f, bool tracking, bool drive, bool judged);

/// What the printout is of: which fields apply (field_applies), and the cycles run (at least one
/// whole pick-and-place cycle: the energies are per cycle).
struct PrintoutContext {
  bool tracking = false, drive = false, judged = false;
  double cycles = 0;
};
/// The printed lines of `lines` (every line when empty), each "  title: label value unit, ...",
/// from the field table: a field is printed where its table entry says, nowhere else. A
/// per-motor value is three numbers; a per-motor figure that is NaN for all three (a gearbox
/// without ratings) is left out.
std::vector<std::string> summary_printout(const RunSummary& summary, const PrintoutContext& context,
                                          std::span<const PrintLine> lines = {});
/// The context of a run of `config` that ended as `summary`: what `deltasim run` prints (the
/// verdict where the drives were in the loop and the run completed).
PrintoutContext printout_context(const CaseConfig& config, const RunSummary& summary);

}  // namespace deltasim
