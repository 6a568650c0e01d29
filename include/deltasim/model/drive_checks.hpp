#pragma once
// Plausibility of a drive's data, as warnings (the run goes on): a motor whose peak current at top
// speed needs more than the supply, torque and back-EMF constants that disagree in SI units, and
// current-loop gains far from what the motor's bandwidth gives.
#include <string>
#include <vector>

#include "deltasim/model/actuation_config.hpp"

namespace deltasim {

/// One line per finding, naming the keys; empty without drives or when nothing is odd.
std::vector<std::string> drive_warnings(const DriveConfig& drive);

}  // namespace deltasim
