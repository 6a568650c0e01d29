#pragma once
// The figures a design study keeps of each run (docs/studies.md), read from the run's summary
// (run_record.hpp), so a study needs no sample stored: peak and RMS torque per motor, drift,
// energy error, tracking error after the settling time, and with drives currents, voltages,
// energy, the motor side, the envelope margins and the verdict.
#include <span>
#include <string>
#include <string_view>

#include "deltasim/simulation/run_record.hpp"
#include "deltasim/simulation/simulate_system.hpp"

namespace deltasim {

struct RunMetrics {
  int status = 0;        ///< 0 ok, 1 the simulation failed, 2 bad input for this point
  std::string message;   ///< why it failed; empty when ok
  std::string limiting;  ///< the verdict's nearest or failing limit (drives; RunSummary::limiting)
  double t_end = 0;      ///< [s]
  long steps = 0;
  double wall_s = 0;
  Vec3 max_abs_tau = Vec3::Zero(), rms_tau = Vec3::Zero();  ///< [N m]
  double max_constraint = 0;                                ///< max |g| [m^2]
  double max_energy_error = 0;                              ///< [J]
  bool tracking = false;
  double max_tracking_error = 0, rms_tracking_error = 0;  ///< |phi - phi_ref| after settling [rad]
  bool drive = false;
  Vec3 max_abs_current = Vec3::Zero(), rms_current = Vec3::Zero();  ///< [A]
  Vec3 max_abs_voltage = Vec3::Zero();                              ///< [V]
  double electrical_energy = 0;                                     ///< [J]
  long limit_events = 0;
  /// What `info` prints: limit / need along the planned trajectory (DriveMargins).
  double torque_margin = 0, speed_margin = 0, current_margin = 0, rms_current_margin = 0, voltage_margin = 0;
  /// The run's own motor side and envelope margins per motor, and its verdict (RunSummary).
  Vec3 peak_shaft_torque = Vec3::Zero(), rms_shaft_torque = Vec3::Zero(), peak_shaft_speed = Vec3::Zero();
  Vec3 rated_torque_margin = Vec3::Zero(), peak_torque_margin = Vec3::Zero(), supply_margin = Vec3::Zero();
  Vec3 shaft_speed_margin = Vec3::Zero();
  Vec3 gearbox_rated_torque_margin = Vec3::Zero(), gearbox_peak_torque_margin = Vec3::Zero();  ///< NaN: not rated
  Vec3 steady_state_winding_temperature = Vec3::Zero();                                        ///< [degC]
  long feasible = 0;  ///< 1 when the run meets every requirement (a number: the study table holds numbers)
};

/// Which figures a run has beyond the common ones.
enum class MetricGroup { common, timing, arm_torques, tracking, drive };

/// One figure of RunMetrics as a study stores it: its name in the file, columns, unit, and how
/// to read it out of RunMetrics and back. The one list the study table, --resume and the MPI
/// messages all use, so a new figure is added in one place (run_metrics.cpp).
struct MetricField {
  std::string_view name;
  std::size_t cols;  ///< 3 for per-motor figures
  std::string_view unit;
  bool integer;
  MetricGroup group;
  void (*get)(const RunMetrics&, double* row);
  void (*put)(RunMetrics&, const double* row);
};

std::span<const MetricField> metric_fields();

/// The groups a case's runs have: tracking where it has a reference to follow, drive where
/// drives are in the loop (known before the run, so a study's table is laid out up front).
bool case_tracks_reference(const CaseConfig& config);
bool case_has_drives(const CaseConfig& config);

/// RunMetrics as numbers (the message apart): every field in order, then the tracking and drive
/// flags. For sending figures between processes.
std::size_t packed_metrics_size();
void pack_metrics(const RunMetrics& m, double* out);
RunMetrics unpack_metrics(const double* in);

/// The study's figures of a finished run.
RunMetrics metrics_of(const RunSummary& summary);
/// A run of another mechanical system: the common figures it has (no arm torques, tracking or drives).
RunMetrics metrics_of(const SystemRun& run);

/// A failed point's figures as NaN (integers 0), status, message and t_end kept: a failed run's
/// partial figures are not the design's.
void blank_figures(RunMetrics& m);

}  // namespace deltasim
