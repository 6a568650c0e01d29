#pragma once
// Motor and gearbox of one arm as plain functions of the configuration: the joint torque from the
// motor current and the arm rate (efficiency by power direction, viscous and smoothed Coulomb
// friction), the motor's electrical equation L di/dt = u - R i - Ke N phi', and the reflected
// inertia N^2 Jm.
//
// Efficiency by power direction (docs/drives.md): with p = Kt i N phi' the motor's shaft power,
// the gear passes torque N Kt i f(p) to the arm, f = eta when motoring (p > 0) and 1/eta when
// back-driven (p < 0), so the gear loses (1 - eta) p, or (1/eta - 1)|p|, never creates energy.
// Smoothly: f(p) = 1 - c(p) tanh(p/ps), c(p) = c+ (1 + tanh(p/ps))/2 + c- (1 - tanh(p/ps))/2,
// c+ = 1 - eta, c- = 1/eta - 1; the loss c(p) tanh(p/ps) p is >= 0 for every p and the torque
// and its Jacobian are continuous (ps = gearbox.power_smoothing).
#include "deltasim/model/actuation_config.hpp"

namespace deltasim {

/// A scalar with its partial derivatives with respect to the motor current and the arm rate.
struct DriveTorque {
  double value = 0;      ///< [N m]
  double d_current = 0;  ///< [N m/A]
  double d_rate = 0;     ///< [N m s/rad]
};

/// Joint-side torque per ampere when motoring: eta N Kt [N m/A].
double torque_per_ampere(const ArmDriveConfig& d);

/// Torque the gear passes to the arm, N Kt i f(p), with its partials.
DriveTorque gear_torque(const ArmDriveConfig& d, double current, double rate);

/// Power lost in the gear at (current, rate): (1 - f(p)) p >= 0 [W].
double gear_loss(const ArmDriveConfig& d, double current, double rate);

/// The motor current at which the gear passes `torque` to the arm at `rate` (inverse of
/// gear_torque in the current).
double current_for_gear_torque(const ArmDriveConfig& d, double torque, double rate);

/// Gearbox friction at arm rate `rate`: b phi' + Tc tanh(phi'/w_s). Smoothing instead of a
/// stick-slip event because the arms rarely rest under load in a cycle (docs/drives.md).
DriveTorque friction_torque(const ArmDriveConfig& d, double rate);

/// Torque on the arm: N Kt i f(p) - friction(phi').
DriveTorque joint_torque(const ArmDriveConfig& d, double current, double rate);

/// di/dt = (u - R i - Ke N phi') / L.
double current_rate(const ArmDriveConfig& d, double voltage, double current, double rate);

/// Where one motor's electrical power goes at one instant [W]: u i = R i^2 + d/dt(L i^2 / 2)
/// + shaft, shaft = gear + friction + arm (the torque on the arm times its rate).
struct DrivePower {
  double electrical = 0, copper = 0, shaft = 0, gear = 0, friction = 0, arm = 0;
};
DrivePower drive_power(const ArmDriveConfig& d, double current, double voltage, double rate);

/// The winding's resistance at temperature T: R (1 + 0.00393 (T - T_ref)) [ohm] (copper).
inline constexpr double kCopperTemperatureCoefficient = 0.00393;  // [1/K]
inline double winding_resistance(const MotorConfig& m, double temperature) {
  return m.resistance * (1.0 + kCopperTemperatureCoefficient * (temperature - m.resistance_temperature));
}

/// N^2 Jm [kg m^2], added to the arm's inertia.
double reflected_inertia(const ArmDriveConfig& d);

/// What a motor must deliver for a joint torque and rate: current, voltage at steady current,
/// and motor speed.
struct MotorOperatingPoint {
  double current = 0;      ///< [A]
  double voltage = 0;      ///< [V]
  double motor_speed = 0;  ///< [rad/s]
};
MotorOperatingPoint operating_point(const ArmDriveConfig& d, double joint_torque, double rate,
                                    double current_rate = 0.0);

}  // namespace deltasim
