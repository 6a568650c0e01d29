#pragma once
// Plausibility of a drive's data, as warnings (the run goes on): a motor whose peak current at top
// speed needs more than the supply, torque and back-EMF constants that disagree in SI units, and
// current-loop gains far from what the motor's bandwidth gives.
#include <functional>
#include <string>
#include <vector>

#include "deltasim/model/actuation_config.hpp"

namespace deltasim {

/// One line per finding, naming the keys, and the arm ("drive.motor (arm 2): ...") when not every
/// arm's motor gives it; empty without drives or when nothing is odd.
std::vector<std::string> drive_warnings(const DriveConfig& drive);

/// What is said about each arm's drive: `say(i, arm)` is arm i's text ("" for nothing), with `arm`
/// naming the arm (" (arm 2)") or empty. The one text when all three arms give the same, else
/// each arm's that is not empty, named.
std::vector<std::string> said_per_arm(const std::function<std::string(int i, const std::string& arm)>& say);

}  // namespace deltasim
