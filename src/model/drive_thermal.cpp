// Each motor's winding as a two-node thermal network (drive.thermal, docs/sizing.md): the winding
// (capacity C_w) heated by its copper loss i^2 R(T_w) and cooled through R_wh into the housing
// (C_h), which the ambient cools through R_ha:
//   T_w' = (i^2 R(T_w) - (T_w - T_h) / R_wh) / C_w
//   T_h' = ((T_w - T_h) / R_wh - (T_h - T_amb) / R_ha) / C_h
// written as x' - f(x) rows like the other drive states, with their analytic Jacobian. The
// resistance R(T_w) also enters the motor's electrical equation (drive_motor.cpp).
#include "deltasim/model/drive_system.hpp"

#include "deltasim/model/drive.hpp"

namespace deltasim {

double DriveSystem::resistance(int i, const double* x) const {
  const MotorConfig& m = arms_[i].motor;
  return temperature_ >= 0 ? winding_resistance(m, x[temperature_ + i]) : m.resistance;
}

bool DriveSystem::winding_temperatures(const double* x, Vec3& winding) const {
  if (temperature_ < 0) return false;
  for (int i = 0; i < kNumChains; ++i) winding[i] = x[temperature_ + i];
  return true;
}

void DriveSystem::thermal_residual(const double* x, const double* xp, double* r) const {
  for (int i = 0; i < kNumChains; ++i) {
    const MotorConfig& m = arms_[i].motor;
    const int w = temperature_ + i, h = temperature_ + 3 + i;
    const double current = x[current_ + i];
    const double to_housing = (x[w] - x[h]) / m.winding_thermal_resistance;
    const double to_ambient = (x[h] - config_.ambient_temperature) / m.housing_thermal_resistance;
    r[w] = xp[w] - (current * current * resistance(i, x) - to_housing) / winding_capacity_[i];
    r[h] = xp[h] - (to_housing - to_ambient) / housing_capacity_[i];
  }
}

void DriveSystem::add_thermal_jacobian(const double* x, double cj, Eigen::MatrixXd& J, int row,
                                       ActuatorColumns c) const {
  for (int i = 0; i < kNumChains; ++i) {
    const MotorConfig& m = arms_[i].motor;
    const int w = temperature_ + i, h = temperature_ + 3 + i, k = current_ + i;
    const double current = x[k], cw = winding_capacity_[i], ch = housing_capacity_[i];
    const double g_wh = 1.0 / m.winding_thermal_resistance, g_ha = 1.0 / m.housing_thermal_resistance;
    const double dr_dt = m.resistance * kCopperTemperatureCoefficient;
    J(row + w, c.x + k) += -2.0 * current * resistance(i, x) / cw;
    J(row + w, c.x + w) += cj - (current * current * dr_dt - g_wh) / cw;
    J(row + w, c.x + h) += -g_wh / cw;
    J(row + h, c.x + w) += -g_wh / ch;
    J(row + h, c.x + h) += cj + (g_wh + g_ha) / ch;
  }
}

void DriveSystem::mark_thermal_structure(Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>& s, int row,
                                         ActuatorColumns c) const {
  for (int i = 0; i < kNumChains; ++i) {
    const int w = temperature_ + i, h = temperature_ + 3 + i, k = current_ + i;
    s(row + k, c.x + w) = true;  // R(T_w) in the electrical row
    for (int col : {k, w, h}) s(row + w, c.x + col) = true;
    for (int col : {w, h}) s(row + h, c.x + col) = true;
  }
}

}  // namespace deltasim
