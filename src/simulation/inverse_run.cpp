#include "deltasim/simulation/inverse_run.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "deltasim/formulation/initial_state.hpp"
#include "deltasim/model/dynamics.hpp"
#include "deltasim/model/inverse_dynamics.hpp"
#include "deltasim/model/kinematics.hpp"
#include "deltasim/model/trajectory.hpp"
#include "deltasim/output/hdf5_writer.hpp"

namespace deltasim {

InverseSummary run_inverse(const CaseConfig& config, Hdf5Writer* writer, SampleSink* sink) {
  const auto wall_start = std::chrono::steady_clock::now();
  if (config.trajectory.kind == TrajectoryKind::none)
    throw std::invalid_argument("inverse dynamics needs a planned trajectory: the case has no [trajectory] section");
  const Model model = build_model(config);
  const MechanicalPose pose = resolve_initial_pose(model, config.initial);
  const Trajectory path(model, config.trajectory, pose.q.head<3>());
  std::size_t accel = 0;
  if (writer)
    accel = writer->add_series("state/a", {"Xp", "Yp", "Zp", "phi1", "phi2", "phi3"},
                               {"m/s^2", "m/s^2", "m/s^2", "rad/s^2", "rad/s^2", "rad/s^2"});

  InverseSummary summary;
  const double t_end = config.simulation.duration;
  const long n = std::max(1L, std::lround(t_end / config.output.interval));
  double work = 0, previous_power = 0, previous_t = 0;
  for (long k = 0; k <= n; ++k) {
    const double t = k == n ? t_end : static_cast<double>(k) * config.output.interval;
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
    s.energy = kinetic_energy(model, id->q, id->v) + potential_energy(model, id->q) - work;
    if (writer) {
      writer->write(s);
      writer->write_series(accel, id->a.data());
    }
    if (sink) sink->write(s);
    summary.peak_torque = summary.peak_torque.cwiseMax(id->tau.cwiseAbs());
    summary.peak_rate = summary.peak_rate.cwiseMax(id->v.tail<3>().cwiseAbs());
    ++summary.samples;
    summary.t_end = t;
  }
  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return summary;
}

}  // namespace deltasim
