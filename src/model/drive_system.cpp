// Construction of the drives: what is fixed for every run of a case. The layout of the states x
// (which groups the mode has), the gains resolved per arm (torque per ampere, the current loop's
// gains that follow each motor, the anti-windup gains) and the reference's fallback (hold the
// initial pose) are worked out once here, so the evaluations in the other drive_*.cpp files only
// read them. Also here: the names and tolerances of the states, which follow from that layout.
#include "deltasim/model/drive_system.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "deltasim/model/drive.hpp"
#include "deltasim/model/statics.hpp"
#include "deltasim/model/trajectory.hpp"

namespace deltasim {

DriveSystem::~DriveSystem() = default;

DriveSystem::DriveSystem(const Model& model, const DriveConfig& config, const TrajectoryConfig& trajectory,
                         const Vec6& initial_q)
    : model_(&model), config_(config) {
  if (config.mode == DriveMode::none) throw std::invalid_argument("drive: mode none has no drives");
  for (int i = 0; i < kNumChains; ++i) {
    arms_[i] = config.arm(i);
    k_torque_[i] = torque_per_ampere(arms_[i]);
    kp_current_[i] = config.current_loop.proportional_gain(arms_[i].motor);
    ki_current_[i] = config.current_loop.integral_gain(arms_[i].motor);
  }
  const PositionLoopConfig& p = config.position_loop;
  int n = 0;
  if (drive_has_states(config.mode)) current_ = n, n += 3;
  if (config.mode == DriveMode::position) {
    z_current_ = n, n += 3;
    sample_period_ = p.sample_rate > 0 ? 1.0 / p.sample_rate : 0.0;
    if (sample_period_ == 0) z_position_ = n, n += 3;
    // Back-calculation tracking time T_t = sqrt(Ti Td) (Astrom and Hagglund), or Ti without D.
    if (p.ki > 0) {
      const double tracking_time = p.kd > 0 ? std::sqrt(p.kd / p.ki) : (p.kp > 0 ? p.kp / p.ki : 1.0 / p.ki);
      aw_position_ = 1.0 / (p.ki * tracking_time);
    }
    for (int i = 0; i < kNumChains; ++i)
      if (ki_current_[i] > 0 && kp_current_[i] > 0) aw_current_[i] = 1.0 / kp_current_[i];  // T_t = Ti = kp / ki
  }
  if (config.thermal && current_ >= 0) {
    temperature_ = n, n += 6;
    for (int i = 0; i < kNumChains; ++i) {
      const MotorConfig& m = arms_[i].motor;
      winding_capacity_[i] = m.winding_time_constant / m.winding_thermal_resistance;
      housing_capacity_[i] = m.housing_time_constant / m.housing_thermal_resistance;
    }
  }
  state_count_ = n;
  if (trajectory.kind != TrajectoryKind::none)
    trajectory_ = std::make_unique<const Trajectory>(model, trajectory, initial_q.head<3>());
  hold_angle_ = initial_q.segment<3>(kArms);
  hold_torque_ = static_equilibrium(model, initial_q).torque;
}

std::string DriveSystem::state_name(int k) const {
  if (temperature_ >= 0 && k >= temperature_)
    return fmt::format("drive.{}_temperature{}", k - temperature_ < 3 ? "winding" : "housing",
                       (k - temperature_) % 3 + 1);
  if (z_position_ >= 0 && k >= z_position_) return fmt::format("drive.z_position{}", k - z_position_ + 1);
  if (z_current_ >= 0 && k >= z_current_) return fmt::format("drive.z_current{}", k - z_current_ + 1);
  return fmt::format("drive.current{}", k - current_ + 1);
}

double DriveSystem::state_tolerance(int k, double angle_tolerance) const {
  // Errors that matter as much as an angle error of angle_tolerance: the torque the position
  // loop makes of that error (kp atol), the current that gives this torque, and the integrator
  // values that give the same loop outputs as their proportional paths.
  // [K]: 1e-3 K at an angle tolerance of 1e-6 rad, far below what changes a margin.
  if (temperature_ >= 0 && k >= temperature_) return 1e3 * angle_tolerance;
  const CurrentLoopConfig& c = config_.current_loop;
  const PositionLoopConfig& p = config_.position_loop;
  const bool position = config_.mode == DriveMode::position && p.kp > 0;
  if (z_position_ >= 0 && k >= z_position_)
    return p.ki > 0 && p.kp > 0 ? angle_tolerance * p.kp / p.ki : angle_tolerance;
  const bool integrator = z_current_ >= 0 && k >= z_current_;
  const int i = k - (integrator ? z_current_ : current_);  // the arm
  const double torque = position ? p.kp * angle_tolerance : k_torque_[i] * c.current_limit * angle_tolerance;
  const double current = torque / k_torque_[i];
  if (integrator) {
    const double kp = kp_current_[i], ki = ki_current_[i];
    return ki > 0 && kp > 0 ? current * kp / ki : current * 1e-3;
  }
  return current;
}

}  // namespace deltasim
