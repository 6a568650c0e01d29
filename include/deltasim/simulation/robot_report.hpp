#pragma once
// The text of `deltasim info`: the resolved robot, its home pose and statics, and how far the
// home pose is from the singularities.
#include <string>

#include "deltasim/simulation/case.hpp"

namespace deltasim {

std::string robot_report(const CaseConfig& config);

}  // namespace deltasim
