// The control laws of the position mode, and the limits of every mode: the PID position loop
// (with velocity and current feed-forward) giving a current reference, the PI current loop
// (with back-EMF feed-forward) giving a voltage, each limited according to the switching mode
// the run's state holds, with the partials the Jacobian needs; and the digital position loop,
// which evaluates the same PID at the samples and holds its output (conditional integration as
// its anti-windup). Apart from the motor's equations because these are the controller's choices,
// which a different drive would replace while the motor stays.
#include "deltasim/model/drive_system.hpp"

#include <algorithm>

namespace deltasim {

template <bool kPartials>
DriveSystem::LoopQuantities<kPartials> DriveSystem::loop_t(const ActuatorState& s, int i, double t, double angle,
                                                           double rate, const double* x,
                                                           const DriveReference& ref) const {
  using Q = Quantity<kPartials>;
  const PositionLoopConfig& p = config_.position_loop;
  const CurrentLoopConfig& c = config_.current_loop;
  LoopQuantities<kPartials> l;
  if (config_.mode == DriveMode::position) {
    if (z_position_ >= 0) {
      l.position_error.value = ref.angle[i] - angle;
      const double z = x[z_position_ + i];
      const double feedback =
          p.kp * l.position_error.value + p.ki * z + p.kd * (p.velocity_feedforward * ref.rate[i] - rate);
      l.current_command.value = feedback / k_torque_[i] + ref.feedforward_current[i];
      if constexpr (kPartials) {
        l.position_error.d[kAngle] = -1.0;
        l.current_command.d[kAngle] = -p.kp / k_torque_[i];
        l.current_command.d[kRate] = -p.kd / k_torque_[i];
        l.current_command.d[kZPosition] = p.ki / k_torque_[i];
      }
      l.current_reference = l.current_command;
      if (s.current_mode[i] != 0) l.current_reference = Q{s.current_mode[i] * c.current_limit, {}};
    } else {
      l.current_command.value = l.current_reference.value = s.held_reference[i];  // sampled: held
    }
    // PI current loop.
    const double kp = kp_current_[i], ki = ki_current_[i];
    const double error = l.current_reference.value - x[current_ + i];
    l.voltage_command.value = kp * error + ki * x[z_current_ + i];
    if constexpr (kPartials) {
      for (int k = 0; k < 5; ++k) l.voltage_command.d[k] = kp * l.current_reference.d[k];
      l.voltage_command.d[kCurrent] -= kp;
      l.voltage_command.d[kZCurrent] += ki;
    }
    if (c.back_emf_feedforward) {
      const double back_emf = back_emf_factor(i);
      l.voltage_command.value += back_emf * rate;
      if constexpr (kPartials) l.voltage_command.d[kRate] += back_emf;
    }
  } else if (config_.mode == DriveMode::voltage) {
    l.voltage_command.value = command(i, t);
  } else {
    l.current_command.value = command(i, t);
    l.current_reference = Q{limited(s.current_mode[i], l.current_command.value, c.current_limit), {}};
    return l;
  }
  l.voltage = l.voltage_command;
  if (s.voltage_mode[i] != 0) l.voltage = Q{s.voltage_mode[i] * c.voltage_limit, {}};
  return l;
}

template DriveSystem::Loop DriveSystem::loop_t<true>(const ActuatorState&, int, double, double, double, const double*,
                                                     const DriveReference&) const;
template DriveSystem::LoopValues DriveSystem::loop_t<false>(const ActuatorState&, int, double, double, double,
                                                            const double*, const DriveReference&) const;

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

}  // namespace deltasim
