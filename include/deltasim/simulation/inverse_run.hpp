#pragma once
// `deltasim inverse`: the report's five steps along the case's planned trajectory, sampled on
// the output grid: phi, phi', phi'', lambda and the motor torques.
#include <string>

#include "deltasim/config/case_config.hpp"
#include "deltasim/simulation/simulate.hpp"

namespace deltasim {

class Hdf5Writer;

struct InverseSummary {
  long samples = 0;
  double t_end = 0;
  Vec3 peak_torque = Vec3::Zero();  ///< max |tau_i| [N m]
  Vec3 peak_rate = Vec3::Zero();    ///< max |phi_i'| [rad/s]
  double wall_seconds = 0;
};

/// Throws std::invalid_argument if the case has no trajectory or leaves the workspace. With a
/// writer, the samples go to its file with /state/a beside the run datasets.
InverseSummary run_inverse(const CaseConfig& config, Hdf5Writer* writer, SampleSink* sink = nullptr);

}  // namespace deltasim
