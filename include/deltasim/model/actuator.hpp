#pragma once
// What moves the arms, as the formulations see it: a torque per motor as a function of time, the
// mechanical state and the actuator's own states x (motor currents, controller integrators),
// which the formulations append to their unknowns with the actuator's equations F_x(t, q, v, x, x').
// Torque inputs have no states; drives have them, plus switching (limits) located by root functions.
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "deltasim/model/model.hpp"

namespace deltasim {

/// Torque of one motor with its partial derivatives (it depends on its own joint and at most one
/// actuator state).
struct MotorTorque {
  double value = 0;     ///< tau_i [N m]
  double d_angle = 0;   ///< dtau_i/dphi_i [N m/rad]
  double d_rate = 0;    ///< dtau_i/dphi_i' [N m s/rad]
  double d_state = 0;   ///< dtau_i/dx_state [N m per unit of the state]
  int state = -1;       ///< index in x of that state (-1: none)
};

/// Column offsets of q, v and x in y, for the actuator's Jacobian rows.
struct ActuatorColumns {
  int q, v, x;
};

/// A switching event (a limit engaged or released), for the run's event list.
struct ActuatorEvent {
  enum Limit { current = 1, voltage = 2 };
  double t = 0;
  int motor = 0;          ///< 0, 1, 2
  Limit limit = current;
  int side = 1;           ///< +1 upper, -1 lower limit
  bool engaged = true;    ///< false: released
};

class Actuator {
 public:
  virtual ~Actuator() = default;

  /// x may be nullptr when state_count() == 0.
  virtual MotorTorque motor(int i, double t, const Vec6& q, const Vec6& v, const double* x) const = 0;
  Vec3 torques(double t, const Vec6& q, const Vec6& v, const double* x) const {
    return {motor(0, t, q, v, x).value, motor(1, t, q, v, x).value, motor(2, t, q, v, x).value};
  }

  // Actuator states (all differential).
  virtual int state_count() const { return 0; }
  virtual std::string state_name(int /*k*/) const { return {}; }
  /// Absolute tolerance of state k, as accurate as the angles are to `angle_tolerance` [rad].
  virtual double state_tolerance(int /*k*/, double angle_tolerance) const { return angle_tolerance; }
  /// F_x = x' - f(t, q, v, x) into r (state_count() rows; dF_x/dx' is the identity).
  virtual void state_residual(double /*t*/, const Vec6& /*q*/, const Vec6& /*v*/, const double* /*x*/,
                              const double* /*xp*/, double* /*r*/) const {}
  /// dF_x/dy + cj dF_x/dy' added into J at rows [row, row + state_count()).
  virtual void add_state_jacobian(double /*t*/, const Vec6& /*q*/, const Vec6& /*v*/, const double* /*x*/,
                                  double /*cj*/, Eigen::MatrixXd& /*J*/, int /*row*/, ActuatorColumns /*c*/) const {}
  /// Marks every entry add_state_jacobian may write in any switching mode (the sparsity pattern
  /// is probed in one mode only).
  virtual void mark_state_structure(Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>& /*s*/, int /*row*/,
                                    ActuatorColumns /*c*/) const {}
  /// Consistent x and x' at t0 for the pose (q, v): a drive starts holding its reference.
  virtual void initial_states(double /*t0*/, const Vec6& /*q*/, const Vec6& /*v*/, double* /*x*/,
                              double* /*xp*/) const {}

  // Sampled control: the driver calls sample() at t0 and at every k * sample_period().
  virtual double sample_period() const { return 0.0; }
  virtual void sample(double /*t*/, const Vec6& /*q*/, const Vec6& /*v*/, const double* /*x*/) {}
  /// Times where the input is not smooth in t (trajectory kinks), for the integrator to stop at.
  virtual std::vector<double> breakpoints() const { return {}; }

  // Switching: root functions g(t, q, v, x) whose sign changes mark a limit engaging or releasing.
  virtual int root_count() const { return 0; }
  virtual void roots(double /*t*/, const Vec6& /*q*/, const Vec6& /*v*/, const double* /*x*/, double* /*g*/) const {}
  /// Update the switching modes after IDA found roots (crossed[k] = +1 rising, -1 falling, 0 not);
  /// appends what changed to `events` and returns true if the equations changed.
  virtual bool switch_modes(double /*t*/, const Vec6& /*q*/, const Vec6& /*v*/, const double* /*x*/,
                            const int* /*crossed*/, std::vector<ActuatorEvent>& /*events*/) {
    return false;
  }

  /// Reference angle of motor i at t (NaN when there is none), for output and plots.
  virtual double reference(int /*i*/, double /*t*/) const { return std::numeric_limits<double>::quiet_NaN(); }
  /// Motor currents [A] and terminal voltages [V] at the state, for output; false without drives.
  virtual bool electrical_state(double /*t*/, const Vec6& /*q*/, const Vec6& /*v*/, const double* /*x*/,
                                Vec3& /*current*/, Vec3& /*voltage*/) const {
    return false;
  }
};

}  // namespace deltasim
