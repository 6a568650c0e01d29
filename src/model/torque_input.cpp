#include "deltasim/model/torque_input.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "deltasim/model/inverse_dynamics.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/statics.hpp"
#include "deltasim/model/trajectory.hpp"

namespace deltasim {
namespace {

double interpolate_table(const std::vector<double>& time, const std::vector<double>& value, double t) {
  if (t <= time.front()) return value.front();
  if (t >= time.back()) return value.back();
  const auto hi = std::upper_bound(time.begin(), time.end(), t);
  const auto k = static_cast<std::size_t>(hi - time.begin());
  const double s = (t - time[k - 1]) / (time[k] - time[k - 1]);
  return value[k - 1] + s * (value[k] - value[k - 1]);
}

}  // namespace

TorqueInput::~TorqueInput() = default;

TorqueInput::TorqueInput(const Model& model, const InputConfig& config, const TrajectoryConfig& trajectory,
                         const Vec6& initial_q)
    : TorqueInput(model, config, initial_q) {
  if (trajectory.kind != TrajectoryKind::none)
    trajectory_ = std::make_unique<const Trajectory>(model, trajectory, initial_q.head<3>());
  for (int i = 0; i < kNumChains; ++i) initial_hold_[i] = continuous(nullptr, i, 0.0, initial_q, Vec6::Zero()).value;
  for (const Motor& m : motors_)
    if (m.config.kind == InputKind::tracking && !trajectory_)
      throw std::invalid_argument("input: kind tracking needs a planned trajectory");
}

TorqueInput::TorqueInput(const Model& model, const InputConfig& config, const Vec6& initial_q)
    : sample_period_(config.sample_rate > 0 ? 1.0 / config.sample_rate : 0.0), model_(&model) {
  const StaticEquilibrium initial_hold = static_equilibrium(model, initial_q);
  Vec3 reference_offsets = initial_q.segment<3>(kArms);
  bool own_reference = false;
  for (int i = 0; i < kNumChains; ++i) {
    const MotorInputConfig& c = config.motors[i];
    if (c.kind == InputKind::pd && c.offset_given) {
      reference_offsets[i] = c.offset;
      own_reference = true;
    }
  }
  Vec3 reference_hold = initial_hold.torque;
  if (own_reference) {
    const auto q_ref = pose_from_angles(model, reference_offsets);
    if (!q_ref) throw std::invalid_argument("input: the PD reference offset pose cannot be assembled");
    reference_hold = static_equilibrium(model, *q_ref).torque;
  }
  for (int i = 0; i < kNumChains; ++i) {
    Motor& m = motors_[i];
    m.config = config.motors[i];
    m.offset = reference_offsets[i];
    m.hold = m.config.kind == InputKind::pd ? reference_hold[i] : initial_hold.torque[i];
    if (m.config.kind == InputKind::table && m.config.table_time.size() < 2)
      throw std::invalid_argument("input: a torque table needs at least two rows");
  }
}

ActuatorState TorqueInput::initial_state() const {
  ActuatorState s;
  s.held_torque = initial_hold_;
  return s;
}

void TorqueInput::sample(ActuatorState& s, double t, const Vec6& q, const Vec6& v, const double* /*x*/) const {
  for (int i = 0; i < kNumChains; ++i) s.held_torque[i] = continuous(&s, i, t, q, v).value;
}

MotorTorque TorqueInput::motor(const ActuatorState& s, int i, double t, const Vec6& q, const Vec6& v,
                               const double* /*x*/) const {
  const InputKind kind = motors_[i].config.kind;
  if (sample_period_ > 0 && (kind == InputKind::pd || kind == InputKind::tracking)) return {s.held_torque[i], 0.0, 0.0};
  return continuous(&s, i, t, q, v);
}

TorqueInput::Phase TorqueInput::phase_at(const ActuatorState* s, int i, double t) const {
  if (s && s->phase.time[i] == t) return {s->phase.sin[i], s->phase.cos[i]};
  const MotorInputConfig& c = motors_[i].config;
  const double omega = 2.0 * std::numbers::pi * c.frequency;
  const Phase p{std::sin(omega * t + c.phase), std::cos(omega * t + c.phase)};
  if (s) {
    s->phase.time[i] = t;
    s->phase.sin[i] = p.sin;
    s->phase.cos[i] = p.cos;
  }
  return p;
}

MotorTorque TorqueInput::continuous(const ActuatorState* s, int i, double t, const Vec6& q, const Vec6& v) const {
  const Motor& m = motors_[i];
  const MotorInputConfig& c = m.config;
  const double omega = 2.0 * std::numbers::pi * c.frequency;
  MotorTorque out;
  switch (c.kind) {
    case InputKind::constant:
      out.value = c.torque;
      break;
    case InputKind::hold:
      out.value = m.hold;
      break;
    case InputKind::sinusoid:
      out.value = c.offset + c.amplitude * phase_at(s, i, t).sin;
      break;
    case InputKind::table:
      out.value = interpolate_table(c.table_time, c.table_torque, t);
      break;
    case InputKind::pd: {
      const Phase phase = phase_at(s, i, t);
      const double ref = m.offset + c.amplitude * phase.sin;
      const double ref_rate = c.amplitude * omega * phase.cos;
      const double ff = c.feedforward ? m.hold : 0.0;
      out.value = ff + c.kp * (ref - q[kArms + i]) + c.kd * (ref_rate - v[kArms + i]);
      out.d_angle = -c.kp;
      out.d_rate = -c.kd;
      break;
    }
    case InputKind::tracking: {
      if (!trajectory_) throw std::logic_error("tracking input without a trajectory");
      const PathPoint target = trajectory_->at(t);
      const auto id = inverse_dynamics(*model_, target);
      if (!id) throw std::runtime_error("tracking: the trajectory left the workspace");
      const double ff = c.feedforward ? id->tau[i] : 0.0;
      out.value = ff + c.kp * (id->q[kArms + i] - q[kArms + i]) + c.kd * (id->v[kArms + i] - v[kArms + i]);
      out.d_angle = -c.kp;
      out.d_rate = -c.kd;
      break;
    }
  }
  return out;
}

std::vector<double> TorqueInput::breakpoints() const {
  return trajectory_ ? trajectory_->breakpoints() : std::vector<double>{};
}

double TorqueInput::reference(const ActuatorState& s, int i, double t) const {
  const Motor& m = motors_[i];
  if (m.config.kind == InputKind::tracking && trajectory_) {
    const auto phi = inverse_kinematics(*model_, trajectory_->at(t).p);
    return phi ? (*phi)[i] : std::numeric_limits<double>::quiet_NaN();
  }
  if (m.config.kind != InputKind::pd) return std::numeric_limits<double>::quiet_NaN();
  return m.offset + m.config.amplitude * phase_at(&s, i, t).sin;
}

}  // namespace deltasim
