#pragma once
// The text of `deltasim info`: the resolved robot, its home pose and statics, and how far the
// home pose is from the singularities.
#include <string>

#include "deltasim/simulation/case.hpp"

namespace deltasim {

std::string robot_report(const CaseConfig& config);

/// What a case with drives asks of them, against their limits: the peaks along the planned
/// trajectory (its inverse dynamics) or at the holding pose, and each margin = limit / need
/// (below 1 the drive cannot follow; infinity where nothing is needed).
struct DriveMargins {
  double torque = 0, speed = 0, current = 0, rms_current = 0, voltage = 0;  ///< needs [N m, rad/s, A, A, V]
  double torque_margin = 0, speed_margin = 0, current_margin = 0, rms_current_margin = 0, voltage_margin = 0;
  bool along_trajectory = false;  ///< false: at the holding pose
};
DriveMargins drive_margins(const CaseConfig& config);

}  // namespace deltasim
