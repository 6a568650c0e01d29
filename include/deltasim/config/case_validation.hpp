#pragma once
// Checks of a parsed case that need the model: the initial pose assembles, its velocity is
// defined, and it is clear of the serial and parallel singularities.
#include <optional>
#include <string>

#include "deltasim/config/case_config.hpp"

namespace deltasim {

/// A description of what is wrong with the initial pose, or nothing.
std::optional<std::string> check_initial_pose(const CaseConfig& config);

/// What is wrong with the case's trajectory (an unreachable or singular waypoint, a path that
/// leaves the workspace or crosses a singularity), or nothing.
std::optional<std::string> check_planned_trajectory(const CaseConfig& config);

}  // namespace deltasim
