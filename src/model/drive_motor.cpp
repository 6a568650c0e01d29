// The equations the drives add to the DAE and what they put out: per motor the torque on its arm
// (the gear's torque from the motor current, less friction), the motor's electrical equation
// L di/dt = u - R i - Ke N phi' and the loops' integrator rows with their back-calculation
// anti-windup, all written as x' - f(t, q, v, x) with the voltage and the current reference of
// loop_t() (drive_loops.cpp: the values alone, and with their partials for the Jacobian); their
// analytic Jacobian and its structure in every mode; and the motor currents and terminal
// voltages for output. The residual, its Jacobian and the Jacobian's
// structure stand together because they must change together.
#include "deltasim/model/drive_system.hpp"

#include <array>
#include <cstddef>
#include <vector>

#include "deltasim/model/drive.hpp"

namespace deltasim {

MotorTorque DriveSystem::motor(const ActuatorState& s, int i, double t, const Vec6& /*q*/, const Vec6& v,
                               const double* x) const {
  const double rate = v[kArms + i];
  MotorTorque out;
  if (current_ >= 0) {
    const DriveTorque tau = joint_torque(arms_[i], x[current_ + i], rate);
    out.value = tau.value;
    out.d_rate = tau.d_rate;
    out.d_state = tau.d_current;
    out.state = current_ + i;
  } else {  // ideal current source
    const double current = limited(s.current_mode[i], command(i, t), config_.current_loop.current_limit);
    const DriveTorque tau = joint_torque(arms_[i], current, rate);
    out.value = tau.value;
    out.d_rate = tau.d_rate;
  }
  return out;
}

void DriveSystem::state_residual(const ActuatorState& s, double t, const Vec6& q, const Vec6& v, const double* x,
                                 const double* xp, double* r) const {
  const DriveReference ref = loop_reference(s, t);
  for (int i = 0; i < kNumChains; ++i) {
    const MotorConfig& m = arms_[i].motor;
    const double back_emf = back_emf_factor(i);
    const double angle = q[kArms + i], rate = v[kArms + i];
    const LoopValues l = loop_values(s, i, t, angle, rate, x, ref);
    if (current_ >= 0) {
      const double current = x[current_ + i];
      r[current_ + i] =
          xp[current_ + i] - (l.voltage.value - resistance(i, x) * current - back_emf * rate) / m.inductance;
    }
    if (z_current_ >= 0) {
      const double error = l.current_reference.value - x[current_ + i];
      r[z_current_ + i] = xp[z_current_ + i] - error - aw_current_[i] * (l.voltage.value - l.voltage_command.value);
    }
    if (z_position_ >= 0) {
      r[z_position_ + i] = xp[z_position_ + i] - l.position_error.value -
                           aw_position_ * k_torque_[i] * (l.current_reference.value - l.current_command.value);
    }
  }
  if (temperature_ >= 0) thermal_residual(x, xp, r);
}

void DriveSystem::add_state_jacobian(const ActuatorState& s, double t, const Vec6& q, const Vec6& v, const double* x,
                                     double cj, Eigen::MatrixXd& J, int row, ActuatorColumns c) const {
  const DriveReference ref = loop_reference(s, t);
  for (int i = 0; i < kNumChains; ++i) {
    const MotorConfig& m = arms_[i].motor;
    const double back_emf = back_emf_factor(i);
    const Loop l = loop(s, i, t, q[kArms + i], v[kArms + i], x, ref);
    const std::array<int, 5> col = {c.q + kArms + i, c.v + kArms + i, current_ >= 0 ? c.x + current_ + i : -1,
                                    z_current_ >= 0 ? c.x + z_current_ + i : -1,
                                    z_position_ >= 0 ? c.x + z_position_ + i : -1};
    auto add = [&](int r, const std::array<double, 5>& d) {
      for (int k = 0; k < 5; ++k)
        if (col[static_cast<std::size_t>(k)] >= 0 && d[static_cast<std::size_t>(k)] != 0.0)
          J(r, col[static_cast<std::size_t>(k)]) += d[static_cast<std::size_t>(k)];
    };
    if (current_ >= 0) {
      std::array<double, 5> d{};
      for (std::size_t k = 0; k < 5; ++k) d[k] = -l.voltage.d[k] / m.inductance;
      d[kCurrent] += resistance(i, x) / m.inductance + cj;
      d[kRate] += back_emf / m.inductance;
      add(row + current_ + i, d);
      if (temperature_ >= 0)  // R(T_w) i: a hotter winding, a larger drop
        J(row + current_ + i, c.x + temperature_ + i) +=
            m.resistance * kCopperTemperatureCoefficient * x[current_ + i] / m.inductance;
    }
    if (z_current_ >= 0) {
      std::array<double, 5> d{};
      for (std::size_t k = 0; k < 5; ++k)
        d[k] = -l.current_reference.d[k] - aw_current_[i] * (l.voltage.d[k] - l.voltage_command.d[k]);
      d[kCurrent] += 1.0;
      d[kZCurrent] += cj;
      add(row + z_current_ + i, d);
    }
    if (z_position_ >= 0) {
      std::array<double, 5> d{};
      for (std::size_t k = 0; k < 5; ++k)
        d[k] =
            -l.position_error.d[k] - aw_position_ * k_torque_[i] * (l.current_reference.d[k] - l.current_command.d[k]);
      d[kZPosition] += cj;
      add(row + z_position_ + i, d);
    }
  }
  if (temperature_ >= 0) add_thermal_jacobian(x, cj, J, row, c);
}

void DriveSystem::mark_state_structure(Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>& s, int row,
                                       ActuatorColumns c) const {
  // Each drive row may depend on its own motor's angle, rate and states, whatever the mode.
  for (int i = 0; i < kNumChains; ++i) {
    std::vector<int> cols = {c.q + kArms + i, c.v + kArms + i};
    for (int group : {current_, z_current_, z_position_})
      if (group >= 0) cols.push_back(c.x + group + i);
    for (int group : {current_, z_current_, z_position_}) {
      if (group < 0) continue;
      for (int col : cols) s(row + group + i, col) = true;
    }
  }
  if (temperature_ >= 0) mark_thermal_structure(s, row, c);
}

bool DriveSystem::electrical_state(const ActuatorState& s, double t, const Vec6& q, const Vec6& v, const double* x,
                                   Vec3& current, Vec3& voltage) const {
  const DriveReference ref = loop_reference(s, t);
  for (int i = 0; i < kNumChains; ++i) {
    const MotorConfig& m = arms_[i].motor;
    const LoopValues l = loop_values(s, i, t, q[kArms + i], v[kArms + i], x, ref);
    if (current_ >= 0) {
      current[i] = x[current_ + i];
      voltage[i] = l.voltage.value;
    } else {  // the voltage an ideal current source applies: R i + L di/dt + Ke N phi'
      current[i] = l.current_reference.value;
      const double di_dt = s.current_mode[i] == 0 ? command_rate(i, t) : 0.0;
      voltage[i] = m.resistance * current[i] + m.inductance * di_dt + back_emf_factor(i) * v[kArms + i];
    }
  }
  return true;
}

}  // namespace deltasim
