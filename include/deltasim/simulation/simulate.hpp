#pragma once
// The integrator driver: from a resolved case to a stream of output samples and a run summary.
// Samples sit on the case's output grid and come from IDA's interpolant, so the grid never
// shapes the step sequence.
#include <atomic>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "deltasim/integrator/integrator.hpp"
#include "deltasim/model/actuator.hpp"
#include "deltasim/model/model.hpp"
#include "deltasim/simulation/case.hpp"

namespace deltasim {

/// One output sample: everything the HDF5 contract holds per time.
struct Sample {
  double t = 0;
  Vec6 q, v;
  Vec3 lambda, tau;
  Vec3 constraint;           ///< g(q) [m^2]
  Vec3 constraint_velocity;  ///< G(q) v [m^2/s]
  double energy = 0;         ///< T + V - W(t) [J]
  int order = 0;             ///< IDA order of the step that covers t
  double step = 0;           ///< size of that step [s]
  bool drive = false;        ///< drives in the loop: current and voltage are set
  Vec3 current, voltage;     ///< motor currents [A] and terminal voltages [V]
  Vec3 shaft_torque;         ///< the motors' electromagnetic torque Kt i [N m] (motor side of the gearbox)
  Vec3 shaft_speed;          ///< the motor shafts' speed N phi' [rad/s]
  bool thermal = false;      ///< the windings' temperatures are states (drive.thermal): winding_temperature is set
  Vec3 winding_temperature;  ///< [degC]
  bool tracking = false;     ///< a controller follows a reference: reference is set
  Vec6 reference;            ///< reference pose (platform from FK of the reference angles)
  bool inverse = false;      ///< inverse dynamics: acceleration is set
  Vec6 acceleration;         ///< q'' [m/s^2, rad/s^2]
};

/// Receives samples in time order.
class SampleSink {
 public:
  virtual ~SampleSink() = default;
  virtual void write(const Sample& sample) = 0;
};

struct RunSummary;

/// A sink that also takes the run's summary when it ends (the HDF5 writer, say).
class RunSink : public SampleSink {
 public:
  virtual void finish(const RunSummary& summary) = 0;
};

/// A pick or a place (trajectory.carry_payload): the model changed at t.
struct PayloadChange {
  double t = 0;              ///< [s]
  bool picked = true;        ///< true: the payload joined the platform; false: released
  double platform_mass = 0;  ///< mp from t on [kg]
  double energy = 0;         ///< T + V the payload brought in (negative: took out) [J]
};

struct RunSummary {
  SolverStats stats;
  long samples = 0;
  double t_end = 0;                    ///< time reached [s]
  double max_constraint = 0;           ///< max |g| over samples [m^2]
  double max_constraint_velocity = 0;  ///< max |G v| over samples [m^2/s]
  double max_energy_error = 0;         ///< max |E(t) - E(0)| [J]
  long projections = 0;                ///< restarts after projection onto the constraints
  double max_tracking_error = 0;       ///< max |phi - phi_ref| over samples [rad] (0 without a reference)
  /// The same from requirements.settling_time on (run_metrics.hpp): without the reference's initial
  /// step, which dominates the overall max [rad] (0 without a reference or a shorter run).
  double max_settled_tracking_error = 0;
  double max_platform_error = 0;    ///< max |p - p_ref| over samples [m]
  double peak_torque = 0;           ///< max |tau| over samples [N m]
  Vec3 rms_torque = Vec3::Zero();   ///< per motor, over the samples [N m] (what sizes a motor thermally)
  Vec3 rms_current = Vec3::Zero();  ///< per motor, over the samples [A] (drives)
  double peak_current = 0;          ///< max |i| [A] (drives)
  double peak_voltage = 0;          ///< max |u| [V] (drives)
  double electrical_energy = 0;     ///< integral of sum u i over the samples (trapezoid) [J] (drives)
  // Drives: where the energy went, each the integral over the samples (trapezoid) [J], and what
  // the bus takes back. electrical = copper + magnetic change + gear + friction + arm work.
  double regenerated_energy =
      0;  ///< integral of max(0, -sum u i): returned to the bus (or burnt in a braking resistor)
  double peak_regenerative_power = 0;  ///< max of -sum u i [W] (0 if the drives never return power)
  double copper_loss = 0;              ///< integral of sum R i^2
  double gear_loss = 0;                ///< integral of the gear losses (efficiency by power direction)
  double friction_loss = 0;            ///< integral of the gearbox friction's power
  double arm_work = 0;                 ///< integral of sum tau phi' (work done on the arms)
  /// What the supply delivers: the net electrical energy on a regenerative bus, the drawn part
  /// (integral of max(0, sum u i)) where it cannot take energy back.
  double supply_energy = 0;
  std::vector<ActuatorEvent> events;           ///< limits engaged and released, in time order (drives)
  std::vector<PayloadChange> payload_changes;  ///< picks and places (trajectory.carry_payload), in time order
  bool tracking = false;                       ///< a controller followed a reference (the tracking figures are set)
  bool drive = false;                          ///< drives in the loop (the drive figures are set)
  Vec3 max_abs_torque = Vec3::Zero();          ///< per motor max |tau| at the arm [N m]
  double rms_settled_tracking_error = 0;       ///< RMS of |phi - phi_ref| from requirements.settling_time on [rad]
  Vec3 max_abs_current = Vec3::Zero();         ///< per motor [A] (drives)
  Vec3 max_abs_voltage = Vec3::Zero();         ///< per motor [V] (drives)
  // The motor side (drives): at the motor shaft, before the gearbox, as a datasheet gives it.
  Vec3 peak_shaft_torque = Vec3::Zero();  ///< max |Kt i| [N m]
  Vec3 rms_shaft_torque = Vec3::Zero();   ///< RMS of Kt i over the samples [N m]
  Vec3 peak_shaft_speed = Vec3::Zero();   ///< max |N phi'| [rad/s]
  Vec3 peak_supply_need = Vec3::Zero();   ///< max |R i + Ke w_m|: the steady voltage the operating points need [V]
  // The motors' envelopes (drives), each limit / need per motor, over every operating point.
  Vec3 rated_torque_margin = Vec3::Zero();  ///< rated (S1) torque / RMS shaft torque
  Vec3 peak_torque_margin = Vec3::Zero();   ///< peak torque rating / peak shaft torque
  Vec3 supply_margin = Vec3::Zero();        ///< supply voltage / peak_supply_need (the voltage-limited line)
  Vec3 shaft_speed_margin = Vec3::Zero();   ///< max speed / peak shaft speed
  /// The gearbox's output ratings against the arm torque: rated / RMS, peak / max |tau| (NaN where not rated)
  Vec3 gearbox_rated_torque_margin = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  Vec3 gearbox_peak_torque_margin = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  /// The winding temperature of the last cycle repeated for ever (run_record.hpp) [degC]
  Vec3 steady_state_winding_temperature = Vec3::Zero();
  /// The highest winding temperature over the run, with drive.thermal (else 0) [degC]
  Vec3 peak_winding_temperature = Vec3::Zero();
  /// The verdict (run_record.hpp): every requirement met, and what limits the design (the
  /// margin or requirement nearest to failing, or the one that fails first).
  bool feasible = false;
  std::string limiting;
  long restarts = 0;  ///< IDA restarts after a switching event
  double wall_seconds = 0;
  bool complete = false;
  std::string failure;  ///< why the run stopped early (empty when complete)
};

/// Called every few steps with (t, steps, h) so a front end can show progress.
using ProgressFn = std::function<void(double t, long steps, double h)>;

/// What drives the arms in this case: its torque inputs, or its drives; const, with each run
/// holding its own state (Actuator::initial_state). Throws std::invalid_argument.
std::unique_ptr<const Actuator> make_actuator(const Model& model, const CaseConfig& config, const Vec6& q0);

/// Integrate the case. Failures during integration (solver, singularity, step collapse) end the
/// run with complete = false and the reason; samples up to there have been written. Setting
/// `*stop` (e.g. from a signal handler) ends the run the same way after the current step.
/// Failures before integration (inconsistent initial values) and of the sink throw. With a
/// workspace the run starts on the solver memory its last run left (solver_workspace.hpp): the
/// same numbers, less set-up; a loop or a study worker keeps one.
RunSummary simulate(const CaseConfig& config, SampleSink* sink, const ProgressFn& progress = {},
                    const std::atomic<bool>* stop = nullptr, SolverWorkspace* workspace = nullptr);

}  // namespace deltasim
