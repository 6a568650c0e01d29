#include "deltasim/analysis/inverse_run.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "deltasim/formulation/initial_state.hpp"
#include "deltasim/model/drive.hpp"
#include "deltasim/model/dynamics.hpp"
#include "deltasim/model/inverse_dynamics.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/trajectory.hpp"
#include "deltasim/simulation/run_record.hpp"

namespace deltasim {

InverseSummary run_inverse(const CaseConfig& config, SampleSink* sink) {
  const auto wall_start = std::chrono::steady_clock::now();
  if (config.trajectory.kind == TrajectoryKind::none)
    throw std::invalid_argument("inverse dynamics needs a planned trajectory: the case has no [trajectory] section");
  // The payload's schedule as the forward run has it: a sample at a pick or a place still sees
  // the model before it.
  const PayloadSchedule payload = payload_schedule(config.trajectory);
  const Model loaded = build_model(config, true), empty = build_model(config, false);
  auto model_at = [&](double t) -> const Model& { return payload.carried_at(t) ? loaded : empty; };
  const MechanicalPose pose = resolve_initial_pose(loaded, config.initial);
  const Trajectory path(loaded, config.trajectory, pose.q.head<3>());

  // Each arm's motor current i = (tau + friction) / (eta N Kt) and voltage u = R i + L di/dt +
  // Ke N phi' from its own motor and gearbox (without [drive], the default drive's data), with
  // di/dt by a central difference along the trajectory.
  const DriveConfig& drive = config.drive;
  auto currents = [&](const Model& model, double t) {
    const auto id = inverse_dynamics(model, path.at(t));
    if (!id) throw std::invalid_argument("inverse dynamics: the trajectory leaves the workspace");
    Vec3 i;
    for (int k = 0; k < kNumChains; ++k) i[k] = operating_point(drive.arm(k), id->tau[k], id->v[kArms + k]).current;
    return i;
  };
  constexpr double kDt = 1e-6;

  InverseSummary summary;
  RecordContext context = record_context(config);
  context.drive = &drive;  // the case's drives, or the default drive's data
  SummaryAccumulator record(context);
  Vec3 current_squares = Vec3::Zero(), torque_squares = Vec3::Zero();
  const double t_end = config.simulation.duration;
  const long n = std::max(1L, std::lround(t_end / config.output.interval));
  double work = 0, previous_power = 0, previous_t = 0;
  // T + V the payload brought in at the picks passed so far and took out at the places.
  const std::vector<PayloadSchedule::Change> changes = payload.changes(0.0, t_end);
  std::size_t next_change = 0;
  double payload_energy = 0;
  for (long k = 0; k <= n; ++k) {
    const double t = k == n ? t_end : static_cast<double>(k) * config.output.interval;
    for (; next_change < changes.size() && changes[next_change].t < t; ++next_change) {
      const PayloadSchedule::Change& c = changes[next_change];
      const auto at = inverse_dynamics(loaded, path.at(c.t));  // (q, v) alone: any model
      if (!at) throw std::invalid_argument("inverse dynamics: the trajectory leaves the workspace");
      const double change = kinetic_energy(loaded, at->q, at->v) + potential_energy(loaded, at->q) -
                            kinetic_energy(empty, at->q, at->v) - potential_energy(empty, at->q);
      payload_energy += c.picked ? change : -change;
      summary.sizing.payload_changes.push_back(
          {c.t, c.picked, (c.picked ? loaded : empty).mp, c.picked ? change : -change});
    }
    const Model& model = model_at(t);
    const auto id = inverse_dynamics(model, path.at(t));
    if (!id) throw std::invalid_argument("inverse dynamics: the trajectory leaves the workspace");
    // W by the trapezoidal rule on the output grid (the trajectory is smooth between samples).
    const double power = id->tau.dot(id->v.tail<3>()) + model.external_force.dot(id->v.head<3>());
    if (k > 0) work += 0.5 * (power + previous_power) * (t - previous_t);
    previous_power = power;
    previous_t = t;
    Sample s;
    s.t = t;
    s.q = id->q;
    s.v = id->v;
    s.lambda = id->lambda;
    s.tau = id->tau;
    s.constraint = constraint(model, id->q);
    s.constraint_velocity = constraint_jacobian(model, id->q) * id->v;
    s.energy = kinetic_energy(model, id->q, id->v) + potential_energy(model, id->q) - work - payload_energy;
    s.drive = true;
    s.inverse = true;
    s.acceleration = id->a;
    const Vec3 di_dt =
        (currents(model, t + kDt) - currents(model, std::max(0.0, t - kDt))) / (t + kDt - std::max(0.0, t - kDt));
    for (int i = 0; i < kNumChains; ++i) {
      const MotorOperatingPoint op = operating_point(drive.arm(i), id->tau[i], id->v[kArms + i], di_dt[i]);
      s.current[i] = op.current;
      s.voltage[i] = op.voltage;
      s.shaft_torque[i] = drive.motors[i].torque_constant * op.current;
      s.shaft_speed[i] = drive.gearboxes[i].ratio * id->v[kArms + i];
    }
    record.add(s);
    summary.peak_current = summary.peak_current.cwiseMax(s.current.cwiseAbs());
    summary.peak_voltage = summary.peak_voltage.cwiseMax(s.voltage.cwiseAbs());
    current_squares += s.current.cwiseAbs2();
    torque_squares += id->tau.cwiseAbs2();
    if (sink) sink->write(s);
    summary.peak_torque = summary.peak_torque.cwiseMax(id->tau.cwiseAbs());
    summary.peak_rate = summary.peak_rate.cwiseMax(id->v.tail<3>().cwiseAbs());
    ++summary.samples;
    summary.t_end = t;
  }
  summary.rms_current = (current_squares / static_cast<double>(std::max(1L, summary.samples))).cwiseSqrt();
  summary.rms_torque = (torque_squares / static_cast<double>(std::max(1L, summary.samples))).cwiseSqrt();
  summary.sizing.complete = true;
  summary.sizing.t_end = summary.t_end;
  record.finish(summary.sizing);
  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  summary.sizing.wall_seconds = summary.wall_seconds;
  return summary;
}

}  // namespace deltasim
