// What the position loop follows: the reference angle and rate of each motor along the planned
// trajectory (its inverse kinematics), or the initial pose held without one, and the
// feed-forward torque (the trajectory's inverse dynamics and the gearbox friction at the planned
// rate) with the current that gives it. Apart from the loop laws because it depends on time
// and the model only, never on the drives' states: it is computed once per time and cached in
// the run's state. Also here: the bumpless start's integrator, which balances this
// feed-forward, and the times where the reference (or the command signal) has a kink.
#include "deltasim/model/drive_system.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "deltasim/model/drive.hpp"
#include "deltasim/model/inverse_dynamics.hpp"
#include "deltasim/model/trajectory.hpp"

namespace deltasim {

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
  if (config_.mode != DriveMode::position &&
      (config_.command.kind == SignalKind::step || config_.command.kind == SignalKind::ramp))
    b.push_back(config_.command.time);
  std::sort(b.begin(), b.end());
  return b;
}

}  // namespace deltasim
