#pragma once
// Cases that are valid but probably not what was meant: a planned trajectory nothing follows, a
// duration that cuts the motion or holds long after it. The run goes on; front ends print these
// (the CLI as "deltasim: warning: ..." on stderr).
#include <string>
#include <vector>

#include "deltasim/simulation/case.hpp"

namespace deltasim {

/// What the case is used for: a forward run, or `inverse` (which always follows the trajectory).
enum class CaseUse { run, inverse };

/// End of the planned motion [s] from the trajectory's settings (0 without a trajectory).
double planned_trajectory_time(const TrajectoryConfig& trajectory);

/// One sentence per warning, without a prefix; empty when nothing looks wrong.
std::vector<std::string> case_warnings(const CaseConfig& config, CaseUse use = CaseUse::run);

}  // namespace deltasim
