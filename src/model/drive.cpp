#include "deltasim/model/drive.hpp"

#include <cmath>

namespace deltasim {

double torque_per_ampere(const DriveConfig& d) {
  return d.gearbox.efficiency * d.gearbox.ratio * d.motor.torque_constant;
}

DriveTorque friction_torque(const DriveConfig& d, double rate) {
  const GearboxConfig& g = d.gearbox;
  const double th = std::tanh(rate / g.coulomb_speed);
  return {g.viscous * rate + g.coulomb * th, 0.0, g.viscous + g.coulomb * (1.0 - th * th) / g.coulomb_speed};
}

DriveTorque joint_torque(const DriveConfig& d, double current, double rate) {
  const DriveTorque f = friction_torque(d, rate);
  const double k = torque_per_ampere(d);
  return {k * current - f.value, k, -f.d_rate};
}

double current_rate(const DriveConfig& d, double voltage, double current, double rate) {
  const MotorConfig& m = d.motor;
  return (voltage - m.resistance * current - m.back_emf_constant * d.gearbox.ratio * rate) / m.inductance;
}

double reflected_inertia(const DriveConfig& d) {
  return d.mode == DriveMode::none ? 0.0 : d.gearbox.ratio * d.gearbox.ratio * d.motor.rotor_inertia;
}

MotorOperatingPoint operating_point(const DriveConfig& d, double joint_torque_required, double rate, double di_dt) {
  const MotorConfig& m = d.motor;
  MotorOperatingPoint p;
  p.current = (joint_torque_required + friction_torque(d, rate).value) / torque_per_ampere(d);
  p.motor_speed = d.gearbox.ratio * rate;
  p.voltage = m.resistance * p.current + m.inductance * di_dt + m.back_emf_constant * p.motor_speed;
  return p;
}

}  // namespace deltasim
