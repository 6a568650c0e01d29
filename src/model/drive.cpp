#include "deltasim/model/drive.hpp"

#include <cmath>

namespace deltasim {

double torque_per_ampere(const ArmDriveConfig& d) {
  return d.gearbox.efficiency * d.gearbox.ratio * d.motor.torque_constant;
}

DriveTorque friction_torque(const ArmDriveConfig& d, double rate) {
  const GearboxConfig& g = d.gearbox;
  const double th = std::tanh(rate / g.coulomb_speed);
  return {g.viscous * rate + g.coulomb * th, 0.0, g.viscous + g.coulomb * (1.0 - th * th) / g.coulomb_speed};
}

namespace {

/// The gear's torque factor f(p) and df/dp.
struct GearFactor {
  double f, df;
};

GearFactor gear_factor(const GearboxConfig& g, double power) {
  const double eta = g.efficiency, ps = g.power_smoothing;
  const double motoring = 1.0 - eta, back_driven = 1.0 / eta - 1.0;
  const double th = std::tanh(power / ps), dth = (1.0 - th * th) / ps;
  const double c = 0.5 * (motoring + back_driven) + 0.5 * (motoring - back_driven) * th;
  const double dc = 0.5 * (motoring - back_driven) * dth;
  return {1.0 - c * th, -(dc * th + c * dth)};
}

}  // namespace

DriveTorque gear_torque(const ArmDriveConfig& d, double current, double rate) {
  const double nk = d.gearbox.ratio * d.motor.torque_constant;
  const double power = nk * current * rate;
  const GearFactor g = gear_factor(d.gearbox, power);
  // d(p)/d(current) = nk rate, d(p)/d(rate) = nk current.
  return {nk * current * g.f, nk * (g.f + power * g.df), nk * current * g.df * nk * current};
}

double gear_loss(const ArmDriveConfig& d, double current, double rate) {
  const double power = d.gearbox.ratio * d.motor.torque_constant * current * rate;
  return (1.0 - gear_factor(d.gearbox, power).f) * power;
}

double current_for_gear_torque(const ArmDriveConfig& d, double torque, double rate) {
  // Newton from the motoring or back-driven guess: i -> gear_torque is smooth and increasing
  // (d/di = N Kt d(p - loss)/dp > 0 for any efficiency above about 0.3).
  const double nk = d.gearbox.ratio * d.motor.torque_constant;
  const double eta = d.gearbox.efficiency;
  double i = torque * rate >= 0 ? torque / (eta * nk) : torque * eta / nk;
  for (int k = 0; k < 50; ++k) {
    const DriveTorque g = gear_torque(d, i, rate);
    const double step = (g.value - torque) / g.d_current;
    i -= step;
    if (std::abs(step) <= 1e-14 * std::max(1.0, std::abs(i))) break;
  }
  return i;
}

DriveTorque joint_torque(const ArmDriveConfig& d, double current, double rate) {
  const DriveTorque f = friction_torque(d, rate);
  const DriveTorque g = gear_torque(d, current, rate);
  return {g.value - f.value, g.d_current, g.d_rate - f.d_rate};
}

double current_rate(const ArmDriveConfig& d, double voltage, double current, double rate) {
  const MotorConfig& m = d.motor;
  return (voltage - m.resistance * current - m.back_emf_constant * d.gearbox.ratio * rate) / m.inductance;
}

DrivePower drive_power(const ArmDriveConfig& d, double current, double voltage, double rate) {
  DrivePower p;
  p.electrical = voltage * current;
  p.copper = d.motor.resistance * current * current;
  p.shaft = d.motor.back_emf_constant * d.gearbox.ratio * rate * current;
  p.gear = gear_loss(d, current, rate);
  p.friction = friction_torque(d, rate).value * rate;
  p.arm = joint_torque(d, current, rate).value * rate;
  return p;
}

double reflected_inertia(const ArmDriveConfig& d) {
  return d.gearbox.ratio * d.gearbox.ratio * (d.motor.rotor_inertia + d.gearbox.inertia);
}

MotorOperatingPoint operating_point(const ArmDriveConfig& d, double joint_torque_required, double rate, double di_dt) {
  const MotorConfig& m = d.motor;
  MotorOperatingPoint p;
  p.current = current_for_gear_torque(d, joint_torque_required + friction_torque(d, rate).value, rate);
  p.motor_speed = d.gearbox.ratio * rate;
  p.voltage = m.resistance * p.current + m.inductance * di_dt + m.back_emf_constant * p.motor_speed;
  return p;
}

}  // namespace deltasim
