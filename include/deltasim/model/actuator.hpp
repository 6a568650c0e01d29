#pragma once
// What moves the arms, as the formulations see it: a torque per motor as a function of time, the
// mechanical state and the actuator's own states x (motor currents, controller integrators),
// which the formulations append to their unknowns with the actuator's equations F_x(t, q, v, x, x').
// Torque inputs have no states; drives have them, plus switching (limits) located by root functions.
//
// Model and data (docs/api.md): an Actuator is part of the model and const after construction.
// What changes during a run (the limits' switching modes, what a sampled controller holds) is the
// run's ActuatorState, made by initial_state(), passed to every evaluation and updated by
// sample() and switch_modes() only. One actuator can serve several runs at once, each with its
// own state. An ActuatorView binds the actuator to one run's state for the formulations.
#include <array>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "deltasim/model/model.hpp"

namespace deltasim {

/// Torque of one motor with its partial derivatives (it depends on its own joint and at most one
/// actuator state).
struct MotorTorque {
  double value = 0;    ///< tau_i [N m]
  double d_angle = 0;  ///< dtau_i/dphi_i [N m/rad]
  double d_rate = 0;   ///< dtau_i/dphi_i' [N m s/rad]
  double d_state = 0;  ///< dtau_i/dx_state [N m per unit of the state]
  int state = -1;      ///< index in x of that state (-1: none)
};

/// Column offsets of q, v and x in y, for the actuator's Jacobian rows.
struct ActuatorColumns {
  int q, v, x;
};

/// A switching event (a limit engaged or released), for the run's event list.
struct ActuatorEvent {
  enum Limit { current = 1, voltage = 2 };
  double t = 0;
  int motor = 0;  ///< 0, 1, 2
  Limit limit = current;
  int side = 1;         ///< +1 upper, -1 lower limit
  bool engaged = true;  ///< false: released
};

/// The position-loop reference of all motors at one time: angle, rate, feed-forward torque and
/// the current that gives it at the planned rate.
struct DriveReference {
  Vec3 angle, rate, feedforward, feedforward_current;
};

/// What changes during one run, per motor; plain data, copied freely. Drives use the modes and,
/// with a sampled position loop, the held reference and integrator; sampled torque inputs the
/// held torque. Everything else about the actuator is fixed at its construction.
struct ActuatorState {
  /// Switching modes of the limits: -1 at the lower limit, 0 free, +1 at the upper.
  std::array<int, 3> current_mode{}, voltage_mode{};
  /// Sampled position loop: the current reference held until the next sample [A] and the
  /// digital controller's integrator of the sampled error [rad s].
  std::array<double, 3> held_reference{}, held_integrator{};
  /// Sampled torque input: the feedback torque held until the next sample [N m].
  std::array<double, 3> held_torque{};
  /// A pure cache, no result depends on it: the drive's reference at the last time asked (IDA
  /// evaluates the residual, the Jacobian and the root functions at one t several times). Mutable
  /// so that evaluations take the state const; a state belongs to one run, so to one thread.
  struct ReferenceCache {
    double time = std::numeric_limits<double>::quiet_NaN();
    DriveReference value;
  };
  mutable ReferenceCache reference;
  /// Also a pure cache: sin and cos of each motor's sinusoid phase (omega t + phase) at the last t
  /// asked, which the residual, the Jacobian and the output ask again at one t.
  struct PhaseCache {
    std::array<double, 3> time{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
                               std::numeric_limits<double>::quiet_NaN()};
    std::array<double, 3> sin{}, cos{};
  };
  mutable PhaseCache phase;
};

class Actuator {
 public:
  virtual ~Actuator() = default;

  /// The state a run starts from (limits already exceeded at t = 0 engaged, the first hold).
  virtual ActuatorState initial_state() const { return {}; }

  /// x may be nullptr when state_count() == 0.
  virtual MotorTorque motor(const ActuatorState& s, int i, double t, const Vec6& q, const Vec6& v,
                            const double* x) const = 0;
  Vec3 torques(const ActuatorState& s, double t, const Vec6& q, const Vec6& v, const double* x) const {
    return {motor(s, 0, t, q, v, x).value, motor(s, 1, t, q, v, x).value, motor(s, 2, t, q, v, x).value};
  }

  // Actuator states (all differential).
  virtual int state_count() const { return 0; }
  virtual std::string state_name(int /*k*/) const { return {}; }
  /// Absolute tolerance of state k, as accurate as the angles are to `angle_tolerance` [rad].
  virtual double state_tolerance(int /*k*/, double angle_tolerance) const { return angle_tolerance; }
  /// F_x = x' - f(t, q, v, x) into r (state_count() rows; dF_x/dx' is the identity).
  virtual void state_residual(const ActuatorState& /*s*/, double /*t*/, const Vec6& /*q*/, const Vec6& /*v*/,
                              const double* /*x*/, const double* /*xp*/, double* /*r*/) const {}
  /// False where f above depends on the motor rates only affinely and not on the angles (drives
  /// without a continuous position loop): f at rest (v = 0) is then the actuator's own stiff
  /// dynamics, and the rest is (df/dv) v, which an additive integrator can take explicitly.
  virtual bool state_laws_depend_on_pose() const { return true; }
  /// True where f above is affine in x while the switching modes hold (its dF_x/dx is fixed by
  /// the modes): with state_laws_depend_on_pose() false, one Newton iteration then solves an
  /// implicit stage of the actuator at rest exactly.
  virtual bool state_laws_affine_in_states() const { return false; }
  /// dF_x/dy + cj dF_x/dy' added into J at rows [row, row + state_count()).
  virtual void add_state_jacobian(const ActuatorState& /*s*/, double /*t*/, const Vec6& /*q*/, const Vec6& /*v*/,
                                  const double* /*x*/, double /*cj*/, Eigen::MatrixXd& /*J*/, int /*row*/,
                                  ActuatorColumns /*c*/) const {}
  /// Marks every entry add_state_jacobian may write in any switching mode (the sparsity pattern
  /// is probed in one mode only).
  virtual void mark_state_structure(Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>& /*s*/, int /*row*/,
                                    ActuatorColumns /*c*/) const {}
  /// Consistent x and x' at t0 for the pose (q, v): a drive starts holding its reference.
  virtual void initial_states(const ActuatorState& /*s*/, double /*t0*/, const Vec6& /*q*/, const Vec6& /*v*/,
                              double* /*x*/, double* /*xp*/) const {}

  // Sampled control: the driver calls sample() at t0 and at every k * sample_period(); it
  // updates what `s` holds until the next sample.
  virtual double sample_period() const { return 0.0; }
  virtual void sample(ActuatorState& /*s*/, double /*t*/, const Vec6& /*q*/, const Vec6& /*v*/,
                      const double* /*x*/) const {}
  /// Times where the input is not smooth in t (trajectory kinks), for the integrator to stop at.
  virtual std::vector<double> breakpoints() const { return {}; }

  // Switching: root functions g(t, q, v, x) whose sign changes mark a limit engaging or releasing.
  virtual int root_count() const { return 0; }
  virtual void roots(const ActuatorState& /*s*/, double /*t*/, const Vec6& /*q*/, const Vec6& /*v*/,
                     const double* /*x*/, double* /*g*/) const {}
  /// Update the switching modes in `s` after IDA found roots (crossed[k] = +1 rising, -1
  /// falling, 0 not); appends what changed to `events` and returns true if the equations changed.
  virtual bool switch_modes(ActuatorState& /*s*/, double /*t*/, const Vec6& /*q*/, const Vec6& /*v*/,
                            const double* /*x*/, const int* /*crossed*/, std::vector<ActuatorEvent>& /*events*/) const {
    return false;
  }

  /// Reference angle of motor i at t (NaN when there is none), for output and plots.
  virtual double reference(const ActuatorState& /*s*/, int /*i*/, double /*t*/) const {
    return std::numeric_limits<double>::quiet_NaN();
  }
  /// Motor currents [A] and terminal voltages [V] at the state, for output; false without drives.
  /// The motors' winding temperatures [degC] where they are states (drive.thermal); false else.
  virtual bool winding_temperatures(const double* /*x*/, Vec3& /*winding*/) const { return false; }
  virtual bool electrical_state(const ActuatorState& /*s*/, double /*t*/, const Vec6& /*q*/, const Vec6& /*v*/,
                                const double* /*x*/, Vec3& /*current*/, Vec3& /*voltage*/) const {
    return false;
  }
};

/// One run's actuator as the formulations and the output call it: the actuator with the run's
/// state bound, so those calls carry no state. Two pointers, copied freely; the actuator and the
/// state must outlive it. Read-only: the run changes the state through Actuator::sample and
/// Actuator::switch_modes, and every view of it sees the change.
class ActuatorView {
 public:
  ActuatorView(const Actuator& actuator, const ActuatorState& state) : actuator_(&actuator), state_(&state) {}

  const Actuator& actuator() const { return *actuator_; }
  const ActuatorState& state() const { return *state_; }

  MotorTorque motor(int i, double t, const Vec6& q, const Vec6& v, const double* x) const {
    return actuator_->motor(*state_, i, t, q, v, x);
  }
  Vec3 torques(double t, const Vec6& q, const Vec6& v, const double* x) const {
    return actuator_->torques(*state_, t, q, v, x);
  }
  int state_count() const { return actuator_->state_count(); }
  std::string state_name(int k) const { return actuator_->state_name(k); }
  double state_tolerance(int k, double angle_tolerance) const { return actuator_->state_tolerance(k, angle_tolerance); }
  void state_residual(double t, const Vec6& q, const Vec6& v, const double* x, const double* xp, double* r) const {
    actuator_->state_residual(*state_, t, q, v, x, xp, r);
  }
  bool state_laws_depend_on_pose() const { return actuator_->state_laws_depend_on_pose(); }
  bool state_laws_affine_in_states() const { return actuator_->state_laws_affine_in_states(); }
  void add_state_jacobian(double t, const Vec6& q, const Vec6& v, const double* x, double cj, Eigen::MatrixXd& J,
                          int row, ActuatorColumns c) const {
    actuator_->add_state_jacobian(*state_, t, q, v, x, cj, J, row, c);
  }
  void mark_state_structure(Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>& s, int row, ActuatorColumns c) const {
    actuator_->mark_state_structure(s, row, c);
  }
  void initial_states(double t0, const Vec6& q, const Vec6& v, double* x, double* xp) const {
    actuator_->initial_states(*state_, t0, q, v, x, xp);
  }
  double sample_period() const { return actuator_->sample_period(); }
  std::vector<double> breakpoints() const { return actuator_->breakpoints(); }
  int root_count() const { return actuator_->root_count(); }
  void roots(double t, const Vec6& q, const Vec6& v, const double* x, double* g) const {
    actuator_->roots(*state_, t, q, v, x, g);
  }
  double reference(int i, double t) const { return actuator_->reference(*state_, i, t); }
  bool electrical_state(double t, const Vec6& q, const Vec6& v, const double* x, Vec3& current, Vec3& voltage) const {
    return actuator_->electrical_state(*state_, t, q, v, x, current, voltage);
  }
  bool winding_temperatures(const double* x, Vec3& winding) const {
    return actuator_->winding_temperatures(x, winding);
  }

 private:
  const Actuator* actuator_;
  const ActuatorState* state_;
};

}  // namespace deltasim
