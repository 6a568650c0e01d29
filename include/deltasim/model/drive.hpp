#pragma once
// Motor and gearbox of one arm as plain functions of the configuration: the joint torque from the
// motor current and the arm rate (efficiency, viscous and smoothed Coulomb friction), the motor's
// electrical equation L di/dt = u - R i - Ke N phi', and the reflected inertia N^2 Jm.
#include "deltasim/model/actuation_config.hpp"

namespace deltasim {

/// A scalar with its partial derivatives with respect to the motor current and the arm rate.
struct DriveTorque {
  double value = 0;      ///< [N m]
  double d_current = 0;  ///< [N m/A]
  double d_rate = 0;     ///< [N m s/rad]
};

/// Joint-side torque per ampere: eta N Kt [N m/A].
double torque_per_ampere(const DriveConfig& d);

/// Gearbox friction at arm rate `rate`: b phi' + Tc tanh(phi'/w_s). Smoothing instead of a
/// stick-slip event because the arms rarely rest under load in a cycle (docs/drives.md).
DriveTorque friction_torque(const DriveConfig& d, double rate);

/// Torque on the arm: eta N Kt i - friction(phi').
DriveTorque joint_torque(const DriveConfig& d, double current, double rate);

/// di/dt = (u - R i - Ke N phi') / L.
double current_rate(const DriveConfig& d, double voltage, double current, double rate);

/// N^2 Jm [kg m^2], added to each arm's inertia.
double reflected_inertia(const DriveConfig& d);

/// What a motor must deliver for a joint torque and rate: current, voltage at steady current,
/// and motor speed.
struct MotorOperatingPoint {
  double current = 0;      ///< [A]
  double voltage = 0;      ///< [V]
  double motor_speed = 0;  ///< [rad/s]
};
MotorOperatingPoint operating_point(const DriveConfig& d, double joint_torque, double rate, double current_rate = 0.0);

}  // namespace deltasim
