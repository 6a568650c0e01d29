#include "deltasim/model/drive_system.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include "deltasim/model/drive.hpp"
#include "deltasim/model/inverse_dynamics.hpp"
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
  if (config.mode == DriveMode::voltage || config.mode == DriveMode::position) current_ = n, n += 3;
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
  state_count_ = n;
  if (trajectory.kind != TrajectoryKind::none)
    trajectory_ = std::make_unique<const Trajectory>(model, trajectory, initial_q.head<3>());
  hold_angle_ = initial_q.segment<3>(kArms);
  hold_torque_ = static_equilibrium(model, initial_q).torque;
}

std::string DriveSystem::state_name(int k) const {
  if (z_position_ >= 0 && k >= z_position_) return fmt::format("drive.z_position{}", k - z_position_ + 1);
  if (z_current_ >= 0 && k >= z_current_) return fmt::format("drive.z_current{}", k - z_current_ + 1);
  return fmt::format("drive.current{}", k - current_ + 1);
}

double DriveSystem::state_tolerance(int k, double angle_tolerance) const {
  // Errors that matter as much as an angle error of angle_tolerance: the torque the position
  // loop makes of that error (kp atol), the current that gives this torque, and the integrator
  // values that give the same loop outputs as their proportional paths.
  const CurrentLoopConfig& c = config_.current_loop;
  const PositionLoopConfig& p = config_.position_loop;
  const bool position = config_.mode == DriveMode::position && p.kp > 0;
  if (z_position_ >= 0 && k >= z_position_) return p.ki > 0 && p.kp > 0 ? angle_tolerance * p.kp / p.ki : angle_tolerance;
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

double DriveSystem::command(int i, double t) const {
  const SignalConfig& s = config_.command;
  const auto k = static_cast<std::size_t>(i);
  switch (s.kind) {
    case SignalKind::constant: return s.value[k];
    case SignalKind::step: return t >= s.time ? s.value[k] : 0.0;
    case SignalKind::ramp: return s.value[k] + (t > s.time ? s.slope[k] * (t - s.time) : 0.0);
    case SignalKind::sinusoid:
      return s.value[k] + s.amplitude[k] * std::sin(2.0 * std::numbers::pi * s.frequency * t + s.phase);
  }
  return 0.0;
}

double DriveSystem::command_rate(int i, double t) const {
  const SignalConfig& s = config_.command;
  const auto k = static_cast<std::size_t>(i);
  const double w = 2.0 * std::numbers::pi * s.frequency;
  switch (s.kind) {
    case SignalKind::ramp: return t > s.time ? s.slope[k] : 0.0;
    case SignalKind::sinusoid: return s.amplitude[k] * w * std::cos(w * t + s.phase);
    default: return 0.0;
  }
}

DriveReference DriveSystem::reference_at(const ActuatorState& s, double t) const {
  // IDA evaluates the residual, the Jacobian and the root functions several times at one t.
  if (t == s.reference.time) return s.reference.value;
  DriveReference r{hold_angle_, Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  const PositionLoopConfig& p = config_.position_loop;
  Vec3 dynamics = hold_torque_;
  if (trajectory_) {
    const auto id = inverse_dynamics(*model_, trajectory_->at(t));
    if (!id) throw std::runtime_error(fmt::format("drive: the trajectory left the workspace at t = {:.9g} s", t));
    r.angle = id->q.segment<3>(kArms);
    r.rate = id->v.segment<3>(kArms);
    dynamics = id->tau;
  }
  for (int i = 0; i < kNumChains; ++i) {
    r.feedforward[i] = (p.dynamics_feedforward ? dynamics[i] : 0.0) +
                       (p.friction_feedforward ? friction_torque(arms_[i], r.rate[i]).value : 0.0);
    // The gear's efficiency depends on the power direction: the current that gives this torque
    // at the planned rate, not the torque over the motoring eta N Kt.
    r.feedforward_current[i] = current_for_gear_torque(arms_[i], r.feedforward[i], r.rate[i]);
  }
  s.reference.time = t;
  s.reference.value = r;
  return r;
}

double DriveSystem::reference(const ActuatorState& s, int i, double t) const {
  if (config_.mode != DriveMode::position) return std::numeric_limits<double>::quiet_NaN();
  return reference_at(s, t).angle[i];
}

double DriveSystem::bumpless_integrator(int i, double rate, double pd, const DriveReference& ref) const {
  const ArmDriveConfig& a = arms_[i];
  const double needed = current_for_gear_torque(a, hold_torque_[i] + friction_torque(a, rate).value, rate);
  return (k_torque_[i] * (needed - ref.feedforward_current[i]) - pd) / config_.position_loop.ki;
}

std::vector<double> DriveSystem::breakpoints() const {
  std::vector<double> b = trajectory_ ? trajectory_->breakpoints() : std::vector<double>{};
  if (config_.mode != DriveMode::position && (config_.command.kind == SignalKind::step || config_.command.kind == SignalKind::ramp))
    b.push_back(config_.command.time);
  std::sort(b.begin(), b.end());
  return b;
}

DriveSystem::Loop DriveSystem::loop(const ActuatorState& s, int i, double t, double angle, double rate,
                                    const double* x, const DriveReference& ref) const {
  const PositionLoopConfig& p = config_.position_loop;
  const CurrentLoopConfig& c = config_.current_loop;
  Loop l;
  if (config_.mode == DriveMode::position) {
    l.position_error.value = ref.angle[i] - angle;
    l.position_error.d[kAngle] = -1.0;
    if (z_position_ >= 0) {
      const double z = x[z_position_ + i];
      const double feedback = p.kp * l.position_error.value + p.ki * z + p.kd * (p.velocity_feedforward * ref.rate[i] - rate);
      l.current_command.value = feedback / k_torque_[i] + ref.feedforward_current[i];
      l.current_command.d[kAngle] = -p.kp / k_torque_[i];
      l.current_command.d[kRate] = -p.kd / k_torque_[i];
      l.current_command.d[kZPosition] = p.ki / k_torque_[i];
      l.current_reference = l.current_command;
      if (s.current_mode[i] != 0) l.current_reference = {s.current_mode[i] * c.current_limit, {}};
    } else {
      l.current_command.value = l.current_reference.value = s.held_reference[i];  // sampled: held
    }
    // PI current loop.
    const double kp = kp_current_[i], ki = ki_current_[i];
    const double error = l.current_reference.value - x[current_ + i];
    l.voltage_command.value = kp * error + ki * x[z_current_ + i];
    for (int k = 0; k < 5; ++k) l.voltage_command.d[k] = kp * l.current_reference.d[k];
    l.voltage_command.d[kCurrent] -= kp;
    l.voltage_command.d[kZCurrent] += ki;
    if (c.back_emf_feedforward) {
      const double back_emf = back_emf_factor(i);
      l.voltage_command.value += back_emf * rate;
      l.voltage_command.d[kRate] += back_emf;
    }
  } else if (config_.mode == DriveMode::voltage) {
    l.voltage_command.value = command(i, t);
  } else {
    l.current_command.value = command(i, t);
    l.current_reference = {limited(s.current_mode[i], l.current_command.value, c.current_limit), {}};
    return l;
  }
  l.voltage = l.voltage_command;
  if (s.voltage_mode[i] != 0) l.voltage = {s.voltage_mode[i] * c.voltage_limit, {}};
  return l;
}

void DriveSystem::sample(ActuatorState& s, double t, const Vec6& q, const Vec6& v, const double* /*x*/) const {
  if (config_.mode != DriveMode::position || z_position_ >= 0) return;
  // Digital PID: the integrator sums the sampled error (conditional integration: not while the
  // reference is limited and the error pushes further into the limit).
  const PositionLoopConfig& p = config_.position_loop;
  const double limit = config_.current_loop.current_limit;
  const DriveReference ref = reference_at(s, t);
  const bool first = t <= 0.0 && s.held_integrator == std::array<double, 3>{};
  for (int i = 0; i < kNumChains; ++i) {
    const double angle = q[kArms + i], rate = v[kArms + i];
    const double error = ref.angle[i] - angle;
    const double pd = p.kp * error + p.kd * (p.velocity_feedforward * ref.rate[i] - rate);
    if (first && p.ki > 0) s.held_integrator[i] = bumpless_integrator(i, rate, pd, ref);  // as in the continuous loop
    const double command = (pd + p.ki * s.held_integrator[i]) / k_torque_[i] + ref.feedforward_current[i];
    s.held_reference[i] = std::clamp(command, -limit, limit);
    const bool pushing = (command > limit && error > 0) || (command < -limit && error < 0);
    if (!pushing) s.held_integrator[i] += error * sample_period_;
  }
}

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
  const DriveReference ref = config_.mode == DriveMode::position ? reference_at(s, t) : DriveReference{};
  for (int i = 0; i < kNumChains; ++i) {
    const MotorConfig& m = arms_[i].motor;
    const double back_emf = back_emf_factor(i);
    const double angle = q[kArms + i], rate = v[kArms + i];
    const Loop l = loop(s, i, t, angle, rate, x, ref);
    if (current_ >= 0) {
      const double current = x[current_ + i];
      r[current_ + i] = xp[current_ + i] - (l.voltage.value - m.resistance * current - back_emf * rate) / m.inductance;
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
}

void DriveSystem::add_state_jacobian(const ActuatorState& s, double t, const Vec6& q, const Vec6& v, const double* x,
                                     double cj, Eigen::MatrixXd& J, int row, ActuatorColumns c) const {
  const DriveReference ref = config_.mode == DriveMode::position ? reference_at(s, t) : DriveReference{};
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
      d[kCurrent] += m.resistance / m.inductance + cj;
      d[kRate] += back_emf / m.inductance;
      add(row + current_ + i, d);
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
        d[k] = -l.position_error.d[k] - aw_position_ * k_torque_[i] * (l.current_reference.d[k] - l.current_command.d[k]);
      d[kZPosition] += cj;
      add(row + z_position_ + i, d);
    }
  }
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
}

bool DriveSystem::electrical_state(const ActuatorState& s, double t, const Vec6& q, const Vec6& v, const double* x,
                                   Vec3& current, Vec3& voltage) const {
  const DriveReference ref = config_.mode == DriveMode::position ? reference_at(s, t) : DriveReference{};
  for (int i = 0; i < kNumChains; ++i) {
    const MotorConfig& m = arms_[i].motor;
    const Loop l = loop(s, i, t, q[kArms + i], v[kArms + i], x, ref);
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

namespace {

/// Roots per motor, in this order: current command - Imax, + Imax, voltage command - Umax, + Umax
/// (each limit present only where the mode has it).
constexpr int kUpper = 0, kLower = 1;

}  // namespace

ActuatorState DriveSystem::initial_state() const {
  const CurrentLoopConfig& c = config_.current_loop;
  ActuatorState s;
  // Limits already exceeded at the start.
  for (int i = 0; i < kNumChains; ++i) {
    if (config_.mode == DriveMode::voltage) {
      const double u = command(i, 0.0);
      s.voltage_mode[i] = u > c.voltage_limit ? 1 : (u < -c.voltage_limit ? -1 : 0);
    } else if (config_.mode == DriveMode::current) {
      const double ic = command(i, 0.0);
      s.current_mode[i] = ic > c.current_limit ? 1 : (ic < -c.current_limit ? -1 : 0);
    }
  }
  return s;
}

int DriveSystem::root_count() const {
  return kNumChains * 2 * ((current_limit_has_roots() ? 1 : 0) + (voltage_limit_has_roots() ? 1 : 0));
}

void DriveSystem::roots(const ActuatorState& s, double t, const Vec6& q, const Vec6& v, const double* x,
                        double* g) const {
  const CurrentLoopConfig& c = config_.current_loop;
  const DriveReference ref = config_.mode == DriveMode::position ? reference_at(s, t) : DriveReference{};
  int k = 0;
  for (int i = 0; i < kNumChains; ++i) {
    const Loop l = loop(s, i, t, q[kArms + i], v[kArms + i], x, ref);
    if (current_limit_has_roots()) {
      g[k++] = l.current_command.value - c.current_limit;
      g[k++] = l.current_command.value + c.current_limit;
    }
    if (voltage_limit_has_roots()) {
      g[k++] = l.voltage_command.value - c.voltage_limit;
      g[k++] = l.voltage_command.value + c.voltage_limit;
    }
  }
}

bool DriveSystem::switch_modes(ActuatorState& s, double t, const Vec6& /*q*/, const Vec6& /*v*/, const double* /*x*/,
                               const int* crossed, std::vector<ActuatorEvent>& events) const {
  bool changed = false;
  // A limit engages when its command crosses it outwards and releases when it comes back.
  auto update = [&](int i, const int* dir, int& mode, ActuatorEvent::Limit limit) {
    int next = mode;
    if (dir[kUpper] > 0) next = 1;
    if (dir[kUpper] < 0 && mode == 1) next = 0;
    if (dir[kLower] < 0) next = -1;
    if (dir[kLower] > 0 && mode == -1) next = 0;
    if (next == mode) return;
    events.push_back({t, i, limit, next != 0 ? next : mode, next != 0});
    mode = next;
    changed = true;
  };
  int k = 0;
  for (int i = 0; i < kNumChains; ++i) {
    if (current_limit_has_roots()) {
      update(i, crossed + k, s.current_mode[i], ActuatorEvent::current);
      k += 2;
    }
    if (voltage_limit_has_roots()) {
      update(i, crossed + k, s.voltage_mode[i], ActuatorEvent::voltage);
      k += 2;
    }
  }
  return changed;
}

void DriveSystem::initial_states(const ActuatorState& s, double t0, const Vec6& q, const Vec6& v, double* x,
                                 double* xp) const {
  const CurrentLoopConfig& c = config_.current_loop;
  const PositionLoopConfig& p = config_.position_loop;
  if (config_.mode == DriveMode::voltage) {
    for (int i = 0; i < kNumChains; ++i) {
      x[current_ + i] = 0.0;  // a motor switched on at t0
      const double u = limited(s.voltage_mode[i], command(i, t0), c.voltage_limit);
      xp[current_ + i] = current_rate(arms_[i], u, 0.0, v[kArms + i]);
    }
    return;
  }
  if (config_.mode != DriveMode::position) return;
  // Start in equilibrium: the position integrator supplies whatever the feed-forward does not of
  // the torque that holds the start (bumpless), the current equals its reference, and the
  // current integrator supplies the voltage that keeps it steady.
  const DriveReference ref = reference_at(s, t0);
  for (int i = 0; i < kNumChains; ++i) {
    const double angle = q[kArms + i], rate = v[kArms + i];
    const double pd = p.kp * (ref.angle[i] - angle) + p.kd * (p.velocity_feedforward * ref.rate[i] - rate);
    const double integral = p.ki > 0 ? bumpless_integrator(i, rate, pd, ref) : 0.0;
    if (z_position_ >= 0) x[z_position_ + i] = integral;
    const double command = (pd + (p.ki > 0 ? p.ki * integral : 0.0)) / k_torque_[i] + ref.feedforward_current[i];
    const double current = std::clamp(z_position_ >= 0 ? command : s.held_reference[i], -c.current_limit, c.current_limit);
    x[current_ + i] = current;
    const double back_emf = back_emf_factor(i) * rate;
    const double voltage = std::clamp(arms_[i].motor.resistance * current + back_emf, -c.voltage_limit, c.voltage_limit);
    const double ki = ki_current_[i];
    x[z_current_ + i] = ki > 0 ? (voltage - (c.back_emf_feedforward ? back_emf : 0.0)) / ki : 0.0;
  }
  // The derivatives follow from the state equations with x' = 0 substituted.
  Eigen::VectorXd r(state_count_), zero = Eigen::VectorXd::Zero(state_count_);
  state_residual(s, t0, q, v, x, zero.data(), r.data());
  for (int k = 0; k < state_count_; ++k) xp[k] = -r[k];
}

}  // namespace deltasim
