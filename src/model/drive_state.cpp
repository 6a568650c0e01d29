// The drives' state over a run. The run owns an ActuatorState (the limits' switching modes, the
// sampled loop's held values); here is where it starts (limits a command exceeds at t = 0 start
// engaged), the root functions that locate a limit being crossed, and the switch IDA's roots
// trigger (engage on an outward crossing, release on the way back), which are one protocol and so
// one file: the order of the roots is theirs alone. Also the states x at t0: consistent with the
// drive equations and in equilibrium (bumpless), so a run starts without a transient.
#include "deltasim/model/drive_system.hpp"

#include <algorithm>

#include "deltasim/model/drive.hpp"

namespace deltasim {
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
  const DriveReference ref = loop_reference(s, t);
  int k = 0;
  for (int i = 0; i < kNumChains; ++i) {
    const LoopValues l = loop_values(s, i, t, q[kArms + i], v[kArms + i], x, ref);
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
  if (temperature_ >= 0)  // the windings and housings start at the ambient (rates from the equations below)
    for (int k = 0; k < 6; ++k) x[temperature_ + k] = config_.ambient_temperature, xp[temperature_ + k] = 0.0;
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
    const double current =
        std::clamp(z_position_ >= 0 ? command : s.held_reference[i], -c.current_limit, c.current_limit);
    x[current_ + i] = current;
    const double back_emf = back_emf_factor(i) * rate;
    const double voltage = std::clamp(resistance(i, x) * current + back_emf, -c.voltage_limit, c.voltage_limit);
    const double ki = ki_current_[i];
    x[z_current_ + i] = ki > 0 ? (voltage - (c.back_emf_feedforward ? back_emf : 0.0)) / ki : 0.0;
  }
  // The derivatives follow from the state equations with x' = 0 substituted.
  Eigen::VectorXd r(state_count_), zero = Eigen::VectorXd::Zero(state_count_);
  state_residual(s, t0, q, v, x, zero.data(), r.data());
  for (int k = 0; k < state_count_; ++k) xp[k] = -r[k];
}

}  // namespace deltasim
