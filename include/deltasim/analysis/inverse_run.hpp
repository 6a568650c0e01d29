#pragma once
// `deltasim inverse`: the report's five steps along the case's planned trajectory, sampled on
// the output grid: phi, phi', phi'', lambda and the motor torques, and the motor currents and
// voltages the case's drives (or the default drive, for a case without drives) need for them.
#include <string>

#include "deltasim/simulation/case.hpp"
#include "deltasim/simulation/simulate.hpp"

namespace deltasim {

struct InverseSummary {
  long samples = 0;
  double t_end = 0;
  Vec3 peak_torque = Vec3::Zero();   ///< max |tau_i| [N m]
  Vec3 rms_torque = Vec3::Zero();    ///< root mean square of tau_i over the samples [N m]
  Vec3 peak_rate = Vec3::Zero();     ///< max |phi_i'| [rad/s]
  Vec3 peak_current = Vec3::Zero();  ///< max |i_i| [A]
  Vec3 rms_current = Vec3::Zero();   ///< root mean square of i_i over the samples [A]
  Vec3 peak_voltage = Vec3::Zero();  ///< max |u_i| [V]
  double wall_seconds = 0;
  /// The sizing view of what the trajectory needs (run_record.hpp): the motor side, the margins
  /// against each motor's envelope at every sample, the steady winding temperature and the
  /// verdict, as a forward run with drives has them (without its limits: the needs are unlimited).
  RunSummary sizing;
};

/// Throws std::invalid_argument if the case has no trajectory or leaves the workspace. The
/// samples (with their accelerations, `state/a`) go to `sink` if given.
InverseSummary run_inverse(const CaseConfig& config, SampleSink* sink = nullptr);

}  // namespace deltasim
